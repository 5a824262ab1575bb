"""The viewport's mouse and keys: the active tool's gestures, the orbit, count steps.

A Qt event filter on the interactor widget. A left press goes to the
active tool (:mod:`app.tools`) with what lies under it; if the tool keeps
the drag (the select tool on a corner), the moves and the release go to it
too, otherwise the drag orbits the view about the surface point under the
press (:mod:`app.navigation`), and a press and release in place is a click
for the tool. Middle drag (pan) and the plain wheel (zoom) go on to VTK.
The wheel with Ctrl steps the selected side's count, one undoable step per
notch.

VTK's own key bindings ('w' wireframe, 'e'/'q' exit, 'j'/'t' style, '3'
stereo, ...) would surprise an artist or stop the viewport, so no key
reaches VTK; the editor's keys are window shortcuts, which Qt matches
before the key gets here, and the rest are offered to the active tool.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QKeySequence

__all__ = ["ViewportInput", "CLICK_SLOP", "modifier_names"]

#: A press and release closer than this (in logical pixels) is a click, not an orbit.
CLICK_SLOP = 4

_MODIFIERS = ((Qt.ShiftModifier, "Shift"), (Qt.ControlModifier, "Ctrl"), (Qt.AltModifier, "Alt"))


def modifier_names(modifiers) -> frozenset:
    """Qt's keyboard modifiers as the tools' names for them (see :mod:`app.tools.base`)."""
    return frozenset(name for flag, name in _MODIFIERS if modifiers & flag)


class ViewportInput(QObject):
    """Event filter turning viewport input into calls on the active tool (see module notes)."""

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.press_pos = None
        self.captured = None  # the tool that kept the current drag
        self._wheel_rest = 0  # wheel angle not yet turned into a count step

    def _moved_beyond_slop(self, pos) -> bool:
        if self.press_pos is None:
            return True
        d = pos - self.press_pos
        return abs(d.x()) > CLICK_SLOP or abs(d.y()) > CLICK_SLOP

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        w = self.window
        t = event.type()
        try:
            if t == QEvent.KeyPress and w.doc is not None:
                w.editor.tool.key(w.editor, QKeySequence(event.keyCombination()).toString())
            if t in (QEvent.KeyPress, QEvent.KeyRelease):
                return True
            if t == QEvent.MouseButtonPress and event.button() == Qt.LeftButton:
                return self._press(event)
            if t == QEvent.MouseMove:
                return self._move(event)
            if t == QEvent.MouseButtonRelease and event.button() == Qt.LeftButton:
                return self._release(event)
            if t == QEvent.Wheel and event.modifiers() & Qt.ControlModifier:
                return self._count_wheel(event)
        except Exception as error:  # never let an event handler kill the editor
            self.captured = None
            self.press_pos = None
            w.navigation.end_orbit()
            w.report_error(error)
            return True
        return False

    def _press(self, event) -> bool:
        w = self.window
        self.press_pos = event.position()
        pick = w.pick_at(event.position())
        mods = modifier_names(event.modifiers())
        if "Ctrl" in mods and pick.kind == "side":
            return True  # a Ctrl+click on a side selects its strip, on release (see _release)
        if w.doc is not None and w.editor.tool.press(w.editor, pick, mods):
            self.captured = w.editor.tool
            return True
        w.navigation.begin_orbit(pick, event.position())
        return True  # the orbit is ours, not VTK's trackball

    def _move(self, event) -> bool:
        w = self.window
        if self.captured is not None:
            self.captured.move(w.editor, w.pick_at(event.position()))
            return True
        if w.navigation.orbiting:
            if self._moved_beyond_slop(event.position()):
                self.press_pos = None  # a drag now, not a click
                w.navigation.orbit_to(event.position())
            return True
        return False

    def _release(self, event) -> bool:
        w = self.window
        tool, self.captured = self.captured, None
        if tool is not None:
            self.press_pos = None
            tool.release(w.editor, w.pick_at(event.position()))
            return True
        w.navigation.end_orbit()
        click = self.press_pos is not None and not self._moved_beyond_slop(event.position())
        self.press_pos = None
        if click and w.doc is not None:
            pick, mods = w.pick_at(event.position()), modifier_names(event.modifiers())
            if "Ctrl" in mods and pick.kind == "side":
                w.editor.select_strip(pick.key)
            else:
                w.editor.tool.click(w.editor, pick, mods)
        return True

    def _count_wheel(self, event) -> bool:
        """Ctrl+wheel: step the selected side's count (or every count of the selected strip) by one
        per notch (120 units)."""
        w = self.window
        if w.editor.selected("side") is None and w.editor.selected("strip") is None:
            return False  # nothing to step: VTK zooms as for a plain wheel
        self._wheel_rest += event.angleDelta().y()
        while abs(self._wheel_rest) >= 120:
            step = 1 if self._wheel_rest > 0 else -1
            self._wheel_rest -= 120 * step
            w.editor.step_selected_count(step)
        return True
