"""Input sequences that once killed the editor, each run in a process of its own.

A segmentation fault takes the whole process with it, so these do not run
inside pytest's process: ``test_crash_scenarios.py`` starts this script once
per scenario and reads its exit status (0: the editor survived and the edit
took effect; a negative status: killed by a signal)::

    python tests/app/crash_scenarios.py SCENARIO SETTINGS_DIR

Every event is a real Qt key or mouse event (``QTest``, as pytest-qt sends
them) delivered to the widget an artist would be using.
"""

from __future__ import annotations

import faulthandler
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def settle(app, rounds: int = 5) -> None:
    for _ in range(rounds):
        app.processEvents()


def make_window(app, folder: Path):
    from PySide6.QtCore import QSettings
    from PySide6.QtTest import QTest

    from app.window import DEMO_SESSION, MainWindow

    settings = QSettings(str(folder / "settings.ini"), QSettings.IniFormat)
    window = MainWindow(session=DEMO_SESSION, settings=settings, autosave_path=folder / "autosave.json",
                        size=(780, 560))
    window.show()
    QTest.qWaitForWindowExposed(window)
    window.activateWindow()
    settle(app)
    return window


def lower_middle_patch(window) -> int:
    """The patch the crash report used."""
    from app_helpers import lower_middle_patch as find

    return find(window.doc.network)


def alternative_by_keyboard(app, window) -> None:
    """Issue 10, item 1: open the Alternative list, Down + Return twice, then Up + Return."""
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    net = window.doc.network
    patch = lower_middle_patch(window)
    window.editor.select(("patch", patch))
    settle(app)
    chosen = []
    for key in (Qt.Key_Down, Qt.Key_Down, Qt.Key_Up):
        combo = window.inspector.alternatives
        combo.setFocus()
        QTest.keyClick(combo, Qt.Key_F4)  # opens the list, as Alt+Down does
        settle(app)
        QTest.keyClick(combo.view(), key)
        QTest.keyClick(combo.view(), Qt.Key_Return)
        settle(app)
        chosen.append(dict(net.patch(patch).controls))
    # The same keys on the closed list step it directly.
    combo = window.inspector.alternatives
    combo.setFocus()
    for key in (Qt.Key_Down, Qt.Key_Down, Qt.Key_Up, Qt.Key_Up):
        QTest.keyClick(combo, key)
        settle(app)
    patterns = [c.get("pattern") for c in chosen]
    assert len(set(map(str, chosen))) >= 2, f"the picks changed nothing: {chosen}"
    assert "rect-4" in patterns, patterns


def control_spinbox_keys(app, window) -> None:
    """Step every pattern control with the arrow keys, across alternatives that change the controls."""
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    net = window.doc.network
    # rect-2 has a rect-4 alternative with one more control; tri-2 has alpha and inner paddings.
    for patch in [p for p in sorted(net.patches) if net.patch_mesh(p).pattern in ("rect-2", "tri-2")]:
        window.editor.select(("patch", patch))
        settle(app)
        combo = window.inspector.alternatives
        for index in range(combo.count()):
            combo = window.inspector.alternatives
            combo.setFocus()
            QTest.keyClick(combo, Qt.Key_Home)
            for _ in range(index):
                QTest.keyClick(combo, Qt.Key_Down)
            settle(app)
            for name in sorted(window.inspector.control_boxes):
                box = window.inspector.control_boxes.get(name)
                if box is None or not box.isEnabled():
                    continue
                box.setFocus()
                for key in (Qt.Key_Up, Qt.Key_Down, Qt.Key_PageUp):
                    box = window.inspector.control_boxes.get(name)
                    if box is None:
                        break
                    QTest.keyClick(box, key)
                    settle(app, 2)
    assert window.stack.count() > 0


def count_spinbox_keys(app, window) -> None:
    """Step a patch's counts with the keyboard through odd and even totals and pattern changes."""
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    net = window.doc.network
    patch = lower_middle_patch(window)
    window.editor.select(("patch", patch))
    settle(app)
    before = net.patch_counts(patch)
    for side in list(net.patch(patch).sides):
        box = window.inspector.count_boxes[side]
        box.setFocus()
        for key in (Qt.Key_Up, Qt.Key_Up, Qt.Key_Down, Qt.Key_PageUp, Qt.Key_PageDown):
            QTest.keyClick(window.inspector.count_boxes[side], key)
            settle(app, 2)
    assert net.patch_counts(patch) != before or window.stack.count() > 0


SCENARIOS = {f.__name__: f for f in (alternative_by_keyboard, control_spinbox_keys, count_spinbox_keys)}


def main(argv) -> int:
    faulthandler.enable()
    name, folder = argv[1], Path(argv[2])
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication([])
    window = make_window(app, folder)
    SCENARIOS[name](app, window)
    settle(app)
    assert window.isVisible()
    window.stack.setClean()
    window.close()
    print(f"{name}: survived")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
