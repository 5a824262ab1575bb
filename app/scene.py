"""Drawing a network's elements on a :class:`~app.viewport.Viewport`.

Shared by the window (whose :class:`NetworkView` redraws element by element
on change events) and the headless ``quadfill render`` command (which draws
everything once), so a screenshot shows exactly what the editor shows.
"""

from __future__ import annotations

import numpy as np

from .document import irregular_marks
from .viewport import Viewport

__all__ = ["home_view", "show_patch", "show_side", "show_corners", "show_network", "show_labels", "side_state",
           "patch_outline", "count_labels", "side_midpoint", "NetworkView"]


def patch_outline(net, patch_id: int) -> np.ndarray:
    """The patch's boundary loop as points along its side curves."""
    patch = net.patch(patch_id)
    return np.vstack([net.side(s).curve[:-1] if f else net.side(s).curve[::-1][:-1]
                      for s, f in zip(patch.sides, patch.forward)])


def side_state(net, side_id: int, selection=None, highlight=None, strip=frozenset(), doomed=frozenset()) -> str:
    """How a side is drawn, most important first.

    ``"highlight"`` (its count field is hovered or focused), ``"erase"`` (in
    ``doomed``: an erase stroke crossed it), ``"strip"`` (in ``strip``: the
    selected strip's sides), ``"selected"``, ``"odd"`` (a patch on it cannot
    be filled), ``"problem"`` (a patch on it has quads that are not usable
    as they are: folded, over a hole, or over another patch) or ``""``.
    """
    if highlight == side_id:
        return "highlight"
    if side_id in doomed:
        return "erase"
    if side_id in strip:
        return "strip"
    if selection == ("side", side_id):
        return "selected"
    patches = net.side_patches(side_id)
    if any(net.patch_mesh(p) is None for p in patches):
        return "odd"
    if any(net.problem(p) for p in patches):
        return "problem"
    return ""


def show_side(viewport: Viewport, net, side_id: int, selection=None, highlight=None, strip=frozenset(),
              doomed=frozenset()) -> None:
    """Draw one side in its current state (see :func:`side_state`)."""
    viewport.set_side(side_id, net.side(side_id).curve,
                      side_state(net, side_id, selection, highlight, strip, doomed), render=False)


def show_patch(viewport: Viewport, net, patch_id: int, selection=None) -> None:
    """Draw one patch: its quads, irregular vertices and folded quads, or a warning fill."""
    mesh = net.patch_mesh(patch_id)
    if mesh is None:
        viewport.set_patch(patch_id, None, None, state="odd", outline=patch_outline(net, patch_id),
                           render=False)
        return
    state = ("selected" if selection == ("patch", patch_id)
             else "problem" if net.problem(patch_id) else "")
    viewport.set_patch(patch_id, mesh.points, mesh.faces, irregular_marks(mesh), state=state,
                       folded=mesh.folded_faces, render=False)


def side_midpoint(curve: np.ndarray) -> np.ndarray:
    """The point halfway along a polyline, by length."""
    curve = np.asarray(curve, dtype=float)
    if len(curve) < 2:
        return curve[0]
    lengths = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(lengths)])
    half = 0.5 * along[-1]
    i = min(int(np.searchsorted(along, half, side="right")) - 1, len(lengths) - 1)
    t = (half - along[i]) / lengths[i] if lengths[i] > 0 else 0.0
    return curve[i] + t * (curve[i + 1] - curve[i])


def count_labels(net, selection) -> list[tuple[np.ndarray, str]]:
    """The edge count of every side of the selected patch (or of the selected side), at its middle."""
    if selection is None:
        return []
    kind, key = selection
    if kind == "patch" and key in net.patches:
        sides = net.patch(key).sides
    elif kind == "side" and key in net.sides:
        sides = (key,)
    elif kind == "strip" and key in net.sides:
        sides = net.strip(key)
    else:
        return []
    return [(side_midpoint(net.side(s).curve), str(net.side(s).count)) for s in sides]


def show_labels(viewport: Viewport, net, selection=None) -> None:
    """Show the selection's count labels (see :func:`count_labels`)."""
    viewport.set_labels(count_labels(net, selection), render=False)


def show_corners(viewport: Viewport, net, selection=None, pending=()) -> None:
    """Draw all corners, marking the selected one and those a tool collected (with symmetry on, and their
    mirrors: the loop being clicked is previewed on both halves)."""
    states = {c: "pending" for c in pending}
    if net.symmetry is not None:
        states.update({m: "pending" for m in map(net.corner_mirror, pending) if m is not None})
    if selection is not None and selection[0] == "corner":
        states[selection[1]] = "selected"
    viewport.set_corners({c: k.position for c, k in net.corners.items()}, states, render=False)


def show_network(viewport: Viewport, net, selection=None, pending=(), highlight=None, strip=frozenset()) -> None:
    """Draw every element of the network (after :meth:`Viewport.set_surface`)."""
    viewport.clear_network()
    for p in net.patches:
        show_patch(viewport, net, p, selection)
    for s in net.sides:
        show_side(viewport, net, s, selection, highlight, strip)
    show_corners(viewport, net, selection, pending)
    show_labels(viewport, net, selection)


def home_view(viewport: Viewport, net, *, up: str = "y", render: bool = False) -> None:
    """The default camera: facing the network's corners with ``up`` kept up, the network framed
    (an empty network: the front view of the whole surface)."""
    viewport.look_at_points([c.position for c in net.corners.values()], up=up, render=render)


class NetworkView:
    """Keeps a viewport showing the editor's network, selection and collected corners.

    Parameters
    ----------
    viewport : Viewport
    editor : app.state.EditorState
        Whose document, selection and pending corners are shown.

    Nothing here renders: the caller renders once its other views are up to date.
    """

    def __init__(self, viewport: Viewport, editor) -> None:
        self.viewport = viewport
        self.editor = editor
        #: The side whose count field is hovered or focused (drawn cyan), if any.
        self.highlighted_side: int | None = None
        #: The network's problems as last drawn (patch id to reason).
        self.drawn_problems: dict = {}
        #: The selected strip's sides, and the sides an erase stroke has crossed, as drawn now.
        self.strip: frozenset = frozenset()
        self.doomed: frozenset = frozenset()

    @property
    def net(self):
        return self.editor.doc.network

    def show_all(self) -> None:
        """Draw everything afresh (a new document)."""
        self.strip, self.doomed = self._strip(), frozenset()
        show_network(self.viewport, self.net, self.editor.selection, self.editor.pending, self.highlighted_side,
                     self.strip)
        self.drawn_problems = self.net.problems()

    def show_change(self, change) -> None:
        """Redraw exactly what a :class:`~quadcore.network.NetworkChange` touched."""
        net, vp = self.net, self.viewport
        for s in change.sides_removed:
            vp.remove_side(s, render=False)
        for p in change.patches_removed:
            vp.remove_patch(p, render=False)
        patches = (change.patches_added | change.patches_changed) - change.patches_removed
        patches = {p for p in patches if p in net.patches}
        for p in sorted(patches):
            self._patch(p)
        # An overlap is between two patches: an edit can slide a patch it did not regenerate under another
        # one, or out from under it, so every patch whose problem changed is redrawn too.
        problems = net.problems()
        recoloured = {p for p in set(problems) | set(self.drawn_problems)
                      if problems.get(p) != self.drawn_problems.get(p) and p in net.patches} - patches
        for p in sorted(recoloured):
            self._patch(p)
        patches |= recoloured
        self.drawn_problems = problems
        sides = (change.sides_added | change.sides_changed) - change.sides_removed
        # A patch turning odd or even recolours all of its sides.
        sides |= {s for p in patches for s in net.patch(p).sides}
        # The strip through the selected side may have grown or shrunk.
        strip, old = self._strip(), self.strip
        self.strip = strip
        sides |= strip ^ old
        for s in sorted(sides):
            if s in net.sides:
                self._side(s)
        if change.corners_added or change.corners_removed or change.corners_moved:
            self.show_corners()
        show_labels(vp, net, self.editor.selection)

    def highlight_side(self, side_id: int | None) -> bool:
        """Draw ``side_id`` highlighted (None: no side); True if anything changed."""
        old, self.highlighted_side = self.highlighted_side, side_id
        if old == side_id or self.editor.doc is None:
            return False
        for s in (old, side_id):
            if s is not None and s in self.net.sides:
                self._side(s)
        return True

    def show_selection(self, old, new) -> None:
        """Restyle the elements that were or are selected, and the count labels."""
        if self.editor.doc is None:
            return
        net = self.net
        strip, old_strip = self._strip(), self.strip
        self.strip = strip
        for s in strip ^ old_strip:
            if s in net.sides:
                self._side(s)
        for sel in (old, new):
            if sel is None:
                continue
            kind, key = sel
            if kind == "side" and key in net.sides:
                self._side(key)
            elif kind == "patch" and key in net.patches:
                self._patch(key)
        self.show_corners()
        show_labels(self.viewport, net, new)

    def show_corners(self) -> None:
        """Draw the corners with the selected and collected ones marked."""
        if self.editor.doc is not None:
            show_corners(self.viewport, self.net, self.editor.selection, self.editor.pending)

    def show_stroke(self) -> None:
        """Draw the sketch tool's stroke in progress, and mark the sides an erase stroke crossed."""
        stroke = self.editor.stroke
        if stroke is None:
            self.viewport.set_stroke([], render=False)
        else:
            self.viewport.set_stroke(stroke.pieces, erasing=stroke.erasing, snap=stroke.snap, corners=stroke.corners,
                                     mirror=self.net.symmetry, render=False)
        doomed = stroke.doomed if stroke is not None else frozenset()
        # With symmetry on the model erases each side with its mirror: both are marked.
        doomed = doomed | {m for s in doomed if s in self.net.sides and (m := self.net.side_mirror(s)) is not None}
        old, self.doomed = self.doomed, doomed
        for s in doomed ^ old:
            if s in self.net.sides:
                self._side(s)

    def _strip(self) -> frozenset:
        selection = self.editor.selection
        if selection is None or selection[0] != "strip" or selection[1] not in self.net.sides:
            return frozenset()
        return frozenset(self.net.strip(selection[1]))

    def _side(self, side_id: int) -> None:
        show_side(self.viewport, self.net, side_id, self.editor.selection, self.highlighted_side,
                  self.strip, self.doomed)

    def _patch(self, patch_id: int) -> None:
        show_patch(self.viewport, self.net, patch_id, self.editor.selection)
