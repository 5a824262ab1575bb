"""The sketch workflow in the real window: strokes drawn with real drags, erase, strips, bends, density.

Every gesture is real Qt input on the viewport (pytest-qt presses, moves
carrying the button, releases; key presses through the window's shortcuts),
at the screen positions of known surface points seen from the front.
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt

from app import scene
from app.viewport import STYLE
from app_helpers import click, drag_through, front_point, grab, mouse_move, qt_pos
from test_screenshots import check_baseline


def key(qtbot, window, k, modifiers=Qt.NoModifier) -> None:
    """A real key press in the viewport (window shortcuts take it as the artist's would)."""
    qtbot.keyClick(window.plotter, k, modifiers)


def line_points(window, start, end, n=12) -> list[np.ndarray]:
    """Surface points seen from the front along a straight screen line from (x, z) to (x, z)."""
    return [front_point(window, *(np.asarray(start) + t * (np.subtract(end, start))))
            for t in np.linspace(0.0, 1.0, n)]


def side_color(window, side_id) -> tuple:
    """A drawn side's colour in 8-bit steps (pyvista hands VTK colours of 8 bits a channel)."""
    actor = window.viewport._side_actors[side_id]["line"]
    return tuple(int(round(255 * c)) for c in actor.GetProperty().GetColor())


def rgb(name) -> tuple:
    return tuple(int(round(255 * c)) for c in STYLE[name])


def lift(window) -> float:
    """More than the viewport lifts the stroke preview and its marker off the surface (twice its
    overlays' lift, 1.5e-3 of the diagonal), less than anything a test tells apart."""
    return 3.5e-3 * window.doc.surface.diagonal


def distance_to_surface(window, points) -> np.ndarray:
    return window.doc.surface.closest_points(np.asarray(points)).distances


# ------------------------------------------------------------------ the sketch tool's stroke
def test_q_chooses_the_sketch_tool_and_a_drag_shows_its_stroke_live(qtbot, window):
    key(qtbot, window, Qt.Key_Q)
    assert window.editor.tool.name == "sketch"
    assert window.tool_actions[window.editor.tool].isChecked()
    points = line_points(window, (-0.6, -0.1), (0.5, 0.15))
    drag_through(qtbot, window, points, release=False)
    shown = window.viewport.shown_stroke
    # One sample per move that went far enough on the screen: all of them here.
    assert len(shown) == len(points)
    # Drawn just off the surface (lifted), along the dragged points, in drawing order.
    assert distance_to_surface(window, shown).max() < lift(window)
    assert np.linalg.norm(shown - np.array(points), axis=1).max() < lift(window)
    assert "Drawing" in window.hint_label.text()
    assert window.stack.count() == 0  # nothing is made before the release
    key(qtbot, window, Qt.Key_Escape)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, points[-1]))


def test_esc_cancels_the_stroke_and_its_release_makes_nothing(qtbot, window):
    key(qtbot, window, Qt.Key_Q)
    before = window.doc.network.to_dict()
    points = line_points(window, (-0.6, 0.0), (0.4, 0.0))
    drag_through(qtbot, window, points[:6], release=False)
    assert len(window.viewport.shown_stroke) == 6
    key(qtbot, window, Qt.Key_Escape)
    assert len(window.viewport.shown_stroke) == 0
    assert window.editor.stroke is None
    # The button is still down: the rest of the drag and the release draw nothing.
    for p in points[6:]:
        mouse_move(window, qt_pos(window, p))
    assert len(window.viewport.shown_stroke) == 0
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, points[-1]))
    assert window.stack.count() == 0
    assert window.doc.network.to_dict() == before
    assert window.statusBar().currentMessage() == "Stroke cancelled"


def test_a_drag_off_the_surface_breaks_the_stroke_and_a_drag_from_off_it_orbits(qtbot, window):
    key(qtbot, window, Qt.Key_Q)
    left = line_points(window, (-0.9, -0.1), (-0.7, 0.0), n=3)
    right = line_points(window, (0.7, 0.0), (0.9, -0.1), n=3)
    above = QPoint(qt_pos(window, left[-1]).x(), 8)  # the background above the model
    # On, off (the background above the model) and back on.
    path = [qt_pos(window, p) for p in left] + [above, QPoint(qt_pos(window, right[0]).x(), 8)] + \
        [qt_pos(window, p) for p in right]
    drag_through(qtbot, window, path, release=False)
    shown = window.viewport.shown_stroke
    assert len(shown) == 6 and window.viewport.shown_stroke_pieces == 2  # nothing drawn across the gap
    assert distance_to_surface(window, shown).max() < lift(window)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, path[-1])
    # One side for each stretch on the surface, both in one undo step.
    net = window.doc.network
    assert len(net.sides) == 2 and window.stack.count() == 1
    for side in net.sides.values():
        assert window.doc.surface.closest_points(side.curve).distances.max() < 1e-6 * window.doc.surface.diagonal
        assert abs(side.curve[:, 0]).min() > 0.6  # each stays on its own side of the gap
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier)
    assert not net.sides and not net.corners
    # A drag that starts off the surface turns the view instead of drawing.
    camera = window.plotter.camera_position
    drag_through(qtbot, window, [above, above + QPoint(60, 0), above + QPoint(120, 0)])
    assert window.plotter.camera_position != camera
    assert not window.doc.network.corners


def test_a_stroke_across_the_gap_between_two_fingers_makes_a_side_on_each(qtbot, make_window):
    from app_helpers import REPO

    w = make_window(surface=REPO / "tests" / "data" / "two_fingers.ply",
                    camera=[(0.0, 0.0, 6.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
    key(qtbot, w, Qt.Key_Q)
    xs = np.linspace(-0.6, 0.6, 25)
    # The rays between the fingers (0.03 apart) miss: the pointer leaves the surface there.
    hits = w.doc.surface.ray_pick(np.column_stack([xs, np.zeros(25), np.full(25, 5.0)]), np.tile([0, 0, -1.0], (25, 1)))
    assert not hits.hit.all() and hits.hit[0] and hits.hit[-1]
    drag_through(qtbot, w, [qt_pos(w, (x, 0.0, 0.5)) for x in xs])
    net = w.doc.network
    assert w.stack.count() == 1 and "not drawn" not in w.statusBar().currentMessage()
    assert sorted(np.sign(side.curve[:, 0].mean()) for side in net.sides.values()) == [-1, 1]
    for side in net.sides.values():
        curve = side.curve
        assert (np.sign(curve[:, 0]) == np.sign(curve[0, 0])).all()  # never across the gap
        assert w.doc.surface.closest_points(curve).distances.max() < 1e-6 * w.doc.surface.diagonal
        assert curve[:, 2].min() > 0.0  # on the top, the side the artist sees


def test_the_snap_marker_shows_where_the_stroke_end_joins_a_corner_or_a_side(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_Q)
    corner = net.corner(3).position  # in the middle of the band's lower edge, seen from the front
    side = max(net.sides, key=lambda s: net.side(s).length)  # a long side: its middle is far from corners
    middle = scene.side_midpoint(net.side(side).curve)
    start = qt_pos(demo, corner) + QPoint(0, 40)
    drag_through(qtbot, demo, [start, start + QPoint(4, -10)], release=False)
    assert demo.viewport.shown_snap is None  # over a patch, not near a corner or a side
    # Over the corner (within the pick tolerance): the marker is on the corner, and so the end.
    mouse_move(demo, qt_pos(demo, corner) + QPoint(3, 2))
    assert np.linalg.norm(demo.viewport.shown_snap - corner) < lift(demo)
    assert np.linalg.norm(demo.viewport.shown_stroke[-1] - corner) < lift(demo)
    # Over the middle of the side: the marker is on the side's curve.
    mouse_move(demo, qt_pos(demo, middle) + QPoint(0, 3))
    snap = demo.viewport.shown_snap
    assert snap is not None
    curve = net.side(side).curve
    assert np.linalg.norm(curve - snap, axis=1).min() < 0.05
    assert np.linalg.norm(snap - middle) < 0.1
    key(qtbot, demo, Qt.Key_Escape)
    assert demo.viewport.shown_snap is None
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, middle))
    assert demo.stack.count() == 0


def test_zoomed_in_the_marker_shows_the_models_snap_distance_beyond_the_pick_pixels(qtbot, demo):
    net = demo.doc.network
    corner = net.corner(3).position
    demo.plotter.camera.zoom(6.0)  # the model's snap distance (half an edge) is now many pixels
    demo.plotter.render()
    reach = 0.5 * net.target_edge_length
    near = front_point(demo, corner[0] + 0.6 * reach, corner[2] - 0.6 * reach)
    assert 0.5 * reach < np.linalg.norm(near - corner) < reach
    pixels = np.linalg.norm(np.subtract(*[demo.viewport.world_to_display(p)[0, :2] for p in (near, corner)]))
    assert pixels > 2 * demo.viewport.pick_tolerance_px
    key(qtbot, demo, Qt.Key_Q)
    sides_before = set(net.corner_sides(3))
    start = front_point(demo, corner[0] + 4 * reach, corner[2] - 3 * reach)
    drag_through(qtbot, demo, [start, near], release=False)
    assert np.linalg.norm(demo.viewport.shown_snap - corner) < lift(demo)
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, near))
    # The stroke ends on the corner, as the marker said: one side more there, the stroke's.
    (new,) = set(net.corner_sides(3)) - sides_before
    assert net.side(new).source.kind == "drawn" and set(net.corner_sides(3)) >= sides_before


def test_the_preview_marks_the_corners_the_stroke_will_make_and_the_release_makes_them(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_Q)
    side = band_side(net)
    middle = scene.side_midpoint(net.side(side).curve)
    # Across the band's side: from the patch on its left to the one on its right.
    points = line_points(demo, (middle[0] - 0.15, middle[2] + 0.05), (middle[0] + 0.15, middle[2] - 0.05), n=10)
    drag_through(qtbot, demo, points, release=False)
    shown = demo.viewport.shown_stroke_corners
    assert len(shown) == 3  # its two open ends and the crossing
    crossing = shown[1]
    curve = net.side(side).curve
    assert np.linalg.norm(curve - crossing, axis=1).min() < 0.03  # on the side it crosses
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, points[-1]))
    assert len(demo.viewport.shown_stroke_corners) == 0
    made = np.array([net.corner(c).position for c in net.corners])
    for point in shown:
        assert np.linalg.norm(made - point, axis=1).min() < lift(demo)


def test_a_stroke_back_over_its_start_shows_it_closing(qtbot, window):
    key(qtbot, window, Qt.Key_Q)
    ring = [front_point(window, 0.4 * np.cos(a), 0.35 * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 16)]
    drag_through(qtbot, window, ring[:8], release=False)
    assert window.viewport.shown_snap is None
    for p in ring[8:]:
        mouse_move(window, qt_pos(window, p))
    assert np.linalg.norm(window.viewport.shown_snap - ring[0]) < lift(window)
    key(qtbot, window, Qt.Key_Escape)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, ring[-1]))


def test_screenshot_sketch_preview_mid_drag(qtbot, demo):
    key(qtbot, demo, Qt.Key_Q)
    net = demo.doc.network
    points = line_points(demo, (-0.8, -0.3), (0.3, 0.05), n=10)
    drag_through(qtbot, demo, points + [net.corner(14).position], release=False)
    image = grab(demo)
    check_baseline(image, "sketch_preview")
    key(qtbot, demo, Qt.Key_Escape)
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, points[-1]))


# ---------------------------------------------------------------------------- strokes made
def stroke(qtbot, window, start, end, n=14, modifiers=Qt.NoModifier):
    """A real drag in the sketch tool along a straight screen line between two (x, z) front points."""
    drag_through(qtbot, window, line_points(window, start, end, n), modifiers=modifiers)


#: Two strokes across and two up, (x, z) front points: a rectangle where they cross, open ends around it.
HASH = [((-0.65, 0.2), (0.65, 0.2)), ((-0.65, -0.2), (0.65, -0.2)), ((-0.4, 0.4), (-0.4, -0.4)),
        ((0.4, 0.4), (0.4, -0.4))]


def draw_hash(qtbot, window):
    """The four strokes of :data:`HASH`, drawn in the sketch tool."""
    for start, end in HASH:
        stroke(qtbot, window, start, end)


def corner_near(net, point, within=0.03):
    """The corner within ``within`` of a point, or None."""
    best = min(net.corners, key=lambda c: np.linalg.norm(net.corner(c).position - point), default=None)
    if best is None or np.linalg.norm(net.corner(best).position - point) > within:
        return None
    return best


def elements(net) -> dict:
    """The network's data but its next ids (an undone addition does not give its ids out again)."""
    data = net.to_dict()
    del data["next_ids"]
    return data


def check_undo_redo_bit_exact(qtbot, window, before):
    """Ctrl+Z gives the elements of ``before`` (a ``to_dict``) back exactly, Ctrl+Shift+Z the
    state it undid, exactly."""
    after = window.doc.network.to_dict()
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier)
    assert elements(window.doc.network) == {k: v for k, v in before.items() if k != "next_ids"}
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert window.doc.network.to_dict() == after


def assert_patch_on_surface(window, patch_id, xz_box):
    """The patch has quads that lie on the surface, inside the front-view box (x0, x1, z0, z1)."""
    net = window.doc.network
    mesh = net.patch_mesh(patch_id)
    assert mesh is not None and mesh.n_faces > 0 and mesh.n_folded == 0
    assert window.doc.surface.closest_points(mesh.points).distances.max() < 1e-3 * window.doc.surface.diagonal
    x0, x1, z0, z1 = xz_box
    margin = 0.06
    assert mesh.points[:, 0].min() > x0 - margin and mesh.points[:, 0].max() < x1 + margin
    assert mesh.points[:, 2].min() > z0 - margin and mesh.points[:, 2].max() < z1 + margin
    # The quads face the viewer, as the surface does here (its front looks along -y).
    assert mesh.points[:, 1].max() < 0.0


def test_four_strokes_make_a_rectangle_with_corners_at_their_crossings(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    history = []
    for start, end in HASH:
        history.append(net.to_dict())
        stroke(qtbot, window, start, end)
        check_undo_redo_bit_exact(qtbot, window, history[-1])
    assert window.stack.count() == 4 and window.stack.undoText() == "Sketch stroke"
    # A corner at each crossing, where both strokes were drawn.
    crossings = [corner_near(net, front_point(window, x, z)) for x in (-0.4, 0.4) for z in (-0.2, 0.2)]
    assert None not in crossings
    assert len(net.patches) == 1
    patch = next(iter(net.patches))
    assert net.patch(patch).n_sides == 4 and set(net.patch_corners(patch)) == set(crossings)
    assert_patch_on_surface(window, patch, (-0.4, 0.4, -0.2, 0.2))
    assert patch in window.viewport.drawn_patches
    assert not net.odd_patches()  # default counts: even, matched across the rectangle
    # The ends of the strokes stay open sides; Erase Open Sides takes them, the patch stays.
    assert len(net.corners) == 12 and len(net.sides) == 12
    edit = next(a for a in window.menuBar().actions() if a.text() == "&Edit").menu()
    next(a for a in edit.actions() if a.text() == "Erase &Open Sides").trigger()
    assert len(net.sides) == 4 and len(net.corners) == 4 and set(net.patches) == {patch}
    # Undo goes all the way back to the empty network, bit for bit at every step.
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier)
    for state in reversed(history):
        key(qtbot, window, Qt.Key_Z, Qt.ControlModifier)
        assert elements(net) == {k: v for k, v in state.items() if k != "next_ids"}
    assert not net.corners and not window.viewport.drawn_sides


def test_a_stroke_across_a_patch_splits_it_in_two(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    (old,) = net.patches
    before = net.to_dict()
    stroke(qtbot, window, (0.0, 0.4), (0.0, -0.4))
    assert old not in net.patches and old not in window.viewport.drawn_patches
    assert len(net.patches) == 2
    for p in net.patches:
        assert net.patch(p).n_sides == 4
        xs = [net.corner(c).position[0] for c in net.patch_corners(p)]
        box = (-0.4, 0.0, -0.2, 0.2) if np.mean(xs) < 0 else (0.0, 0.4, -0.2, 0.2)
        assert_patch_on_surface(window, p, box)
        assert p in window.viewport.drawn_patches
    assert corner_near(net, front_point(window, 0.0, 0.2)) is not None
    assert corner_near(net, front_point(window, 0.0, -0.2)) is not None
    assert not net.odd_patches()
    check_undo_redo_bit_exact(qtbot, window, before)


def test_a_stroke_the_model_refuses_part_way_changes_nothing_and_says_so(qtbot, window, monkeypatch):
    """A failure at the stroke's last step (here forced: making its patches fails as a curve off the surface
    would): the drag leaves the network, the drawing and the undo stack as they were, and says why."""
    import quadcore.network.strokes as strokes
    from quadcore.network.curves import CurveError

    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    before, steps = net.to_dict(), window.stack.count()
    drawn = (set(window.viewport.drawn_sides), set(window.viewport.drawn_patches))

    def fails(*args, **kwargs):
        raise CurveError("a side curve leaves the surface between two of its points")

    with monkeypatch.context() as patched:  # only this (the window's fixtures patch things of their own)
        patched.setattr(strokes, "_patch_loops", fails)
        stroke(qtbot, window, (0.0, 0.4), (0.0, -0.4))
    assert net.to_dict() == before and window.stack.count() == steps
    assert (set(window.viewport.drawn_sides), set(window.viewport.drawn_patches)) == drawn
    message = window.statusBar().currentMessage()
    assert message.startswith("Not done") and "nothing was changed" in message
    stroke(qtbot, window, (0.0, 0.4), (0.0, -0.4))  # made now, as it would have been
    assert len(net.patches) == 2 and window.stack.count() == steps + 1
    check_undo_redo_bit_exact(qtbot, window, before)


def _counting_plans(monkeypatch, net) -> list:
    """Every stroke the model plans from now on (its points), in order."""
    planned, real = [], net.plan_stroke

    def counted(points, **kwargs):
        planned.append(np.array(points, dtype=float))
        return real(points, **kwargs)

    monkeypatch.setattr(net, "plan_stroke", counted)
    return planned


def test_the_release_makes_the_stroke_its_preview_planned_without_planning_it_again(qtbot, window, monkeypatch):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    points = line_points(window, (0.0, 0.4), (0.0, -0.4), 14)
    drag_through(qtbot, window, points, release=False)
    shown = window.viewport.shown_stroke_corners
    planned = _counting_plans(monkeypatch, net)
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, points[-1]))
    # The release's own move plans the finished stroke for the preview; the stroke made is that plan.
    assert len(planned) == 1
    assert len(net.patches) == 2 and window.stack.undoText() == "Sketch stroke"
    made = np.array([net.corner(c).position for c in net.corners])
    for point in shown:
        assert np.linalg.norm(made - point, axis=1).min() < lift(window)


def test_a_preview_plan_made_before_a_setting_changed_is_planned_again(qtbot, window, monkeypatch):
    net, editor = window.doc.network, window.editor
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    points = np.array(line_points(window, (0.0, 0.4), (0.0, -0.4), 14))
    editor.plan_stroke(points)  # the preview's plan, with patches from closed strokes on
    net.auto_patches = False
    planned = _counting_plans(monkeypatch, net)
    editor.add_stroke(points)
    assert len(planned) == 1  # planned again with the setting as it is now
    assert not net.patches and len(net.sides) == 12 + 2 + 3  # the hash, the two it split once more, its own


def test_three_strokes_make_a_triangle_and_a_stroke_ending_on_a_side_splits_it(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    a, b, c = (-0.5, -0.3), (0.5, -0.3), (0.0, 0.45)
    extend = lambda p, q, t=0.15: tuple(np.add(p, t * np.subtract(p, q)))  # noqa: E731 - a line past its ends
    for p, q in [(a, b), (b, c), (c, a)]:
        stroke(qtbot, window, extend(p, q), extend(q, p))
    assert len(net.patches) == 1
    (tri,) = net.patches
    assert net.patch(tri).n_sides == 3
    assert_patch_on_surface(window, tri, (-0.5, 0.5, -0.3, 0.45))
    # From the middle of the bottom side up to the middle of the left one: both ends on sides.
    bottom, left = np.add(a, b) / 2, np.add(a, c) / 2
    before = net.to_dict()
    stroke(qtbot, window, bottom, left)
    assert tri not in net.patches
    shapes = sorted(net.patch(p).n_sides for p in net.patches)
    assert shapes == [3, 4]  # a triangle cut off at the corner, a four-sided rest
    for end in (bottom, left):
        corner = corner_near(net, front_point(window, *end), within=0.05)
        assert corner is not None and len(net.corner_sides(corner)) == 3  # a T: the split side and the stroke
    check_undo_redo_bit_exact(qtbot, window, before)


def test_a_loop_of_seven_sides_is_reported_not_filled(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    stroke(qtbot, window, (-0.6, 0.2), (0.6, 0.2))
    for x in (-0.25, 0.0, 0.25):  # three strokes from above that end on it: a T each
        stroke(qtbot, window, (x, 0.4), (x, 0.18), n=6)
    stroke(qtbot, window, (-0.45, 0.4), (-0.45, -0.35))
    stroke(qtbot, window, (0.45, 0.4), (0.45, -0.35))
    assert not net.patches and not net.unfilled_loops()
    stroke(qtbot, window, (-0.6, -0.2), (0.6, -0.2))  # closes a loop of 4 + 3 sides
    assert not net.patches
    (loop,) = net.unfilled_loops()
    assert len(loop) == 7
    assert "1 closed loop of 7 or more sides not filled" in window.statusBar().currentMessage()
    # Undone, the loop is gone, and so is the message about it; redone, both are back.
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier)
    assert not net.unfilled_loops()
    assert window.statusBar().currentMessage() == "Undid “Sketch stroke”"
    key(qtbot, window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert len(net.unfilled_loops()) == 1
    assert window.statusBar().currentMessage() == "Redid “Sketch stroke”"
    # A stroke across it makes two loops a patch can fill.
    stroke(qtbot, window, (-0.1, 0.35), (-0.1, -0.35))
    assert sorted(net.patch(p).n_sides for p in net.patches) == [5, 6]
    assert not net.unfilled_loops()


# ------------------------------------------------------------------------------------ erase
def test_shift_drag_erases_the_sides_it_crosses_in_one_undo_step(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_Q)
    side = max(net.sides, key=lambda s: net.side(s).length)
    middle = scene.side_midpoint(net.side(side).curve)
    patches = set(net.side_patches(side))
    before = net.to_dict()
    # Across the side's middle, from 30 pixels to one side to 30 to the other (screen space).
    centre = qt_pos(demo, middle)
    curve = demo.viewport.world_to_display(net.side(side).curve)
    tangent = curve[-1, :2] - curve[0, :2]
    across = np.array([tangent[1], tangent[0]]) / np.linalg.norm(tangent)  # screen y points down in Qt
    path = [centre + QPoint(*np.round(t * 30 * across).astype(int)) for t in np.linspace(-1, 1, 7)]
    demo.statusBar().showMessage("Stroke: 1 patch made")  # a stroke's message must not outlive the erase
    drag_through(qtbot, demo, path[:5], modifiers=Qt.ShiftModifier, release=False)
    # Crossed so far: marked in the erase colour, not yet deleted.
    assert side_color(demo, side) == rgb("side_erase")
    assert side in net.sides
    for p in path[5:]:
        mouse_move(demo, p, modifiers=Qt.ShiftModifier)
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.ShiftModifier, path[-1])
    assert side not in net.sides and not patches & set(net.patches)
    assert side not in demo.viewport.drawn_sides
    assert demo.stack.count() == 1 and demo.stack.undoText() == "Erase"
    assert len(patches) == 2
    assert demo.statusBar().currentMessage() == "Erased 1 side, 2 patches"
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before
    assert side_color(demo, side) != rgb("side_erase")


def test_erasing_a_stroke_that_split_two_sides_joins_each_back_into_one(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    (old,) = net.patches
    curves = {s: net.side(s).curve.copy() for s in net.patch(old).sides}
    # From the top side to the bottom one: its ends split them, the patch is two.
    stroke(qtbot, window, (0.0, 0.2), (0.0, -0.2))
    splits = [corner_near(net, front_point(window, 0.0, z), within=0.05) for z in (0.2, -0.2)]
    assert None not in splits and all(len(net.corner_sides(c)) == 3 for c in splits) and len(net.patches) == 2
    middle = next(s for s in net.sides if set(net.side(s).corners) == set(splits))
    counts = [sum(net.side(s).count for s in net.corner_sides(c) if s != middle) for c in splits]
    net.update()
    before = net.to_dict()
    steps = window.stack.count()
    # A real Shift+drag across the stroke's one side.
    drag_through(qtbot, window, line_points(window, (-0.1, 0.0), (0.1, 0.0), n=7), modifiers=Qt.ShiftModifier)
    assert window.stack.count() == steps + 1 and window.stack.undoText() == "Erase"
    # The split corners are gone; the top and bottom are one side each again, along the curve each had.
    assert not set(splits) & set(net.corners) and middle not in net.sides
    (patch,) = net.patches
    assert net.patch(patch).n_sides == 4 and patch in window.viewport.drawn_patches
    assert set(net.patch_corners(patch)) == {corner_near(net, front_point(window, x, z))
                                             for x in (-0.4, 0.4) for z in (-0.2, 0.2)}
    joined = [s for s in net.patch(patch).sides if s not in curves]
    assert len(joined) == 2
    for s in joined:
        curve = net.side(s).curve
        original = next(c for c in curves.values() if np.linalg.norm(c[len(c) // 2] - curve[len(curve) // 2]) < 0.1)
        assert all((curve == p).all(axis=1).any() for p in original)
        assert net.side(s).count in counts and s in window.viewport.drawn_sides
    assert sorted(net.side(s).count for s in joined) == sorted(counts)
    assert_patch_on_surface(window, patch, (-0.4, 0.4, -0.2, 0.2))
    assert not net.odd_patches() and not net.problems()
    check_undo_redo_bit_exact(qtbot, window, before)


def test_erase_open_sides_joins_a_side_an_open_stroke_split(qtbot, window):
    net = window.doc.network
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    # A stub from below ending on the bottom side: a T there, the patch five-sided.
    stroke(qtbot, window, (0.05, -0.35), (0.05, -0.2), n=6)
    (patch,) = net.patches
    assert net.patch(patch).n_sides == 5
    total = sum(net.patch_counts(patch))
    net.update()
    before = net.to_dict()
    edit = next(a for a in window.menuBar().actions() if a.text() == "&Edit").menu()
    next(a for a in edit.actions() if a.text() == "Erase &Open Sides").trigger()
    # Every open side is gone; the T's corner with them, the bottom one side; the square's corners stay.
    assert len(net.corners) == 4 and len(net.sides) == 4
    (again,) = net.patches
    assert net.patch(again).n_sides == 4 and sum(net.patch_counts(again)) == total
    assert_patch_on_surface(window, again, (-0.4, 0.4, -0.2, 0.2))
    check_undo_redo_bit_exact(qtbot, window, before)


def test_erase_open_sides_with_symmetry_on_erases_both_halves_in_one_undo_step(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_M, Qt.ControlModifier)
    assert net.symmetry is not None
    band = 0
    demo.editor.select(("patch", band))
    key(qtbot, demo, Qt.Key_Delete)  # the patch and its mirror: their outer sides are open now
    open_sides = [s for s in net.sides if not net.side_patches(s)]
    assert open_sides and {net.side_mirror(s) for s in open_sides} == set(open_sides)
    net.update()
    before = net.to_dict()
    steps = demo.stack.count()
    edit = next(a for a in demo.menuBar().actions() if a.text() == "&Edit").menu()
    next(a for a in edit.actions() if a.text() == "Erase &Open Sides").trigger()
    assert demo.stack.count() == steps + 1 and demo.stack.undoText() == "Erase open sides"
    assert all(net.side_patches(s) for s in net.sides) and not set(open_sides) & set(net.sides)
    check_undo_redo_bit_exact(qtbot, demo, before)


def test_a_shift_drag_that_crosses_nothing_erases_nothing(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_Q)
    before = net.to_dict()
    start = QPoint(20, 20)  # the background, top left
    drag_through(qtbot, demo, [start, start + QPoint(30, 0), start + QPoint(60, 5)], modifiers=Qt.ShiftModifier)
    assert net.to_dict() == before and demo.stack.count() == 0
    # Up to a side and along it, 5 pixels short: near is not across.
    corner = qt_pos(demo, net.corner(3).position)  # the band's lower edge runs left and right of it
    drag_through(qtbot, demo, [corner + QPoint(-60, 20), corner + QPoint(-40, 5), corner + QPoint(-15, 5)],
                 modifiers=Qt.ShiftModifier)
    assert net.to_dict() == before and demo.stack.count() == 0
    assert "Nothing to erase" in demo.statusBar().currentMessage()


def test_erase_open_sides_deletes_the_sides_no_patch_uses(qtbot, demo):
    net = demo.doc.network
    band = 0  # a rectangle at the end of the demo's band: three of its sides border nothing else
    lonely = [s for s in net.patch(band).sides if len(net.side_patches(s)) == 1]
    demo.editor.select(("patch", band))
    key(qtbot, demo, Qt.Key_Delete)
    assert band not in net.patches and all(s in net.sides for s in lonely)
    before = net.to_dict()
    action = next(a for a in demo.menuBar().actions() if a.text() == "&Edit").menu()
    erase = next(a for a in action.actions() if a.text() == "Erase &Open Sides")
    demo.statusBar().showMessage("Stroke: 1 patch made")
    erase.trigger()
    assert not any(s in net.sides for s in lonely)
    assert demo.statusBar().currentMessage() == f"Erased {len(lonely)} sides"
    assert all(net.side_patches(s) for s in net.sides)
    # Corners that had only those sides went with them; the others stayed.
    assert all(net.corner_sides(c) for c in net.corners)
    assert demo.stack.undoText() == "Erase open sides"
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before
    erase.trigger()
    erase.trigger()  # nothing left to erase: says so, pushes nothing
    assert demo.stack.undoText() == "Erase open sides" and demo.stack.index() == 2
    assert "nothing to erase" in demo.statusBar().currentMessage()


# ----------------------------------------------------------------------------------- strips
def band_side(net) -> int:
    """A side across the demo's band of five rectangles (its strip has six sides)."""
    return next(s for s in sorted(net.sides) if len(net.strip(s)) == 6 and len(net.side_patches(s)) == 2)


def test_ctrl_click_selects_the_strip_and_highlights_it(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    strip = set(net.strip(side))
    middle = scene.side_midpoint(net.side(side).curve)
    click(qtbot, demo, middle)  # the select tool: the side alone
    assert demo.editor.selection == ("side", side)
    qtbot.mouseClick(demo.plotter, Qt.LeftButton, Qt.ControlModifier, qt_pos(demo, middle))
    assert demo.editor.selection == ("strip", side)
    assert {s for s in net.sides if side_color(demo, s) == rgb("side_strip")} == strip
    assert sorted(text for _, text in demo.viewport.shown_labels) == sorted(str(net.side(s).count) for s in strip)
    assert demo.inspector.title.text() == f"Strip through side {side} (6 sides)"
    # Clicking elsewhere drops it: the strip is drawn as before.
    click(qtbot, demo, front_point(demo, 0.0, 0.6), offset=(0, 0))
    assert not any(side_color(demo, s) == rgb("side_strip") for s in net.sides)


def test_l_selects_the_selected_sides_strip_and_plus_minus_step_it(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    strip = net.strip(side)
    demo.editor.select(("side", side))
    key(qtbot, demo, Qt.Key_L)
    assert demo.editor.selection == ("strip", side)
    before = net.to_dict()
    counts = {s: net.side(s).count for s in strip}
    odd = set(net.odd_patches())
    key(qtbot, demo, Qt.Key_Plus)
    assert {s: net.side(s).count for s in strip} == {s: c + 1 for s, c in counts.items()}
    # Every rectangle along the strip had two of its sides stepped: no new odd patch.
    along = {p for s in strip for p in net.side_patches(s) if net.patch(p).n_sides == 4}
    assert not (set(net.odd_patches()) - odd) & along
    assert demo.stack.count() == 1
    key(qtbot, demo, Qt.Key_Plus)
    key(qtbot, demo, Qt.Key_Minus)
    assert demo.stack.count() == 3  # one undo step each
    assert {s: net.side(s).count for s in strip} == {s: c + 1 for s, c in counts.items()}
    after_one = net.to_dict()
    for _ in range(3):
        key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.to_dict() == after_one
    # The strip is still selected and drawn so through the steps and the undo.
    assert {s for s in net.sides if side_color(demo, s) == rgb("side_strip")} == set(strip)


def test_ctrl_wheel_steps_the_selected_strip(qtbot, demo):
    from test_view import wheel

    net = demo.doc.network
    side = band_side(net)
    demo.editor.select(("strip", side))
    counts = {s: net.side(s).count for s in net.strip(side)}
    wheel(demo, qt_pos(demo, front_point(demo, 0.0, 0.0)), 240, Qt.ControlModifier)  # two notches up
    assert {s: net.side(s).count for s in counts} == {s: c + 2 for s, c in counts.items()}
    assert demo.stack.count() == 2


def test_l_with_nothing_selected_says_what_to_do(qtbot, demo):
    key(qtbot, demo, Qt.Key_L)
    assert demo.editor.selection is None
    assert "Select a side first" in demo.statusBar().currentMessage()


def test_a_strip_step_below_one_edge_is_refused_and_changes_nothing(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    demo.editor.select(("side", side))
    key(qtbot, demo, Qt.Key_L)
    before = net.to_dict()
    lowest = min(net.side(s).count for s in net.strip(side))
    for _ in range(lowest):
        key(qtbot, demo, Qt.Key_Minus)
    assert demo.stack.count() == lowest - 1
    assert "Not done" in demo.statusBar().currentMessage()
    for _ in range(lowest - 1):
        key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before


def test_screenshot_strip_highlight(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    qtbot.mouseClick(demo.plotter, Qt.LeftButton, Qt.ControlModifier,
                     qt_pos(demo, scene.side_midpoint(net.side(side).curve)))
    assert demo.editor.selection == ("strip", side)
    check_baseline(grab(demo), "strip_highlight")


# ---------------------------------------------------------------------------------- density
@pytest.fixture
def grid(window):
    """The editor on the demo surface with a 3 x 2 grid of rectangles on its front, every count a
    default (from the target edge length), drawn."""
    from quadcore.network.builders import grid_network

    grid_network(window.doc.surface, center=(0.0, -1.0, 0.0), view=(0.0, 1.0, 0.0), up=(0.0, 0.0, 1.0),
                 width=1.4, height=0.7, columns=3, rows=2, network=window.doc.network)
    window.plotter.render()
    return window


def edge_length_field(window):
    edit = next(a for a in window.menuBar().actions() if a.text() == "&Edit").menu()
    next(a for a in edit.actions() if a.text() == "Edge &Length…").trigger()
    box = window.inspector.edge_length
    assert box.isVisible() and box.hasFocus()
    return box


def test_the_edge_length_field_changes_the_density_in_one_undo_step(qtbot, grid):
    demo = grid
    net = demo.doc.network
    set_by_hand = min(net.sides)
    demo.editor.select(("side", set_by_hand))
    key(qtbot, demo, Qt.Key_Plus)  # a count the artist set: the density leaves it alone
    hand_count = net.side(set_by_hand).count
    before = net.to_dict()
    box = edge_length_field(demo)
    assert demo.editor.selection is None  # the field is the network's, shown with nothing selected
    assert box.value() == pytest.approx(net.target_edge_length, rel=1e-3)
    counts = {s: side.count for s, side in net.sides.items()}
    qtbot.keyClicks(box, "0.05")  # about half the demo's length: about twice the edges
    assert net.target_edge_length == before["target_edge_length"]  # nothing before Enter
    qtbot.keyClick(box, Qt.Key_Return)
    assert net.target_edge_length == pytest.approx(0.05)
    assert net.side(set_by_hand).count == hand_count
    grown = [s for s in net.sides if net.side(s).count > counts[s]]
    assert len(grown) == len(net.sides) - 1
    # Even counts, matched across the rectangles: every patch but the two on the hand-set side fills.
    assert set(net.odd_patches()) <= set(net.side_patches(set_by_hand))
    assert demo.stack.count() == 2 and demo.stack.undoText() == "Edge length 0.05"
    after = net.to_dict()
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before
    assert box.value() == pytest.approx(before["target_edge_length"], rel=1e-3)
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.to_dict() == after


def test_the_edge_length_fields_arrows_merge_into_one_undo_step(qtbot, grid):
    demo = grid
    net = demo.doc.network
    before = net.to_dict()
    box = edge_length_field(demo)
    for _ in range(3):
        qtbot.keyClick(box, Qt.Key_Down)
    assert net.target_edge_length < before["target_edge_length"]
    assert sum(side.count for side in net.sides.values()) > sum(s["count"] for s in before["sides"])
    assert demo.stack.count() == 1
    key(qtbot, demo, Qt.Key_Z, Qt.ControlModifier)
    assert net.to_dict() == before


def test_an_edge_length_with_every_count_set_by_hand_says_so(qtbot, demo):
    # The demo session's counts were all chosen by hand: a new density leaves them.
    net = demo.doc.network
    counts = {s: side.count for s, side in net.sides.items()}
    box = edge_length_field(demo)
    qtbot.keyClicks(box, "0.05")
    qtbot.keyClick(box, Qt.Key_Return)
    assert net.target_edge_length == pytest.approx(0.05)
    assert {s: side.count for s, side in net.sides.items()} == counts
    assert "set by hand" in demo.statusBar().currentMessage()


# ------------------------------------------------------------------------------------ bends
def test_dragging_a_side_bends_it_and_its_patches_live_and_esc_puts_them_back(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    patches = net.side_patches(side)
    curve = net.side(side).curve.copy()
    old_along = net.side_points(side)
    net.update()
    before = net.to_dict()
    middle = scene.side_midpoint(curve)
    target = front_point(demo, middle[0] + 0.12, middle[2])
    drag_through(qtbot, demo, [middle, middle + 0.5 * (target - middle), target], release=False)
    # While the button is down the side is bent, its ends at its corners, its middle at the pointer ...
    bent = net.side(side).curve
    assert np.array_equal(bent[0], curve[0]) and np.array_equal(bent[-1], curve[-1])
    assert np.linalg.norm(bent - target, axis=1).min() < 0.03
    assert demo.doc.surface.closest_points(bent).distances.max() < 1e-6 * demo.doc.surface.diagonal
    # ... and the patches on both sides of it follow: rebuilt on it and drawn so, with no undo step yet.
    along = net.side_points(side)
    for p in patches:
        assert p not in net.mesher.stale  # meshed already, for the window to draw
        mesh = net.patch_mesh(p)
        assert mesh is not None and mesh.n_folded == 0
        assert all(np.linalg.norm(mesh.points - q, axis=1).min() < 1e-9 for q in along)
        drawn = np.asarray(demo.viewport._patch_actors[p]["quads"].GetMapper().GetInput().points)
        assert len(drawn) == len(mesh.points)
        # The drawing is the new quads: their vertices along the bent side are drawn there (lifted a little).
        assert max(np.linalg.norm(drawn - q, axis=1).min() for q in along) < lift(demo)
        assert max(np.linalg.norm(drawn - q, axis=1).min() for q in old_along) > 0.02
    assert demo.stack.count() == 0
    key(qtbot, demo, Qt.Key_Escape)
    assert net.to_dict() == before  # back bit for bit, quads and all
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(demo, target))
    assert net.to_dict() == before and demo.stack.count() == 0


def test_releasing_a_bent_side_redraws_it_and_its_patches_in_one_undo_step(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    patches = net.side_patches(side)
    curve = net.side(side).curve.copy()
    before = net.to_dict()
    middle = scene.side_midpoint(curve)
    target = front_point(demo, middle[0] + 0.1, middle[2])
    drag_through(qtbot, demo, [middle, middle + 0.5 * (target - middle), target])
    assert len(demo.viewport.shown_stroke) == 0
    assert demo.stack.count() == 1 and demo.stack.undoText() == f"Bend side {side}"
    assert demo.editor.selection == ("side", side)
    bent = net.side(side).curve
    # The same corners; its middle went to the pointer; it lies on the surface.
    assert np.array_equal(bent[0], curve[0]) and np.array_equal(bent[-1], curve[-1])
    assert np.linalg.norm(bent - target, axis=1).min() < 0.03
    assert demo.doc.surface.closest_points(bent).distances.max() < 1e-6 * demo.doc.surface.diagonal
    assert net.side(side).source.kind == "drawn"
    # The quad vertices along the side lie on the bent curve, and both patches are built on them.
    along = net.side_points(side)
    gaps = [np.linalg.norm(bent - p, axis=1).min() for p in along]
    assert max(gaps) < 0.5 * np.linalg.norm(np.diff(bent, axis=0), axis=1).max()
    assert np.linalg.norm(scene.side_midpoint(bent) - target) < 0.5 * np.linalg.norm(middle - target)
    for p in patches:
        mesh = net.patch_mesh(p)
        assert mesh is not None and mesh.n_folded == 0
        assert all(np.linalg.norm(mesh.points - q, axis=1).min() < 1e-9 for q in along)
    check_undo_redo_bit_exact(qtbot, demo, before)


def test_a_click_on_a_side_in_the_select_tool_still_selects_it(qtbot, demo):
    net = demo.doc.network
    side = band_side(net)
    middle = qt_pos(demo, scene.side_midpoint(net.side(side).curve))
    drag_through(qtbot, demo, [middle, middle + QPoint(2, 1)])  # a wobble, not a bend
    assert demo.editor.selection == ("side", side) and demo.stack.count() == 0


def test_with_patches_from_strokes_off_a_closed_loop_stays_sides(qtbot, window):
    net = window.doc.network
    tools = next(a for a in window.menuBar().actions() if a.text() == "&Tools").menu()
    auto = next(a for a in tools.actions() if a.text() == "Patches from Closed &Strokes")
    assert auto.isChecked()
    auto.trigger()
    assert not auto.isChecked() and net.auto_patches is False
    key(qtbot, window, Qt.Key_Q)
    draw_hash(qtbot, window)
    assert not net.patches and len(net.sides) == 12
    # The patch tool makes it from the loop's corners, reusing the drawn sides.
    crossings = [corner_near(net, front_point(window, x, z)) for x, z in ((-0.4, -0.2), (0.4, -0.2), (0.4, 0.2), (-0.4, 0.2))]
    key(qtbot, window, Qt.Key_P)
    for c in crossings:
        click(qtbot, window, net.corner(c).position)
    (patch,) = net.patches
    assert len(net.sides) == 12 and set(net.patch_corners(patch)) == set(crossings)


def test_side_picks_from_one_table_agree_with_side_by_side_distances(demo):
    """Every pointer move of a stroke picks: the sides are measured all at once; the answer is
    the one measuring each side's screen polyline on its own gives."""
    vp, net = demo.viewport, demo.doc.network
    rng = np.random.default_rng(7)
    width, height = vp.plotter.renderer.GetSize()
    checked = 0
    for x, y in rng.uniform((0, 0), (width, height), size=(400, 2)):
        pick = vp.pick(x, y)
        if pick.kind == "corner":
            continue
        best, best_d = None, vp.pick_tolerance_px
        for s in net.sides:
            xy = vp.world_to_display(net.side(s).curve)[:, :2]
            for a, b in zip(xy[:-1], xy[1:]):
                t = np.clip(np.dot((x, y) - a, b - a) / max(np.dot(b - a, b - a), 1e-12), 0, 1)
                d = np.linalg.norm(a + t * (b - a) - (x, y))
                if d < best_d:
                    best, best_d = s, d
        # The demo's front: every side near the pointer is in view, none hidden behind the surface.
        if best is None:
            assert pick.kind != "side"
        else:
            checked += 1
            assert pick.kind == "side" and pick.key == best
            # Its anchor: on the side's curve, under the pointer within the pick tolerance.
            curve = net.side(best).curve
            a, ab = curve[:-1], np.diff(curve, axis=0)
            t = np.clip(((pick.anchor - a) * ab).sum(axis=1) / (ab ** 2).sum(axis=1), 0, 1)
            assert np.linalg.norm(a + t[:, None] * ab - pick.anchor, axis=1).min() < 1e-12
            assert np.linalg.norm(vp.world_to_display(pick.anchor)[0, :2] - (x, y)) <= vp.pick_tolerance_px + 1
    assert checked > 10


def test_screenshot_erase_stroke_mid_drag(qtbot, demo):
    net = demo.doc.network
    key(qtbot, demo, Qt.Key_Q)
    middle = qt_pos(demo, scene.side_midpoint(net.side(band_side(net)).curve))
    drag_through(qtbot, demo, [middle + QPoint(-30, -20), middle, middle + QPoint(30, 20)],
                 modifiers=Qt.ShiftModifier, release=False)
    check_baseline(grab(demo), "erase_preview")
    key(qtbot, demo, Qt.Key_Escape)
    qtbot.mouseRelease(demo.plotter, Qt.LeftButton, Qt.ShiftModifier, middle + QPoint(30, 20))
    assert demo.stack.count() == 0
