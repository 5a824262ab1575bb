"""Mirror symmetry in the editor: the toggle (toolbar and View menu), its undoable command, the plane drawn,
and symmetrizing a surface that is only nearly symmetric (Tools menu).

Turning symmetry on offers the plane the surface is symmetric about
(:meth:`quadcore.PatchNetwork.suggested_symmetry`, found once per surface).
A surface that is only nearly symmetric (a scan:
:func:`quadcore.find_near_symmetry`) is offered symmetrizing instead: its
half on the positive side of the plane mirrored
(:func:`quadcore.symmetrized_surface`), saved as a new surface file, opened
in place of the old one with an empty network, and symmetry turned on.  Only
a surface with no network is symmetrized: the network's corners and quads lie
on the old surface and would not fit the new one.  A surface with no plane at
all says so and stays as it is.  From then on the model makes every edit on
both halves (:mod:`quadcore.network.symmetry`), so the tools, their live drags
and their undo need nothing of their own: a dragged corner's mirror moves
with it, frame by frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtWidgets import QFileDialog, QMessageBox

from quadcore.network import NetworkError
from quadcore.network.surface import SAVE_SUFFIXES
from quadcore.network.symmetrize import NEAR_SYMMETRY_TOLERANCE, find_near_symmetry, symmetrized_surface
from quadcore.network.symmetry import SymmetryPlane, mirror_maps

from . import commands as cmd
from .document import plural

__all__ = ["SetSymmetry", "SymmetryControl", "plane_outline", "SYMMETRIC_SURFACE_FILTER"]

#: The formats a symmetrized surface is saved in (they keep every coordinate exactly).
SYMMETRIC_SURFACE_FILTER = "Wavefront OBJ (*.obj);;VTK PolyData (*.vtp)"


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
    """The symmetry toggle of a window (one action, on the tools bar and in the View menu), the plane drawn, and
    the Tools menu's *Symmetrize Surface…*.

    Parameters
    ----------
    window : MainWindow
    menu : QMenu
        The View menu.
    toolbar : QToolBar
    tools_menu : QMenu, optional
        The Tools menu, for *Symmetrize Surface…*.
    """

    def __init__(self, window, menu, toolbar, tools_menu=None) -> None:
        self.window = window
        self._found: dict = {}  # id(surface) -> (surface, its plane or None)
        self._near: dict = {}  # id(surface) -> (surface, the plane it is nearly symmetric about or None)
        self._shown = ("nothing yet",)
        menu.addSeparator()
        self.action = window._action("&Mirror Symmetry", self.toggle, "Ctrl+M",
                                     "Edit both halves of a symmetric surface at once", menu, toolbar)
        self.action.setCheckable(True)
        if tools_menu is not None:
            tools_menu.addSeparator()
        self.symmetrize_action = window._action(
            "S&ymmetrize Surface…", self.symmetrize, None,
            "Make a nearly symmetric surface (a scan) exactly symmetric: mirror one half, save it, open it",
            tools_menu)
        self.sync()

    def suggested(self, doc):
        """The plane the document's surface is exactly symmetric about, triangles too (found once per surface),
        or None."""
        key = id(doc.surface)
        if key not in self._found or self._found[key][0] is not doc.surface:
            plane = doc.network.suggested_symmetry()
            if plane is not None:
                try:  # what set_symmetry checks: vertices within the tolerance may still have unmirrored triangles
                    mirror_maps(doc.surface, SymmetryPlane("xyz".index(plane[0]), plane[1]))
                except NetworkError:
                    plane = None
            self._found[key] = (doc.surface, plane)
        return self._found[key][1]

    def near(self, doc):
        """The plane the document's surface is nearly symmetric about (found once per surface), or None."""
        key = id(doc.surface)
        if key not in self._near or self._near[key][0] is not doc.surface:
            self._near[key] = (doc.surface, find_near_symmetry(doc.surface))
        return self._near[key][1]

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
                near = self.near(doc)
                if near is not None:
                    self.symmetrize(near, offered=True)
                    return
                window.statusBar().showMessage(
                    "This surface is not mirror symmetric about an x, y or z plane, not even nearly (to "
                    f"{NEAR_SYMMETRY_TOLERANCE:.0%} of its size), so there is no symmetry to turn on.", 10000)
                return
            if window.run(SetSymmetry(doc, plane)) is not None:
                window.statusBar().showMessage(f"Symmetry on about {describe(plane)}: every edit is mirrored.", 6000)
        finally:
            self.sync()

    # ------------------------------------------------------------ symmetrizing
    def symmetrize(self, plane=None, offered: bool = False) -> bool:
        """Symmetrize the document's surface about ``plane`` (by default the one it is nearly symmetric about):
        ask where to save the new surface, open it with an empty network, turn symmetry on.

        ``offered``: asked for by turning symmetry on, so first ask whether to.
        Returns whether the new surface was opened.
        """
        window, doc = self.window, self.window.doc
        status = window.statusBar()
        try:
            if doc is None:
                status.showMessage("Open a surface first: symmetrizing mirrors half of it.", 6000)
                return False
            if plane is None and self.suggested(doc) is not None:
                status.showMessage(f"This surface is already exactly symmetric, about {describe(self.suggested(doc))}:"
                                   " turn Mirror Symmetry on (Ctrl+M).", 10000)
                return False
            plane = plane if plane is not None else self.near(doc)
            if plane is None:
                QMessageBox.warning(
                    window, "Cannot symmetrize",
                    "This surface is not mirror symmetric about an x, y or z plane, not even nearly (to "
                    f"{NEAR_SYMMETRY_TOLERANCE:.0%} of its size), so there is no plane to mirror it about.\n\n"
                    "To mirror it about a plane of your choice, use the command line:\n"
                    "quadfill symmetrize IN OUT --axis x --offset 0", QMessageBox.Ok)
                return False
            net = doc.network
            if net.corners:
                QMessageBox.warning(
                    window, "Cannot symmetrize",
                    f"The surface has a network on it ({plural(len(net.corners), 'corner')}, "
                    f"{plural(len(net.patches), 'patch', 'patches')}). Symmetrizing makes a new surface, on which "
                    "this network's corners, sides and quads would not lie, so it is done on a surface with no "
                    "network only.\n\nSave this session if you want to keep it, open the surface again "
                    "(File > Open Surface), and symmetrize it before you start the network.", QMessageBox.Ok)
                return False
            if offered:
                answer = QMessageBox.question(
                    window, "Symmetrize the surface?",
                    f"This surface is only nearly mirror symmetric about {describe(plane)} (within "
                    f"{NEAR_SYMMETRY_TOLERANCE:.0%} of its size); mirror symmetry needs it exactly symmetric, "
                    "triangles and all.\n\nMake it so: keep its half on the positive side of the plane, mirror "
                    "it, save the result as a new surface file and open that, with symmetry on?",
                    QMessageBox.Yes | QMessageBox.No, QMessageBox.Yes)
                if answer != QMessageBox.Yes:
                    status.showMessage("Symmetry stays off: the surface is not exactly symmetric.", 8000)
                    return False
            return self._symmetrize_to_file(doc, plane)
        finally:
            self.sync()

    def _symmetrize_to_file(self, doc, plane) -> bool:
        window, files = self.window, self.window.files
        folder = doc.surface.path.parent if doc.surface.path is not None else Path.cwd()
        stem = doc.surface.path.stem if doc.surface.path is not None else "surface"
        path, chosen = QFileDialog.getSaveFileName(window, "Save the symmetric surface",
                                                   str(folder / f"{stem}_symmetric.obj"), SYMMETRIC_SURFACE_FILTER)
        if not path:
            window.statusBar().showMessage("Symmetrize cancelled: nothing written.", 6000)
            return False
        path = Path(path)
        if path.suffix.lower() not in SAVE_SUFFIXES:
            path = path.with_name(path.name + (".vtp" if "VTK" in chosen else ".obj"))
        source = doc.surface
        if source.path is not None and path.resolve() == source.path.resolve():
            QMessageBox.warning(window, "Cannot symmetrize",
                                f"{path.name} is the surface open now: saving over it would change the surface "
                                "that sessions made on it refer to. Choose another name.", QMessageBox.Ok)
            return False
        if not files.open_made_surface(path, lambda: symmetrized_surface(source, *plane).save(path),
                                       "Cannot symmetrize surface"):
            return False
        new = window.doc
        self._found[id(new.surface)] = (new.surface, plane)  # the plane it was made about, to the bit
        if window.run(SetSymmetry(new, plane)) is None:
            return False
        window.statusBar().showMessage(
            f"Symmetrized about {describe(plane)} and saved as {path.name} "
            f"({plural(new.surface.n_triangles, 'triangle')}): symmetry is on.", 10000)
        return True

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
