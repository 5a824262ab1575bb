"""Drawing a patch's planar layout as a picture, in the paper's colours.

Corners are red circles; interior irregular vertices of valence 3 are orange
and of valence 5 blue; a side vertex of valence 2 is an orange square and a
corner of valence 3 gets a blue ring. Each side has its own colour (B green,
R purple, T brown, L cyan for a rectangle; see :mod:`quadcore.shapes`) and a
label with its name and edge count.
"""

from __future__ import annotations

import os

import numpy as np

from .layout import REGULAR_VALENCE
from .quad_patch import QuadPatch
from .shapes import SHAPES

__all__ = ["draw_patch", "draw_patches", "label_anchors", "DEFICIT_COLOUR", "EXCESS_COLOUR"]
#: Fill colours of the paper's figures: orange for a vertex with fewer edges
#: than a regular one in its place (valence 3 inside, 2 on a side), blue for
#: more (valence 5 inside, 4 on a side, 3 at a corner).
DEFICIT_COLOUR, EXCESS_COLOUR = "#ff7f0e", "#1f5fd6"


def draw_patch(patch: QuadPatch, path: str | os.PathLike, *, size: tuple[int, int] = (800, 800), title: str | None = None) -> None:
    """Write a PNG drawing of ``patch.uv``.

    Parameters
    ----------
    patch : QuadPatch
    path : path-like
        Where to write the PNG.
    size : (int, int)
        Width and height in pixels.
    title : str, optional
        Defaults to the pattern, the side counts and the parameters.
    """
    draw_patches([patch], path, size=size, titles=[title])


def draw_patches(patches, path: str | os.PathLike, *, size: tuple[int, int] | None = None, titles=None) -> None:
    """Write a PNG with several patches side by side (see :func:`draw_patch`)."""
    from matplotlib.figure import Figure

    dpi = 100
    width, height = size or (600 * len(patches), 640)
    figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    titles = titles or [None] * len(patches)
    for index, (patch, title) in enumerate(zip(patches, titles)):
        axes = figure.add_subplot(1, len(patches), index + 1)
        _draw(axes, patch, title)
    figure.tight_layout()
    figure.savefig(os.fspath(path), format="png")


def label_anchors(patch: QuadPatch, distance: float = 0.06) -> np.ndarray:
    """``(N, 2)``: where each side's label is centred, ``distance`` outside the middle of the side.

    Outside is to the right of the side's way at its middle (the boundary
    runs counter-clockwise). Measured from the patch's centre instead, a
    two-sided patch's straight one-edge side had its label on the line: the
    middle of that side is the centre.
    """
    anchors = np.empty((patch.n_sides, 2))
    for side in range(patch.n_sides):
        run = patch.uv[patch.side_vertices(side)]
        half = len(run) // 2
        if len(run) % 2:
            middle, way = run[half], run[half + 1] - run[half - 1]
        else:
            middle, way = (run[half - 1] + run[half]) / 2, run[half] - run[half - 1]
        outward = np.array([way[1], -way[0]])
        anchors[side] = middle + outward / (np.linalg.norm(outward) or 1.0) * distance
    return anchors


def _draw(axes, patch: QuadPatch, title: str | None) -> None:
    from matplotlib.collections import PolyCollection

    axes.set_aspect("equal")
    axes.axis("off")
    uv = patch.uv
    axes.add_collection(
        PolyCollection(uv[patch.faces], facecolors="#f4f1ea", edgecolors="#333333", linewidths=0.6)
    )
    n = patch.n_sides
    shape = SHAPES[n]
    for side, anchor in enumerate(label_anchors(patch)):
        run = uv[patch.side_vertices(side)]
        colour = shape.side_colours[side]
        axes.plot(run[:, 0], run[:, 1], color=colour, linewidth=3, solid_capstyle="round", zorder=3)
        axes.scatter(run[1:-1, 0], run[1:-1, 1], s=8, color=colour, zorder=4)
        axes.annotate(
            f"{shape.side_names[side]}={patch.sides[side]}", anchor, color=colour, fontsize=12,
            fontweight="bold", ha="center", va="center",
        )
    corners = uv[patch.corners]
    axes.scatter(corners[:, 0], corners[:, 1], s=70, color="#d62728", edgecolors="black", linewidths=0.8, zorder=6)
    for vertex in patch.irregular:
        x, y = uv[vertex.vertex]
        colour = DEFICIT_COLOUR if vertex.valence < REGULAR_VALENCE[vertex.location] else EXCESS_COLOUR
        if vertex.location == "corner":
            axes.scatter([x], [y], s=260, facecolors="none", edgecolors=colour, linewidths=2.2, zorder=7)
            continue
        marker = "s" if vertex.location == "side" else "o"
        axes.scatter([x], [y], s=90, marker=marker, color=colour, edgecolors="black", linewidths=0.8, zorder=7)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    pad = 0.12 * float((hi - lo).max())
    axes.set_xlim(lo[0] - pad, hi[0] + pad)
    axes.set_ylim(lo[1] - pad, hi[1] + pad)
    if title is None:
        params = "  ".join(f"{k}={v}" for k, v in patch.params.items())
        title = f"{patch.pattern}   sides {list(patch.sides)}   F={patch.n_faces}\n{params}"
    axes.set_title(title, fontsize=11)
