"""The patch tool: click corners in turn; the loop closes into a patch."""

from __future__ import annotations

from quadcore.patch.shapes import NETWORK_SIDES

from .. import commands as cmd
from ..document import plural
from .base import Tool

__all__ = ["PatchTool"]

#: How many corners a patch may have: the shapes a network places on a surface.
MIN_SIDES, MAX_SIDES = min(NETWORK_SIDES), max(NETWORK_SIDES)


class PatchTool(Tool):
    """Collects corners (a click on the bare surface places one first) into the editor's
    pending corners; clicking the first corner again closes the loop into a patch of 2 to 6
    sides (:data:`~quadcore.shapes.NETWORK_SIDES`). A loop closes by itself at its 4th corner, as a
    rectangle, unless Shift is held to go on to a pentagon or a hexagon, and always at its
    6th. Existing sides are reused, so neighbours share them."""

    name, label, shortcut = "patch", "Patch", "P"
    hint = ("Click 3 or 4 corners in turn (or the surface for a new corner; Shift+click for a 5th and "
            "6th); click the first corner again to close a loop of 2, 3, 5 or 6. Esc cancels.")
    #: The loop closes by itself at this many corners unless Shift is held.
    CLOSES_AT = 4

    def prompt(self, editor) -> str:
        n = len(editor.pending)
        if not n:
            return self.hint
        if n == self.CLOSES_AT - 1:
            then = "click the first corner to close it, or a 4th corner to make a rectangle (Shift: go on)"
        elif n >= MIN_SIDES:
            then = "click the first corner to close it, or the next corner"
        else:
            then = "click the next corner"
        return f"Patch: {plural(n, 'corner')} so far; {then}. Esc cancels."

    def click(self, editor, pick, mods: frozenset = frozenset()) -> None:
        if pick.kind == "corner":
            corner = pick.key
        elif pick.point is None:
            editor.message("Missed the surface")
            return
        else:
            command = editor.run(cmd.AddCorner(editor.doc, pick.point))
            if command is None:
                return
            corner = command.corner_id
        pending = editor.pending
        if pending and corner == pending[0]:
            if len(pending) >= MIN_SIDES:
                self._close(editor)
            else:
                editor.message(f"A patch needs {MIN_SIDES} to {MAX_SIDES} corners")
        elif corner in pending:
            editor.message("That corner is already in the patch")
        else:
            editor.set_pending(pending + (corner,))
            n = len(editor.pending)
            if n == MAX_SIDES or (n == self.CLOSES_AT and "Shift" not in mods):
                self._close(editor)

    def _close(self, editor) -> None:
        corners = editor.pending
        editor.set_pending(())
        command = editor.run(cmd.MakePatch(editor.doc, corners))
        if command is not None:
            editor.select(("patch", command.patch_id))

    def cancel(self, editor) -> None:
        editor.set_pending(())
