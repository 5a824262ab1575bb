"""The inspector's input fields, made to live inside the editor window.

Two things a stock ``QSpinBox`` / ``QComboBox`` gets wrong here:

* A focused spinbox claims Ctrl+Z for its own text (a ``ShortcutOverride``),
  so the window's undo never fires while the artist's last click was on an
  arrow. The fields here let the window's undo and redo keys through; they
  have no text history worth keeping (a count is stepped, not typed at
  length).
* The other way round, a closed combo box does not claim Home, End, Page Up
  and Page Down, so the window's view shortcuts (Home frames the surface)
  took them and the list did not move. The fields here keep those keys.
* The viewport highlights the side whose count field is hovered or focused,
  so a count field knows which side it stands for and says when the pointer
  or the focus comes and goes.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, Qt, QTimer, Signal
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QAbstractSpinBox, QComboBox, QDoubleSpinBox, QSpinBox

__all__ = ["UNDO_KEYS", "REDO_KEYS", "is_undo_or_redo", "CountSpinBox", "ControlSpinBox", "AlternativeCombo",
           "EdgeLengthSpinBox"]

#: The window's undo and redo shortcuts (also used for its actions).
UNDO_KEYS = ("Ctrl+Z",)
REDO_KEYS = ("Ctrl+Shift+Z", "Ctrl+Y")
_WINDOW_KEYS = tuple(QKeySequence(k) for k in UNDO_KEYS + REDO_KEYS)


def is_undo_or_redo(event) -> bool:
    """Whether a key event is one of the window's undo or redo shortcuts."""
    pressed = QKeySequence(event.keyCombination())
    return any(pressed.matches(k) == QKeySequence.ExactMatch for k in _WINDOW_KEYS)


#: Keys a focused field moves through its values with, before any window shortcut.
_FIELD_KEYS = (Qt.Key_Home, Qt.Key_End, Qt.Key_PageUp, Qt.Key_PageDown)


class _PassesWindowKeys:
    """Mixin: the window's undo/redo keys are not claimed by the field, its navigation keys are."""

    def event(self, event) -> bool:  # noqa: D102 - Qt API
        if event.type() == QEvent.ShortcutOverride:
            if is_undo_or_redo(event):
                event.ignore()  # not overridden: the window's shortcut fires
                return True
            if event.key() in _FIELD_KEYS and not (event.modifiers() & ~Qt.KeypadModifier):
                event.accept()  # overridden: the key goes to the field
                return True
        return super().event(event)


class CountSpinBox(_PassesWindowKeys, QSpinBox):
    """A side's edge count.

    ``side_id`` is the side the field stands for now (the inspector reuses
    fields when the selection changes); ``attention`` fires whenever the
    pointer enters or leaves the field or it gains or loses focus.
    """

    attention = Signal()

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.side_id: int | None = None

    def enterEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().enterEvent(event)
        self.attention.emit()

    def leaveEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().leaveEvent(event)
        self.attention.emit()

    def focusInEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().focusInEvent(event)
        self.attention.emit()

    def focusOutEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().focusOutEvent(event)
        self.attention.emit()


class ControlSpinBox(_PassesWindowKeys, QSpinBox):
    """A pattern control's value."""


class EdgeLengthSpinBox(_PassesWindowKeys, QDoubleSpinBox):
    """The network's target edge length: a value typed takes effect on Enter, an arrow at once,
    each step by about a tenth of the value (Qt's adaptive steps)."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setKeyboardTracking(False)  # typing "0.05" must not re-count the network at "0.0"
        self.setStepType(QAbstractSpinBox.AdaptiveDecimalStepType)
        self.setDecimals(4)

    def set_surface_size(self, diagonal: float, shortest: float) -> None:
        """Fit the range and the shown digits to a surface: ``shortest`` up to its diagonal."""
        import math

        # Three significant digits of the shortest length the model takes.
        self.setDecimals(max(2, 2 - int(math.floor(math.log10(shortest)))))
        self.setRange(shortest, diagonal)


class AlternativeCombo(_PassesWindowKeys, QComboBox):
    """The pattern alternatives, with pictures drawn when they are looked at.

    ``icon_for(index)`` (set by the inspector) returns the picture of an
    item. Pictures are not drawn on the live path of a count step: the
    chosen item's is drawn once the counts have rested for
    :attr:`ICON_DELAY_MS`, the others when the list is opened.
    """

    ICON_DELAY_MS = 120

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.icon_for = None
        self._missing_icons: set[int] = set()
        self._icon_timer = QTimer(self)
        self._icon_timer.setSingleShot(True)
        self._icon_timer.timeout.connect(lambda: self._draw_icons([self.currentIndex()]))

    def set_items(self, texts, current: int) -> None:
        """Replace the items (signals blocked); their pictures come later."""
        self.blockSignals(True)
        try:
            self.clear()
            for text in texts:
                self.addItem(text)
            self._missing_icons = set(range(len(texts)))
            self.set_current_quietly(current)
        finally:
            self.blockSignals(False)

    def set_current_quietly(self, index: int) -> None:
        """Show ``index`` as chosen without asking for a change."""
        self.blockSignals(True)
        try:
            if self.currentIndex() != index:
                self.setCurrentIndex(index)
        finally:
            self.blockSignals(False)
        self._icon_timer.start(self.ICON_DELAY_MS)

    def redraw_icon(self, index: int) -> None:
        """The picture of ``index`` is out of date (its controls changed): draw it again soon."""
        self._missing_icons.add(index)
        self._icon_timer.start(self.ICON_DELAY_MS)

    def _draw_icons(self, indices) -> None:
        if self.icon_for is None:
            return
        for i in indices:
            if i in self._missing_icons and 0 <= i < self.count():
                self.setItemIcon(i, self.icon_for(i))
                self._missing_icons.discard(i)

    def showPopup(self) -> None:  # noqa: N802 - Qt API
        self._draw_icons(sorted(self._missing_icons))
        super().showPopup()
