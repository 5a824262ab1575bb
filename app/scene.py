"""Drawing a network's elements on a :class:`~app.viewport.Viewport`.

Shared by the window (which redraws element by element on change events)
and the headless ``quadfill render`` command (which draws everything once),
so a screenshot shows exactly what the editor shows.
"""

from __future__ import annotations

import numpy as np

from .document import irregular_marks
from .viewport import Viewport

__all__ = ["home_view", "draw_patch", "draw_side", "draw_corners", "draw_network", "side_state", "patch_outline"]


def patch_outline(net, patch_id: int) -> np.ndarray:
    """The patch's boundary loop as points along its side curves."""
    patch = net.patch(patch_id)
    return np.vstack([net.side(s).curve[:-1] if f else net.side(s).curve[::-1][:-1]
                      for s, f in zip(patch.sides, patch.forward)])


def side_state(net, side_id: int, selection=None) -> str:
    """``"selected"``, ``"odd"`` (a patch on it cannot be filled) or ``""``."""
    if selection == ("side", side_id):
        return "selected"
    if any(net.patch_mesh(p) is None for p in net.side_patches(side_id)):
        return "odd"
    return ""


def draw_side(viewport: Viewport, net, side_id: int, selection=None) -> None:
    """Draw one side in its current state."""
    viewport.set_side(side_id, net.side(side_id).curve, side_state(net, side_id, selection), render=False)


def draw_patch(viewport: Viewport, net, patch_id: int, selection=None) -> None:
    """Draw one patch: its quads and irregular vertices, or a warning fill."""
    mesh = net.patch_mesh(patch_id)
    if mesh is None:
        viewport.set_patch(patch_id, None, None, state="odd", outline=patch_outline(net, patch_id),
                           render=False)
        return
    state = "selected" if selection == ("patch", patch_id) else ""
    viewport.set_patch(patch_id, mesh.points, mesh.faces, irregular_marks(mesh), state=state,
                       render=False)


def draw_corners(viewport: Viewport, net, selection=None, pending=()) -> None:
    """Draw all corners, marking the selected one and those a tool collected."""
    states = {c: "pending" for c in pending}
    if selection is not None and selection[0] == "corner":
        states[selection[1]] = "selected"
    viewport.set_corners({c: k.position for c, k in net.corners.items()}, states, render=False)


def draw_network(viewport: Viewport, net, selection=None, pending=()) -> None:
    """Draw every element of the network (after :meth:`Viewport.set_surface`)."""
    viewport.clear_network()
    for p in net.patches:
        draw_patch(viewport, net, p, selection)
    for s in net.sides:
        draw_side(viewport, net, s, selection)
    draw_corners(viewport, net, selection, pending)


def home_view(viewport: Viewport, net, *, up: str = "y", render: bool = False) -> None:
    """The default camera: facing the network's corners with ``up`` kept up, the network framed
    (an empty network: the front view of the whole surface)."""
    viewport.look_at_points([c.position for c in net.corners.values()], up=up, render=render)
