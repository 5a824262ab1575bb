"""The view belongs to the user: it moves only when asked, and the usual ways of asking work."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication

from app_helpers import ASSETS, REPO


def camera_of(window):
    # VTK's camera: pyvista's ``plotter.camera`` getter would itself mark the camera as set.
    cam = window.plotter.renderer.GetActiveCamera()
    return np.array([*cam.GetPosition(), *cam.GetFocalPoint(), *cam.GetViewUp()])


def drag_on_viewport(qtbot, window, start: QPoint, end: QPoint, button=Qt.LeftButton, steps=5,
                     modifiers=Qt.NoModifier) -> None:
    """A real drag on the viewport: press, moves carrying the button, release."""
    qtbot.mousePress(window.plotter, button, modifiers, start)
    for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
        p = QPoint(int(start.x() + t * (end.x() - start.x())), int(start.y() + t * (end.y() - start.y())))
        QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(p),
                                                           QPointF(window.plotter.mapToGlobal(p)),
                                                           Qt.NoButton, button, modifiers))
    qtbot.mouseRelease(window.plotter, button, modifiers, end)


def wheel(window, pos: QPoint, delta: int, modifiers=Qt.NoModifier) -> None:
    """One real wheel step on the viewport (120 = one notch away from the user)."""
    from PySide6.QtGui import QWheelEvent

    event = QWheelEvent(QPointF(pos), QPointF(window.plotter.mapToGlobal(pos)), QPoint(0, 0), QPoint(0, delta),
                        Qt.NoButton, modifiers, Qt.NoScrollPhase, False)
    QApplication.sendEvent(window.plotter, event)


def surface_pixels(window, n: int, rng) -> list[QPoint]:
    """``n`` viewport positions where the surface is, spread around the middle."""
    w, h = window.plotter.width(), window.plotter.height()
    found = []
    for _ in range(2000):
        pos = QPoint(int(w * rng.uniform(0.3, 0.7)), int(h * rng.uniform(0.3, 0.7)))
        if window.pick_at(QPointF(pos)).point is not None and all(
                (pos - q).manhattanLength() > 40 for q in found):
            found.append(pos)
            if len(found) == n:
                return found
    raise AssertionError("the surface is not in view")


def test_new_corners_and_patches_never_move_the_camera_on_a_fresh_surface(qtbot, make_window):
    """Issue 10, item 4: on an opened surface (not a session) every new corner reset the view."""
    w = make_window(surface=ASSETS / "demo_surface.ply", camera=None)
    # The artist turns the model a little and zooms in, then starts placing corners.
    centre = QPoint(w.plotter.width() // 2, w.plotter.height() // 2)
    start = camera_of(w)
    drag_on_viewport(qtbot, w, centre, centre + QPoint(60, 25))
    for _ in range(3):
        wheel(w, centre, 120)
    chosen = camera_of(w)
    assert np.linalg.norm(chosen[:3] - chosen[3:6]) < 0.9 * np.linalg.norm(start[:3] - start[3:6])
    rng = np.random.default_rng(3)
    spots = surface_pixels(w, 4, rng)
    w.editor.set_tool("corner")
    for pos in spots:
        qtbot.mouseClick(w.plotter, Qt.LeftButton, Qt.NoModifier, pos)
        np.testing.assert_allclose(camera_of(w), chosen, err_msg="a new corner moved the camera")
    assert len(w.doc.network.corners) == 4
    w.editor.set_tool("patch")
    for pos in spots:
        qtbot.mouseClick(w.plotter, Qt.LeftButton, Qt.NoModifier, pos)
    assert len(w.doc.network.patches) == 1
    np.testing.assert_allclose(camera_of(w), chosen, err_msg="a new patch moved the camera")
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    np.testing.assert_allclose(camera_of(w), chosen, err_msg="an undo moved the camera")


def view_axes(window):
    """(direction from the focal point to the camera, view up) of the current camera, unit length."""
    cam = camera_of(window)
    direction = cam[:3] - cam[3:6]
    return direction / np.linalg.norm(direction), cam[6:] / np.linalg.norm(cam[6:])


SPOT = REPO / "tests" / "data" / "spot.obj"
BUNNY = REPO / "tests" / "data" / "stanford-bunny.obj"


@pytest.mark.parametrize("mesh", [SPOT, BUNNY], ids=["spot", "bunny"])
def test_a_y_up_scan_opens_standing_up(qtbot, make_window, mesh):
    """Issue 10, item 5: scans are mostly y-up; the cow lay on its side."""
    w = make_window(surface=mesh, camera=None)
    direction, up = view_axes(w)
    assert up @ np.array([0.0, 1.0, 0.0]) > 0.99
    assert abs(direction @ np.array([0.0, 0.0, 1.0])) > 0.99  # the front view of a y-up model
    # On screen the model's top (largest y) is above its bottom.
    points = w.doc.surface.points
    top, bottom = points[np.argmax(points[:, 1])], points[np.argmin(points[:, 1])]
    from app_helpers import qt_pos

    assert qt_pos(w, top).y() < qt_pos(w, bottom).y()


@pytest.mark.parametrize("key, modifiers, view", [
    (Qt.Key_1, Qt.NoModifier, "front"), (Qt.Key_1, Qt.ControlModifier, "back"),
    (Qt.Key_3, Qt.NoModifier, "right"), (Qt.Key_3, Qt.ControlModifier, "left"),
    (Qt.Key_7, Qt.NoModifier, "top"), (Qt.Key_7, Qt.ControlModifier, "bottom"),
    (Qt.Key_1, Qt.KeypadModifier, "front"), (Qt.Key_7, Qt.KeypadModifier | Qt.ControlModifier, "bottom"),
])
def test_standard_views_from_the_keyboard(qtbot, make_window, key, modifiers, view):
    from app import camera

    w = make_window(surface=SPOT)
    w.plotter.setFocus()
    qtbot.keyClick(w.plotter, key, modifiers)
    direction, up = view_axes(w)
    want_direction, want_up = camera.view_direction(view, "y")
    np.testing.assert_allclose(direction, want_direction, atol=1e-6)
    np.testing.assert_allclose(up, want_up, atol=1e-6)
    # The whole model is in view.
    from app_helpers import qt_pos

    for p in w.doc.surface.bounds:
        pos = qt_pos(w, p)
        assert -5 <= pos.x() <= w.plotter.width() + 5 and -5 <= pos.y() <= w.plotter.height() + 5


def test_standard_views_and_the_up_axis_from_the_view_menu(qtbot, make_window, tmp_path):
    import shutil

    from app import camera

    surface = tmp_path / "spot.obj"
    shutil.copy(SPOT, surface)
    w = make_window(surface=surface)
    view_menu = next(a.menu() for a in w.menuBar().actions() if a.text() == "&View")
    # Alt+V, then the first item (Front) is chosen with Return after moving to Right and back.
    qtbot.keyClick(w, Qt.Key_V, Qt.AltModifier)
    qtbot.waitUntil(view_menu.isVisible)
    for _ in range(2):
        qtbot.keyClick(view_menu, Qt.Key_Down)
    assert view_menu.activeAction().text() == "&Right"
    qtbot.keyClick(view_menu, Qt.Key_Return)
    np.testing.assert_allclose(view_axes(w)[0], camera.view_direction("right", "y")[0], atol=1e-6)
    # Z up, from the menu's Up Axis submenu: remembered for this surface.
    w.navigation.up_actions["z"].trigger()
    direction, up = view_axes(w)
    np.testing.assert_allclose(up, [0.0, 0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(direction, camera.view_direction("front", "z")[0], atol=1e-6)
    w2 = make_window(surface=surface, camera=None)
    assert w2.navigation.up == "z" and w2.navigation.up_actions["z"].isChecked()
    np.testing.assert_allclose(view_axes(w2)[1], [0.0, 0.0, 1.0], atol=1e-6)


def test_orbit_turns_about_the_point_under_the_cursor_and_keeps_the_horizon(qtbot, make_window):
    from app_helpers import qt_pos

    w = make_window(surface=SPOT, camera=None)
    (press,) = surface_pixels(w, 1, np.random.default_rng(5))
    pivot = w.pick_at(QPointF(press)).point
    drag_on_viewport(qtbot, w, press, press + QPoint(80, 0), steps=8)
    direction, up = view_axes(w)
    assert abs(direction @ np.array([0.0, 0.0, 1.0])) < 0.9, "the drag did not orbit"
    np.testing.assert_allclose(up, [0.0, 1.0, 0.0], atol=1e-6)  # turntable: the up axis stays up
    after = qt_pos(w, pivot)
    assert abs(after.x() - press.x()) <= 2 and abs(after.y() - press.y()) <= 2
    # A vertical drag tilts: seen more from above after dragging down.
    drag_on_viewport(qtbot, w, press, press + QPoint(0, 60), steps=6)
    assert view_axes(w)[0] @ np.array([0.0, 1.0, 0.0]) > 0.3
    after = qt_pos(w, pivot)
    assert abs(after.x() - press.x()) <= 2 and abs(after.y() - press.y()) <= 2
    # A press and release in place is a click, not an orbit.
    before = camera_of(w)
    qtbot.mouseClick(w.plotter, Qt.LeftButton, Qt.NoModifier, press)
    np.testing.assert_allclose(camera_of(w), before)


def test_frame_selection_fits_the_selected_patch(qtbot, make_window, demo_files):
    from app_helpers import qt_pos

    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    patch = min(net.patches)
    w.editor.select(("patch", patch))
    direction_before = view_axes(w)[0]
    w.plotter.setFocus()
    qtbot.keyClick(w.plotter, Qt.Key_Period)
    np.testing.assert_allclose(view_axes(w)[0], direction_before, atol=1e-9)  # same direction
    xy = np.array([[qt_pos(w, p).x(), qt_pos(w, p).y()] for p in net.patch_mesh(patch).points])
    width, height = w.plotter.width(), w.plotter.height()
    assert (xy >= 0).all() and (xy[:, 0] <= width).all() and (xy[:, 1] <= height).all()
    extent = xy.max(axis=0) - xy.min(axis=0)
    assert extent[0] > 0.35 * width or extent[1] > 0.35 * height, "the patch is not framed, only in view"
    # Frame all (F, or Home) brings the whole surface back.
    qtbot.keyClick(w.plotter, Qt.Key_Home)
    corners = [qt_pos(w, p) for p in w.doc.surface.bounds]
    assert all(-5 <= c.x() <= width + 5 for c in corners)


def test_the_window_remembers_its_size_position_and_maximised_state(qtbot, make_window):
    w = make_window(surface=SPOT)
    w.resize(700, 520)
    w.move(30, 20)
    qtbot.waitUntil(lambda: w.width() == 700)
    w.close()
    where = w.pos()
    w2 = make_window(surface=SPOT)
    assert (w2.width(), w2.height()) == (700, 520)
    # Within a few pixels: without a window manager (Xvfb) Qt guesses the frame's size.
    assert (w2.pos() - where).manhattanLength() <= 10
    w2.showMaximized()
    qtbot.waitUntil(w2.isMaximized)
    w2.close()
    w3 = make_window(surface=SPOT)
    assert w3.isMaximized()


def count_frames(window):
    frames = []
    window.plotter.renderer.AddObserver("EndEvent", lambda *_: frames.append(1))
    return frames


def test_an_idle_editor_renders_nothing(qtbot, make_window, demo_files):
    """Issue 10, item 12: identical frames were rendered 5 times a second (a quarter of a core)."""
    _, session = demo_files
    w = make_window(session=session)
    w.editor.select(("patch", min(w.doc.network.patches)))
    qtbot.wait(200)
    frames = count_frames(w)
    qtbot.wait(1500)
    # Moving the pointer over the viewport without a button changes nothing either.
    for x in range(20, 300, 40):
        QApplication.sendEvent(w.plotter, QMouseEvent(QEvent.MouseMove, QPointF(x, 100),
                                                      QPointF(w.plotter.mapToGlobal(QPoint(x, 100))),
                                                      Qt.NoButton, Qt.NoButton, Qt.NoModifier))
    qtbot.wait(300)
    assert len(frames) == 0, f"{len(frames)} frames rendered while nothing changed"
    # A change is drawn at once, with one frame.
    side = w.inspector.count_boxes[next(iter(w.inspector.count_boxes))]
    side.setFocus()
    qtbot.keyClick(side, Qt.Key_Up)
    assert len(frames) >= 1


def test_a_focused_field_stops_blinking_when_nobody_types_and_blinks_again_on_a_key(qtbot, demo):
    """Issue 10, item 12: a blinking cursor in a focused count field kept the editor at 3% of a core idle."""
    from PySide6.QtWidgets import QApplication

    from app.blink import BlinkTimeout

    flash = QApplication.cursorFlashTime()
    assert flash > 0
    demo.blink.deleteLater()
    demo.blink = BlinkTimeout(demo, timeout_ms=300)
    demo.editor.select(("patch", min(demo.doc.network.patches)))
    box = next(iter(demo.inspector.count_boxes.values()))
    box.setFocus()
    qtbot.waitUntil(box.hasFocus)
    assert QApplication.cursorFlashTime() == flash
    qtbot.waitUntil(lambda: QApplication.cursorFlashTime() == 0, timeout=3000)
    qtbot.keyClick(box, Qt.Key_Up)
    assert QApplication.cursorFlashTime() == flash
