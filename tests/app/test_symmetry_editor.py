"""Mirror symmetry in the editor (issue 15), driven through the real window with real input."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QEvent, QPointF, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication

from app_helpers import REPO, click, drag_through, front_point, grab, qt_pos
from test_screenshots import check_baseline

#: A three-quarter view of the demo pebble, its plane of symmetry (y = 0) seen at a slant.
SLANTED_CAMERA = [(6.3, -5.4, 3.6), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]


def toolbar_click(qtbot, window, action) -> None:
    """A real click on an action's tools-bar button."""
    bar = next(b for b in window.findChildren(type(window.addToolBar("probe"))) if b.widgetForAction(action))
    qtbot.mouseClick(bar.widgetForAction(action), Qt.LeftButton)


def reflect_y(point):
    mirrored = np.array(point, dtype=float)
    mirrored[..., 1] = -mirrored[..., 1]
    return mirrored


def test_the_toolbar_toggle_mirrors_the_demo_and_undo_takes_it_back(qtbot, demo):
    net = demo.doc.network
    before = (set(net.corners), set(net.sides), set(net.patches))
    image = grab(demo)
    toolbar_click(qtbot, demo, demo.symmetry.action)
    assert net.symmetry == ("y", 0.0)  # the offered plane: the pebble is symmetric front to back
    assert demo.symmetry.action.isChecked() and demo.viewport.mirror_plane_shown
    assert len(net.patches) == 2 * len(before[2])
    assert set(demo.viewport.drawn_patches) == set(net.patches)
    assert "Symmetry on about y = 0" in demo.statusBar().currentMessage()
    assert "y = 0" in demo.symmetry.action.text()
    made = (set(net.corners), set(net.sides), set(net.patches))
    qtbot.keyClick(demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.symmetry is None and not demo.symmetry.action.isChecked()
    assert (set(net.corners), set(net.sides), set(net.patches)) == before
    assert not demo.viewport.mirror_plane_shown
    assert np.array_equal(grab(demo), image)
    qtbot.keyClick(demo, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.symmetry == ("y", 0.0) and demo.symmetry.action.isChecked()
    assert (set(net.corners), set(net.sides), set(net.patches)) == made  # the same ids
    # Off again with its shortcut, the View menu's entry.
    view = next(a.menu() for a in demo.menuBar().actions() if a.text() == "&View")
    assert demo.symmetry.action in view.actions()
    qtbot.keyClick(demo, Qt.Key_M, Qt.ControlModifier)
    assert net.symmetry is None and len(net.patches) == len(made[2])  # off keeps both halves


def test_a_corner_placed_and_dragged_on_one_half_is_mirrored_live(qtbot, window):
    net = window.doc.network
    toolbar_click(qtbot, window, window.symmetry.action)
    assert net.symmetry == ("y", 0.0)
    qtbot.keyClick(window, Qt.Key_C)
    point = front_point(window, -0.5, 0.2)
    click(qtbot, window, point)
    assert len(net.corners) == 2
    corner = next(c for c in net.corners if net.corner(c).position[1] < 0)
    mirror = net.corner_mirror(corner)
    assert np.array_equal(net.corner(mirror).position, reflect_y(net.corner(corner).position))
    # Drag it with the select tool: the mirror follows at every step of the drag.
    qtbot.keyClick(window, Qt.Key_S)
    start, target = net.corner(corner).position.copy(), front_point(window, -0.3, 0.35)
    qtbot.mousePress(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, start))
    for t in (0.5, 1.0):
        p = qt_pos(window, start + t * (target - start))
        QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(p), QPointF(p),
                                                           Qt.NoButton, Qt.LeftButton, Qt.NoModifier))
        assert np.array_equal(net.corner(mirror).position, reflect_y(net.corner(corner).position))
        assert not np.array_equal(net.corner(corner).position, start)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, target))
    assert np.linalg.norm(net.corner(corner).position - target) < 0.05
    # One undo takes both back; Delete takes both away, and its undo brings both back.
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert np.array_equal(net.corner(corner).position, start)
    assert np.array_equal(net.corner(mirror).position, reflect_y(start))
    window.editor.select(("corner", mirror))
    qtbot.keyClick(window, Qt.Key_Delete)
    assert not net.corners
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert set(net.corners) == {corner, mirror}


def test_a_patch_made_on_one_half_by_clicks_gets_its_mirror_and_undo_removes_both(qtbot, window):
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window, Qt.Key_P)
    for x, z in ((-0.6, -0.2), (-0.2, -0.2), (-0.2, 0.2), (-0.6, 0.2)):
        click(qtbot, window, front_point(window, x, z))
        if window.editor.pending:  # the loop being clicked is previewed on both halves
            mirrors = [net.corner_mirror(c) for c in window.editor.pending]
            assert all(window.viewport._corner_state.get(m) == "pending" for m in mirrors)
    assert len(net.patches) == 2
    (patch,) = [p for p in net.patches if net.corner(net.patch_corners(p)[0]).position[1] < 0]
    mirror = net.patch_mirror(patch)
    assert np.array_equal(net.patch_mesh(mirror).points, reflect_y(net.patch_mesh(patch).points))
    assert set(window.viewport.drawn_patches) == {patch, mirror}
    # A count step in the inspector steps the mirror side too.
    side = net.patch(patch).sides[0]
    window.editor.select(("side", side))
    qtbot.keyClick(window, Qt.Key_Plus)
    assert net.side(net.side_mirror(side)).count == net.side(side).count
    while window.stack.canUndo():
        qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert not net.patches and not net.corners and net.symmetry is None


def test_an_asymmetric_surface_offers_no_symmetry(qtbot, make_window):
    window = make_window(surface=REPO / "tests" / "data" / "stanford-bunny.obj")
    toolbar_click(qtbot, window, window.symmetry.action)
    assert window.doc.network.symmetry is None
    assert not window.symmetry.action.isChecked()
    assert "not mirror symmetric" in window.statusBar().currentMessage()
    assert not window.stack.canUndo()


def test_screenshot_mirror_plane(qtbot, make_window, demo_files):
    _, session = demo_files
    window = make_window(session=session, camera=SLANTED_CAMERA)
    before = grab(window)
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    image = grab(window)
    check_baseline(image, "mirror_plane")
    # The plane is drawn faintly: it changes the picture, and the surface still shows through it.
    changed = np.abs(image.astype(int) - before.astype(int)).max(axis=2) > 0
    assert changed.mean() > 0.05
    background = before[5, 5]
    assert np.abs(image[5, 5].astype(int) - background.astype(int)).max() < 60


def test_the_inspector_on_a_mirror_patch_chooses_alternatives_for_both(qtbot, demo):
    from app_helpers import lower_middle_patch

    net = demo.doc.network
    source = lower_middle_patch(net)
    qtbot.keyClick(demo, Qt.Key_M, Qt.ControlModifier)
    mirror = net.patch_mirror(source)
    demo.editor.select(("patch", mirror))
    assert demo.inspector.title.text().startswith(f"Patch {mirror}")
    combo = demo.inspector.alternatives
    combo.setFocus()
    qtbot.waitUntil(combo.hasFocus)
    qtbot.keyClick(combo, Qt.Key_Down)
    image, mesh = net.patch_mesh(mirror), net.patch_mesh(source)
    # The mirror's list speaks of the mirror's sides: the item chosen is what the mirror shows.
    assert combo.currentText().startswith(f"{image.pattern}, its B on side {image.quad.caller_side(0)}")
    assert image.pattern == mesh.pattern == "rect-4"
    assert np.array_equal(image.points, reflect_y(mesh.points))
    qtbot.keyClick(demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.patch_mesh(source).pattern == net.patch_mesh(mirror).pattern == "rect-2"


def _state(net) -> dict:
    """The network as a session holds it, less the id counters (ids are never reused after an undo)."""
    data = net.to_dict()
    data.pop("next_ids")
    return data


def test_a_stroke_across_a_side_with_symmetry_on_is_one_undo_step_on_both_halves(qtbot, window):
    """A fresh tester's failure: the second, crossing stroke split the mirror side the editor had not
    recorded, the edit was refused as not undoable and Ctrl+Z then left a state that never was."""
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window, Qt.Key_Q)
    drag_through(qtbot, window, [front_point(window, x, 0.0) for x in np.linspace(-0.6, 0.6, 14)])
    first, steps = _state(net), window.stack.count()
    drag_through(qtbot, window, [front_point(window, 0.0, z) for z in np.linspace(-0.4, 0.4, 14)])
    assert "error" not in window.statusBar().currentMessage().lower()
    assert window.stack.count() == steps + 1
    second = _state(net)
    # The crossing made a corner on each half, each the other's mirror.
    assert len(net.corners) == 2 * 5 and len(net.sides) == 2 * 4
    for c in net.corners:
        assert np.array_equal(net.corner(net.corner_mirror(c)).position, reflect_y(net.corner(c).position))
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert _state(net) == first
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert _state(net) == second
