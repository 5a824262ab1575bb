"""Networks built programmatically, for scripts, tests and benchmarks.

:func:`grid_network` casts a rectangular grid of rays at the surface, as if
the user had clicked a grid of corners in an orthographic view, and joins
them into a grid of 4-sided patches (optionally each split by a diagonal into
two 3-sided patches).
"""

from __future__ import annotations

import numbers

import numpy as np

from .patch_network import MAX_SIDE_COUNT, NetworkError, PatchNetwork
from .surface import MAX_COORDINATE, Surface

__all__ = ["grid_network", "MAX_GRID_DIVISIONS"]

#: Most patches a grid may have across or up (a million cells in all): a
#: mistyped size would otherwise cast millions of rays and add as many patches.
MAX_GRID_DIVISIONS = 1000

#: How far from parallel ``up`` and ``view`` must be: the sine of the angle
#: between them (below it, the rows' direction on screen is rounding).
_MIN_UP_SINE = 1e-6


def _shown(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _vector(name: str, value, *, direction: bool) -> np.ndarray:
    """A finite 3D vector (non-zero for a direction), or NetworkError saying what to pass."""
    what = "a non-zero 3D direction" if direction else "a 3D point"
    try:
        vector = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise NetworkError(f"grid_network: {name} must be {what} (3 numbers), got {_shown(value)}") from None
    if vector.shape != (3,):
        raise NetworkError(f"grid_network: {name} must be {what} (3 numbers), got {_shown(value)} "
                           f"of shape {vector.shape}")
    if not np.isfinite(vector).all() or np.abs(vector).max() > MAX_COORDINATE:
        raise NetworkError(f"grid_network: {name} must be finite, within {MAX_COORDINATE:g} "
                           f"(quadcore.surface.MAX_COORDINATE), got {_shown(value)}")
    if direction:
        length = float(np.linalg.norm(vector))
        if not length > 0 or not np.isfinite(1.0 / length):
            raise NetworkError(f"grid_network: {name} must be {what}, got {_shown(value)}")
        vector = vector / length
    return vector


def _size(name: str, value, diagonal: float) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise NetworkError(f"grid_network: {name} must be a positive number (a length on the surface), "
                           f"got {_shown(value)}")
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise NetworkError(f"grid_network: {name} must be a positive, finite length, got {_shown(value)}")
    if value > MAX_COORDINATE:
        raise NetworkError(f"grid_network: {name} must be within {MAX_COORDINATE:g} "
                           f"(quadcore.surface.MAX_COORDINATE), got {value:g}; the surface is {diagonal:.3g} across")
    return value


def _whole(name: str, value, low: int, high: int, meaning: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise NetworkError(f"grid_network: {name} must be a whole number ({meaning}), got {_shown(value)}")
    if not low <= value <= high:
        raise NetworkError(f"grid_network: {name} must be in {low}..{high:,} ({meaning}), got {_shown(value)}")
    return int(value)


def grid_network(surface, *, center, view, up, width, height, columns, rows,
                 count=None, triangles=False, target_edge_length=None, network=None) -> PatchNetwork:
    """A grid of patches on the surface, seen along ``view``.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    center : array_like of shape (3,)
        Point the grid is centred on (rays pass through the grid around it).
    view : array_like of shape (3,)
        Viewing direction (rays travel along it); any non-zero length.
    up : array_like of shape (3,)
        Direction of the grid's rows on screen (need not be orthogonal to
        ``view``, but not parallel to it); any non-zero length.
    width, height : float
        Size of the grid across and along ``up``, positive.
    columns, rows : int
        Number of patches across and up, 1 to :data:`MAX_GRID_DIVISIONS`.
    count : int, optional
        Edge count of every side, 1 to :data:`quadcore.network.MAX_SIDE_COUNT`;
        by default from the target edge length.
    triangles : bool
        Split every grid cell along a diagonal into two 3-sided patches.
    target_edge_length : float, optional
        Passed to a new :class:`PatchNetwork` (not with ``network``).
    network : PatchNetwork, optional
        Add to this network (on the same ``surface``) instead of a new one.

    Returns
    -------
    PatchNetwork

    Raises
    ------
    NetworkError
        If an argument is not what is described above, or a ray of the grid
        misses the surface; the message says what to change, and a given
        ``network`` is left as it was.
    """
    if not isinstance(surface, Surface):
        raise NetworkError(f"grid_network: surface must be a quadcore Surface (Surface.load(path) gives one), "
                           f"got {type(surface).__name__}")
    if network is not None:
        if not isinstance(network, PatchNetwork):
            raise NetworkError(f"grid_network: network must be a PatchNetwork to add to, or None for a new one, "
                               f"got {type(network).__name__}")
        if network.surface is not surface:
            raise NetworkError("grid_network: network lies on another surface; pass network.surface as surface")
        if target_edge_length is not None:
            raise NetworkError("grid_network: target_edge_length is for a new network; set it when you make "
                               "the network you pass, or leave network out")
    center = _vector("center", center, direction=False)
    view = _vector("view", view, direction=True)
    up = _vector("up", up, direction=True)
    up = up - (up @ view) * view
    if np.linalg.norm(up) < _MIN_UP_SINE:
        raise NetworkError("grid_network: up must not be parallel to view (it gives the direction of the rows "
                           f"on screen), got up {_shown(up.tolist())} and view {_shown(view.tolist())}")
    up /= np.linalg.norm(up)
    width = _size("width", width, surface.diagonal)
    height = _size("height", height, surface.diagonal)
    columns = _whole("columns", columns, 1, MAX_GRID_DIVISIONS, "patches across, quadcore.builders.MAX_GRID_DIVISIONS "
                     "at most")
    rows = _whole("rows", rows, 1, MAX_GRID_DIVISIONS, "patches up, quadcore.builders.MAX_GRID_DIVISIONS at most")
    if count is not None:
        count = _whole("count", count, 1, MAX_SIDE_COUNT, "edges on every side, quadcore.network.MAX_SIDE_COUNT "
                       "at most; or None to follow the target edge length")
    if not isinstance(triangles, (bool, np.bool_)):
        raise NetworkError(f"grid_network: triangles must be True (split every cell into two triangles) or False, "
                           f"got {_shown(triangles)}")
    across = np.cross(view, up)
    xs = np.linspace(-0.5, 0.5, columns + 1) * width
    ys = np.linspace(-0.5, 0.5, rows + 1) * height
    grid = center + xs[None, :, None] * across + ys[:, None, None] * up
    origins = grid.reshape(-1, 3) - view * surface.diagonal * 2.0
    hits = surface.ray_pick(origins, np.broadcast_to(view, origins.shape))
    if not hits.hit.all():
        raise NetworkError(f"grid_network: {int((~hits.hit).sum())} of the grid's {len(origins)} rays miss the "
                           "surface; move center onto the model, make width and height smaller, or turn view "
                           f"towards the model (its bounds: {np.round(surface.bounds, 3).tolist()})")
    if network is None:
        network = PatchNetwork(surface, target_edge_length=target_edge_length)
    before = set(network.corners)
    points = hits.points.reshape(rows + 1, columns + 1, 3)
    added = []
    try:
        with network.batch():
            ids = np.array([[network.add_corner(points[j, i]) for i in range(columns + 1)]
                            for j in range(rows + 1)])
            added = ids.ravel().tolist()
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
    except NetworkError:
        # A given network is left as it was: its corners' removal takes the
        # grid's sides and patches with them.
        with network.batch():
            for corner in added or [c for c in network.corners if c not in before]:
                network.remove_corner(corner)
        raise
    return network
