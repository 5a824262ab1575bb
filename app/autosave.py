"""The recovery copy of unsaved work.

A crash must lose seconds, not a minute: the copy is written shortly after
every change (undo and redo included), once the edits pause or at the
latest :attr:`Autosave.DELAY_MS` after the first unsaved one, and removed on a
clean exit or a save. It is not a file the artist chose, so it is never
listed under Open Recent.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from PySide6.QtCore import QObject, QStandardPaths, QTimer

__all__ = ["Autosave", "default_autosave_path"]


def default_autosave_path() -> Path:
    """Where the recovery copy lives by default: the user's data folder for quadfill."""
    folder = QStandardPaths.writableLocation(QStandardPaths.AppDataLocation) or str(Path.home())
    return Path(folder) / "autosave.json"


class Autosave(QObject):
    """Calls ``write()`` a little after a change.

    Parameters
    ----------
    path : path-like
        The recovery file.
    write : callable() -> bool
        Writes the copy (the window's :meth:`~app.window.MainWindow.autosave`).
    """

    #: At most this long (ms) between the first unsaved change and its copy.
    DELAY_MS = 2000

    def __init__(self, path, write: Callable[[], bool], parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.path = Path(path)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(write)

    def schedule(self) -> None:
        """Note a change: the copy is written within :attr:`DELAY_MS`.

        A running countdown is not restarted, so a long run of edits (a held
        spinbox arrow) is still copied every couple of seconds.
        """
        if not self._timer.isActive():
            self._timer.start(self.DELAY_MS)

    def stop(self) -> None:
        """Cancel a pending copy."""
        self._timer.stop()

    @property
    def pending(self) -> bool:
        """Whether a copy is due."""
        return self._timer.isActive()

    def remove(self) -> None:
        """Delete the recovery file (no error if there is none)."""
        self._timer.stop()
        try:
            self.path.unlink()
        except OSError:
            pass

    def is_copy(self, path) -> bool:
        """Whether ``path`` is this recovery file."""
        try:
            return Path(path).resolve() == self.path.resolve()
        except OSError:
            return False
