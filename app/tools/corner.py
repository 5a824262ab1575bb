"""The corner tool: click the surface to place a corner."""

from __future__ import annotations

from .. import commands as cmd
from .base import Tool

__all__ = ["CornerTool"]


class CornerTool(Tool):
    """Places a corner where the surface is clicked; a click on a corner selects it."""

    name, label, shortcut = "corner", "Corner", "C"
    hint = "Click the surface to place a corner; click a corner to select it."

    def click(self, editor, pick, mods: frozenset = frozenset()) -> None:
        if pick.kind == "corner":
            editor.select(("corner", pick.key))
        elif pick.point is None:
            editor.message("Missed the surface: click on the model to place a corner")
        else:
            command = editor.run(cmd.AddCorner(editor.doc, pick.point))
            if command is not None:
                editor.select(("corner", command.corner_id))
