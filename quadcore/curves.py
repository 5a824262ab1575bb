"""Side curves: polylines that lie on the surface between two corners.

Choice: a *projected and relaxed polyline*.  The curve starts as the shortest
path along mesh edges (Dijkstra on the edges near the two corners, so it cannot cut through
the volume or jump across a gap the way a projected chord can), and is then
relaxed coarse to fine: resampled uniformly by arc length at 8, 16, 32...
samples, and at each level a few rounds of moving every inner sample towards
the midpoint of its neighbours followed by projection onto the surface.  Relaxation removes the zig-zag of the edge path, so the
result approximates a geodesic; it is not an exact geodesic (no exact
geodesic solver is available without a further dependency).

Every sample of a curve, and every point :func:`sample_curve` returns, is a
closest point of the surface, and both ends are exactly the corners.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import dijkstra

__all__ = ["CurveError", "trace_curve", "sample_curve", "curve_length"]

#: Fewest and most samples of a traced curve.
MIN_SAMPLES, MAX_SAMPLES = 16, 128
#: Samples of the coarsest level of relaxation.
COARSEST_SAMPLES = 8
#: Relaxation rounds per level (each one projection of the inner samples);
#: the coarsest level gets four times as many.
RELAX_ROUNDS = 6
#: Path lengths, in chords, that the edge path search tries before the whole
#: edge graph (plus four mean edge lengths each, for very short sides).
SEARCH_LIMITS = (1.5, 4.0)


class CurveError(ValueError):
    """No curve can join two points on the surface."""


def curve_length(curve: np.ndarray) -> float:
    """Arc length of a polyline."""
    return float(np.linalg.norm(np.diff(curve, axis=0), axis=1).sum())


def _resample(curve: np.ndarray, n_points: int) -> np.ndarray:
    """Points at uniform arc length along a polyline (ends kept exactly)."""
    steps = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    if arc[-1] <= 0:
        return np.repeat(curve[:1], n_points, axis=0)
    targets = np.linspace(0.0, arc[-1], n_points)
    result = np.column_stack([np.interp(targets, arc, curve[:, k]) for k in range(3)])
    result[0], result[-1] = curve[0], curve[-1]
    return result


def trace_curve(surface, start, end) -> np.ndarray:
    """A polyline on the surface from ``start`` to ``end``.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    start, end : array_like of shape (3,)
        Points on the surface (corners).

    Returns
    -------
    ndarray of shape (m, 3)
        Samples from ``start`` to ``end`` inclusive.

    Raises
    ------
    CurveError
        If the two points lie on parts of the surface that no mesh edge path
        joins.
    """
    start = np.asarray(start, dtype=np.float64)
    end = np.asarray(end, dtype=np.float64)
    source, target = surface.nearest_triangle_vertices(np.stack([start, end]))
    path = [target]
    if source != target:
        chord = float(np.linalg.norm(end - start))
        # The search radius bounds the work on large surfaces: only the edges
        # that a path of the limit's length can use (a small graph, built for
        # this side alone), the limit growing until a path is found; past the
        # last, the whole edge graph.  Each limit finds the same shortest path
        # if it finds one at all.
        for factor in SEARCH_LIMITS:
            limit = factor * chord + 4.0 * surface.mean_edge_length
            graph, vertices = surface.edge_graph_near(source, target, limit)
            local_source, local_target = np.searchsorted(vertices, [source, target])
            distances, predecessors = dijkstra(graph, indices=local_source, limit=limit,
                                               return_predecessors=True)
            if np.isfinite(distances[local_target]):
                break
        if np.isfinite(distances[local_target]):
            node = local_target
            while node != local_source:
                node = predecessors[node]
                path.append(int(vertices[node]))
        else:
            distances, predecessors = dijkstra(surface.edge_graph, indices=source, return_predecessors=True)
            if not np.isfinite(distances[target]):
                raise CurveError("the two corners lie on parts of the surface that are not connected")
            node = target
            while node != source:
                node = predecessors[node]
                path.append(node)
    path = np.array(path[::-1], dtype=np.int64)
    polyline = np.vstack([start, surface.points[path], end])
    n_samples = int(np.clip(2 * len(path), MIN_SAMPLES, MAX_SAMPLES))
    # Coarse to fine: an edge path can be far from a geodesic (on a regular
    # grid every staircase is a shortest path, an L shape included), and
    # smoothing a fine polyline straightens it only at the scale of a few
    # samples; relaxing a coarse polyline first straightens it globally.
    curve = polyline
    levels = []
    n = n_samples
    while n > COARSEST_SAMPLES:
        levels.append(n)
        n = (n + 1) // 2
    levels.append(max(n, 3))
    for level, n in enumerate(reversed(levels)):
        curve = _resample(curve, n)
        for _ in range(RELAX_ROUNDS if level else 4 * RELAX_ROUNDS):
            inner = 0.5 * curve[1:-1] + 0.25 * (curve[:-2] + curve[2:])
            curve[1:-1] = surface.project(inner)[0]
    # Relaxation bunches samples slightly where the curve bends; a final
    # uniform resampling with projection keeps arc-length sampling honest.
    curve = _resample(curve, n_samples)
    curve[1:-1] = surface.project(curve[1:-1])[0]
    return curve


def sample_curve(surface, curve: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count + 1`` points at uniform arc length along a curve, on the surface.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    curve : ndarray of shape (m, 3)
        A traced curve.
    count : int
        Number of edges.

    Returns
    -------
    points : ndarray of shape (count + 1, 3)
        First and last are exactly the curve's ends.
    triangles : ndarray of shape (count + 1,)
        Surface triangle of each point.
    """
    points = _resample(curve, count + 1)
    answer = surface.closest_points(points)
    points[1:-1] = answer.points[1:-1]
    return points, answer.triangles
