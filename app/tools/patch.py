"""The patch tool: click corners in turn; the loop closes into a patch."""

from __future__ import annotations

from .. import commands as cmd
from ..document import plural
from .base import Tool

__all__ = ["PatchTool"]


class PatchTool(Tool):
    """Collects corners (a click on the bare surface places one first) into the editor's
    pending corners; clicking the first corner again closes the loop, and the loop closes by
    itself at the largest size. Existing sides are reused, so neighbours share them."""

    name, label, shortcut = "patch", "Patch", "P"
    hint = ("Click 3 or 4 corners in turn (or the surface for a new corner); "
            "click the first corner again to close a triangle. Esc cancels.")
    #: How many corners a patch may have.
    SIZES = (3, 4)

    def prompt(self, editor) -> str:
        n = len(editor.pending)
        if not n:
            return self.hint
        return (f"Patch: {plural(n, 'corner')} so far; "
                + ("click the first corner to close a triangle, or a 4th corner"
                   if n == 3 else "click the next corner") + ". Esc cancels.")

    def click(self, editor, pick) -> None:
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
            if len(pending) >= min(self.SIZES):
                self._close(editor)
            else:
                editor.message("A patch needs 3 or 4 corners")
        elif corner in pending:
            editor.message("That corner is already in the patch")
        else:
            editor.set_pending(pending + (corner,))
            if len(editor.pending) == max(self.SIZES):
                self._close(editor)

    def _close(self, editor) -> None:
        corners = editor.pending
        editor.set_pending(())
        command = editor.run(cmd.MakePatch(editor.doc, corners))
        if command is not None:
            editor.select(("patch", command.patch_id))

    def cancel(self, editor) -> None:
        editor.set_pending(())
