"""The editor's document: one surface and its patch network.

Elements are known by their model ids everywhere (commands, selection,
inspector): the network never gives an id to another element and restores
removed ones under their old ids. The document has no Qt widgets, so
scripts and the model-level tests (the soak test) drive it without a window.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from quadcore.network import NetworkError, PatchNetwork
from quadcore.network.surface import Surface

__all__ = ["Document", "Figures", "irregular_marks", "plural", "problem_lines", "NetworkError"]


@dataclass(frozen=True)
class Figures:
    """The network's headline numbers, shown in the status bar."""

    corners: int
    sides: int
    patches: int
    quads: int
    irregular: int
    odd: int
    #: Filled patches whose quads are not usable as they are (folded, over a hole, over another patch).
    problems: int = 0

    def text(self) -> str:
        """One line for the status bar."""
        text = (f"{plural(self.patches, 'patch', 'patches')} · {plural(self.quads, 'quad')} · "
                f"{self.irregular} irregular · {self.odd} odd")
        if self.problems:
            text += f" · {plural(self.problems, 'problem')}"
        return text


def plural(n: int, one: str, many: str | None = None) -> str:
    """``"1 patch"``, ``"2 patches"``."""
    return f"{n} {one if n == 1 else (many or one + 's')}"


class Document:
    """A surface with its network, as edited by the window and its commands.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    network : quadcore.network.PatchNetwork, optional
        An existing network on ``surface`` (e.g. from a session file); a new
        empty one by default.
    """

    def __init__(self, surface: Surface, network: PatchNetwork | None = None) -> None:
        self.surface = surface
        self.network = network if network is not None else PatchNetwork(surface)
        self.session_path: Path | None = None

    @classmethod
    def open_surface(cls, path) -> "Document":
        """A new document with an empty network on the surface in ``path``.

        Raises
        ------
        quadcore.surface.SurfaceError
            If the file cannot be used as a surface.
        """
        return cls(Surface.load(path))

    def exists(self, selection: tuple | None) -> bool:
        """Whether ``(kind, model id)`` names an element of the network now (a ``"strip"`` is
        known by a side of it)."""
        if selection is None:
            return False
        kind, key = selection
        net = self.network
        table = {"corner": net.corners, "side": net.sides, "strip": net.sides, "patch": net.patches}.get(kind, {})
        return key in table

    def sides_between(self, a: int, b: int) -> list[int]:
        """The sides joining corners ``a`` and ``b``, oldest first (two if one is drawn)."""
        net = self.network
        return sorted(set(net.corner_sides(a)) & set(net.corner_sides(b)))

    # ------------------------------------------------------------ figures
    def figures(self) -> Figures:
        """Counts of the whole network (regenerates out-of-date patches)."""
        net = self.network
        quads = irregular = 0
        for p in net.patches:
            mesh = net.patch_mesh(p)
            if mesh is not None:
                quads += mesh.n_faces
                irregular += len(irregular_marks(mesh))
        problems = sum(1 for p in net.problems() if net.patch_mesh(p) is not None)
        return Figures(len(net.corners), len(net.sides), len(net.patches), quads, irregular,
                       len(net.odd_patches()), problems)


def irregular_marks(mesh) -> list[tuple[int, int]]:
    """(vertex index, valence) of the irregular vertices of one patch mesh.

    Boundary vertices are regular with one valence less than interior ones,
    so a side vertex of valence 4 is drawn like an interior valence-5
    vertex, and one of valence 2 like an interior valence-3 vertex: that is
    the "extra / missing edge" the paper's colours mean.
    """
    marks = []
    for v in mesh.irregular:
        valence = int(v.valence)
        location = getattr(v, "location", "interior")
        if location == "side":
            valence += 1
        elif location == "corner":
            valence += 2
        if valence == 4:
            continue
        marks.append((int(v.vertex), valence))
    return marks


def problem_lines(net) -> list[str]:
    """One line per patch with a problem, saying what an export of the network would get."""
    lines = []
    for p, reason in sorted(net.problems().items()):
        if net.patch_mesh(p) is None:
            lines.append(f"patch {p} is left out (it cannot be filled): {reason}")
        else:
            lines.append(f"patch {p}: {reason}")
    return lines
