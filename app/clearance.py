"""How far overlays must stand off a surface to stay visible over it.

The network is drawn a little off the surface, along its normals. Two things
about real scans decide how: their triangles may be wound inwards (the
normals then point into the model and the overlays sink into it), and their
noise makes bumps that rise above a quad's flat face (the quad's vertices lie
on the surface, its interior cuts through the bumps between them).

:func:`overlay_normals` gives lift directions that point out of closed parts
and do not wobble with the noise; :func:`bump_clearance` gives, per surface
vertex, how far the surface around it rises above it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

__all__ = ["overlay_normals", "bump_clearance"]


def _adjacency(n_points: int, triangles: np.ndarray) -> sp.csr_matrix:
    """Vertex adjacency over the triangles' edges (symmetric, unit weights)."""
    tri = np.asarray(triangles, dtype=np.int64)
    a = np.concatenate([tri[:, 0], tri[:, 1], tri[:, 2]])
    b = np.concatenate([tri[:, 1], tri[:, 2], tri[:, 0]])
    adj = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(n_points, n_points)).tocsr()
    adj = adj + adj.T
    adj.data[:] = 1.0
    return adj


def overlay_normals(points: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                    smoothing: int = 2) -> np.ndarray:
    """Unit lift directions, (n, 3): the vertex normals, outward and smoothed.

    A closed part whose triangles are wound inwards (signed volume below
    zero) has its normals flipped; an open part keeps its winding, having no
    inside. The normals are then averaged over ``smoothing`` rings, so a
    noisy scan's overlays are lifted along the shape rather than the noise.

    Parameters
    ----------
    points : (n, 3) float array
    triangles : (m, 3) int array
    normals : (n, 3) float array
        Vertex normals as the triangles' winding gives them.
    smoothing : int
        Rounds of neighbour averaging.
    """
    points = np.asarray(points, dtype=float)
    tri = np.asarray(triangles, dtype=np.int64)
    out = np.array(normals, dtype=float, copy=True)
    if len(points) == 0 or len(tri) == 0:
        return out
    adj = _adjacency(len(points), tri)
    n_parts, part = connected_components(adj, directed=False)
    # Closed parts: every undirected edge is used by exactly two triangles.
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    _, inverse, uses = np.unique(edges[:, 0] * len(points) + edges[:, 1], return_inverse=True, return_counts=True)
    open_edge = uses[inverse] != 2
    open_part = np.zeros(n_parts, dtype=bool)
    open_part[part[edges[open_edge, 0]]] = True
    v0, v1, v2 = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    volume = np.zeros(n_parts)
    np.add.at(volume, part[tri[:, 0]], np.einsum("ij,ij->i", v0, np.cross(v1, v2)))
    flip = (volume < 0.0) & ~open_part
    out[flip[part]] *= -1.0
    for _ in range(smoothing):
        out = out + adj @ out
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, length, out=np.zeros_like(out), where=length > 1e-12)


def bump_clearance(points: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                   rings: int = 3) -> np.ndarray:
    """How far to lift each vertex to clear the bumps around it, (n,), >= 0.

    A vertex's height is its offset along ``normals`` from the surface
    smoothed over ``rings`` rings (noise and fine detail, not the shape).
    The ceiling over it is the highest height within ``rings`` rings, then
    averaged over as many, so that neighbouring vertices' ceilings agree; the
    clearance is the ceiling less the vertex's own height. Points lifted by
    it lie on one smooth sheet above the bumps, so neither a flat face nor a
    line between them is cut by the noise, and a side and the quads beside
    it stay at the same level.

    Parameters
    ----------
    points : (n, 3) float array
    triangles : (m, 3) int array
    normals : (n, 3) float array
        Unit lift directions (:func:`overlay_normals`).
    rings : int
        How far around a vertex the bumps are looked for.
    """
    points = np.asarray(points, dtype=float)
    tri = np.asarray(triangles, dtype=np.int64)
    if len(points) == 0 or len(tri) == 0:
        return np.zeros(len(points))
    adj = _adjacency(len(points), tri)
    degree = np.asarray(adj.sum(axis=1)).ravel()
    has_neighbours = degree > 0
    weight = 1.0 / (1.0 + degree)

    def averaged(values: np.ndarray) -> np.ndarray:
        return (values + adj @ values) * (weight if values.ndim == 1 else weight[:, None])

    smooth = points
    for _ in range(rings):
        smooth = averaged(smooth)
    height = np.einsum("ij,ij->i", points - smooth, normals)
    ceiling = height.copy()
    starts = adj.indptr[:-1][has_neighbours]
    for _ in range(rings):
        around = np.maximum.reduceat(ceiling[adj.indices], starts)
        ceiling[has_neighbours] = np.maximum(ceiling[has_neighbours], around)
    for _ in range(rings):
        ceiling = averaged(ceiling)
    return np.maximum(ceiling - height, 0.0)
