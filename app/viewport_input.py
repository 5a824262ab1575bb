"""The viewport's mouse and keys: clicks, corner drags, the orbit, count steps.

A Qt event filter on the interactor widget. A left press on a corner (in
the select tool) drags it along the surface; any other left drag orbits
the view about the surface point under the press (:mod:`app.navigation`);
a left press and release in place is a click for the active tool. Middle
drag (pan) and the plain wheel (zoom) go on to VTK. The wheel with Ctrl
steps the selected side's count, one undoable step per notch.

VTK's own key bindings ('w' wireframe, 'e'/'q' exit, 'j'/'t' style, '3'
stereo, ...) would surprise an artist or stop the viewport, so no key
reaches VTK; the editor's keys are window shortcuts, which Qt matches
before the key gets here.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, Qt

__all__ = ["ViewportInput", "CLICK_SLOP"]

#: A press and release closer than this (in logical pixels) is a click, not an orbit.
CLICK_SLOP = 4


class ViewportInput(QObject):
    """Event filter turning viewport input into editor actions (see module notes)."""

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.press_pos = None
        self.dragging = None  # (corner id, start position)
        self._wheel_rest = 0  # wheel angle not yet turned into a count step

    def _moved_beyond_slop(self, pos) -> bool:
        if self.press_pos is None:
            return True
        d = pos - self.press_pos
        return abs(d.x()) > CLICK_SLOP or abs(d.y()) > CLICK_SLOP

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        w = self.window
        t = event.type()
        if t in (QEvent.KeyPress, QEvent.KeyRelease):
            return True
        try:
            if t == QEvent.MouseButtonPress and event.button() == Qt.LeftButton:
                return self._press(event)
            if t == QEvent.MouseMove:
                return self._move(event)
            if t == QEvent.MouseButtonRelease and event.button() == Qt.LeftButton:
                return self._release(event)
            if t == QEvent.Wheel and event.modifiers() & Qt.ControlModifier:
                return self._count_wheel(event)
        except Exception as error:  # never let an event handler kill the editor
            self.dragging = None
            self.press_pos = None
            w.navigation.end_orbit()
            w.report_error(error)
            return True
        return False

    def _press(self, event) -> bool:
        w = self.window
        self.press_pos = event.position()
        pick = w.pick_at(event.position())
        if w.tool == "select" and w.doc is not None and pick.kind == "corner":
            corner = w.doc.network.corner(pick.key)
            self.dragging = (pick.key, corner.position.copy())
            w.select(("corner", pick.key))
            return True
        w.navigation.begin_orbit(pick, event.position())
        return True  # the orbit is ours, not VTK's trackball

    def _move(self, event) -> bool:
        w = self.window
        if self.dragging is not None:
            w.drag_corner_to(self.dragging[0], event.position())
            return True
        if w.navigation.orbiting:
            if self._moved_beyond_slop(event.position()):
                self.press_pos = None  # a drag now, not a click
                w.navigation.orbit_to(event.position())
            return True
        return False

    def _release(self, event) -> bool:
        w = self.window
        if self.dragging is not None:
            corner_id, start = self.dragging
            self.dragging = None
            self.press_pos = None
            w.finish_drag(corner_id, start)
            return True
        w.navigation.end_orbit()
        click = self.press_pos is not None and not self._moved_beyond_slop(event.position())
        self.press_pos = None
        if click:
            w.click_at(event.position())
        return True

    def _count_wheel(self, event) -> bool:
        """Ctrl+wheel: step the selected side's count by one per notch (120 units)."""
        w = self.window
        if w.selected_side() is None:
            return False  # nothing to step: VTK zooms as for a plain wheel
        self._wheel_rest += event.angleDelta().y()
        while abs(self._wheel_rest) >= 120:
            step = 1 if self._wheel_rest > 0 else -1
            self._wheel_rest -= 120 * step
            w.step_selected_count(step)
        return True
