"""The editor driven like an artist would: real clicks, spinbox steps, undo."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PySide6.QtCore import QMimeData, QPoint, QPointF, Qt, QUrl
from PySide6.QtGui import QDropEvent
from PySide6.QtWidgets import QMessageBox

from app_helpers import ASSETS, click, front_point, grab, qt_pos

# A rectangle on the front of the demo pebble, and a second one sharing its
# right side.
RECT = [(-0.5, -0.2), (0.1, -0.2), (0.1, 0.25), (-0.5, 0.25)]
RIGHT = [(0.1, -0.2), (0.6, -0.2), (0.6, 0.25), (0.1, 0.25)]


def place_corners(qtbot, window, xz):
    window.editor.set_tool("corner")
    points = [front_point(window, x, z) for x, z in xz]
    for p in points:
        click(qtbot, window, p)
    return points


def make_rect_by_clicks(qtbot, window):
    points = place_corners(qtbot, window, RECT)
    window.editor.set_tool("patch")
    for p in points:
        click(qtbot, window, p)
    return points


def add_right_patch_by_clicks(qtbot, window):
    """The neighbouring patch on the right: shared corners are hit by clicking them, new ones by
    clicking the surface."""
    window.editor.set_tool("patch")
    for x, z in RIGHT:
        click(qtbot, window, front_point(window, x, z))


def patch_arrays(net):
    """Every patch's quads as comparable arrays, keyed by corner positions."""
    out = {}
    for p in net.patches:
        mesh = net.patch_mesh(p)
        key = tuple(sorted(tuple(np.round(net.corner(c).position, 9)) for c in net.patch_corners(p)))
        out[key] = None if mesh is None else (mesh.points.copy(), mesh.faces.copy())
    return out


def assert_same_meshes(a, b, atol=0.0):
    """Same patches with the same quads; bit-identical points unless ``atol``."""
    assert a.keys() == b.keys()
    for k in a:
        if a[k] is None or b[k] is None:
            assert a[k] is None and b[k] is None
        else:
            np.testing.assert_allclose(a[k][0], b[k][0], rtol=0, atol=atol)
            np.testing.assert_array_equal(a[k][1], b[k][1])


def test_clicks_on_the_surface_place_corners_where_clicked(qtbot, window):
    points = place_corners(qtbot, window, RECT)
    net = window.doc.network
    assert len(net.corners) == 4
    placed = np.array([c.position for c in net.corners.values()])
    # Each corner lies within a pixel or two of the clicked surface point.
    pixel = window.doc.surface.diagonal / 400
    for p in points:
        assert np.linalg.norm(placed - p, axis=1).min() < 3 * pixel


def test_click_that_misses_the_surface_does_nothing(qtbot, window):
    window.editor.set_tool("corner")
    qtbot.mouseClick(window.plotter, Qt.LeftButton, Qt.NoModifier, QPoint(5, 5))
    assert len(window.doc.network.corners) == 0
    assert window.stack.count() == 0
    assert "Missed" in window.statusBar().currentMessage()


def test_click_near_a_corner_selects_it_instead_of_adding(qtbot, window):
    (p,) = place_corners(qtbot, window, RECT[:1])
    click(qtbot, window, p, offset=(3, -2))
    net = window.doc.network
    assert len(net.corners) == 1
    assert window.editor.selection == ("corner", next(iter(net.corners)))
    assert window.inspector.title.text().startswith("Corner")


def test_clicking_four_corners_makes_a_patch_with_quads(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    assert len(net.patches) == 1 and len(net.sides) == 4
    (pid,) = net.patches
    assert net.patch_mesh(pid).n_faces > 0
    assert window.editor.selection == ("patch", pid)
    assert window.viewport.drawn_patches == [pid]
    assert window.figures_label.text().startswith("1 patch · ")


def test_clicking_the_first_corner_again_closes_a_triangle(qtbot, window):
    points = place_corners(qtbot, window, RECT[:3])
    window.editor.set_tool("patch")
    for p in points + points[:1]:
        click(qtbot, window, p)
    net = window.doc.network
    assert [patch.n_sides for patch in net.patches.values()] == [3]


def test_neighbouring_patch_reuses_the_shared_side(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    add_right_patch_by_clicks(qtbot, window)
    net = window.doc.network
    assert len(net.patches) == 2
    assert len(net.corners) == 6
    assert len(net.sides) == 7  # 4 + 4 - the shared one
    shared = [s for s in net.sides if len(net.side_patches(s)) == 2]
    assert len(shared) == 1


def test_click_selects_side_and_patch(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    window.editor.set_tool("select")
    net = window.doc.network
    mid = net.side(next(iter(net.sides))).curve
    click(qtbot, window, mid[len(mid) // 2])
    assert window.editor.selection is not None and window.editor.selection[0] == "side"
    assert window.inspector.count_boxes  # one spinbox for the side
    centre = front_point(window, -0.2, 0.02)
    click(qtbot, window, centre)
    assert window.editor.selection == ("patch", next(iter(net.patches)))
    assert len(window.inspector.count_boxes) == 4


def test_spinbox_steps_regenerate_quads_live_and_undo_restores_exactly(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (pid,) = net.patches
    before_meshes = patch_arrays(net)
    before_faces = net.patch_mesh(pid).n_faces
    before_img = grab(window)
    depth_before = window.stack.count()
    side = net.patch(pid).sides[0]
    box = window.inspector.count_boxes[side]
    opposite = window.inspector.count_boxes[net.patch(pid).sides[2]]
    # Step the bottom and the top up by one each: the total stays even.
    box.stepUp()
    assert net.patch_mesh(pid) is None  # odd in between: no quads, a warning
    opposite.stepUp()
    after = net.patch_mesh(pid)
    assert after is not None and after.n_faces > before_faces
    after_img = grab(window)
    changed = np.any(after_img != before_img, axis=2).mean()
    assert changed > 0.002, "the quads' pixels did not change"
    # Two steps of two different sides: two undo entries.
    assert window.stack.count() == depth_before + 2
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert_same_meshes(patch_arrays(net), before_meshes)
    assert box.value() == net.side(side).count
    import pyvista as pv

    assert pv.compare_images(grab(window), before_img) == 0.0
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.patch_mesh(pid).n_faces == after.n_faces


def test_held_spinbox_steps_merge_into_one_undo(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (pid,) = net.patches
    side = net.patch(pid).sides[1]
    box = window.inspector.count_boxes[side]
    start, depth = box.value(), window.stack.count()
    for _ in range(4):
        box.stepUp()
    assert net.side(side).count == start + 4
    assert window.stack.count() == depth + 1
    window.stack.undo()
    assert net.side(side).count == start


def test_delete_and_undo_restore_the_network_exactly(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    add_right_patch_by_clicks(qtbot, window)
    net = window.doc.network
    before = patch_arrays(net)
    counts = sorted(s.count for s in net.sides.values())
    shared_corner = net.patch_corners(next(iter(net.patches)))[1]
    window.editor.select(("corner", shared_corner))
    qtbot.keyClick(window, Qt.Key_Delete)
    assert len(net.patches) == 0 and len(net.corners) == 5
    window.stack.undo()
    assert_same_meshes(patch_arrays(net), before)
    assert sorted(s.count for s in net.sides.values()) == counts
    assert len(window.viewport.drawn_patches) == 2
    window.stack.redo()
    assert len(net.patches) == 0
    window.stack.undo()
    assert_same_meshes(patch_arrays(net), before)


def test_deleting_a_selected_patch_keeps_its_sides(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (pid,) = net.patches
    window.editor.select(("patch", pid))
    qtbot.keyClick(window, Qt.Key_Delete)
    assert not net.patches and len(net.sides) == 4
    assert window.viewport.drawn_patches == []
    assert window.editor.selection is None
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    assert len(net.patches) == 1


def test_dragging_a_corner_moves_it_with_its_quads_and_undo_moves_it_back(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    window.editor.set_tool("select")
    net = window.doc.network
    # A corner that re-projecting onto the surface would move by a rounding
    # step (about half the points are such): undo must still put it back
    # exactly.
    def reprojected(c):
        return net.surface.closest_points(net.corner(c).position).points[0]

    cid = next(c for c in net.patch_corners(next(iter(net.patches)))
               if not np.array_equal(reprojected(c), net.corner(c).position))
    start = net.corner(cid).position.copy()
    before = patch_arrays(net)
    target = front_point(window, 0.25, 0.35)
    qtbot.mousePress(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, start))
    # Intermediate moves: the corner follows the cursor live.
    for t in (0.3, 0.6, 1.0):
        p = qt_pos(window, start + t * (target - start))
        qtbot.mouseMove(window.plotter, p)
        from PySide6.QtGui import QMouseEvent
        from PySide6.QtCore import QEvent
        from PySide6.QtWidgets import QApplication

        QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(p), QPointF(p),
                                                           Qt.NoButton, Qt.LeftButton, Qt.NoModifier))
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, target))
    moved = net.corner(cid).position.copy()
    assert np.linalg.norm(moved - target) < 0.05
    assert net.patch_mesh(next(iter(net.patches))) is not None
    assert window.stack.undoText() == "Move corner"
    window.stack.undo()
    # Undo puts the corner back bit for bit, and so every quad point.
    assert np.array_equal(net.corner(cid).position, start)
    assert_same_meshes(patch_arrays(net), before)
    window.stack.redo()
    assert np.array_equal(net.corner(cid).position, moved)


def test_odd_patch_is_flagged_and_fix_parity_makes_it_even(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (pid,) = net.patches
    window.inspector.count_boxes[net.patch(pid).sides[0]].stepUp()
    assert net.odd_patches() == [pid]
    assert "1 odd" in window.figures_label.text()
    assert window.inspector.fix_button.isVisible()
    assert "odd" in window.inspector.problem.text()
    assert window.viewport._side_actors  # sides drawn, in the warning colour:
    from app.scene import side_state

    assert {side_state(net, s) for s in net.patch(pid).sides} == {"odd"}
    qtbot.mouseClick(window.inspector.fix_button, Qt.LeftButton)
    assert net.odd_patches() == []
    assert net.patch_mesh(pid) is not None
    assert "0 odd" in window.figures_label.text()
    window.stack.undo()
    assert net.odd_patches() == [pid]


def test_pattern_alternatives_and_controls_are_offered_and_undoable(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (pid,) = net.patches
    sides = net.patch(pid).sides
    net.set_counts({sides[0]: 10, sides[1]: 2, sides[2]: 2, sides[3]: 2})  # the paper's example
    window.editor.select(("patch", pid))
    assert net.patch_mesh(pid).pattern == "rect-3"
    combo = window.inspector.alternatives
    assert combo is not None and combo.count() >= 2
    assert combo.itemText(0) == "rect-3, its B on side 0", "the paper's choice first, B on the 10-edge side"
    before = net.patch_mesh(pid).points.copy()
    combo.setCurrentIndex(1)
    assert net.patch(pid).controls.get("mirrored") is not None
    assert not np.array_equal(net.patch_mesh(pid).points, before)
    window.stack.undo()
    np.testing.assert_array_equal(net.patch_mesh(pid).points, before)
    form = window.inspector.controls_form
    labels = {name: form.labelForField(box).text() for name, box in window.inspector.control_boxes.items()}
    quad = net.patch_mesh(pid).quad
    assert labels == {
        "pX_left": f"pX along side {quad.caller_side(3)} ({'BRTL'[quad.caller_side(3)]})",
        "pX_middle": "pX in the middle",
        "pY_bottom": f"pY along side {quad.caller_side(0)} ({'BRTL'[quad.caller_side(0)]})",
    }
    assert sides[quad.caller_side(0)] == sides[0], "the pattern's B is the patch side that got 10 edges"
    boxes = [b for b in window.inspector.control_boxes.values() if b.isEnabled()]
    assert boxes, "rect-3 on [10, 2, 2, 2] has a movable padding"
    box = boxes[0]
    box.setValue(box.minimum() if box.value() != box.minimum() else box.maximum())
    assert not np.array_equal(net.patch_mesh(pid).points, before)
    window.stack.undo()
    np.testing.assert_array_equal(net.patch_mesh(pid).points, before)


# pyvista warns about the broken file before the loader turns it into an error.
@pytest.mark.filterwarnings("ignore:The VTK reader:UserWarning")
def test_bad_surface_file_shows_an_error_and_keeps_the_document(qtbot, window, dialogs, tmp_path):
    make_rect_by_clicks(qtbot, window)
    doc = window.doc
    bad = tmp_path / "broken.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing here\n")
    window.stack.setClean()
    for path in (bad, empty, tmp_path / "missing.stl"):
        assert window.files.open_surface(path) is False
    assert len(dialogs.critical) == 3
    assert all(title == "Cannot open surface" for title, _ in dialogs.critical)
    assert window.doc is doc and len(doc.network.patches) == 1


def test_malformed_obj_is_reported_as_unreadable_not_as_empty(qtbot, window, dialogs, tmp_path):
    bad = tmp_path / "malformed.obj"
    bad.write_text("v 1 2\nf 1 2 3\n")  # a vertex with two coordinates
    empty = tmp_path / "empty.obj"
    empty.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")  # well formed, but no faces
    assert window.files.open_surface(bad) is False
    assert window.files.open_surface(empty) is False
    (_, malformed_text), (_, empty_text) = dialogs.critical
    assert "cannot read surface file" in malformed_text and "as a mesh" in malformed_text
    assert "no triangles" not in malformed_text
    assert "no triangles" in empty_text


def test_bad_session_files_show_an_error_and_change_nothing(qtbot, window, dialogs, demo_files, tmp_path):
    _, session = demo_files
    text = session.read_text()
    cases = {
        "truncated.json": text[: len(text) // 2],
        "not-json.json": "this is not json",
        "wrong-version.json": re.sub(r'"version": \d+', '"version": 99', text),
    }
    doc = window.doc
    for name, body in cases.items():
        path = tmp_path / name
        path.write_text(body)
        assert window.files.open_session(path) is False, name
    assert len(dialogs.critical) == len(cases)
    assert window.doc is doc


def test_session_save_and_reopen_round_trip(qtbot, make_window, demo_files, tmp_path):
    surface, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    assert len(net.patches) == 11
    side = next(iter(net.sides))
    w.editor.set_count(side, net.side(side).count + 2)
    out = tmp_path / "edited.json"
    assert w.files.save_to(out)
    assert w.stack.isClean()
    before = patch_arrays(net)
    w2 = make_window(session=out)
    assert_same_meshes(patch_arrays(w2.doc.network), before)
    assert str(out.resolve()) in w2.files.recent_files()


# PySide marks QDragEnterEvent's only constructor deprecated (Qt 6 has no other).
@pytest.mark.filterwarnings("ignore:Function.*QDragEnterEvent:DeprecationWarning")
def test_drop_a_surface_file_opens_it(qtbot, window, tmp_path):
    import shutil

    dropped = tmp_path / "dropped.ply"
    shutil.copy(ASSETS / "demo_surface.ply", dropped)
    from PySide6.QtGui import QDragEnterEvent
    from PySide6.QtWidgets import QApplication

    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(dropped))])
    # What Qt delivers during a drag from a file manager: enter, then drop.
    enter = QDragEnterEvent(QPoint(50, 50), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    QApplication.sendEvent(window, enter)
    assert enter.isAccepted()
    drop = QDropEvent(QPointF(50, 50), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    QApplication.sendEvent(window, drop)
    assert window.doc.surface.path == dropped.resolve()
    assert len(window.doc.network.corners) == 0
    # Text is not a file: refused at the door.
    text = QMimeData()
    text.setText("hello")
    enter = QDragEnterEvent(QPoint(50, 50), Qt.CopyAction, text, Qt.LeftButton, Qt.NoModifier)
    QApplication.sendEvent(window, enter)
    assert not enter.isAccepted()


def test_unsaved_changes_prompt_on_close(qtbot, window, dialogs):
    place_corners(qtbot, window, RECT[:1])
    dialogs.answers = [QMessageBox.Cancel]
    window.close()
    assert window.isVisible()
    assert dialogs.questions and "unsaved" in dialogs.questions[0][1]
    dialogs.answers = [QMessageBox.Discard]
    window.close()
    assert not window.isVisible()


def test_autosave_is_offered_for_recovery_at_next_start(qtbot, make_window, dialogs, demo_files, tmp_path):
    _, session = demo_files
    autosave = tmp_path / "recover.json"
    w = make_window(session=session, autosave=autosave)
    side = next(iter(w.doc.network.sides))
    w.editor.set_count(side, w.doc.network.side(side).count + 2)
    assert w.files.autosave() and autosave.is_file()
    count = w.doc.network.side(side).count
    w2 = make_window(autosave=autosave)
    dialogs.answers = [QMessageBox.Open]
    assert w2.files.offer_recovery()
    assert w2.doc.network.side(side).count == count
    assert not w2.stack.isClean()  # recovered work still needs saving


def test_export_writes_the_welded_mesh(qtbot, make_window, demo_files, tmp_path):
    _, session = demo_files
    w = make_window(session=session)
    out = tmp_path / "quads.obj"
    assert w.files.export_to(out)
    faces = [line for line in out.read_text().splitlines() if line.startswith("f ")]
    assert len(faces) == w.doc.network.predicted_face_count()


@pytest.mark.parametrize("tool, key", [("corner", Qt.Key_C), ("patch", Qt.Key_P), ("select", Qt.Key_S)])
def test_tool_shortcuts(qtbot, window, tool, key):
    window.editor.set_tool("select" if tool != "select" else "corner")
    qtbot.keyClick(window, key)
    assert window.editor.tool.name == tool
    assert window.hint_label.text()


def test_long_load_keeps_the_window_responsive(qtbot, window, monkeypatch):
    import time

    from PySide6.QtCore import QTimer

    from app.files import Files

    real = Files._load_surface

    def slow(path):
        time.sleep(1.0)  # stands in for reading and indexing a 1M-triangle mesh
        return real(path)

    monkeypatch.setattr(Files, "_load_surface", staticmethod(slow))
    ticks = []
    timer = QTimer()
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start(50)
    try:
        assert window.files.open_surface(ASSETS / "demo_surface.ply")
    finally:
        timer.stop()
    # The GUI thread kept handling events through the whole load.
    assert len(ticks) >= 10
    assert max(b - a for a, b in zip(ticks, ticks[1:])) < 0.5


def test_vtk_key_bindings_do_not_reach_the_viewport(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    before = grab(window)
    for key in (Qt.Key_W, Qt.Key_J, Qt.Key_E, Qt.Key_Q, Qt.Key_T, Qt.Key_U):  # ('3' is the right view)
        qtbot.keyClick(window.plotter, key)
    assert window.plotter.isVisible()
    import pyvista as pv

    assert pv.compare_images(grab(window), before) == 0.0  # no wireframe, no stereo
    # The editor's own shortcuts still work with the viewport focused.
    window.plotter.setFocus()
    qtbot.keyClick(window.plotter, Qt.Key_C)
    assert window.editor.tool.name == "corner"


def test_stepping_a_shared_side_regenerates_both_neighbours_only(qtbot, make_window, demo_files):
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    shared = next(s for s in sorted(net.sides) if len(net.side_patches(s)) == 2)
    w.editor.select(("side", shared))
    box = w.inspector.count_boxes[shared]
    before = {p: net.patch_mesh(p).points.copy() for p in net.patches}
    net.regenerated.clear()
    box.setValue(box.value() + 2)
    assert sorted(net.regenerated) == sorted(net.side_patches(shared))
    for p in net.patches:
        same = np.array_equal(before[p], net.patch_mesh(p).points) if net.patch_mesh(p) else False
        assert same == (p not in net.side_patches(shared))


def test_save_never_overwrites_the_shipped_demo(qtbot, make_window, monkeypatch, tmp_path):
    from PySide6.QtWidgets import QFileDialog

    from app.window import DEMO_SESSION

    original = DEMO_SESSION.read_bytes()
    w = make_window(session=DEMO_SESSION)
    target = tmp_path / "mine"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(lambda *a, **k: (str(target), "")))
    side = next(iter(w.doc.network.sides))
    w.editor.set_count(side, w.doc.network.side(side).count + 2)
    assert w.files.save()
    assert DEMO_SESSION.read_bytes() == original
    assert (tmp_path / "mine.json").is_file() and w.doc.session_path == (tmp_path / "mine.json").resolve()


def test_inspector_names_only_the_irregular_vertices_a_patch_has(qtbot, window):
    make_rect_by_clicks(qtbot, window)
    net = window.doc.network
    (rect,) = net.patches
    assert net.patch_mesh(rect).pattern == "rect-0"
    info = window.inspector.info.text()
    assert "irregular: none" in info and "0×" not in info
    # A triangle always has a valence-3 vertex and, with these counts, no valence 5.
    window.editor.set_tool("patch")
    points = [front_point(window, x, z) for x, z in [(0.1, -0.2), (0.6, 0.0), (0.1, 0.25)]]
    for p in points + points[:1]:
        click(qtbot, window, p)
    (tri,) = [p for p in net.patches if net.patch(p).n_sides == 3]
    assert window.editor.selection == ("patch", tri)
    info = window.inspector.info.text()
    assert "irregular: 1× valence 3\n" in info and "valence 5" not in info


def test_status_bar_hint_is_elided_and_the_figures_stay_whole(qtbot, window):
    from PySide6.QtWidgets import QApplication

    window.editor.set_tool("select")  # the longest hint, wider than the status bar
    QApplication.processEvents()
    hint, figures = window.hint_label, window.figures_label
    full = hint.text()
    assert hint.toolTip() == full
    assert hint.fontMetrics().horizontalAdvance(full) > hint.width()
    shown = hint.displayed_text()
    assert shown.endswith("…") and full.startswith(shown[:-1])
    # The figures are not clipped and lie inside the window.
    assert figures.width() >= figures.sizeHint().width()
    assert figures.mapTo(window, figures.rect().topRight()).x() < window.width()


def test_every_pattern_control_has_a_readable_label():
    from app.inspector import control_label
    from quadcore import SHAPES, alternatives

    # One patch of every shape, with counts that give every pattern of its family room for its
    # controls; each control has a label in quadcore.SHAPES (never just its raw name), naming a side by the
    # shape's own name for it where the control pads one.
    sides = {2: [9, 7], 3: [12, 8, 6], 4: [12, 8, 10, 6], 5: [9, 7, 5, 7, 6], 6: [9, 7, 5, 7, 6, 8]}
    for n, shape in SHAPES.items():
        seen = set()
        for alt in alternatives(sides[n]):
            quad = alt.build()
            for name in quad.control_ranges:
                label = control_label(name, quad)
                assert label != name and name in shape.control_labels, (quad.pattern, name, label)
                pads = shape.control_labels[name].pads_side
                if pads is not None:
                    caller = quad.caller_side(pads)
                    assert label.endswith(f" side {caller} ({shape.side_names[caller]})"), label
                seen.add(name)
        assert seen, f"no {shape.name} pattern has a control with these counts"


def drag(qtbot, window, start, end, steps=4):
    """A real left-button drag on the viewport from one world point to another."""
    from PySide6.QtCore import QEvent
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    qtbot.mousePress(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, start))
    for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
        p = qt_pos(window, start + t * (np.asarray(end) - start))
        QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(p), QPointF(p),
                                                           Qt.NoButton, Qt.LeftButton, Qt.NoModifier))
    qtbot.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, qt_pos(window, end))


def delete_an_inverted_patch(qtbot, w) -> tuple[int, dict]:
    """Drag a corner across its patch (turning it inside out), then delete that patch with the
    Delete key; returns the patch and every patch's quads before the delete."""
    net = w.doc.network
    corner, inverted = 1, 1
    target = front_point(w, -0.4, 0.3)
    drag(qtbot, w, net.corner(corner).position, target)
    assert np.linalg.norm(net.corner(corner).position - target) < 0.05
    before = patch_arrays(net)
    w.editor.select(("patch", inverted))
    qtbot.keyClick(w, Qt.Key_Delete)
    assert inverted not in net.patches
    return inverted, before


def test_undo_brings_a_deleted_inverted_patch_back_as_it_was(qtbot, make_window, demo_files):
    """Undoing the delete of a patch a drag turned inside out used to be refused: made again, it
    would overlap its neighbour. The network now restores it under its id, with its quads."""
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    inverted, before = delete_an_inverted_patch(qtbot, w)
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert inverted in net.patches
    assert_same_meshes(patch_arrays(net), before)
    assert "Cannot undo" not in w.statusBar().currentMessage()
    assert sorted(w.viewport.drawn_patches) == sorted(net.patches)
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert inverted not in net.patches and sorted(w.viewport.drawn_patches) == sorted(net.patches)


def test_an_undo_the_model_refuses_changes_nothing_and_says_why(qtbot, make_window, demo_files):
    """Should the model refuse an undo, the stack stays where it is. Found by the input soak: the
    stack went on as if undone while the model was not, so every later undo and redo was off by one."""
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    inverted, _ = delete_an_inverted_patch(qtbot, w)

    from quadcore.network import NetworkError

    def refuse(records):
        raise NetworkError("patch 1 would overlap patch 2")

    net.restore = refuse  # the instance's attribute hides the method until deleted
    done, before = w.stack.index(), patch_arrays(net)
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert w.stack.index() == done, "the stack moved although the model refused the undo"
    assert_same_meshes(patch_arrays(net), before)
    message = w.statusBar().currentMessage()
    assert "Cannot undo" in message and "overlap" in message
    assert sorted(w.viewport.drawn_patches) == sorted(net.patches)
    # Nothing is off by one: there is nothing to redo, and once the model agrees the undo goes ahead.
    assert not w.stack.canRedo()
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert w.stack.index() == done
    del net.restore
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert w.stack.index() == done - 1 and inverted in net.patches


def test_a_change_is_autosaved_within_seconds(qtbot, make_window, demo_files, tmp_path):
    from app.autosave import Autosave
    from quadcore.session import load_session

    _, session = demo_files
    autosave = tmp_path / "recover.json"
    w = make_window(session=session, autosave=autosave)
    net = w.doc.network
    side = min(net.sides)
    w.editor.select(("side", side))
    box = w.inspector.count_boxes[side]
    box.setFocus()
    qtbot.keyClick(box, Qt.Key_Up)
    count = net.side(side).count
    assert not autosave.exists()
    qtbot.waitUntil(autosave.exists, timeout=Autosave.DELAY_MS + 2000)
    assert load_session(autosave).side(side).count == count
    # Saving removes the copy, and an undone-to-saved state writes none.
    assert w.files.save_to(tmp_path / "saved.json")
    assert not autosave.exists()
    qtbot.keyClick(box, Qt.Key_Up)
    qtbot.keyClick(w, Qt.Key_Z, Qt.ControlModifier)
    assert w.stack.isClean()
    qtbot.wait(Autosave.DELAY_MS + 300)
    assert not autosave.exists()


def test_the_autosave_is_never_listed_under_open_recent(qtbot, make_window, dialogs, demo_files, tmp_path):
    _, session = demo_files
    autosave = tmp_path / "recover.json"
    w = make_window(session=session, autosave=autosave)
    w.editor.set_count(min(w.doc.network.sides), 7)
    assert w.files.autosave()
    w2 = make_window(autosave=autosave)
    dialogs.answers = [QMessageBox.Open]
    assert w2.files.offer_recovery()
    # An older version listed it: it is left out all the same.
    w2.settings.setValue("recent", [str(autosave.resolve())] + w2.settings.value("recent", []))
    w2.files.recent_menu.aboutToShow.emit()
    listed = [a.text() for a in w2.files.recent_menu.actions()]
    assert str(autosave.resolve()) not in listed and str(autosave.resolve()) not in w2.files.recent_files()
    assert str(session.resolve()) in listed


def test_open_recent_opens_the_file_chosen_from_the_menu(qtbot, make_window, demo_files):
    """The menu rebuilds itself only as it opens, not inside its own item's trigger."""
    surface, session = demo_files
    w = make_window(session=session)
    assert w.files.open_surface(surface)
    file_menu = w.menuBar().actions()[0].menu()
    for expected in (session, surface, session):
        qtbot.waitUntil(w.isActiveWindow)  # keys reach the editor again after a load
        qtbot.keyClick(w, Qt.Key_F, Qt.AltModifier)
        qtbot.waitUntil(file_menu.isVisible)
        file_menu.setActiveAction(w.files.recent_menu.menuAction())
        qtbot.keyClick(file_menu, Qt.Key_Right)
        qtbot.waitUntil(w.files.recent_menu.isVisible)
        qtbot.keyClick(w.files.recent_menu, Qt.Key_Down)
        assert w.files.recent_menu.activeAction().text() == str(expected.resolve())
        qtbot.keyClick(w.files.recent_menu, Qt.Key_Return)
        opened = w.doc.session_path or w.doc.surface.path
        assert opened == expected.resolve()
