"""Fixtures for driving the real editor window under Xvfb.

Clicks are real Qt mouse events sent to the ``QtInteractor`` widget at the
screen position of a known surface point: the point is projected with the
viewport's own camera matrices (VTK display coordinates, y up) and turned
into Qt widget coordinates (y down, logical pixels).
"""

from __future__ import annotations

import shutil

import pytest
from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QMessageBox

from app_helpers import ASSETS

#: Fixed window and camera so that renders and click positions are repeatable;
#: the window fits on the virtual screen so every pixel GL draws is owned.
WINDOW_SIZE = (780, 560)  # inside pytest-xvfb's default 800x600 screen
FRONT_CAMERA = [(0.0, -6.0, 0.3), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]


@pytest.fixture
def demo_files(tmp_path):
    """A private copy of the demo surface and session (tests may save over them)."""
    for name in ("demo_surface.ply", "demo_session.json"):
        shutil.copy(ASSETS / name, tmp_path / name)
    return tmp_path / "demo_surface.ply", tmp_path / "demo_session.json"


@pytest.fixture
def dialogs(monkeypatch):
    """Record message boxes instead of showing them (they would block the test).

    ``dialogs.answers`` is a list of buttons that ``question`` and ``warning``
    return in turn (Discard, and Cancel for a warning, when empty).
    """

    class Recorder:
        def __init__(self):
            self.critical = []
            self.questions = []
            self.warnings = []
            self.answers = []

    rec = Recorder()

    def critical(parent, title, text, *args, **kwargs):
        rec.critical.append((title, text))
        return QMessageBox.Ok

    def question(parent, title, text, *args, **kwargs):
        rec.questions.append((title, text))
        return rec.answers.pop(0) if rec.answers else QMessageBox.Discard

    def warning(parent, title, text, *args, **kwargs):
        rec.warnings.append((title, text))
        return rec.answers.pop(0) if rec.answers else QMessageBox.Cancel

    monkeypatch.setattr(QMessageBox, "critical", staticmethod(critical))
    monkeypatch.setattr(QMessageBox, "warning", staticmethod(warning))
    monkeypatch.setattr(QMessageBox, "question", staticmethod(question))
    return rec


@pytest.fixture
def make_window(qtbot, tmp_path, dialogs):
    """Factory for shown editor windows with throw-away settings and autosave."""
    from app.window import MainWindow

    made = []

    def make(surface=None, session=None, autosave=None, camera=FRONT_CAMERA):
        settings = QSettings(str(tmp_path / "settings.ini"), QSettings.IniFormat)
        w = MainWindow(surface=surface, session=session, settings=settings,
                       autosave_path=autosave or (tmp_path / "autosave.json"), size=WINDOW_SIZE)
        qtbot.addWidget(w)
        w.show()
        qtbot.waitExposed(w)
        # Window shortcuts (Ctrl+Z, tool keys) only fire in the active window.
        w.activateWindow()
        qtbot.waitUntil(w.isActiveWindow, timeout=3000)
        if camera is not None:  # None: the camera the editor chose itself
            w.plotter.camera_position = camera
            w.plotter.render()
        made.append(w)
        return w

    yield make
    for w in made:
        # Nothing may prompt at teardown: mark everything saved.
        try:
            w.stack.setClean()
        except RuntimeError:
            pass


@pytest.fixture
def window(make_window):
    """The editor on the demo surface with an empty network, seen from the front."""
    return make_window(surface=ASSETS / "demo_surface.ply")


@pytest.fixture
def demo(make_window, demo_files):
    """The editor on a private copy of the demo session, seen from the front."""
    _, session = demo_files
    return make_window(session=session)
