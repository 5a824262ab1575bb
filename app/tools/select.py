"""The select tool: click a corner, side or patch; drag a corner along the surface."""

from __future__ import annotations

import numpy as np
from quadcore.network import NetworkError

from .. import commands as cmd
from .base import Tool

__all__ = ["SelectTool"]


class SelectTool(Tool):
    """Selects what is clicked; a press on a corner drags it, its quads following live."""

    name, label, shortcut = "select", "Select", "S"
    hint = ("Click a corner, side or patch to select it; drag a corner to move it "
            "(left-drag elsewhere orbits, middle pans, wheel zooms, F frames all).")

    def __init__(self) -> None:
        self.drag: tuple[int, np.ndarray] | None = None  # corner id, its position when the drag began

    def press(self, editor, pick) -> bool:
        self.drag = None
        if pick.kind != "corner":
            return False
        self.drag = (pick.key, editor.doc.network.corner(pick.key).position.copy())
        editor.select(("corner", pick.key))
        return True

    def move(self, editor, pick) -> None:
        # Off the surface the corner stays where it last was. The live moves
        # bypass the undo stack; the release records the whole drag.
        if self.drag is not None and pick.point is not None:
            try:
                editor.doc.network.move_corner(self.drag[0], pick.point)
            except NetworkError as error:
                editor.report(error)

    def release(self, editor, pick) -> None:
        if self.drag is None:
            return
        (corner, start), self.drag = self.drag, None
        end = editor.doc.network.corner(corner).position.copy()
        if not np.array_equal(start, end):
            editor.run(cmd.MoveCorner(editor.doc, corner, start, end))

    def click(self, editor, pick, extend: bool = False) -> None:
        editor.select((pick.kind, pick.key) if pick.kind in ("corner", "side", "patch") else None)
