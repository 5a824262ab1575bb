"""Pentagons, hexagons and two-sided patches in the editor, made and inspected with real input."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage
from PySide6.QtWidgets import QFormLayout

import quadcore
from app_helpers import click, front_point, qt_pos


def polygon_points(window, n: int, centre=(-0.2, 0.02), radius=0.3) -> list[np.ndarray]:
    """``n`` surface points counter-clockwise on a circle on the front of the demo pebble."""
    angles = -np.pi / 2 + 2 * np.pi * np.arange(n) / n
    return [front_point(window, centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)) for a in angles]


def shift_click(qtbot, window, point) -> None:
    qtbot.mouseClick(window.plotter, Qt.LeftButton, Qt.ShiftModifier, qt_pos(window, point))


@pytest.mark.parametrize("n", [5, 6])
def test_shift_clicks_make_a_pentagon_or_hexagon_and_the_inspector_shows_it(qtbot, window, n):
    qtbot.keyClick(window, Qt.Key_P)
    assert window.editor.tool.name == "patch"
    points = polygon_points(window, n)
    for i, p in enumerate(points):  # on the bare surface: each click places a corner
        (shift_click if i >= 3 else click)(qtbot, window, p)
    net = window.doc.network
    if n == 5:
        assert not net.patches and len(window.editor.pending) == 5
        assert window.hint_label.text().startswith("Patch: 5 corners so far; click the first corner")
        click(qtbot, window, points[0])
    (patch,) = net.patches  # a sixth corner closes the loop by itself
    assert net.patch(patch).n_sides == n and window.editor.pending == ()
    assert window.editor.selection == ("patch", patch)
    mesh = net.patch_mesh(patch)
    assert mesh is not None and mesh.pattern.startswith("pent" if n == 5 else "hex")
    assert window.viewport.drawn_patches == [patch]

    inspector, shape = window.inspector, quadcore.SHAPES[n]
    assert inspector.title.text() == f"Patch {patch} ({n} sides)"
    labels = [inspector.counts_form.itemAt(i, QFormLayout.LabelRole).widget().text() for i in range(n)]
    assert labels == [f"Side {i} ({shape.side_names[i]})" for i in range(n)]
    assert f"pattern {mesh.pattern} (its {shape.side_names[0]}: side {mesh.quad.caller_side(0)})" in inspector.info.text()
    assert "parameters: " in inspector.info.text()
    counts = [net.side(s).count for s in net.patch(patch).sides]
    alternatives = list(quadcore.alternatives(counts))
    assert inspector.alternatives.count() == len(alternatives) > 1
    assert inspector.alternatives.currentText().startswith(f"{mesh.pattern}, its {shape.side_names[0]} on side ")
    assert set(inspector.control_boxes) == set(mesh.quad.control_ranges)
    for name, box in inspector.control_boxes.items():
        label = inspector.controls_form.labelForField(box).text()
        assert label.startswith(shape.control_labels[name].label), (name, label)

    # Another alternative with the keyboard, as an artist would; one Ctrl+Z takes it back.
    before = (mesh.pattern, mesh.quad.rotation, mesh.quad.mirrored)
    combo = inspector.alternatives
    combo.setFocus()
    qtbot.waitUntil(combo.hasFocus)
    qtbot.keyClick(combo, Qt.Key_Down if combo.currentIndex() + 1 < combo.count() else Qt.Key_Up)
    chosen = net.patch_mesh(patch)
    assert (chosen.pattern, chosen.quad.rotation, chosen.quad.mirrored) != before
    assert net.patch(patch).fill.pattern == chosen.pattern
    assert window.stack.undoText() == f"Pattern: {combo.currentText()}"
    qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
    again = net.patch_mesh(patch)
    assert (again.pattern, again.quad.rotation, again.quad.mirrored) == before


def test_a_pentagon_next_to_a_rectangle_shares_its_side(qtbot, window):
    """Neighbours share a side whatever their shapes: the pentagon's loop runs over the
    rectangle's right side, so that side's count is both patches'."""
    net = window.doc.network
    qtbot.keyClick(window, Qt.Key_P)
    rect = [front_point(window, x, z) for x, z in [(-0.6, -0.2), (-0.1, -0.2), (-0.1, 0.25), (-0.6, 0.25)]]
    for p in rect:
        click(qtbot, window, p)
    pent = [rect[1], front_point(window, 0.4, -0.25), front_point(window, 0.6, 0.05),
            front_point(window, 0.35, 0.35), rect[2]]
    for i, p in enumerate(pent):
        (shift_click if i >= 3 else click)(qtbot, window, p)
    click(qtbot, window, pent[0])
    assert sorted(p.n_sides for p in net.patches.values()) == [4, 5]
    (shared,) = [s for s in net.sides if len(net.side_patches(s)) == 2]
    window.editor.set_count(shared, net.side(shared).count + 2)
    for p in net.patches:
        mesh = net.patch_mesh(p)
        assert mesh is not None and mesh.n_faces > 0
    welded = net.welded_mesh()
    assert welded.n_faces == net.predicted_face_count()


def test_every_alternative_of_every_shape_has_a_picture():
    from app.pattern_icons import layout_image

    sides = {2: [9, 7], 3: [12, 8, 6], 4: [12, 8, 10, 6], 5: [9, 7, 5, 7, 6], 6: [9, 7, 5, 7, 6, 8]}
    for n in quadcore.SHAPES:
        pictures = set()
        for alternative in quadcore.alternatives(sides[n]):
            image = layout_image(alternative.build(), 56).convertToFormat(QImage.Format_RGBA8888)
            pixels = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(56, 56, 4)
            covered = (pixels[..., 3] > 0).mean()
            # The layout fills the picture's middle (the shape's polygon, not a blank or a sliver).
            assert 0.3 < covered < 0.95, (n, alternative.pattern, covered)
            assert pixels[28, 28, 3] > 0, (n, alternative.pattern)
            pictures.add(pixels.tobytes())
        assert len(pictures) > 1, f"every alternative of the {n}-sided patch looks the same"
