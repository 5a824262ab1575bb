"""The editor's document: one surface, its patch network, and stable ids.

The model (:class:`quadcore.network.PatchNetwork`) never reuses an id, so
when an undo re-creates a deleted corner, side or patch, the model hands out
a *new* id. Commands on the undo stack must keep working across any number
of undo/redo rounds, so they never hold model ids: they hold *handles*,
which are the id an element got when it was first created. The document
maps handles to the element's current model id and back
(:meth:`Document.current` / :meth:`Document.handle`), and a command that
re-creates an element rebinds its handle (:meth:`Document.rebind`).

The document itself has no Qt widgets, so scripts and the model-level tests
(the soak test) drive it without a window.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from quadcore.network import NetworkError, PatchNetwork
from quadcore.surface import Surface

__all__ = ["Document", "Figures", "SideRecord", "PatchRecord", "irregular_marks", "plural", "problem_lines",
           "NetworkError"]


@dataclass(frozen=True)
class Figures:
    """The network's headline numbers, shown in the status bar."""

    corners: int
    sides: int
    patches: int
    quads: int
    irregular: int
    odd: int
    #: Filled patches whose quads are not usable as they are (folded, over a hole).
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


@dataclass(frozen=True)
class SideRecord:
    """What is needed to re-create a side: its corners (handles) and count."""

    handle: int
    start: int
    end: int
    count: int


@dataclass(frozen=True)
class PatchRecord:
    """What is needed to re-create a patch: its sides (handles, in loop order)
    and its pattern controls."""

    handle: int
    sides: tuple
    controls: dict


class Document:
    """A surface with its network, as edited by the window and its commands.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    network : quadcore.network.PatchNetwork, optional
        An existing network on ``surface`` (e.g. from a session file); a new
        empty one by default.
    """

    KINDS = ("corner", "side", "patch")

    def __init__(self, surface: Surface, network: PatchNetwork | None = None) -> None:
        self.surface = surface
        self.network = network if network is not None else PatchNetwork(surface)
        self.session_path: Path | None = None
        # handle -> current id and current id -> handle, per kind.
        self._current = {k: {} for k in self.KINDS}
        self._handle = {k: {} for k in self.KINDS}

    @classmethod
    def open_surface(cls, path) -> "Document":
        """A new document with an empty network on the surface in ``path``.

        Raises
        ------
        quadcore.surface.SurfaceError
            If the file cannot be used as a surface.
        """
        return cls(Surface.load(path))

    # ------------------------------------------------------------- handles
    def current(self, kind: str, handle: int) -> int:
        """The model id an element's handle refers to now."""
        return self._current[kind].get(handle, handle)

    def handle(self, kind: str, model_id: int) -> int:
        """The stable handle of the element with this model id."""
        return self._handle[kind].get(model_id, model_id)

    def rebind(self, kind: str, handle: int, model_id: int) -> None:
        """Record that the element known by ``handle`` now has ``model_id``."""
        old = self._current[kind].pop(handle, None)
        if old is not None:
            self._handle[kind].pop(old, None)
        if model_id != handle:
            self._current[kind][handle] = model_id
            self._handle[kind][model_id] = handle

    # ------------------------------------------------------------- records
    def side_record(self, side_id: int) -> SideRecord:
        """A side as handles, to re-create it later."""
        side = self.network.side(side_id)
        return SideRecord(self.handle("side", side_id), self.handle("corner", side.corners[0]),
                          self.handle("corner", side.corners[1]), side.count)

    def patch_record(self, patch_id: int) -> PatchRecord:
        """A patch as handles, to re-create it later."""
        patch = self.network.patch(patch_id)
        return PatchRecord(self.handle("patch", patch_id),
                           tuple(self.handle("side", s) for s in patch.sides), dict(patch.controls))

    def exists(self, selection: tuple | None) -> bool:
        """Whether ``(kind, model id)`` names an element of the network now."""
        if selection is None:
            return False
        kind, key = selection
        net = self.network
        table = {"corner": net.corners, "side": net.sides, "patch": net.patches}.get(kind, {})
        return key in table

    def find_side(self, a: int, b: int) -> int | None:
        """Model id of the side joining corners ``a`` and ``b`` (model ids), if any."""
        net = self.network
        shared = set(net.corner_sides(a)) & set(net.corner_sides(b))
        return min(shared) if shared else None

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



def problem_lines(net, name=None) -> list[str]:
    """One line per patch with a problem, saying what an export of the network would get.

    Parameters
    ----------
    net : quadcore.network.PatchNetwork
    name : callable(patch id) -> str, optional
        How to call a patch (the editor shows handles); ``"patch <id>"`` by default.
    """
    name = name or (lambda p: f"patch {p}")
    lines = []
    for p, reason in sorted(net.problems().items()):
        if net.patch_mesh(p) is None:
            lines.append(f"{name(p)} is left out (it cannot be filled): {reason}")
        else:
            lines.append(f"{name(p)}: {reason}")
    return lines
