"""The select tool: click a corner, side or patch; drag a corner along the surface; drag a side to bend it."""

from __future__ import annotations

import numpy as np
from quadcore.network import NetworkError

from .. import commands as cmd
from .base import Tool

__all__ = ["SelectTool", "bent_curve"]

#: A press and release on a side closer than this (display pixels) is a click, not a bend.
CLICK_SLOP_PX = 4.0


def bent_curve(curve: np.ndarray, grabbed: np.ndarray, target: np.ndarray) -> np.ndarray:
    """A side's curve with the point ``grabbed`` on it pulled to ``target``, its ends kept.

    The pull is shared out along the curve by arc length with a smooth
    weight, 1 at the grabbed point and 0 at the corners, so the side bends
    as a whole and stays put where it meets them. The points are not on the
    surface: the model moves them onto it.

    Parameters
    ----------
    curve : ndarray (k, 3)
    grabbed : ndarray (3,)
        A point on (or next to) the curve.
    target : ndarray (3,)

    Returns
    -------
    ndarray (k, 3)
    """
    curve = np.asarray(curve, dtype=float)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    if along[-1] <= 0.0:
        return curve.copy()
    s = along / along[-1]
    at = s[int(np.argmin(np.linalg.norm(curve - grabbed, axis=1)))]
    at = min(max(at, 1e-3), 1.0 - 1e-3)  # a grab at a corner still bends the side, not the corner
    x = np.where(s <= at, s / at, (1.0 - s) / (1.0 - at))
    weight = x * x * (3.0 - 2.0 * x)  # smoothstep: no kink at the grabbed point or the corners
    return curve + weight[:, None] * (np.asarray(target, dtype=float) - np.asarray(grabbed, dtype=float))


class SelectTool(Tool):
    """Selects what is clicked; a press on a corner drags it, its quads following live; a drag
    from a side bends it, its patches following live (one undoable step on release)."""

    name, label, shortcut = "select", "Select", "S"
    hint = ("Click a corner, side or patch to select it; drag a corner to move it, a side to bend it "
            "(left-drag elsewhere orbits, middle pans, wheel zooms, F frames all).")

    def __init__(self) -> None:
        self.drag: tuple[int, np.ndarray] | None = None  # corner id, its position when the drag began
        self.bend: dict | None = None  # side id, its curve, the grabbed point, the press position
        self.bent: np.ndarray | None = None  # the bent curve shown now

    def press(self, editor, pick, mods: frozenset = frozenset()) -> bool:
        self.drag = self.bend = self.bent = None
        if pick.kind == "side" and pick.anchor is not None:
            self.bend = {"side": pick.key, "curve": editor.doc.network.side(pick.key).curve.copy(),
                         "grabbed": np.asarray(pick.anchor, dtype=float), "screen": pick.screen,
                         "before": editor.begin_bend(pick.key)}
            return True
        if pick.kind != "corner":
            return False
        self.drag = (pick.key, editor.doc.network.corner(pick.key).position.copy())
        editor.select(("corner", pick.key))
        return True

    def move(self, editor, pick) -> None:
        if self.bend is not None:
            self._bend_to(editor, pick)
            return
        # Off the surface the corner stays where it last was. The live moves
        # bypass the undo stack; the release records the whole drag.
        if self.drag is not None and pick.point is not None:
            try:
                editor.doc.network.move_corner(self.drag[0], pick.point)
            except NetworkError as error:
                editor.report(error)

    def _bend_to(self, editor, pick) -> None:
        start = self.bend["screen"]
        if self.bent is None and (pick.screen is None or start is None
                                  or np.hypot(*np.subtract(pick.screen, start)) <= CLICK_SLOP_PX):
            return  # not a drag yet
        if pick.point is None:
            return  # off the surface: the side keeps the last bend shown
        bent = bent_curve(self.bend["curve"], self.bend["grabbed"], pick.point)
        if self.bent is not None and np.array_equal(bent, self.bent):
            return
        # Live, as a corner drag: the side and its patches follow; the release makes it one undo step.
        self.bent = bent
        editor.bend_live(self.bend["side"], bent)

    def release(self, editor, pick) -> None:
        if self.bend is not None:
            self._bend_to(editor, pick)
            bend, bent, self.bend, self.bent = self.bend, self.bent, None, None
            if bent is None:  # pressed and released in place: a click on the side
                editor.select(("side", bend["side"]))
                return
            editor.bend_side(bend["side"], bent, before=bend["before"])
            return
        if self.drag is None:
            return
        (corner, start), self.drag = self.drag, None
        end = editor.doc.network.corner(corner).position.copy()
        if not np.array_equal(start, end):
            editor.run(cmd.MoveCorner(editor.doc, corner, start, end))

    def click(self, editor, pick, mods: frozenset = frozenset()) -> None:
        editor.select((pick.kind, pick.key) if pick.kind in ("corner", "side", "patch") else None)

    def cancel(self, editor) -> None:
        if self.bend is not None:
            if self.bent is not None:
                editor.cancel_bend(self.bend["before"])
            self.bend = self.bent = None
