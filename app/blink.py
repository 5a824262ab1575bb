"""A text cursor that stops blinking when nobody types, as GTK's does after ten seconds.

A count field left focused kept its cursor blinking, and every blink repaints
part of the inspector: about 3% of a core on the software renderer, which
breaks the editor's idle budget (under 2%) with nothing happening. After
:data:`BLINK_TIMEOUT_MS` without a key or a click the cursor stays on, steady;
the next key or click brings the blinking back.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, QTimer
from PySide6.QtWidgets import QApplication

__all__ = ["BLINK_TIMEOUT_MS", "BlinkTimeout"]

#: How long the cursor blinks after the last key or click.
BLINK_TIMEOUT_MS = 10_000

_WAKING_EVENTS = frozenset({QEvent.KeyPress, QEvent.MouseButtonPress, QEvent.FocusIn, QEvent.Wheel})


class BlinkTimeout(QObject):
    """Stops the application's cursor blinking ``timeout_ms`` after the last input (an event filter)."""

    def __init__(self, parent: QObject, timeout_ms: int = BLINK_TIMEOUT_MS) -> None:
        super().__init__(parent)
        app = QApplication.instance()
        flash_ms = self._flash_ms = app.cursorFlashTime() or 1000
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(timeout_ms)
        self._timer.timeout.connect(lambda: QApplication.setCursorFlashTime(0))
        app.installEventFilter(self)
        self._timer.start()
        # A plain value, not self: the wrapper may be gone when the object is destroyed.
        self.destroyed.connect(lambda *_: QApplication.setCursorFlashTime(flash_ms)
                               if QApplication.instance() else None)

    def eventFilter(self, watched, event) -> bool:  # noqa: N802 - Qt API
        if event.type() in _WAKING_EVENTS:
            if QApplication.cursorFlashTime() == 0:
                QApplication.setCursorFlashTime(self._flash_ms)
            self._timer.start()
        return False
