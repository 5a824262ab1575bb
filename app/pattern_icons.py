"""Small pictures of a patch's planar layout, for the pattern alternatives.

Each picture is the patch as :func:`quadcore.quadrangulate` lays it out in
the plane (``uv``: the unit square or the unit equilateral triangle, side 0
along the bottom, sides counter-clockwise, as the inspector names them B, R,
T, L), with its quads and its irregular vertices in the viewport's colours.
Pictures are cached per (sides, pattern, rotation, mirrored, size): a patch's
counts are stepped back and forth, and the same few layouts come back.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QColor, QIcon, QImage, QPainter, QPen, QPixmap, QPolygonF

from .document import irregular_marks
from .viewport import OTHER_VALENCE_COLOR, STYLE, VALENCE_COLORS

__all__ = ["ICON_SIZE", "layout_image", "layout_icon"]

#: Side of an alternative's picture in logical pixels.
ICON_SIZE = 56
_CACHE_MAX = 512
_cache: OrderedDict = OrderedDict()


def _qcolor(rgb, alpha: int = 255) -> QColor:
    return QColor(*(int(round(255 * c)) for c in rgb), alpha)


def layout_image(patch, size: int = ICON_SIZE, ratio: float = 1.0) -> QImage:
    """Draw a planar patch (a :class:`quadcore.QuadPatch`) into a square image.

    Parameters
    ----------
    patch : quadcore.QuadPatch
        Its ``uv``, ``faces``, ``boundary`` and ``irregular`` are drawn.
    size : int
        Width and height in logical pixels.
    ratio : float
        Device pixels per logical pixel (the screen's scale).

    Returns
    -------
    QImage
        Transparent outside the patch.
    """
    pixels = max(1, int(round(size * ratio)))
    image = QImage(pixels, pixels, QImage.Format_ARGB32_Premultiplied)
    image.setDevicePixelRatio(ratio)
    image.fill(Qt.transparent)
    uv = np.asarray(patch.uv, dtype=float)
    margin = 0.09 * size
    low, high = uv.min(axis=0), uv.max(axis=0)
    scale = (size - 2 * margin) / max(float((high - low).max()), 1e-12)
    offset = (size - scale * (high - low)) / 2.0
    # Image y grows downwards; the layout's grows upwards (side 0 at the bottom).
    xy = np.column_stack([offset[0] + scale * (uv[:, 0] - low[0]),
                          size - offset[1] - scale * (uv[:, 1] - low[1])])
    points = [QPointF(float(x), float(y)) for x, y in xy]

    painter = QPainter(image)
    try:
        painter.setRenderHint(QPainter.Antialiasing, True)
        painter.setPen(Qt.NoPen)
        painter.setBrush(_qcolor(STYLE["quad_face"]))
        boundary = QPolygonF([points[int(i)] for i in patch.boundary])
        painter.drawPolygon(boundary)
        painter.setBrush(Qt.NoBrush)
        # Thin edges get thinner on a busy layout, so a dense patch stays readable.
        width = 1.0 if len(patch.faces) <= 150 else 0.6
        painter.setPen(QPen(_qcolor(STYLE["quad_edge"], 200), width))
        for face in np.asarray(patch.faces):
            painter.drawPolygon(QPolygonF([points[int(i)] for i in face]))
        painter.setPen(QPen(_qcolor(STYLE["side"]), 2.0))
        painter.drawPolygon(boundary)
        painter.setPen(QPen(QColor(20, 20, 20), 0.8))
        radius = max(2.0, 0.055 * size)
        for vertex, valence in irregular_marks(patch):
            painter.setBrush(_qcolor(VALENCE_COLORS.get(valence, OTHER_VALENCE_COLOR)))
            painter.drawEllipse(points[vertex], radius, radius)
    finally:
        painter.end()
    return image


def _key(source, size: int, ratio: float) -> tuple:
    return (tuple(source.sides), source.pattern, source.rotation, bool(source.mirrored),
            tuple(sorted((k, int(v)) for k, v in source.controls.items())), size, ratio)


def layout_icon(source, size: int = ICON_SIZE, ratio: float = 1.0) -> QIcon:
    """The picture of a patch layout, as an icon (cached).

    Parameters
    ----------
    source : quadcore.Alternative or quadcore.QuadPatch
        An alternative is built first (with its default controls); a patch
        (for example a patch mesh's ``quad``, with the controls it has now)
        is drawn as it is.
    """
    key = _key(source, size, ratio)
    icon = _cache.get(key)
    if icon is None:
        patch = source.build() if hasattr(source, "build") else source
        icon = QIcon(QPixmap.fromImage(layout_image(patch, size, ratio)))
        _cache[key] = icon
        if len(_cache) > _CACHE_MAX:
            _cache.popitem(last=False)
    else:
        _cache.move_to_end(key)
    return icon
