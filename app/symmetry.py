"""Mirror symmetry in the editor: the toggle (toolbar and View menu), its undoable command, the plane drawn.

Turning symmetry on offers the plane the surface is symmetric about
(:meth:`quadcore.PatchNetwork.suggested_symmetry`, found once per surface);
a surface with none says so and stays as it is.  From then on the model makes
every edit on both halves (:mod:`quadcore.network.symmetry`), so the tools,
their live drags and their undo need nothing of their own: a dragged
corner's mirror moves with it, frame by frame.
"""

from __future__ import annotations

import numpy as np

from . import commands as cmd

__all__ = ["SetSymmetry", "SymmetryControl", "plane_outline"]


def plane_outline(surface, axis: str, offset: float, margin: float = 0.08) -> np.ndarray:
    """The four corners of the plane ``axis = offset`` across the surface's bounding box (a little larger)."""
    k = "xyz".index(axis)
    low, high = surface.points.min(axis=0), surface.points.max(axis=0)
    grow = margin * (high - low)
    low, high = low - grow, high + grow
    u, v = [i for i in range(3) if i != k]
    corners = np.zeros((4, 3))
    corners[:, k] = offset
    corners[:, u] = [low[u], high[u], high[u], low[u]]
    corners[:, v] = [low[v], low[v], high[v], high[v]]
    return corners


def describe(plane) -> str:
    axis, offset = plane
    return f"{axis} = {offset:.4g}"


class SetSymmetry(cmd.NetworkCommand):
    """Turn symmetry on about a plane (mirroring the half that has elements), or off.

    Undo of turning it on removes the mirrors it made and puts back the corners
    it moved onto the plane; redo puts them back under their ids (so later
    commands holding those ids still apply).

    Parameters
    ----------
    doc : Document
    plane : (str, float) or None
        ``(axis, offset)``, or None to turn it off.
    """

    def __init__(self, doc, plane) -> None:
        super().__init__(doc, f"Symmetry {describe(plane)}" if plane is not None else "Symmetry off")
        self.old = doc.network.symmetry
        self.new = plane
        self._made: dict | None = None
        self._moved: dict = {}  # corner -> (position before, position on the plane)

    def _do(self, first: bool) -> None:
        net = self.net
        if self.new is None:
            net.set_symmetry(None)
            return
        if not first:
            for c, (_, on_plane) in self._moved.items():
                net.move_corner(c, on_plane)
            net.set_symmetry(*self.new, mirror=False)
            net.restore(self._made)
            return
        ids = (set(net.corners), set(net.sides), set(net.patches))
        positions = {c: corner.position.copy() for c, corner in net.corners.items()}
        net.set_symmetry(*self.new)
        self._moved = {c: (p, net.corner(c).position.copy()) for c, p in positions.items()
                       if not np.array_equal(p, net.corner(c).position)}
        self._made = net.records(corners=sorted(set(net.corners) - ids[0]), sides=sorted(set(net.sides) - ids[1]),
                                 patches=sorted(set(net.patches) - ids[2]), mirrors=False)

    def _undo(self) -> None:
        net = self.net
        if self.new is None:
            net.set_symmetry(*self.old, mirror=False)
            return
        net.set_symmetry(None)
        cmd._remove(net, self._made)
        for c, (before, _) in self._moved.items():
            net.move_corner(c, before)


class SymmetryControl:
    """The symmetry toggle of a window (one action, on the tools bar and in the View menu) and the plane drawn.

    Parameters
    ----------
    window : MainWindow
    menu : QMenu
        The View menu.
    toolbar : QToolBar
    """

    def __init__(self, window, menu, toolbar) -> None:
        self.window = window
        self._found: dict = {}  # id(surface) -> (surface, its plane or None)
        self._shown = ("nothing yet",)
        menu.addSeparator()
        self.action = window._action("&Mirror Symmetry", self.toggle, "Ctrl+M",
                                     "Edit both halves of a symmetric surface at once", menu, toolbar)
        self.action.setCheckable(True)
        self.sync()

    def suggested(self, doc):
        """The plane the document's surface is symmetric about (found once per surface), or None."""
        key = id(doc.surface)
        if key not in self._found or self._found[key][0] is not doc.surface:
            self._found[key] = (doc.surface, doc.network.suggested_symmetry())
        return self._found[key][1]

    def toggle(self) -> None:
        window, doc = self.window, self.window.doc
        try:
            if doc is None:
                window.statusBar().showMessage("Open a surface first: symmetry mirrors its network.", 6000)
                return
            if doc.network.symmetry is not None:
                window.run(SetSymmetry(doc, None))
                return
            plane = self.suggested(doc)
            if plane is None:
                window.statusBar().showMessage(
                    "This surface is not mirror symmetric about an x, y or z plane (to a millionth of its size), "
                    "so there is no symmetry to turn on.", 10000)
                return
            if window.run(SetSymmetry(doc, plane)) is not None:
                window.statusBar().showMessage(f"Symmetry on about {describe(plane)}: every edit is mirrored.", 6000)
        finally:
            self.sync()

    def sync(self) -> None:
        """Show the document's symmetry: the action's check mark and the plane in the viewport."""
        doc = self.window.doc
        plane = None if doc is None else doc.network.symmetry
        self.action.setChecked(plane is not None)
        shown = (None if doc is None else id(doc.surface), plane)
        if shown == self._shown:  # called after every edit: draw only when the plane changed
            return
        self._shown = shown
        self.action.setText("&Mirror Symmetry" + (f" ({describe(plane)})" if plane is not None else ""))
        outline = None if plane is None else plane_outline(doc.surface, *plane)
        self.window.viewport.set_mirror_plane(outline, render=False)
        self.window.viewport.render()
