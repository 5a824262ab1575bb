"""The inspector under the keyboard and the pointer: fields survive their own edits."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt

from app_helpers import lower_middle_patch


def select_lower_middle(window) -> int:
    """Select the demo's lower-middle patch; its id."""
    patch = lower_middle_patch(window.doc.network)
    window.editor.select(("patch", patch))
    return patch


def focused(qtbot, field):
    """``field``, once it has the keyboard focus."""
    field.setFocus()
    qtbot.waitUntil(field.hasFocus)
    return field


def focused_count_box(qtbot, window):
    """The demo's lower-middle patch selected and its first side's count field focused."""
    patch = select_lower_middle(window)
    side = window.doc.network.patch(patch).sides[0]
    return patch, side, focused(qtbot, window.inspector.count_boxes[side])


def test_choosing_alternatives_with_the_keyboard_keeps_the_list_and_its_focus(qtbot, demo):
    w, net = demo, demo.doc.network
    patch = select_lower_middle(w)
    combo = focused(qtbot, w.inspector.alternatives)
    seen = []
    for key in (Qt.Key_Down, Qt.Key_Down, Qt.Key_Up):
        qtbot.keyClick(combo, key)
        # The same list, still focused, so the next key goes on choosing.
        assert w.inspector.alternatives is combo and combo.hasFocus()
        mesh = net.patch_mesh(patch)
        seen.append((mesh.pattern, mesh.quad.rotation, mesh.quad.mirrored))
        assert combo.currentText().startswith(mesh.pattern)
    assert seen[1][0] == "rect-4" and seen[0] != seen[1] and seen[2] == seen[0]
    # The controls of the pattern shown are the fields offered.
    assert set(w.inspector.control_boxes) == set(net.patch_mesh(patch).quad.control_ranges)
    for _ in seen:
        w.stack.undo()
    assert net.patch_mesh(patch).pattern == "rect-2"
    assert combo.currentIndex() == 0


def test_an_edit_after_a_redo_is_an_undo_step_of_its_own(qtbot, demo):
    """Up, undo, redo, then typing a count: Ctrl+Z went back past the redone step."""
    w, net = demo, demo.doc.network
    patch, side, box = focused_count_box(qtbot, w)
    before = net.side(side).count
    qtbot.keyClick(box, Qt.Key_Up)
    assert net.side(side).count == before + 1, "up"
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == before, "undo"
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.side(side).count == before + 1, "redo"
    box = w.inspector.count_boxes[side]
    box.lineEdit().selectAll()
    qtbot.keyClicks(box, str(before + 7))
    qtbot.keyClick(box, Qt.Key_Return)
    assert net.side(side).count == before + 7
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == before + 1
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == before


def test_home_and_end_move_the_focused_alternatives_not_the_camera(qtbot, demo):
    """Home is also the window's Frame All key: it took the key from the focused list."""
    w, net = demo, demo.doc.network
    patch = select_lower_middle(w)
    combo = focused(qtbot, w.inspector.alternatives)
    assert combo.count() >= 3
    camera = w.plotter.camera
    before = np.array([*camera.GetPosition(), *camera.GetFocalPoint()])
    qtbot.keyClick(combo, Qt.Key_End)
    assert combo.currentIndex() == combo.count() - 1
    assert net.patch_mesh(patch).pattern == combo.currentText().split(",")[0]
    qtbot.keyClick(combo, Qt.Key_Home)
    assert combo.currentIndex() == 0
    assert np.array_equal(before, [*camera.GetPosition(), *camera.GetFocalPoint()])
    # Away from the fields Home still frames the surface.
    w.plotter.setFocus()
    qtbot.waitUntil(lambda: not combo.hasFocus())
    w.plotter.camera.zoom(3.0)
    zoomed = np.array([*camera.GetPosition(), *camera.GetFocalPoint()])
    qtbot.keyClick(w.plotter, Qt.Key_Home)
    assert not np.array_equal(zoomed, [*camera.GetPosition(), *camera.GetFocalPoint()])


def test_undo_and_redo_work_with_a_spinbox_or_the_alternatives_focused(qtbot, demo):
    """Issue 10, item 6: a focused spinbox took Ctrl+Z for its own text."""
    w, net = demo, demo.doc.network
    patch, side, box = focused_count_box(qtbot, w)
    before = net.side(side).count
    qtbot.keyClick(box, Qt.Key_Up)
    qtbot.keyClick(box, Qt.Key_Up)
    assert net.side(side).count == before + 2
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == before and box.value() == before
    qtbot.keyClick(box, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert net.side(side).count == before + 2
    qtbot.keyClick(box, Qt.Key_Y, Qt.ControlModifier)  # nothing more to redo: no change, no error
    assert net.side(side).count == before + 2
    control = next(b for b in w.inspector.control_boxes.values() if b.isEnabled())
    control.setFocus()
    qtbot.waitUntil(control.hasFocus)
    qtbot.keyClick(control, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == before
    combo = w.inspector.alternatives
    combo.setFocus()
    qtbot.keyClick(combo, Qt.Key_Down)
    chosen = net.patch(patch).controls.get("pattern")
    qtbot.keyClick(combo, Qt.Key_Z, Qt.ControlModifier)
    assert net.patch(patch).controls.get("pattern") != chosen or chosen is None
    assert combo.currentIndex() == 0


def global_positions(widgets):
    return {name: (w.mapToGlobal(w.rect().topLeft()).x(), w.mapToGlobal(w.rect().topLeft()).y())
            for name, w in widgets.items()}


def test_a_message_that_appears_never_moves_the_field_under_the_cursor(qtbot, demo):
    """Issue 10, item 7: the odd-patch message pushed the spinbox being stepped down."""
    from PySide6.QtWidgets import QApplication

    w, net = demo, demo.doc.network
    patch = lower_middle_patch(net)
    w.editor.select(("patch", patch))
    QApplication.processEvents()
    inspector = w.inspector
    fields = {f"count{i}": inspector.count_boxes[s] for i, s in enumerate(net.patch(patch).sides)}
    fields["alternatives"] = inspector.alternatives
    before = global_positions(fields)
    box = fields["count0"]
    box.setFocus()
    qtbot.keyClick(box, Qt.Key_Up)  # odd: a message and the parity button appear
    QApplication.processEvents()
    assert net.patch_mesh(patch) is None
    assert inspector.problem.isVisible() and inspector.fix_button.isVisible()
    assert global_positions(fields) == before
    qtbot.keyClick(box, Qt.Key_Up)  # even again: the message goes
    QApplication.processEvents()
    assert not inspector.problem.isVisible()
    assert global_positions(fields) == before
    # A side's field stays put too.
    side = net.patch(patch).sides[1]
    w.editor.select(("side", side))
    QApplication.processEvents()
    box = inspector.count_boxes[side]
    where = global_positions({"box": box})
    box.setFocus()
    qtbot.keyClick(box, Qt.Key_Down)
    QApplication.processEvents()
    assert inspector.problem.isVisible()
    assert global_positions({"box": box}) == where


def test_the_alternatives_are_not_cut_and_show_pictures(qtbot, demo):
    from PySide6.QtWidgets import QApplication

    from app.document import irregular_marks
    from app.viewport import VALENCE_COLORS

    w, net = demo, demo.doc.network
    combo = w.inspector.alternatives
    for patch in sorted(net.patches):
        w.editor.select(("patch", patch))
        QApplication.processEvents()
        # Every item's text fits beside its picture in the box as shown (40: arrow and frame).
        room = combo.width() - combo.iconSize().width() - 40
        for i in range(combo.count()):
            assert combo.fontMetrics().horizontalAdvance(combo.itemText(i)) <= room, \
                f"patch {patch}: {combo.itemText(i)!r} is cut"
        labels = [w.inspector.controls_form.labelForField(b) for b in w.inspector.control_boxes.values()]
        assert all(label.width() >= label.sizeHint().width() for label in labels)
    patch = lower_middle_patch(net)
    w.editor.select(("patch", patch))
    # The chosen item's picture comes as soon as the counts rest, the others when the list opens.
    qtbot.waitUntil(lambda: not combo.itemIcon(combo.currentIndex()).isNull())
    combo.showPopup()
    qtbot.waitUntil(combo.view().isVisible)
    icons = [combo.itemIcon(i) for i in range(combo.count())]
    combo.hidePopup()
    assert combo.count() >= 2 and all(not icon.isNull() for icon in icons)
    images = [icon.pixmap(combo.iconSize()).toImage() for icon in icons]
    assert len({bytes(image.constBits()) for image in images}) == len(images), "two choices look the same"
    # The chosen item's picture has this patch's irregular vertices in the viewport's colours.
    marks = {v for _, v in irregular_marks(net.patch_mesh(patch))}
    image = images[combo.currentIndex()]
    colours = {(image.pixelColor(x, y).red(), image.pixelColor(x, y).green(), image.pixelColor(x, y).blue())
               for x in range(image.width()) for y in range(image.height()) if image.pixelColor(x, y).alpha() == 255}
    for valence in marks:
        want = tuple(int(round(255 * c)) for c in VALENCE_COLORS[valence])
        assert want in colours, f"no valence-{valence} mark in the picture"


def side_colour(window, side):
    return tuple(round(c, 3) for c in window.viewport._side_actors[side]["line"].GetProperty().GetColor())


def test_hovering_or_focusing_a_count_field_highlights_its_side(qtbot, demo):
    """Issue 10, item 8."""
    from PySide6.QtCore import QPoint
    from PySide6.QtWidgets import QApplication

    from app.viewport import STYLE
    from app_helpers import grab

    w, net = demo, demo.doc.network
    patch = lower_middle_patch(net)
    w.editor.select(("patch", patch))
    highlight = tuple(round(c, 3) for c in STYLE["side_highlight"])
    plain = grab(w)
    sides = net.patch(patch).sides
    box = w.inspector.count_boxes[sides[2]]
    qtbot.mouseMove(box, box.rect().center())
    qtbot.waitUntil(lambda: w.scene.highlighted_side == sides[2])
    assert side_colour(w, sides[2]) == highlight
    assert all(side_colour(w, s) != highlight for s in sides if s != sides[2])
    assert np.any(grab(w) != plain), "the highlight is not drawn"
    # Off the field: the highlight goes.
    qtbot.mouseMove(w.plotter, QPoint(5, 5))
    qtbot.waitUntil(lambda: w.scene.highlighted_side is None)
    assert side_colour(w, sides[2]) != highlight
    # Focus (Tab into the field) highlights too, and follows the focus.
    first = w.inspector.count_boxes[sides[0]]
    first.setFocus()
    qtbot.waitUntil(lambda: w.scene.highlighted_side == sides[0])
    qtbot.keyClick(first, Qt.Key_Tab)
    qtbot.waitUntil(lambda: w.scene.highlighted_side == sides[1])
    QApplication.processEvents()


def test_the_selection_carries_its_counts_as_labels(qtbot, demo):
    w, net = demo, demo.doc.network
    patch = lower_middle_patch(net)
    assert w.viewport.shown_labels == []
    w.editor.select(("patch", patch))
    sides = net.patch(patch).sides
    texts = sorted(t for _, t in w.viewport.shown_labels)
    assert texts == sorted(str(net.side(s).count) for s in sides)
    box = w.inspector.count_boxes[sides[0]]
    box.setFocus()
    qtbot.keyClick(box, Qt.Key_Up)
    assert sorted(t for _, t in w.viewport.shown_labels) == sorted(str(net.side(s).count) for s in sides)
    # Each label sits by the middle of its side.
    from app.scene import side_midpoint

    for position, text in w.viewport.shown_labels:
        near = min(sides, key=lambda s: np.linalg.norm(side_midpoint(net.side(s).curve) - position))
        assert str(net.side(near).count) == text
        assert np.linalg.norm(side_midpoint(net.side(near).curve) - position) < 0.02 * w.doc.surface.diagonal
    w.editor.select(("side", sides[1]))
    assert [t for _, t in w.viewport.shown_labels] == [str(net.side(sides[1]).count)]
    w.editor.select(None)
    assert w.viewport.shown_labels == []


def test_plus_minus_and_ctrl_wheel_step_the_selected_side(qtbot, demo):
    from PySide6.QtCore import QPoint

    from test_view import camera_of, wheel

    w, net = demo, demo.doc.network
    patch = lower_middle_patch(net)
    side = min(net.sides)
    w.editor.select(("side", side))
    start, depth = net.side(side).count, w.stack.count()
    w.plotter.setFocus()
    qtbot.keyClick(w.plotter, Qt.Key_Plus)
    qtbot.keyClick(w.plotter, Qt.Key_Plus, Qt.ShiftModifier)  # "+" is Shift+= on most keyboards
    qtbot.keyClick(w.plotter, Qt.Key_Equal)
    qtbot.keyClick(w.plotter, Qt.Key_Plus, Qt.KeypadModifier)
    assert net.side(side).count == start + 4
    assert w.stack.count() == depth + 4, "one undo step per key press"
    qtbot.keyClick(w.plotter, Qt.Key_Minus)
    assert net.side(side).count == start + 3
    assert w.inspector.count_boxes[side].value() == start + 3
    qtbot.keyClick(w.plotter, Qt.Key_Z, Qt.ControlModifier)
    assert net.side(side).count == start + 4
    # Ctrl+wheel: one step per notch, and the camera stays.
    view = camera_of(w)
    centre = QPoint(w.plotter.width() // 2, w.plotter.height() // 2)
    depth = w.stack.index()
    wheel(w, centre, 120, Qt.ControlModifier)
    wheel(w, centre, 120, Qt.ControlModifier)
    wheel(w, centre, -120, Qt.ControlModifier)
    assert net.side(side).count == start + 5
    assert w.stack.index() == depth + 3
    np.testing.assert_allclose(camera_of(w), view)
    wheel(w, centre, 120)  # the plain wheel still zooms
    assert not np.allclose(camera_of(w), view)
    # With a patch selected there is no side to step: nothing changes, the status bar says why.
    w.editor.select(("patch", patch))
    counts = {s: v.count for s, v in net.sides.items()}
    qtbot.keyClick(w.plotter, Qt.Key_Plus)
    assert {s: v.count for s, v in net.sides.items()} == counts
    assert "Select a side" in w.statusBar().currentMessage()
