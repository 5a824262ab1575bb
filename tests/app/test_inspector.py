"""The inspector under the keyboard and the pointer: fields survive their own edits."""

from __future__ import annotations

import pytest
from PySide6.QtCore import Qt


def lower_middle_patch(net) -> int:
    return next(p for p in sorted(net.patches) if net.patch_mesh(p).pattern == "rect-2")


@pytest.fixture
def demo(make_window, demo_files):
    _, session = demo_files
    return make_window(session=session)


def test_choosing_alternatives_with_the_keyboard_keeps_the_list_and_its_focus(qtbot, demo):
    w, net = demo, demo.doc.network
    patch = lower_middle_patch(net)
    w.select(("patch", patch))
    combo = w.inspector.alternatives
    combo.setFocus()
    qtbot.waitUntil(combo.hasFocus)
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
