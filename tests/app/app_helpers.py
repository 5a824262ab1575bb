"""Helpers for the editor's GUI tests (imported by the test modules)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PySide6.QtCore import QPoint, Qt

REPO = Path(__file__).resolve().parents[2]
ASSETS = REPO / "assets"
BASELINES = Path(__file__).resolve().parent / "baselines"


def qt_pos(window, point) -> QPoint:
    """Qt widget position of a world point in the window's viewport."""
    disp = window.viewport.world_to_display(np.asarray(point, dtype=float))[0]
    ratio = window.plotter.devicePixelRatioF()
    height = window.plotter.renderer.GetSize()[1]
    return QPoint(int(round(disp[0] / ratio)), int(round((height - 1 - disp[1]) / ratio)))


def front_point(window, x: float, z: float) -> np.ndarray:
    """The surface point seen at (x, z) from the front (-y)."""
    hit = window.doc.surface.ray_pick(np.array([x + 1e-4, -5.0, z + 1.3e-4]), np.array([0.0, 1.0, 0.0]))
    assert hit.hit[0], "test point misses the surface"
    return hit.points[0]


def click(qtbot, window, point, offset=(0, 0)) -> None:
    """A real left click on the viewport where ``point`` is drawn."""
    pos = qt_pos(window, point) + QPoint(*offset)
    qtbot.mouseClick(window.plotter, Qt.LeftButton, Qt.NoModifier, pos)


def grab(window) -> np.ndarray:
    """The viewport's current image (RGB)."""
    window.plotter.render()
    return np.asarray(window.plotter.screenshot(return_img=True)).copy()


def update_baselines() -> bool:
    """Set QUADFILL_UPDATE_BASELINES=1 to rewrite baselines instead of comparing."""
    return os.environ.get("QUADFILL_UPDATE_BASELINES") == "1"


def lower_middle_patch(net) -> int:
    """The demo's rect-2 patch in the middle of its lower row (it has a rect-4 alternative)."""
    return next(p for p in sorted(net.patches) if net.patch_mesh(p) is not None
                and net.patch_mesh(p).pattern == "rect-2")


def mouse_move(window, pos: QPoint, buttons=Qt.LeftButton, modifiers=Qt.NoModifier) -> None:
    """A real pointer move over the viewport with ``buttons`` held (QTest's moves carry none)."""
    from PySide6.QtCore import QEvent, QPointF
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(pos),
                                                       QPointF(window.plotter.mapToGlobal(pos)),
                                                       Qt.NoButton, buttons, modifiers))


def drag_through(qtbot, window, positions, modifiers=Qt.NoModifier, release: bool = True) -> None:
    """A real left-button drag on the viewport through Qt positions (QPoint) or world points:
    a press at the first, a move to each of the others, a release at the last (unless not)."""
    positions = [p if isinstance(p, QPoint) else qt_pos(window, p) for p in positions]
    qtbot.mousePress(window.plotter, Qt.LeftButton, modifiers, positions[0])
    for pos in positions[1:]:
        mouse_move(window, pos, Qt.LeftButton, modifiers)
    if release:
        qtbot.mouseRelease(window.plotter, Qt.LeftButton, modifiers, positions[-1])
