"""Command line: ``python -m quadcore L0 L1 [L2 ...] [-o patch.obj] [--png patch.png] [--json]``.

Two to six edge counts, counter-clockwise: ``B R T L`` for a rectangle, ``B R L``
for a triangle, sides 0 to N-1 for the other shapes.

Prints the pattern the paper selects (or, with ``--selection quality``, the
quality-first fill), its parameters, the face count and
the irregular vertices; optionally writes the patch as OBJ or PLY (uv as x,
y and z = 0) and a PNG drawing. Bad input, the command's own syntax
included, gives a one-line error and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import InvalidSides
from .patch.quad_patch import QuadPatch, quadrangulate
from .patch.selection import SELECTIONS

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line like every other error here (argparse prints the usage too)."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"error: {message} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="python -m quadcore",
        description="Quadrangulate a 2- to 6-sided patch from its side edge counts (Takayama et al., "
        "and their SGP 2014 follow-up for 2, 5 and 6 sides).",
    )
    parser.add_argument(
        "sides", nargs="+",
        help="2 to 6 edge counts counter-clockwise: B R T L for a rectangle, B R L for a triangle",
    )
    parser.add_argument(
        "-o", "--output", metavar="MESH", help="write the patch as .obj or .ply, by the name's suffix (uv as x, y; z = 0)"
    )
    parser.add_argument("--png", metavar="PNG", help="write a drawing of the patch (a .png file)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument(
        "--selection", choices=SELECTIONS, default="paper",
        help="how the fill is chosen: the paper's rule (default) or quality first (no flat side vertex, "
        "fewest irregular vertices on the boundary, then the best layout)",
    )
    parser.add_argument(
        "--pattern", help="force a pattern (rect-0..rect-4, tri-1..tri-3, digon-0, digon-1, pent-0..pent-3, hex-0..hex-3)"
    )
    parser.add_argument("--rotation", type=int, help="force which side is the pattern's B")
    parser.add_argument(
        "--mirrored", action=argparse.BooleanOptionalAction, default=None,
        help="force the mirrored (or, with --no-mirrored, the unmirrored) placement",
    )
    parser.add_argument(
        "--control", action="append", default=[], metavar="NAME=VALUE",
        help="a pattern control, e.g. pX_left=1 or alpha=2 (repeatable)",
    )
    return parser


def _parse_int(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        if text.strip().lstrip("+-").isdigit():  # longer than Python turns into a number (4,300 digits)
            raise InvalidSides(
                f"{what} has {len(text.strip())} digits, far more than a patch within quadcore.MAX_FACES quads "
                "can have; use fewer edges"
            ) from None
        shown = text if len(text) <= 40 else text[:40] + "..."
        raise InvalidSides(f"{what} must be a whole number, got {shown!r}") from None


def _summary(patch: QuadPatch) -> dict:
    return {
        "sides": list(patch.sides),
        "pattern": patch.pattern,
        "params": patch.params,
        "controls": patch.controls,
        "control_ranges": {k: list(v) for k, v in patch.control_ranges.items()},
        "control_steps": patch.control_steps,
        "rotation": patch.rotation,
        "mirrored": patch.mirrored,
        "faces": patch.n_faces,
        "vertices": patch.n_vertices,
        "irregular": [
            {"vertex": int(v.vertex), "valence": v.valence, "location": v.location} for v in patch.irregular
        ],
    }


def _print_text(patch: QuadPatch) -> None:
    print(f"pattern: {patch.pattern}")
    print(f"sides: {' '.join(map(str, patch.sides))}")
    print("params: " + " ".join(f"{k}={v}" for k, v in patch.params.items()))
    if patch.controls:
        print("controls: " + " ".join(f"{k}={v}" for k, v in patch.controls.items()))
    print(f"faces: {patch.n_faces}")
    print(f"vertices: {patch.n_vertices}")
    print(f"irregular vertices: {len(patch.irregular)}")
    for v in patch.irregular:
        print(f"  vertex {v.vertex}: valence {v.valence} ({v.location})")


def _write(path: str, write) -> None:
    try:
        write()
    except OSError as error:
        raise InvalidSides(f"cannot write {path}: {error.strerror or error}") from None


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        sides = [_parse_int(text, "an edge count") for text in args.sides]
        controls = {}
        for item in args.control:
            name, sep, value = item.partition("=")
            if not sep:
                raise InvalidSides(f"a control is written NAME=VALUE, got {item!r}")
            name = name.strip()
            if name in controls:
                raise InvalidSides(f"control {name!r} is given twice; give each control once")
            controls[name] = _parse_int(value.strip(), f"control {name!r}")
        # Names first: a wrong one should not cost the build.
        if args.output is not None and Path(args.output).suffix.lower() not in (".obj", ".ply"):
            raise InvalidSides(f"-o writes .obj or .ply files, got {args.output!r}")
        if args.png is not None and Path(args.png).suffix.lower() != ".png":
            raise InvalidSides(f"--png writes PNG images, so its file name ends in .png, got {args.png!r}")
        patch = quadrangulate(
            sides, pattern=args.pattern, rotation=args.rotation, mirrored=args.mirrored, selection=args.selection,
            **controls,
        )
        if args.output is not None:
            import numpy as np

            from .network.export import write_mesh

            points = np.column_stack((patch.uv, np.zeros(patch.n_vertices)))
            _write(args.output, lambda: write_mesh(args.output, points, patch.faces))
        if args.png is not None:
            from .patch.draw import draw_patch

            _write(args.png, lambda: draw_patch(patch, args.png))
    except InvalidSides as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json:
        print(json.dumps(_summary(patch), indent=2))
    else:
        _print_text(patch)
    return 0


if __name__ == "__main__":
    sys.exit(main())
