"""A soak of the editor through real input: random key and mouse events, seeded.

Every step is what an artist's hands do: a click, drag or wheel turn on the
viewport, a key with the viewport or a field focused, an arrow or a typed
number in an inspector spinbox, a pick in the Alternative list, a menu
opened and an item chosen with the keyboard. After each step the window
must still be there, no handler may have failed, the model's invariants
must hold and the view must show exactly the model. At the end every step
is undone and the demo session must be back, exactly.

Run by ``test_soak.py`` in a child process (a crash then fails a test with
the seed and the last steps instead of killing pytest), or by hand::

    python tests/app/soak_input.py --seed 1234 --steps 300 [--folder DIR]

It prints the seed first and every step as it goes.
"""

from __future__ import annotations

import argparse
import faulthandler
import os
import random
import sys
import tempfile
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(0, str(HERE))

WINDOW_SIZE = (780, 560)


class SoakFailure(AssertionError):
    pass


class InputSoak:
    """Drives one editor window with random real input events."""

    def __init__(self, app, seed: int, folder: Path) -> None:
        from PySide6.QtCore import QSettings
        from PySide6.QtTest import QTest
        from PySide6.QtWidgets import QFileDialog, QMessageBox

        from app.window import DEMO_SESSION, MainWindow

        self.app = app
        self.rng = random.Random(seed)
        self.folder = folder
        self.failures: list[str] = []
        # Dialogs would block: answer them. Files go to the soak's folder.
        QMessageBox.question = staticmethod(lambda *a, **k: QMessageBox.Discard)
        QMessageBox.warning = staticmethod(lambda *a, **k: self.rng.choice([QMessageBox.Cancel, QMessageBox.Save]))
        QMessageBox.critical = staticmethod(lambda *a, **k: QMessageBox.Ok)
        QFileDialog.getSaveFileName = staticmethod(
            lambda parent, title, *a, **k: (str(folder / ("out.obj" if "xport" in title else "saved.json")), ""))
        QFileDialog.getOpenFileName = staticmethod(lambda *a, **k: (str(DEMO_SESSION), ""))
        sys.excepthook = self._excepthook
        settings = QSettings(str(folder / "settings.ini"), QSettings.IniFormat)
        self.window = w = MainWindow(session=DEMO_SESSION, settings=settings,
                                     autosave_path=folder / "autosave.json", size=WINDOW_SIZE)
        real_report = w.report_error

        def report_error(error):
            from quadcore.network import NetworkError

            if not isinstance(error, (NetworkError, ValueError)):
                self.failures.append("internal error: " + "".join(traceback.format_exception(error)))
            real_report(error)

        w.report_error = report_error
        w.show()
        QTest.qWaitForWindowExposed(w)
        w.activateWindow()
        self.settle()

    # ------------------------------------------------------------ plumbing
    def _excepthook(self, kind, value, tb) -> None:
        self.failures.append("".join(traceback.format_exception(kind, value, tb)))
        sys.__excepthook__(kind, value, tb)

    def settle(self, rounds: int = 3) -> None:
        for _ in range(rounds):
            self.app.processEvents()

    @property
    def net(self):
        return self.window.doc.network

    def viewport_pos(self, point):
        from app_helpers import qt_pos

        return qt_pos(self.window, point)

    def random_viewport_pos(self):
        from PySide6.QtCore import QPoint

        p = self.window.plotter
        return QPoint(self.rng.randrange(4, p.width() - 4), self.rng.randrange(4, p.height() - 4))

    def target_pos(self):
        """A position on something: a corner, a side's middle, a patch's middle, or anywhere."""
        import numpy as np

        net, rng = self.net, self.rng
        choice = rng.random()
        if choice < 0.25 and net.corners:
            return self.viewport_pos(net.corner(rng.choice(sorted(net.corners))).position)
        if choice < 0.45 and net.sides:
            curve = net.side(rng.choice(sorted(net.sides))).curve
            return self.viewport_pos(curve[len(curve) // 2])
        if choice < 0.6 and net.patches:
            mesh = net.patch_mesh(rng.choice(sorted(net.patches)))
            if mesh is not None:
                return self.viewport_pos(np.asarray(mesh.points).mean(axis=0))
        return self.random_viewport_pos()

    # ------------------------------------------------------------- actions
    def click_viewport(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        pos = self.target_pos()
        QTest.mouseClick(self.window.plotter, Qt.LeftButton, Qt.NoModifier, pos)
        return f"click viewport at {pos.x()},{pos.y()} ({self.window.editor.tool.name})"

    def drag_viewport(self) -> str:
        """Press, a few moves, release: drags a corner or bends a side in the select tool, draws
        (with Shift: erases) in the sketch tool, orbits elsewhere."""
        from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
        from PySide6.QtGui import QMouseEvent
        from PySide6.QtTest import QTest

        w, rng = self.window, self.rng
        button = rng.choice([Qt.LeftButton, Qt.LeftButton, Qt.MiddleButton])
        modifiers = rng.choice([Qt.NoModifier, Qt.NoModifier, Qt.ShiftModifier])
        start = self.target_pos()
        QTest.mousePress(w.plotter, button, modifiers, start)
        pos = start
        for _ in range(rng.randrange(1, 8)):
            pos = pos + QPoint(rng.randrange(-40, 41), rng.randrange(-40, 41))
            # QTest.mouseMove carries no buttons; a drag's moves do.
            self.app.sendEvent(w.plotter, QMouseEvent(QEvent.MouseMove, QPointF(pos),
                                                      QPointF(w.plotter.mapToGlobal(pos)),
                                                      Qt.NoButton, button, modifiers))
            self.settle(1)
        QTest.mouseRelease(w.plotter, button, modifiers, pos)
        return (f"drag {button.name} {modifiers.name} from {start.x()},{start.y()} to {pos.x()},{pos.y()} "
                f"({w.editor.tool.name})")

    def wheel_viewport(self) -> str:
        from PySide6.QtCore import QPoint, QPointF, Qt
        from PySide6.QtGui import QWheelEvent

        w, rng = self.window, self.rng
        pos = self.random_viewport_pos()
        modifiers = rng.choice([Qt.NoModifier, Qt.NoModifier, Qt.ControlModifier])
        delta = rng.choice([120, -120])
        event = QWheelEvent(QPointF(pos), QPointF(w.plotter.mapToGlobal(pos)), QPoint(0, 0), QPoint(0, delta),
                            Qt.NoButton, modifiers, Qt.NoScrollPhase, False)
        self.app.sendEvent(w.plotter, event)
        return f"wheel {delta} {modifiers.name} at {pos.x()},{pos.y()}"

    VIEWPORT_KEYS = [
        ("S", None), ("C", None), ("P", None), ("Escape", None), ("Delete", None), ("Z", "Ctrl"),
        ("Z", "Ctrl+Shift"), ("Y", "Ctrl"), ("P", "Ctrl"), ("F", None), ("Period", None), ("1", None),
        ("3", None), ("7", None), ("1", "Ctrl"), ("3", "Ctrl"), ("7", "Ctrl"), ("Plus", None),
        ("Minus", None), ("Equal", None), ("W", None), ("E", None), ("Q", None), ("L", None),
    ]

    def key_viewport(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        name, mods = self.rng.choice(self.VIEWPORT_KEYS)
        modifiers = Qt.NoModifier
        for m in (mods or "").split("+"):
            if m:
                modifiers |= {"Ctrl": Qt.ControlModifier, "Shift": Qt.ShiftModifier}[m]
        self.window.plotter.setFocus()
        QTest.keyClick(self.window.plotter, getattr(Qt, f"Key_{name}"), modifiers)
        return f"key {mods + '+' if mods else ''}{name} on the viewport"

    def count_field(self) -> str:
        from PySide6.QtCore import QPoint, Qt
        from PySide6.QtTest import QTest

        boxes = list(self.window.inspector.count_boxes.values())
        if not boxes:
            return self.click_viewport()
        rng = self.rng
        box = rng.choice(boxes)
        box.setFocus()
        how = rng.choice(["key", "key", "arrow", "type"])
        if how == "key":
            key = rng.choice([Qt.Key_Up, Qt.Key_Down, Qt.Key_PageUp, Qt.Key_PageDown])
            QTest.keyClick(box, key)
            return f"count field {box.objectName()}: key {key.name}"
        if how == "arrow":
            up = rng.random() < 0.6
            pos = QPoint(box.width() - 6, box.height() // 4 if up else 3 * box.height() // 4)
            QTest.mouseClick(box, Qt.LeftButton, Qt.NoModifier, pos)
            return f"count field {box.objectName()}: click {'up' if up else 'down'} arrow"
        value = str(rng.randrange(1, 16))
        QTest.keyClick(box, Qt.Key_A, Qt.ControlModifier)
        QTest.keyClicks(box, value)
        QTest.keyClick(box, Qt.Key_Return)
        return f"count field {box.objectName()}: type {value} + Return"

    def control_field(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        boxes = [b for b in self.window.inspector.control_boxes.values() if b.isEnabled()]
        if not boxes:
            return self.alternative()
        box = self.rng.choice(boxes)
        box.setFocus()
        key = self.rng.choice([Qt.Key_Up, Qt.Key_Down, Qt.Key_PageUp, Qt.Key_Home, Qt.Key_End])
        QTest.keyClick(box, key)
        return f"control field {box.objectName()}: key {key.name}"

    def alternative(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        combo = self.window.inspector.alternatives
        if not combo.isVisible() or not combo.isEnabled():
            return self.click_viewport()
        combo.setFocus()
        key = self.rng.choice([Qt.Key_Down, Qt.Key_Up])
        if self.rng.random() < 0.5:
            QTest.keyClick(combo, Qt.Key_F4)
            self.settle(2)
            QTest.keyClick(combo.view(), key)
            QTest.keyClick(combo.view(), Qt.Key_Return)
            return f"alternative list: open, {key.name}, Return"
        QTest.keyClick(combo, key)
        return f"alternative list (closed): {key.name}"

    def menu(self) -> str:
        """Open a menu with its Alt mnemonic and choose an item with the arrows and Return."""
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        w, rng = self.window, self.rng
        menus = {a.text().replace("&", ""): a for a in w.menuBar().actions()}
        # Not File: its Quit would end the soak (its other items come by their shortcuts).
        name = rng.choice([n for n in menus if n != "File"])
        action = menus[name]
        letter = action.text()[action.text().index("&") + 1]
        QTest.keyClick(w, getattr(Qt, f"Key_{letter.upper()}"), Qt.AltModifier)
        self.settle(2)
        menu = action.menu()
        if not menu.isVisible():
            return f"menu {name}: did not open"
        downs = rng.randrange(0, len(menu.actions()))
        for _ in range(downs):
            QTest.keyClick(menu, Qt.Key_Down)
        active = menu.activeAction()
        QTest.keyClick(menu, Qt.Key_Return)
        self.settle(2)
        for m in (menu, *[a.menu() for a in menu.actions() if a.menu()]):
            if m.isVisible():
                QTest.keyClick(m, Qt.Key_Escape)
        return f"menu {name} ▸ {active.text().replace('&', '') if active else '?'}"

    def file_keys(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        key, mods, what = self.rng.choice([(Qt.Key_S, Qt.ControlModifier, "save"),
                                           (Qt.Key_E, Qt.ControlModifier, "export"),
                                           (Qt.Key_S, Qt.ControlModifier | Qt.ShiftModifier, "save as")])
        QTest.keyClick(self.window, key, mods)
        return f"{what} (keyboard)"

    def fix_button(self) -> str:
        from PySide6.QtCore import Qt
        from PySide6.QtTest import QTest

        button = self.window.inspector.fix_button
        if not button.isVisible():
            return self.key_viewport()
        QTest.mouseClick(button, Qt.LeftButton)
        return "click Fix parity"

    ACTIONS = [("click_viewport", 30), ("drag_viewport", 8), ("wheel_viewport", 5), ("key_viewport", 22),
               ("count_field", 16), ("control_field", 5), ("alternative", 6), ("menu", 5),
               ("file_keys", 1), ("fix_button", 2)]

    # ---------------------------------------------------------------- checks
    def check(self, step: int, what: str) -> None:
        from test_soak import check_invariants

        w = self.window
        if self.failures:
            raise SoakFailure(f"step {step} ({what}) failed:\n" + "\n".join(self.failures))
        if not w.isVisible():
            raise SoakFailure(f"step {step} ({what}): the window is gone")
        net, vp = self.net, w.viewport
        check_invariants(w.doc)
        assert sorted(vp.drawn_patches) == sorted(net.patches), (step, what)
        assert sorted(vp.drawn_sides) == sorted(net.sides), (step, what)
        assert sorted(vp._corners) == sorted(net.corners), (step, what)
        for p in net.patches:
            slot = vp._patch_actors[p]
            mesh = net.patch_mesh(p)
            if mesh is None:
                assert "quads" not in slot and "odd" in slot, (step, what)
            else:
                drawn = slot["quads"].GetMapper().GetInput()
                assert drawn.GetNumberOfCells() == mesh.n_faces, (step, what)
        assert w.figures_label.text() == w.doc.figures().text(), (step, what)
        if w.editor.selection is not None:
            assert w.doc.exists(w.editor.selection), (step, what, w.editor.selection)
        assert all(c in net.corners for c in w.editor.pending), (step, what)

    def snapshot(self):
        from test_soak import snapshot

        return snapshot(self.window.doc)

    def run(self, steps: int) -> None:
        names = [n for n, _ in self.ACTIONS]
        weights = [k for _, k in self.ACTIONS]
        start = self.snapshot()
        start_doc = self.window.doc
        for step in range(steps):
            what = getattr(self, self.rng.choices(names, weights)[0])()
            print(f"{step:4d} {what}", flush=True)
            self.settle(2)
            self.check(step, what)
        # Every step undone brings the demo session back (if it is still open),
        # unless the model refuses an undo: then the stack stays where it was.
        from app import commands as cmd

        w = self.window
        if w.doc is start_doc:
            refused = None
            while w.stack.canUndo() and refused is None:
                index = w.stack.index()
                refused = cmd.undo(w.stack)
                assert refused is None or w.stack.index() == index, "a refused undo moved the stack"
            self.check(steps, "undo everything")
            if refused is None:
                assert self.snapshot() == start, "undoing every step did not restore the session"
                print("undo everything: back to the demo session", flush=True)
            else:
                print(f"undo everything: refused by the model at step {w.stack.index()}: {refused}", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--folder", type=Path, default=None)
    args = parser.parse_args(argv)
    seed = args.seed if args.seed is not None else random.SystemRandom().randrange(1, 10**6)
    print(f"soak seed {seed} ({args.steps} steps); reproduce with QUADFILL_SOAK_SEED={seed}", flush=True)
    faulthandler.enable()
    os.environ.pop("QT_QPA_PLATFORM", None)
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication([])
    with tempfile.TemporaryDirectory() as tmp:
        soak = InputSoak(app, seed, args.folder or Path(tmp))
        soak.run(args.steps)
        soak.window.stack.setClean()
        soak.window.close()
    print(f"soak seed {seed}: survived {args.steps} steps", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
