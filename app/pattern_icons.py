"""Small pictures of a patch's planar layout, for the pattern alternatives.

Each picture is the patch as :func:`quadcore.quadrangulate` lays it out in
the plane (``uv``: its shape's reference polygon in :data:`quadcore.SHAPES`,
a lens for two sides; side 0 along the bottom, sides counter-clockwise, as
the inspector names them), with its quads and its irregular vertices in the
viewport's colours; every shape is drawn the same way.
Pictures are cached per (sides, pattern, rotation, mirrored, size): a patch's
counts are stepped back and forth, and the same few layouts come back.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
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


def _edge_image(xy: np.ndarray, faces: np.ndarray, pixels: int, rgb, opacity: float) -> QImage:
    """The quads' edges as an antialiased layer, rasterised with numpy.

    QPainter costs a few microseconds per line: some 65 ms for the 7,000
    edges of a 60x60 patch, on the live path of every count step. Here every
    edge is sampled once per pixel of a 2x finer grid, the samples mark it,
    and the grid is averaged down: about a millisecond at any density.

    Parameters
    ----------
    xy : (V, 2) vertex positions in device pixels (y down).
    faces : (F, 4) quads.
    """
    fine = 2
    # Inner edges come twice (once per quad): marking a pixel twice is harmless and cheaper
    # than finding the unique edges.
    edges = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)
    a, b = xy[edges[:, 0]] * fine, xy[edges[:, 1]] * fine
    samples = np.maximum(2, np.ceil(np.linalg.norm(b - a, axis=1)).astype(np.int64) + 1)
    owner = np.repeat(np.arange(len(edges)), samples)
    first = np.repeat(np.cumsum(samples) - samples, samples)
    t = (np.arange(int(samples.sum())) - first) / np.repeat(samples - 1, samples)
    points = a[owner] + t[:, None] * (b - a)[owner]
    ij = np.clip(np.floor(points).astype(np.int64), 0, pixels * fine - 1)
    marked = np.zeros((pixels * fine, pixels * fine), dtype=np.float32)
    marked[ij[:, 1], ij[:, 0]] = 1.0
    coverage = marked.reshape(pixels, fine, pixels, fine).mean(axis=(1, 3))
    alpha = np.clip(coverage * 1.6, 0.0, 1.0) * opacity
    # Premultiplied BGRA, the byte order of Format_ARGB32_Premultiplied on little-endian machines.
    layer = np.empty((pixels, pixels, 4), dtype=np.uint8)
    for channel, value in zip((2, 1, 0), rgb):
        layer[..., channel] = np.round(alpha * 255 * value).astype(np.uint8)
    layer[..., 3] = np.round(alpha * 255).astype(np.uint8)
    image = QImage(layer.data, pixels, pixels, 4 * pixels, QImage.Format_ARGB32_Premultiplied)
    return image.copy()  # own the pixels: ``layer`` goes away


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

    def point(i) -> QPointF:
        return QPointF(float(xy[i, 0]), float(xy[i, 1]))

    painter = QPainter(image)
    try:
        painter.setRenderHint(QPainter.Antialiasing, True)
        painter.setPen(Qt.NoPen)
        painter.setBrush(_qcolor(STYLE["quad_face"]))
        boundary = QPolygonF([point(int(i)) for i in patch.boundary])
        painter.drawPolygon(boundary)
        painter.setBrush(Qt.NoBrush)
        # A busy layout gets fainter edges, so a dense patch does not turn solid.
        opacity = 0.85 if len(patch.faces) <= 150 else 0.5
        edges = _edge_image(xy * ratio, np.asarray(patch.faces), pixels, STYLE["quad_edge"], opacity)
        painter.drawImage(QRectF(0, 0, size, size), edges)
        painter.setPen(QPen(_qcolor(STYLE["side"]), 2.0))
        painter.drawPolygon(boundary)
        painter.setPen(QPen(QColor(20, 20, 20), 0.8))
        radius = max(2.0, 0.055 * size)
        for vertex, valence in irregular_marks(patch):
            painter.setBrush(_qcolor(VALENCE_COLORS.get(valence, OTHER_VALENCE_COLOR)))
            painter.drawEllipse(point(vertex), radius, radius)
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
