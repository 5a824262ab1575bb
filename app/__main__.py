"""``quadfill``: the editor, and its headless commands.

Usage::

    quadfill [SURFACE] [--session FILE] [--verbose]      open the editor (the demo session by default)
    quadfill render SESSION -o shot.png [--size WxH] [--up y|z]
    quadfill export SESSION -o mesh.obj [--strict] [--half positive|negative]      (or .ply)
    quadfill symmetrize IN OUT [--axis x|y|z] [--offset F] [--keep positive|negative]      (OUT .obj or .vtp)

Bad input never produces a traceback: a one-line error on stderr and exit
status 2 (usage) or 1 (a file that cannot be used). ``export`` prints one
``warning:`` line per patch with a problem (left out because it cannot be
filled, or exported with folded quads or over another patch); with ``--strict``
it then writes nothing and exits with status 3. ``--half`` writes one half of
a session with symmetry on, its seam exactly on the plane (for a mirror modifier).
``symmetrize`` writes a nearly symmetric surface made exactly symmetric (one
half mirrored), about the plane found when none is given.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

__all__ = ["main", "render_session", "export_session", "symmetrize_file", "ProblemsFound", "EXIT_PROBLEMS"]


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1280x800, got {text!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size must be between 16 and 8192 pixels a side, got {text!r}")
    return w, h


#: Exit status of ``export --strict`` when the network has problems.
EXIT_PROBLEMS = 3


class ProblemsFound(Exception):
    """``export --strict`` refused a network with problems (the lines say which)."""

    def __init__(self, lines: list[str]) -> None:
        super().__init__(f"{len(lines)} patch(es) with problems; nothing written (--strict)")
        self.lines = lines


def render_session(session, output, size=(1280, 800), up: str = "y") -> None:
    """Render a session to a PNG exactly as the editor draws it.

    Uses an off-screen ``pyvista.Plotter`` (EGL or an X server, whichever
    VTK finds), with the editor's render settings and default camera.

    Parameters
    ----------
    session : path-like
        Session file.
    output : path-like
        PNG to write.
    size : (int, int)
        Image width and height in pixels.
    up : {"y", "z"}
        The axis kept up by the default camera.
    """
    import pyvista as pv
    from quadcore.network.session import load_session

    from . import scene
    from .viewport import Viewport

    network = load_session(session)
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    try:
        viewport = Viewport(plotter)
        viewport.set_surface(network.surface)
        scene.show_network(viewport, network)
        scene.home_view(viewport, network, up=up)
        plotter.screenshot(str(output))
    finally:
        plotter.close()


def export_session(session, output, *, strict: bool = False, warn=None, half: str | None = None) -> int:
    """Write a session's welded quad mesh (OBJ or PLY by suffix); returns the face count.

    Parameters
    ----------
    strict : bool
        Refuse (:class:`ProblemsFound`, nothing written) if any patch has a problem.
    warn : callable(str), optional
        Called with one line per patch with a problem, before anything is written.
    half : {None, "positive", "negative"}
        With symmetry on, write only that side of the plane (see
        :meth:`quadcore.PatchNetwork.welded_mesh`).
    """
    from quadcore.network.session import load_session

    from .document import problem_lines

    if Path(output).suffix.lower() not in (".obj", ".ply"):
        raise ValueError(f"the output must end in .obj or .ply, got {str(output)!r}")
    network = load_session(session)
    lines = problem_lines(network)
    for line in lines:
        if warn is not None:
            warn(line)
    if strict and lines:
        raise ProblemsFound(lines)
    mesh = network.welded_mesh(half=half)
    if mesh.n_faces == 0:
        raise ValueError("the session has no filled patch, so there is no quad mesh to export")
    mesh.save(output)
    return mesh.n_faces


def symmetrize_file(source, output, axis: str | None = None, offset: float | None = None,
                    keep: str = "positive") -> tuple:
    """Write a surface made exactly symmetric (:func:`quadcore.symmetrized_surface`) to ``output``.

    Parameters
    ----------
    source, output : path-like
        The surface to read (any mesh format), the one to write (``.obj`` or ``.vtp``).
    axis : {None, "x", "y", "z"}
        The plane's axis; None: the plane the surface is nearly symmetric about
        (:func:`quadcore.find_near_symmetry`).
    offset : float, optional
        The plane's offset; without it, the offset the surface is nearest
        symmetric at (along ``axis``).
    keep : {"positive", "negative"}
        The half kept and mirrored.

    Returns
    -------
    (Surface, str, float)
        The surface as written (path and hash set), and the plane.

    Raises
    ------
    ValueError
        For an offset without an axis, an output of another format, or a
        surface with no near symmetry to find.
    """
    from quadcore.network.surface import SAVE_SUFFIXES, Surface
    from quadcore.network.symmetrize import NEAR_SYMMETRY_TOLERANCE, find_near_symmetry, symmetrized_surface

    if Path(output).suffix.lower() not in SAVE_SUFFIXES:
        raise ValueError(f"the output must end in {' or '.join(SAVE_SUFFIXES)} (formats that keep every coordinate "
                         f"exactly), got {str(output)!r}")
    if offset is not None and axis is None:
        raise ValueError("--offset needs --axis: the plane is axis = offset")
    surface = Surface.load(source)
    if offset is None:
        found = find_near_symmetry(surface, axis=axis)
        if found is None:
            about = "an x, y or z plane" if axis is None else f"any {axis} plane"
            raise ValueError(f"{str(source)!r} is not nearly mirror symmetric about {about} (the mirror images of "
                             f"its vertices lie over {NEAR_SYMMETRY_TOLERANCE:g} of its size from it): give the "
                             "plane with --axis and --offset")
        axis, offset = found
    saved = symmetrized_surface(surface, axis, offset, keep=keep).save(output)
    return saved, axis, offset


def _headless(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="quadfill", description="quadfill headless commands")
    sub = parser.add_subparsers(dest="command", required=True)
    render = sub.add_parser("render", help="render a session to a PNG")
    render.add_argument("session", type=Path)
    render.add_argument("-o", "--output", type=Path, required=True)
    render.add_argument("--size", type=_size, default=(1280, 800), help="WxH, default 1280x800")
    render.add_argument("--up", choices=("y", "z"), default="y", help="the axis kept up (default y)")
    export = sub.add_parser("export", help="export a session's quad mesh as OBJ or PLY")
    export.add_argument("session", type=Path)
    export.add_argument("-o", "--output", type=Path, required=True)
    export.add_argument("--strict", action="store_true",
                        help=f"write nothing and exit with status {EXIT_PROBLEMS} if any patch has a problem")
    export.add_argument("--half", choices=("positive", "negative"),
                        help="with symmetry on: write only the patches on that side of the plane (where the axis "
                             "coordinate is above / below it), the seam's vertices exactly on the plane")
    symmetrize = sub.add_parser("symmetrize", help="make a nearly symmetric surface exactly symmetric: one half "
                                                   "cut at the plane, mirrored and welded to it")
    symmetrize.add_argument("input", type=Path, help="the surface (any mesh format quadfill opens)")
    symmetrize.add_argument("output", type=Path, help="the symmetric surface to write (.obj or .vtp)")
    symmetrize.add_argument("--axis", choices=("x", "y", "z"),
                            help="the plane's axis (default: the plane the surface is nearly symmetric about)")
    symmetrize.add_argument("--offset", type=float,
                            help="the plane is axis = offset (default: where the surface is most symmetric)")
    symmetrize.add_argument("--keep", choices=("positive", "negative"), default="positive",
                            help="the half kept and mirrored: where the axis coordinate is above (positive, the "
                                 "default) or below the plane's")
    args = parser.parse_args(argv)
    from quadcore.network.session import SessionError
    from quadcore.network.surface import SurfaceError

    try:
        if args.command == "render":
            render_session(args.session, args.output, args.size, args.up)
            print(f"wrote {args.output}")
        elif args.command == "symmetrize":
            saved, axis, offset = symmetrize_file(args.input, args.output, args.axis, args.offset, args.keep)
            print(f"wrote {args.output} ({saved.n_triangles} triangles, symmetric about {axis} = {offset:.6g}, "
                  f"the {args.keep} half mirrored)")
        else:
            n = export_session(args.session, args.output, strict=args.strict, half=args.half,
                               warn=lambda line: print(f"quadfill: warning: {line}", file=sys.stderr))
            print(f"wrote {args.output} ({n} quads)")
    except ProblemsFound as error:
        print(f"quadfill: error: {error}", file=sys.stderr)
        return EXIT_PROBLEMS
    except (SessionError, SurfaceError, OSError, ValueError) as error:
        print(f"quadfill: error: {error}", file=sys.stderr)
        return 1
    return 0


def _editor(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="quadfill",
        description="Sketch-and-fill retopology editor. Also: 'quadfill render SESSION -o shot.png' "
                    "'quadfill export SESSION -o mesh.obj' and 'quadfill symmetrize IN OUT'.")
    parser.add_argument("surface", nargs="?", type=Path,
                        help="a triangle mesh to open with an empty network (a .json opens as a session)")
    parser.add_argument("--session", type=Path, help="a session file to open")
    parser.add_argument("--verbose", action="store_true",
                        help="also print diagnostics (VTK's warnings among them) to the terminal; "
                             "they always go to the log file")
    args = parser.parse_args(argv)
    from .logs import setup_logging

    setup_logging(verbose=args.verbose)

    from PySide6.QtWidgets import QApplication

    from .window import DEMO_SESSION, MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("quadfill")
    app.setOrganizationName("quadfill")
    session, surface = args.session, args.surface
    if session is None and surface is not None and surface.suffix.lower() == ".json":
        session, surface = surface, None  # a session given where a surface was expected
    if session is None and surface is None and DEMO_SESSION.is_file():
        session = DEMO_SESSION
    window = MainWindow(surface=surface, session=session)
    window.show()
    window.files.offer_recovery()
    return app.exec()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``quadfill`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    # The meshing's band solves are small: OpenBLAS's threads only wait on one another there, and on a
    # busy machine they made a stroke's update 4-12 times slower (bench_sketch.py). Read when numpy is
    # first imported, which is after this; a value the caller set is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    if argv and argv[0] in ("render", "export", "symmetrize"):
        return _headless(argv)
    return _editor(argv)


if __name__ == "__main__":
    raise SystemExit(main())
