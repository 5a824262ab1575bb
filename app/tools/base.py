"""What every tool is: handlers for the left button and keys, fed picks, never Qt events.

The viewport's event filter (:mod:`app.viewport_input`) turns Qt input into
calls on the active tool and hands it :class:`~app.viewport.Pick` values
(what lies under the pointer); a tool changes the network only through
undoable commands run by the :class:`~app.state.EditorState` it is given,
so tools can be driven in tests with no window at all.

A left press goes to :meth:`Tool.press` first. A tool that returns True
owns the drag: the moves and the release come to :meth:`Tool.move` and
:meth:`Tool.release`. Otherwise the drag orbits the view, and a press and
release in place is a :meth:`Tool.click`.

Handlers that care which modifier keys were held get them as ``mods``, a
frozenset of ``"Shift"``, ``"Ctrl"`` and ``"Alt"`` (Qt-free, so tests build
them by hand).
"""

from __future__ import annotations

__all__ = ["Tool"]


class Tool:
    """Base of the editor's tools: every handler does nothing by default."""

    #: Registry key, toolbar and menu label, shortcut, and the status bar's idle prompt.
    name = ""
    label = ""
    shortcut = ""
    hint = ""

    def prompt(self, editor) -> str:
        """The status bar's prompt for what to do next with this tool."""
        return self.hint

    def press(self, editor, pick, mods: frozenset = frozenset()) -> bool:
        """A left press; True keeps the drag for this tool instead of orbiting."""
        return False

    def move(self, editor, pick) -> None:
        """The pointer moved during a drag this tool kept."""

    def release(self, editor, pick) -> None:
        """The end of a drag this tool kept."""

    def click(self, editor, pick, mods: frozenset = frozenset()) -> None:
        """A left press and release in place (a Ctrl+click on a side never gets here: it selects
        the side's strip whatever the tool, see :mod:`app.viewport_input`)."""

    def key(self, editor, key: str) -> bool:
        """A key pressed in the viewport (``"Shift+Q"``, as Qt writes it) that no shortcut took;
        True if the tool used it."""
        return False

    def cancel(self, editor) -> None:
        """Drop what the tool has collected (Esc, or another tool chosen)."""
