"""Every problem visible: folded patches, holes, a missing surface; a status bar that tells the truth."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QMessageBox

from app_helpers import ASSETS, REPO, click, front_point, lower_middle_patch
from test_editor import drag

BUNNY = REPO / "tests" / "data" / "stanford-bunny.obj"


def fold_demo_patch(qtbot, w):
    """Drag the demo's corner 1 to where its patch 1 folds (scaled Jacobian -1), with the mouse."""
    net = w.doc.network
    target = net.surface.project(np.array([[-0.2, -1.0, -0.2]]))[0][0]
    drag(qtbot, w, net.corner(1).position, target)
    mesh = net.patch_mesh(1)
    assert mesh is not None and mesh.n_folded > 0 and net.problem(1)
    return mesh


def test_a_folded_patch_is_drawn_counted_and_explained(qtbot, demo):
    """Issue 10, item 11: a corner drag folded quads and the patch stayed blue."""
    from app.viewport import STYLE

    w, net = demo, demo.doc.network
    assert "problem" not in w.figures_label.text()
    mesh = fold_demo_patch(qtbot, w)
    slot = w.viewport._patch_actors[1]
    assert "folded" in slot and slot["folded"].GetVisibility()
    assert slot["folded"].GetMapper().GetInput().GetNumberOfCells() == mesh.n_folded
    assert tuple(slot["quads"].GetProperty().GetColor()) == pytest.approx(STYLE["quad_face_problem"])
    colour = w.viewport._side_actors[net.patch(1).sides[0]]["line"].GetProperty().GetColor()
    assert tuple(colour) == pytest.approx(STYLE["side_problem"])
    assert tuple(STYLE["side_problem"]) != tuple(STYLE["side_odd"])  # distinct from odd
    # Corner 1 is the pentagon's too (patch 8, below the band), which folds with it; and patch 0
    # now lies over patch 3 (see the next test).
    assert set(net.problems()) == {0, 1, 3, 8} and net.patch(8).n_sides == 5
    assert w.figures_label.text().endswith("· 4 problems")
    # Listed with its reason: with nothing selected, and on the patch itself.
    w.editor.select(None)
    assert "fold" in w.inspector.problem.text() and w.inspector.problem.isVisible()
    w.editor.select(("patch", 1))
    assert "patch 1: " in w.inspector.problem.text() and "fold" in w.inspector.problem.text()
    # Undo takes it all back.
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert not net.problems()
    assert not slot["folded"].GetVisibility()
    assert "problem" not in w.figures_label.text()


def test_patches_lying_over_one_another_are_drawn_counted_and_explained(qtbot, demo):
    """A patch that an edit did not regenerate, slid under by its neighbour, is shown as a problem too."""
    from app.viewport import STYLE

    w, net = demo, demo.doc.network
    net.regenerated.clear()
    fold_demo_patch(qtbot, w)
    # Patch 3 has no corner that moved (it was not made again), but patch 0 now lies over it.
    assert 3 not in net.regenerated and net.mesher.overlaps.overlapping(3) == [0, 1]
    slot = w.viewport._patch_actors[3]
    assert tuple(slot["quads"].GetProperty().GetColor()) == pytest.approx(STYLE["quad_face_problem"])
    colour = w.viewport._side_actors[net.patch(3).sides[1]]["line"].GetProperty().GetColor()
    assert tuple(colour) == pytest.approx(STYLE["side_problem"])
    w.editor.select(None)
    assert "patch 3: the patch overlaps patches 0 and 1 on the surface" in w.inspector.problem.text()
    w.editor.select(("patch", 3))
    assert "overlaps patches 0 and 1" in w.inspector.problem.text() and w.inspector.problem.isVisible()
    assert net.welded_mesh().n_overlapping > 0
    w.editor.select(None)
    # Undo moves the corner back: patch 3 is drawn as before, though it was not regenerated either way.
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert not net.problems() and 3 not in net.regenerated
    assert tuple(slot["quads"].GetProperty().GetColor()) == pytest.approx(STYLE["quad_face"])
    colour = w.viewport._side_actors[net.patch(3).sides[1]]["line"].GetProperty().GetColor()
    assert tuple(colour) != pytest.approx(STYLE["side_problem"])
    assert "problem" not in w.figures_label.text()


def test_export_warns_before_writing_folded_quads(qtbot, demo, dialogs, tmp_path):
    w = demo
    fold_demo_patch(qtbot, w)
    out = tmp_path / "mesh.obj"
    dialogs.answers = [QMessageBox.Cancel]
    assert not w.files.export_to(out)
    assert not out.exists()
    (title, text), = dialogs.warnings
    assert "fold" in text and "patch 1" in text
    dialogs.answers = [QMessageBox.Save]
    assert w.files.export_to(out)
    assert out.is_file()
    # A clean network exports without asking.
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert w.files.export_to(tmp_path / "clean.obj")
    assert len(dialogs.warnings) == 2


def test_quadfill_export_warns_and_strict_refuses(tmp_path, demo_files):
    from quadcore.session import load_session, save_session

    _, session = demo_files
    net = load_session(session)
    net.move_corner(1, net.surface.project(np.array([[-0.2, -1.0, -0.2]]))[0][0])
    folded = tmp_path / "folded.json"
    save_session(net, folded)

    def quadfill(*args):
        return subprocess.run([sys.executable, "-m", "app", *map(str, args)], capture_output=True, text=True,
                              cwd=REPO, timeout=120)

    out = tmp_path / "mesh.obj"
    result = quadfill("export", folded, "-o", out)
    assert result.returncode == 0 and out.is_file()
    assert "warning: patch 1: " in result.stderr and "fold" in result.stderr
    out.unlink()
    result = quadfill("export", folded, "-o", out, "--strict")
    assert result.returncode == 3 and not out.exists()
    assert "warning: patch 1: " in result.stderr and "--strict" in result.stderr
    assert "Traceback" not in result.stderr
    clean = quadfill("export", session, "-o", out, "--strict")
    assert clean.returncode == 0 and "warning" not in clean.stderr


def test_opening_a_mesh_with_holes_says_how_many(qtbot, make_window):
    """Issue 10, item 10: the bunny has 5 open boundaries."""
    w = make_window(surface=BUNNY)
    assert "5 open boundaries" in w.statusBar().currentMessage()
    # The message is not drawn over the tool's hint (it was, when the surface came at start-up).
    assert not w.hint_label.isVisible()
    assert "5 open boundaries" in w.inspector.info.text()
    w2 = make_window(surface=ASSETS / "demo_surface.ply")  # closed
    assert "open boundar" not in w2.inspector.info.text()


@pytest.mark.filterwarnings("ignore:The VTK reader:UserWarning")
def test_after_a_failed_open_the_empty_editor_says_how_to_open_a_surface(qtbot, make_window, dialogs, tmp_path):
    broken = tmp_path / "broken.obj"
    broken.write_text("v 1 2\nf 1 2 3\n")
    w = make_window(surface=broken)
    assert dialogs.critical and w.doc is None
    assert "Open Surface" in w.viewport.message
    # VTK's own font draws ASCII only: a "▸" there came out as nothing.
    assert w.viewport.message.isascii(), w.viewport.message
    assert "Open Surface" in w.hint_label.text() and "Open Surface" in w.inspector.info.text()
    # Clicks and keys on the empty editor do nothing harmful.
    qtbot.mouseClick(w.plotter, Qt.LeftButton)
    qtbot.keyClick(w.plotter, Qt.Key_1)
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert w.files.open_surface(ASSETS / "demo_surface.ply")
    assert w.viewport.message is None
    assert "Open Surface" not in w.hint_label.text()


def test_escape_in_the_patch_tool_resets_its_prompt(qtbot, window):
    """Issue 10, item 9."""
    from app.tools import TOOLS

    window.editor.set_tool("patch")
    for x, z in [(-0.5, -0.2), (0.1, -0.2)]:
        click(qtbot, window, front_point(window, x, z))
    assert window.hint_label.text().startswith("Patch: 2 corners so far")
    qtbot.keyClick(window, Qt.Key_Escape)
    assert window.editor.pending == ()
    assert window.hint_label.text() == TOOLS["patch"].hint
    click(qtbot, window, front_point(window, 0.1, 0.25))
    assert window.hint_label.text().startswith("Patch: 1 corner so far")


def test_the_status_bar_counts_in_good_english(qtbot, window):
    from app.document import Figures

    assert Figures(4, 4, 1, 1, 0, 0).text() == "1 patch · 1 quad · 0 irregular · 0 odd"
    assert Figures(4, 4, 2, 30, 2, 1, 2).text() == "2 patches · 30 quads · 2 irregular · 1 odd · 2 problems"


def test_undo_text_uses_the_inspectors_words(qtbot, demo):
    w, net = demo, demo.doc.network
    patch = next(p for p in sorted(net.patches) if net.patch_mesh(p).pattern == "rect-3")
    w.editor.select(("patch", patch))
    form = w.inspector.controls_form
    name, box = next((n, b) for n, b in sorted(w.inspector.control_boxes.items()) if b.isEnabled())
    label = form.labelForField(box).text()
    box.setFocus()
    qtbot.keyClick(box, Qt.Key_Up if box.value() < box.maximum() else Qt.Key_Down)
    assert w.stack.undoText() == f"{label}: {box.value()}"
    assert name not in w.undo_action.text() and label in w.undo_action.text()
    patch = lower_middle_patch(net)
    w.editor.select(("patch", patch))
    combo = w.inspector.alternatives
    combo.setFocus()
    qtbot.keyClick(combo, Qt.Key_Down)
    assert w.stack.undoText() == f"Pattern: {combo.currentText()}"
    count_box = w.inspector.count_boxes[net.patch(patch).sides[0]]
    count_box.setFocus()
    qtbot.keyClick(count_box, Qt.Key_Up)
    assert w.stack.undoText() == f"Side {net.patch(patch).sides[0]}: {count_box.value()} edges"


def test_vtk_warnings_go_to_the_log_and_only_verbose_shows_them(tmp_path):
    """Issue 10, item 13."""
    script = (
        "import sys; from pathlib import Path\n"
        "from app.logs import setup_logging\n"
        "setup_logging(verbose=sys.argv[1] == 'verbose', log_file=Path(sys.argv[2]))\n"
        "import vtkmodules.vtkFiltersCore as fc\n"
        "fc.vtkCleanPolyData().Update()  # VTK complains: no input\n"
        "import warnings; warnings.warn('a pyvista-style warning')\n"
    )
    for mode in ("quiet", "verbose"):
        log = tmp_path / f"{mode}.log"
        result = subprocess.run([sys.executable, "-c", script, mode, str(log)], capture_output=True, text=True,
                                cwd=REPO, timeout=60)
        assert result.returncode == 0, result.stderr
        text = log.read_text()
        assert "has 0 connections" in text and "a pyvista-style warning" in text
        if mode == "quiet":
            assert result.stderr == "", result.stderr
        else:
            assert "has 0 connections" in result.stderr and "a pyvista-style warning" in result.stderr


def test_a_broken_file_leaves_the_terminal_quiet_and_its_errors_in_the_log(tmp_path):
    """Issue 10, item 13: pyvista reports a reader's VTK errors on the root logger, which printed
    "ERROR:root:Cannot read geometry" on the terminal and left the log empty."""
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n0 0")
    script = (
        "import sys; from pathlib import Path\n"
        "from app.logs import setup_logging\n"
        "setup_logging(verbose=sys.argv[1] == 'verbose', log_file=Path(sys.argv[2]))\n"
        "import pyvista\n"
        "try:\n"
        "    pyvista.read(sys.argv[3])\n"
        "except Exception:\n"
        "    pass\n"
    )
    for mode in ("quiet", "verbose"):
        log = tmp_path / f"{mode}.log"
        result = subprocess.run([sys.executable, "-c", script, mode, str(log), str(broken)], capture_output=True,
                                text=True, cwd=REPO, timeout=60)
        assert result.returncode == 0, result.stderr
        assert "Cannot read" in log.read_text()
        if mode == "quiet":
            assert result.stderr == "", result.stderr
        else:
            assert "Cannot read" in result.stderr


def test_the_log_file_is_where_the_readme_says_before_the_application_is_named():
    """Logging starts before the QApplication exists, so the folder must not depend on its name."""
    script = "from app.logs import default_log_path; print(default_log_path())"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=60,
                            env={**os.environ, "HOME": "/tmp/quadfill-home", "XDG_DATA_HOME": ""})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "/tmp/quadfill-home/.local/share/quadfill/quadfill.log"
