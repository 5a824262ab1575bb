"""Mirror symmetry in the editor (issue 15), driven through the real window with real input."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QEvent, QPointF, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication

from app_helpers import REPO, click, drag_through, front_point, grab, mouse_move, qt_pos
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


# ------------------------------------------------------------------ sketching with symmetry on
#: The demo pebble seen from +x, its plane of symmetry (y = 0) upright across the middle of the view.
SIDE_CAMERA = [(6.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]


def side_point(window, y: float, z: float) -> np.ndarray:
    """The surface point seen at (y, z) from +x."""
    hit = window.doc.surface.ray_pick(np.array([5.0, y + 1e-4, z + 1.3e-4]), np.array([-1.0, 0.0, 0.0]))
    assert hit.hit[0], "test point misses the surface"
    return hit.points[0]


def side_ring(window, middle=0.1, n=24):
    """A closed ring of surface points seen from +x, across the plane."""
    return [side_point(window, middle + 0.4 * np.cos(a), 0.3 * np.sin(a)) for a in np.linspace(0, 2 * np.pi, n)]


def test_a_loop_sketched_across_the_plane_becomes_one_patch_its_own_mirror(qtbot, make_window):
    from test_sketch_editor import check_undo_redo_bit_exact

    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    before = net.to_dict()
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    drag_through(qtbot, window, side_ring(window))
    assert "crosses the symmetry plane" not in window.statusBar().currentMessage()
    assert len(net.patches) == 1
    (patch,) = net.patches
    assert net.patch_mirror(patch) == patch
    assert all(net.corner(c).position[1] == 0.0 for c in net.corners)
    assert set(window.viewport.drawn_patches) == {patch}
    assert window.stack.count() == 2  # symmetry on, the stroke
    check_undo_redo_bit_exact(qtbot, window, before)


def lifted_close(points, targets, within) -> bool:
    """Whether every target has a drawn (lifted) point within ``within``."""
    points = np.asarray(points)
    return all(np.linalg.norm(points - t, axis=1).min() < within for t in np.asarray(targets))


def test_the_sketch_preview_draws_the_strokes_mirror_image_its_corners_and_snap(qtbot, make_window):
    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net, vp = window.doc.network, window.viewport
    within = 3.5e-3 * window.doc.surface.diagonal  # more than the preview's lift off the surface
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    # On the +y half first: drawn twice, the stroke and its mirror image.
    line = [side_point(window, y, 0.1 * y) for y in np.linspace(0.6, 0.25, 8)]
    drag_through(qtbot, window, line, release=False)
    assert vp.shown_stroke_pieces == 2
    assert lifted_close(vp.shown_stroke, line + [reflect_y(p) for p in line], within)
    corners = vp.shown_stroke_corners
    assert len(corners) == 4 and lifted_close(corners, reflect_y(corners), within)
    # On across the plane: a corner planned on it (its own mirror), where the stroke crosses.
    for y in np.linspace(0.15, -0.2, 5):
        mouse_move(window, qt_pos(window, side_point(window, y, 0.1 * y)))
    assert any(abs(c[1]) < within for c in vp.shown_stroke_corners)
    check_baseline(grab(window), "sketch_preview_mirrored")
    qtbot.keyClick(window.plotter, Qt.Key_Escape)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, side_point(window, -0.2, 0)))
    assert not net.sides and vp.shown_stroke_pieces == 0
    # A snap marker is drawn at the mirror of where the end snaps too.
    qtbot.keyClick(window.plotter, Qt.Key_C)
    click(qtbot, window, side_point(window, 0.5, -0.3))
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    corner = next(c for c in net.corners if net.corner(c).position[1] > 0)
    drag_through(qtbot, window, [side_point(window, 0.5, 0.3), side_point(window, 0.5, 0.0),
                                 net.corner(corner).position], release=False)
    snaps = vp.shown_snaps
    assert len(snaps) == 2 and lifted_close(snaps, [net.corner(corner).position,
                                                    net.corner(net.corner_mirror(corner)).position], within)
    qtbot.keyClick(window.plotter, Qt.Key_Escape)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, net.corner(corner).position))


def test_an_erase_stroke_marks_and_erases_the_mirror_sides_in_one_undo_step(qtbot, demo):
    from PySide6.QtCore import QPoint
    from test_sketch_editor import elements, rgb, side_color

    from app import scene

    net = demo.doc.network
    qtbot.keyClick(demo, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(demo.plotter, Qt.Key_Q)
    side = max(net.sides, key=lambda s: net.side(s).length if net.side(s).curve[:, 1].max() < 0 else 0)
    mirror = net.side_mirror(side)
    assert mirror not in (None, side)
    before = elements(net)
    middle = qt_pos(demo, scene.side_midpoint(net.side(side).curve))
    curve = demo.viewport.world_to_display(net.side(side).curve)
    tangent = curve[-1, :2] - curve[0, :2]
    across = np.array([tangent[1], tangent[0]]) / np.linalg.norm(tangent)
    path = [middle + QPoint(*np.round(t * 30 * across).astype(int)) for t in np.linspace(-1, 1, 7)]
    drag_through(qtbot, demo, path[:5], modifiers=Qt.ShiftModifier, release=False)
    # The mirror side (on the far half, out of sight) is marked as the model will erase it.
    assert side_color(demo, side) == side_color(demo, mirror) == rgb("side_erase")
    for p in path[5:]:
        mouse_move(demo, p, modifiers=Qt.ShiftModifier)
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.ShiftModifier, path[-1])
    assert side not in net.sides and mirror not in net.sides
    assert all(net.corner_sides(c) for c in net.corners)  # no corner left alone on either half
    assert demo.stack.undoText() == "Erase"
    qtbot.keyClick(demo, Qt.Key_Z, Qt.ControlModifier)
    assert elements(net) == before
    assert side_color(demo, mirror) != rgb("side_erase")


def test_erase_open_sides_with_symmetry_on_erases_both_halves_in_one_undo_step(qtbot, make_window):
    from test_sketch_editor import elements

    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    drag_through(qtbot, window, side_ring(window))  # a patch across the plane
    drag_through(qtbot, window, [side_point(window, 0.7, z) for z in np.linspace(-0.3, 0.3, 8)])  # open sides
    drag_through(qtbot, window, [side_point(window, y, 0.4) for y in np.linspace(0.3, -0.1, 8)])  # to the plane
    open_sides = [s for s in net.sides if not net.side_patches(s)]
    assert len(open_sides) == 4
    before = elements(net)
    edit = next(a for a in window.menuBar().actions() if a.text() == "&Edit").menu()
    next(a for a in edit.actions() if a.text() == "Erase &Open Sides").trigger()
    assert not any(s in net.sides for s in open_sides)
    assert all(net.corner_sides(c) for c in net.corners)
    assert len(net.patches) == 1 and all(net.corner_mirror(c) is not None for c in net.corners)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert elements(net) == before


def test_bending_a_side_bends_its_mirror_live_and_esc_or_undo_puts_both_back(qtbot, demo):
    from test_sketch_editor import check_undo_redo_bit_exact, elements

    from app import scene

    net = demo.doc.network
    qtbot.keyClick(demo, Qt.Key_M, Qt.ControlModifier)
    side = max(net.sides, key=lambda s: net.side(s).length if net.side(s).curve[:, 1].max() < 0 else 0)
    mirror = net.side_mirror(side)
    assert mirror not in (None, side)
    before = net.to_dict()
    middle = scene.side_midpoint(net.side(side).curve)
    target = front_point(demo, middle[0] + 0.12, middle[2])
    for release in (False, True):
        drag_through(qtbot, demo, [middle, middle + 0.5 * (target - middle), target], release=False)
        # While dragging, the mirror side (on the far half) is bent too: the model mirrors the bend live.
        bent = net.side(side).curve
        assert np.linalg.norm(bent - target, axis=1).min() < 0.02
        np.testing.assert_allclose(net.side(mirror).curve, reflect_y(bent), atol=1e-9)
        assert all(net.patch_mesh(p) is not None for p in net.side_patches(mirror))
        if not release:
            qtbot.keyClick(demo.plotter, Qt.Key_Escape)
            qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, target))
            assert elements(net) == {k: v for k, v in before.items() if k != "next_ids"}
            assert demo.stack.count() == 1  # the symmetry toggle
        else:
            qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, target))
            assert demo.stack.count() == 2
    check_undo_redo_bit_exact(qtbot, demo, before)


def test_erasing_a_side_that_ends_on_the_plane_takes_its_corner_on_the_plane_too(qtbot, make_window):
    from test_sketch_editor import elements

    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    drag_through(qtbot, window, [side_point(window, y, 0.2) for y in np.linspace(0.6, -0.15, 10)])
    assert len(net.corners) == 3 and len(net.sides) == 2  # cut on the plane, mirrored
    before = elements(net)
    drag_through(qtbot, window, [side_point(window, 0.35, z) for z in (0.0, 0.2, 0.4)], modifiers=Qt.ShiftModifier)
    assert not net.sides and not net.corners  # its mirror and the corner on the plane went with it
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert elements(net) == before


def test_a_stroke_across_the_scans_seam_is_drawn_with_symmetry_off_and_on(qtbot, make_window):
    surface = REPO / "tests" / "data" / "symmetric_bunny.ply"
    window = make_window(surface=surface, camera=[(-0.0267, 0.1, 0.6), (-0.0267, 0.1, 0.0), (0.0, 1.0, 0.0)])
    net = window.doc.network
    qtbot.keyClick(window.plotter, Qt.Key_Q)

    def seam_points(y):
        hits = [window.doc.surface.ray_pick(np.array([-0.0267 + dx, y, 1.0]), np.array([0.0, 0.0, -1.0]))
                for dx in np.linspace(-0.03, 0.03, 16)]
        return [h.points[0] for h in hits if h.hit[0]]

    drag_through(qtbot, window, seam_points(0.06))
    assert len(net.sides) == 1, window.statusBar().currentMessage()
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)  # a side across the plane would keep symmetry off
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    assert net.symmetry is not None and not net.sides
    drag_through(qtbot, window, seam_points(0.08))
    assert len(net.sides) == 2, window.statusBar().currentMessage()  # cut on the seam, mirrored
    assert any(net.corner_mirror(c) == c for c in net.corners)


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


def test_erasing_a_stroke_with_symmetry_on_joins_the_split_sides_on_both_halves(qtbot, window):
    from test_sketch_editor import check_undo_redo_bit_exact, corner_near, draw_hash, line_points, stroke

    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_Q)
    draw_hash(qtbot, window)  # on the front half; the model draws its mirror on the back
    assert len(net.patches) == 2
    shape = (len(net.corners), len(net.sides))
    stroke(qtbot, window, (0.0, 0.2), (0.0, -0.2))  # splits the top and bottom sides, and their mirrors
    splits = [corner_near(net, front_point(window, 0.0, z), within=0.05) for z in (0.2, -0.2)]
    assert None not in splits and len(net.patches) == 4
    splits += [net.corner_mirror(c) for c in splits]
    net.update()
    before = net.to_dict()
    drag_through(qtbot, window, line_points(window, (-0.1, 0.0), (0.1, 0.0), n=7), modifiers=Qt.ShiftModifier)
    assert window.stack.undoText() == "Erase"
    # Each half is one rectangle again, its top and bottom one side each, mirrored.
    assert not set(splits) & set(net.corners)
    assert (len(net.corners), len(net.sides)) == shape and len(net.patches) == 2
    (front,) = [p for p in net.patches if net.patch_mirror(p) != p and
                max(net.corner(c).position[1] for c in net.patch_corners(p)) < 0]
    back = net.patch_mirror(front)
    assert net.patch(front).n_sides == net.patch(back).n_sides == 4
    np.testing.assert_array_equal(net.patch_mesh(back).points, reflect_y(net.patch_mesh(front).points))
    check_undo_redo_bit_exact(qtbot, window, before)


def test_undo_and_redo_of_a_stroke_ending_by_a_mirror_side_keep_the_pairs_and_the_next_stroke_works(
        qtbot, make_window):
    """A fresh tester's failure: a stroke ending just past the plane beside a side that runs to it split the
    mirror side (the nearer); after Ctrl+Z and Ctrl+Shift+Z the pieces had no mirrors, a mirror side held a
    curve, and the next stroke said "Internal error (KeyError)" having changed the network, with no undo."""
    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_Q)

    def line(a, b, n=12):
        return [side_point(window, *(np.asarray(a) + t * np.subtract(b, a))) for t in np.linspace(0, 1, n)]

    def paired() -> bool:
        return all(net.corner_mirror(c) is not None for c in net.corners) and \
            all(net.side_mirror(s) is not None for s in net.sides) and \
            all(net.patch_mirror(p) is not None for p in net.patches)

    drag_through(qtbot, window, line((0.3, -0.6), (0.0, 0.0)))  # to the plane: a side and its mirror
    assert len(net.sides) == 2
    drag_through(qtbot, window, line((0.03, -0.8), (-0.015, -0.09)))  # ends nearer the mirror side
    assert len(net.sides) == 4 and paired(), window.statusBar().currentMessage()
    after = _state(net)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert _state(net) == after and paired()
    # Of each pair of sides only the source records its curve.
    curves = {r["id"]: "curve" in r for r in after["sides"]}
    assert all(curves[s] != curves[net.side_mirror(s)] for s in net.sides if net.side_mirror(s) != s)
    # A zigzag across the plane and the sides: made on both halves, one undo step, undone exactly.
    steps = window.stack.count()
    turns = [((-1) ** k * 0.35, -0.55 + 0.04 * k) for k in range(9)]  # (y, z): across the sides and the plane
    drag_through(qtbot, window, [p for a, b in zip(turns, turns[1:]) for p in line(a, b, 6)])
    message = window.statusBar().currentMessage()
    assert "error" not in message.lower() and "Not done" not in message, message
    assert window.stack.count() == steps + 1 and paired()
    for c in net.corners:
        assert np.array_equal(net.corner(net.corner_mirror(c)).position, reflect_y(net.corner(c).position))
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert _state(net) == after and paired()


def test_a_patch_clicked_across_the_plane_is_undone_with_the_corners_made_on_the_plane(qtbot, make_window):
    """A soak's failure: a side across the plane is made as two with a corner on the plane between them,
    which the patch tool's command did not know it had made; undoing it (or refusing the patch) left those
    corners and sides behind, outside the undo history."""
    from test_sketch_editor import elements

    window = make_window(surface=REPO / "assets" / "demo_surface.ply", camera=SIDE_CAMERA)
    net = window.doc.network
    start = elements(net)
    qtbot.keyClick(window, Qt.Key_M, Qt.ControlModifier)
    qtbot.keyClick(window.plotter, Qt.Key_P)
    for y, z in ((0.35, 0.25), (0.35, -0.25), (-0.35, -0.25), (-0.35, 0.25)):
        click(qtbot, window, side_point(window, y, z))
    on_plane = [c for c in net.corners if net.corner_mirror(c) == c]
    assert window.stack.undoText() == "Make patch" and len(net.patches) == 1 and len(on_plane) == 2
    steps = window.stack.index()
    for _ in range(steps):
        qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert window.stack.index() == 0, window.statusBar().currentMessage()
    assert elements(net) == start
    for _ in range(steps):
        qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert len(net.patches) == 1 and len([c for c in net.corners if net.corner_mirror(c) == c]) == 2
