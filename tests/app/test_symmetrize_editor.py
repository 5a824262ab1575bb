"""Symmetrizing a nearly symmetric surface in the editor (issue 15), driven through the real window.

Spot's vertices are symmetric about x = 0, 108 of its triangles are not, so
mirror symmetry cannot be turned on on it as it is: the editor offers to
symmetrize it instead, and Tools > Symmetrize Surface... does it on demand.
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFileDialog, QMessageBox

from app_helpers import REPO, click, front_point
from conftest import FRONT_CAMERA
from test_symmetry_editor import toolbar_click

SPOT = REPO / "tests" / "data" / "spot.obj"


@pytest.fixture
def save_dialog(monkeypatch, tmp_path):
    """The save dialog answers ``save_dialog.answer`` (a path, or "" for Cancel) and records what it was asked."""

    class Dialog:
        answer = str(tmp_path / "spot_symmetric.obj")
        asked: list = []

    def ask(parent, title, directory, filters, *args, **kwargs):
        Dialog.asked.append((title, directory, filters))
        return Dialog.answer, filters.split(";;")[0]

    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(ask))
    return Dialog


def symmetrize_action(window):
    tools = next(a.menu() for a in window.menuBar().actions() if a.text() == "&Tools")
    return next(a for a in tools.actions() if a.text() == "S&ymmetrize Surface…")


def test_mirror_symmetry_on_spot_offers_symmetrizing_and_yes_opens_the_symmetric_surface(
        qtbot, make_window, dialogs, save_dialog, tmp_path):
    from quadcore.network.symmetry import SymmetryPlane, mirror_maps

    window = make_window(surface=SPOT)
    dialogs.answers = [QMessageBox.Yes]
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    (title, text), = dialogs.questions
    assert title == "Symmetrize the surface?" and "nearly mirror symmetric about x = 0" in text
    assert save_dialog.asked[0][1] == str(SPOT.parent / "spot_symmetric.obj")  # beside the scan by default
    saved = tmp_path / "spot_symmetric.obj"
    surface = window.doc.surface
    assert saved.is_file() and surface.path == saved.resolve() and surface.content_hash
    mirror_maps(surface, SymmetryPlane(0, 0.0), tolerance=1e-12)  # exactly symmetric, triangles too
    net = window.doc.network
    assert net.symmetry == ("x", 0.0) and window.symmetry.action.isChecked()
    assert window.viewport.mirror_plane_shown and "saved as spot_symmetric.obj" in window.statusBar().currentMessage()
    assert window.files.recent_files()[0] == str(saved.resolve())
    # Edits on it are mirrored: a corner clicked on one half gets its mirror.
    window.plotter.camera_position = FRONT_CAMERA
    window.plotter.render()
    qtbot.keyClick(window, Qt.Key_C)
    click(qtbot, window, front_point(window, 0.2, 0.3))
    assert len(net.corners) == 2
    a, b = (net.corner(c).position for c in net.corners)
    assert np.array_equal(a * [-1, 1, 1], b)
    # Undo takes the corner back, then the symmetry (the new surface stays open, as it opened: nothing unsaved).
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert net.symmetry is None and not net.corners and window.doc.surface is surface
    assert not window.stack.canUndo() and window.stack.isClean()


def test_declining_the_offer_or_the_save_dialog_changes_nothing(qtbot, make_window, dialogs, save_dialog, tmp_path):
    window = make_window(surface=SPOT)
    surface = window.doc.surface
    dialogs.answers = [QMessageBox.No]
    toolbar_click(qtbot, window, window.symmetry.action)
    assert len(dialogs.questions) == 1 and not save_dialog.asked
    assert "Symmetry stays off" in window.statusBar().currentMessage()
    save_dialog.answer = ""  # Cancel in the save dialog
    dialogs.answers = [QMessageBox.Yes]
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    assert len(save_dialog.asked) == 1 and "nothing written" in window.statusBar().currentMessage()
    assert window.doc.surface is surface and window.doc.network.symmetry is None
    assert not window.symmetry.action.isChecked() and not window.stack.canUndo()
    assert not list(tmp_path.glob("*.obj"))


def test_the_tools_menu_symmetrizes_into_the_format_chosen_and_never_over_the_open_surface(
        qtbot, make_window, dialogs, save_dialog, tmp_path):
    import shutil

    copy = tmp_path / "spot.obj"
    shutil.copy(SPOT, copy)
    window = make_window(surface=copy)
    surface = window.doc.surface
    save_dialog.answer = str(copy)  # over the scan itself: refused, the file kept
    symmetrize_action(window).trigger()
    assert dialogs.warnings[-1][0] == "Cannot symmetrize" and "surface open now" in dialogs.warnings[-1][1]
    assert copy.read_bytes() == SPOT.read_bytes() and window.doc.surface is surface
    save_dialog.answer = str(tmp_path / "half")  # no suffix: the first filter's, OBJ
    symmetrize_action(window).trigger()
    assert not dialogs.questions  # asked for: no offer to confirm
    assert window.doc.surface.path == (tmp_path / "half.obj").resolve()
    assert window.doc.network.symmetry == ("x", 0.0)
    # Asked again on a surface that is now exactly symmetric: it says so and does nothing.
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)  # symmetry off
    assert window.doc.network.symmetry is None
    symmetrize_action(window).trigger()
    assert "already exactly symmetric, about x = 0" in window.statusBar().currentMessage()
    assert len(save_dialog.asked) == 2


def test_a_surface_with_a_network_is_not_symmetrized_and_keeps_it(qtbot, make_window, dialogs, save_dialog, tmp_path):
    window = make_window(surface=SPOT)
    qtbot.keyClick(window, Qt.Key_C)
    click(qtbot, window, front_point(window, 0.2, 0.3))
    net = window.doc.network
    assert len(net.corners) == 1
    dialogs.answers = [QMessageBox.Yes]
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)  # nearly symmetric: it would offer, but the network
    symmetrize_action(window).trigger()
    assert not dialogs.questions and not save_dialog.asked
    assert [t for t, _ in dialogs.warnings] == ["Cannot symmetrize"] * 2
    assert "network on it (1 corner, 0 patches)" in dialogs.warnings[0][1]
    assert window.doc.network is net and len(net.corners) == 1 and net.symmetry is None
    assert not list(tmp_path.glob("*.obj"))


def test_unsaved_changes_are_asked_about_before_the_surface_is_replaced(qtbot, make_window, dialogs, save_dialog,
                                                                        tmp_path):
    window = make_window(surface=SPOT)
    qtbot.keyClick(window, Qt.Key_C)
    click(qtbot, window, front_point(window, 0.2, 0.3))
    qtbot.keyClick(window, Qt.Key_Delete)  # the network is empty again, but the history is not saved
    assert not window.doc.network.corners and not window.stack.isClean()
    surface = window.doc.surface
    dialogs.answers = [QMessageBox.Cancel]
    symmetrize_action(window).trigger()
    assert dialogs.questions[-1][0] == "Unsaved changes"
    assert window.doc.surface is surface and window.stack.canUndo()
    assert not list(tmp_path.glob("*.obj"))  # nothing written before the answer
    dialogs.answers = [QMessageBox.Discard]
    symmetrize_action(window).trigger()
    assert window.doc.surface is not surface and window.doc.network.symmetry == ("x", 0.0)


def test_an_asymmetric_surface_is_not_offered_symmetrizing(qtbot, make_window, dialogs, save_dialog):
    window = make_window(surface=REPO / "tests" / "data" / "stanford-bunny.obj")
    symmetrize_action(window).trigger()
    assert dialogs.warnings[-1][0] == "Cannot symmetrize" and "not even nearly" in dialogs.warnings[-1][1]
    assert "quadfill symmetrize" in dialogs.warnings[-1][1] and not save_dialog.asked


def test_a_symmetrized_scan_opened_again_turns_symmetry_on_about_its_seam(qtbot, make_window, dialogs, tmp_path):
    from quadcore.network.symmetrize import find_near_symmetry, symmetrized_surface
    from quadcore.surface import Surface

    spot = Surface.load(SPOT)
    rng = np.random.default_rng(5)
    scan = Surface(spot.points + rng.normal(scale=0.001 * spot.diagonal, size=spot.points.shape), spot.triangles)
    plane = find_near_symmetry(scan)
    symmetrized_surface(scan, *plane).save(tmp_path / "scan_symmetric.obj")
    window = make_window(surface=tmp_path / "scan_symmetric.obj")
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    assert not dialogs.questions  # exactly symmetric: nothing to offer
    assert window.doc.network.symmetry == plane  # the seam's plane to the bit
