"""What the editor is doing, with no Qt in it: the document, the active tool, the selection,
and the corners a tool has collected.

Tools (:mod:`app.tools`) read and change it; the window subscribes and
shows each change (status bar, viewport, inspector). Tests drive it, its
tools and their commands without a window.
"""

from __future__ import annotations

from typing import Callable

from . import commands as cmd
from .document import Document
from .tools import TOOLS, Tool

__all__ = ["EditorState", "Listener"]

#: A selection's kind -> the keyword of :class:`~app.commands.DeleteItems` that takes it.
_DELETE_KEYWORD = {"corner": "corners", "side": "sides", "patch": "patches"}

#: Called as ``listener(what, detail)``: ``what`` is "tool", "selection" (detail: the previous
#: selection), "pending", "message" (detail: the text and how many ms to show it) or "error"
#: (detail: the exception).
Listener = Callable[[str, object], None]


class EditorState:
    """The editor's state and the tools' one way to act.

    Parameters
    ----------
    run : callable(command) -> command or None
        Executes an undoable command and pushes it (the window's, which
        shows a refusal and returns None).
    """

    def __init__(self, run: Callable) -> None:
        self.run = run
        self.doc: Document | None = None
        self.tools: dict[str, Tool] = {name: tool() for name, tool in TOOLS.items()}
        self.tool: Tool = next(iter(self.tools.values()))  # the first in the toolbar
        self.selection: tuple | None = None  # (kind, model id)
        self.pending: tuple[int, ...] = ()  # corners the tool has collected, in order
        self._listeners: list[Listener] = []

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` on every change; returns the function that stops it."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def _tell(self, what: str, detail=None) -> None:
        for listener in list(self._listeners):
            listener(what, detail)

    def set_document(self, doc: Document | None) -> None:
        """Start on a new document: nothing selected or collected (the caller redraws)."""
        self.doc, self.selection, self.pending = doc, None, ()

    def set_tool(self, name: str) -> None:
        """Switch the active tool by its name in :data:`app.tools.TOOLS`; the old one is cancelled."""
        if name not in self.tools:
            raise ValueError(f"unknown tool {name!r}; the tools are {', '.join(self.tools)}")
        self.tool.cancel(self)
        self.tool = self.tools[name]
        self._tell("tool")

    def cancel(self) -> None:
        """Esc: the active tool drops what it has collected."""
        self.tool.cancel(self)

    def select(self, selection: tuple | None) -> None:
        """Select ``(kind, model id)`` or nothing."""
        old, self.selection = self.selection, selection
        self._tell("selection", old)

    def set_pending(self, corners) -> None:
        """The corners the active tool has collected so far."""
        corners = tuple(corners)
        if corners != self.pending:
            self.pending = corners
            self._tell("pending")

    def message(self, text: str, ms: int = 3000) -> None:
        """A short note for the artist (a missed click, a refused step), shown for ``ms``."""
        self._tell("message", (text, ms))

    def report(self, error: Exception) -> None:
        """An edit the model refused, or a failure: the window says so."""
        self._tell("error", error)

    def selected(self, kind: str) -> int | None:
        """The selected element's model id if it is a ``kind`` and exists, else None."""
        if self.doc is not None and self.selection is not None and self.selection[0] == kind \
                and self.doc.exists(self.selection):
            return self.selection[1]
        return None

    def prune(self) -> None:
        """After an undo or redo: forget a selection or collected corners that are gone."""
        if self.doc is None:
            return
        if self.selection is not None and not self.doc.exists(self.selection):
            self.select(None)
        self.set_pending(c for c in self.pending if c in self.doc.network.corners)

    # ------------------------------------------------------------- edits
    def set_count(self, side_id: int, count: int) -> None:
        """Set a side's count (a spinbox step; steps of one side merge into one undo entry)."""
        if self.doc is not None:
            self.run(cmd.SetCount(self.doc, side_id, count))

    def step_selected_count(self, step: int) -> None:
        """Add (+1) or remove (-1) an edge on the selected side: one undoable step each time."""
        side = self.selected("side")
        if side is None:
            self.message("Select a side first: +/− and Ctrl+wheel step its edge count", 4000)
            return
        count = self.doc.network.side(side).count + step
        if count < 1:
            self.message("A side needs at least 1 edge")
            return
        self.run(cmd.SetCount(self.doc, side, count, merge=False))

    def set_fill(self, patch_id: int, fill, text: str = "Change pattern") -> None:
        """Choose how a patch is filled (a :class:`quadcore.FillChoice`); ``text`` names the undo entry."""
        if self.doc is not None:
            self.run(cmd.SetFill(self.doc, patch_id, fill, text))

    def fix_parity(self) -> None:
        """Apply the model's minimal parity fix as one undoable step."""
        if self.doc is None:
            return
        if not self.doc.network.odd_patches():
            self.message("Every patch already has an even total")
            return
        command = self.run(cmd.FixParity(self.doc))
        if command is not None:
            self.message(f"Fixed parity: changed {len(command.new)} side(s) by one", 4000)

    def delete_selection(self) -> None:
        """Delete the selection with everything that depends on it."""
        if self.doc is None or self.selection is None:
            return
        kind, key = self.selection
        command = cmd.DeleteItems(self.doc, **{_DELETE_KEYWORD[kind]: [key]})
        self.select(None)
        self.run(command)
