"""Networks built programmatically, for scripts, tests and benchmarks.

:func:`grid_network` casts a rectangular grid of rays at the surface, as if
the user had clicked a grid of corners in an orthographic view, and joins
them into a grid of 4-sided patches (optionally each split by a diagonal into
two 3-sided patches).
"""

from __future__ import annotations

import numpy as np

from .patch_network import NetworkError, PatchNetwork

__all__ = ["grid_network"]


def grid_network(surface, *, center, view, up, width, height, columns, rows,
                 count=None, triangles=False, target_edge_length=None, network=None) -> PatchNetwork:
    """A grid of patches on the surface, seen along ``view``.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    center : array_like of shape (3,)
        Point the grid is centred on (rays pass through the grid around it).
    view : array_like of shape (3,)
        Viewing direction (rays travel along it).
    up : array_like of shape (3,)
        Direction of the grid's rows on screen (need not be orthogonal to ``view``).
    width, height : float
        Size of the grid across and along ``up``.
    columns, rows : int
        Number of patches across and up.
    count : int, optional
        Edge count of every side; by default from the target edge length.
    triangles : bool
        Split every grid cell along a diagonal into two 3-sided patches.
    target_edge_length : float, optional
        Passed to a new :class:`PatchNetwork`.
    network : PatchNetwork, optional
        Add to this network instead of a new one.

    Returns
    -------
    PatchNetwork

    Raises
    ------
    NetworkError
        If a ray of the grid misses the surface.
    """
    view = np.asarray(view, dtype=np.float64)
    view /= np.linalg.norm(view)
    up = np.asarray(up, dtype=np.float64)
    up = up - (up @ view) * view
    up /= np.linalg.norm(up)
    across = np.cross(view, up)
    center = np.asarray(center, dtype=np.float64)
    xs = np.linspace(-0.5, 0.5, columns + 1) * width
    ys = np.linspace(-0.5, 0.5, rows + 1) * height
    grid = center + xs[None, :, None] * across + ys[:, None, None] * up
    origins = grid.reshape(-1, 3) - view * surface.diagonal * 2.0
    hits = surface.ray_pick(origins, np.broadcast_to(view, origins.shape))
    if not hits.hit.all():
        raise NetworkError(f"{int((~hits.hit).sum())} rays of the grid miss the surface")
    if network is None:
        network = PatchNetwork(surface, target_edge_length=target_edge_length)
    points = hits.points.reshape(rows + 1, columns + 1, 3)
    with network.batch():
        ids = np.array([[network.add_corner(points[j, i]) for i in range(columns + 1)]
                        for j in range(rows + 1)])
        horizontal = {(j, i): network.add_side(ids[j, i], ids[j, i + 1], count)
                      for j in range(rows + 1) for i in range(columns)}
        vertical = {(j, i): network.add_side(ids[j, i], ids[j + 1, i], count)
                    for j in range(rows) for i in range(columns + 1)}
        for j in range(rows):
            for i in range(columns):
                bottom, top = horizontal[j, i], horizontal[j + 1, i]
                left, right = vertical[j, i], vertical[j, i + 1]
                if triangles:
                    diagonal = network.add_side(ids[j, i], ids[j + 1, i + 1], count)
                    network.add_patch([bottom, right, diagonal])
                    network.add_patch([diagonal, top, left])
                else:
                    network.add_patch([bottom, right, top, left])
    return network
