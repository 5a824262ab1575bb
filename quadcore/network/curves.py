"""Side curves: geodesic paths on the surface between two corners.

A side is traced as an exact geodesic of the triangle mesh (the straightest,
locally shortest path) by potpourri3d's edge-flip solver (Sharp and Crane,
"You can find geodesic paths in triangle meshes by just flipping edges",
2020).  It starts from the shortest path along mesh edges, so it stays on
the sheet of surface it was drawn on: a path along edges cannot jump a gap
(the inner wall of a thin cylinder, the other finger of a hand) the way a
projected chord can.

The solver runs on a small piece of the surface cut around the two corners
(the vertices whose edge-path distances to both corners add up to little more
than the edge path's length), never on the whole mesh, so tracing costs what
the side's neighbourhood holds.  That piece is made manifold first: it is cut
open along non-manifold edges and at non-manifold vertices, so a scan that is
not manifold everywhere still gets geodesics (they treat such places as a
boundary).  Corners lie inside triangles, so they are inserted into the piece
as vertices.  If the solver fails anyway, the side is the edge path itself.

A curve is a :class:`SurfacePath`: its points, and for each point the mesh
element (vertex, edge or triangle) that holds it, so that every point and
every segment between two points lies on a known triangle.  Points lie on the
surface exactly (to rounding): nothing is projected.
"""

from __future__ import annotations

import math
import threading
import weakref
from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from .compiled import kernel
from .connectivity import connectivity, equal_runs
from ..errors import QuadcoreError

__all__ = ["CurveError", "SurfacePath", "trace_path", "locate_path", "sample_path", "curve_length"]

#: Barycentric coordinates below this are zero: the point is on an edge or a vertex.
SNAP = 1e-9
#: A point of a given curve farther than this from the surface (relative to
#: the mean edge length) is not on it.
ON_SURFACE = 1e-6
#: Edge-path lengths, in chords, that the search for the first path tries
#: before the whole edge graph (plus four mean edge lengths each, for very
#: short sides).  Most edge paths are within a fifth of the chord, and the
#: ellipsoid searched grows fast with the limit (1.2 holds about a third of
#: the vertices 1.5 does), so the tight one goes first.
SEARCH_LIMITS = (1.2, 1.5, 4.0)
#: Vertices an edge-path search first makes room for (four times more each time that is too few): a
#: side's ellipsoid holds one or two thousand on the surfaces the editor is fast on.
SEARCH_CAPACITY = 8192
#: The piece of surface given to the geodesic solver: vertices whose edge-path
#: distances to the two corners add up to at most this many edge-path lengths
#: (plus :data:`PIECE_MARGIN` mean edge lengths).  An edge path is at most a
#: few tenths longer than the geodesic, so the geodesic lies inside the
#: widest; the narrower piece is tried first (the solver's cost is its number
#: of triangles, and the narrow one has about half), and kept unless the path
#: runs along its rim.
PIECE_REACHES = (1.1, 1.3)
PIECE_MARGIN = 4.0
#: Each surface's vertex-tree order (:func:`_tree_order`), kept as long as the surface lives.
_TREE_ORDERS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_TREE_ORDER_LOCK = threading.Lock()
#: Faces (by nearest centroid) tried for each point of a traced path when finding the face holding it.
MAX_HOLDING_CANDIDATES = 8


class CurveError(QuadcoreError):
    """No curve can join two points on the surface, or a given curve does not lie on it."""


@dataclass(frozen=True, eq=False)
class SurfacePath:
    """A polyline on the surface whose points and segments each lie on a known triangle.

    Attributes
    ----------
    points : ndarray of shape (m, 3)
        From the start to the end, consecutive points distinct.
    supports : ndarray of shape (m, 3)
        The mesh vertices spanning the smallest element holding each point,
        increasing and padded with -1: one vertex (the point is that vertex),
        two (it lies inside that edge) or three (inside that triangle).
    segment_faces : ndarray of shape (m - 1,)
        A triangle holding each segment (the lowest-numbered one where a
        segment runs along an edge).
    """

    points: np.ndarray
    supports: np.ndarray
    segment_faces: np.ndarray

    @property
    def length(self) -> float:
        """Arc length."""
        return curve_length(self.points)

    @property
    def point_faces(self) -> np.ndarray:
        """A triangle holding each point (the face of the segment it starts, or ends for the last)."""
        return np.concatenate([self.segment_faces, self.segment_faces[-1:]]) if len(self.segment_faces) else \
            np.empty(0, dtype=np.int64)

    def reversed(self) -> "SurfacePath":
        """The same path from its end to its start."""
        return SurfacePath(self.points[::-1], self.supports[::-1], self.segment_faces[::-1])


def curve_length(curve: np.ndarray) -> float:
    """Arc length of a polyline."""
    return float(np.linalg.norm(np.diff(curve, axis=0), axis=1).sum())


def barycentric(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of points in triangles, after projection onto each triangle's plane.

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    corners : ndarray of shape (n, 3, 3)

    Returns
    -------
    ndarray of shape (n, 3)
        NaN or infinite for a degenerate triangle (as IEEE division by zero gives them).
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    corners = np.ascontiguousarray(corners, dtype=np.float64)
    if points.ndim != 2 or corners.ndim != 3 or len(points) != len(corners):
        # (The compiled loop reads row i of both: a mismatch would read past the shorter.)
        raise ValueError(f"barycentric needs one triangle per point: {points.shape} points, {corners.shape} corners")
    return _barycentric_rows(points, corners)


@kernel
def _barycentric_rows(points, corners):
    """:func:`barycentric`, row by row (a compiled loop: the tracing of a side asks it of a few hundred points
    at a time, where a dozen numpy calls cost more than the arithmetic)."""
    n = len(points)
    out = np.empty((n, 3))

    def divided(numerator, denominator):
        # IEEE division, also by zero (numba's own raises there): a degenerate triangle reads as NaN or inf.
        if denominator != 0.0:
            return numerator / denominator
        if numerator != numerator or numerator == 0.0:
            return np.nan
        return np.inf if (numerator > 0.0) == (math.copysign(1.0, denominator) > 0.0) else -np.inf

    for row in range(n):
        e1x, e1y, e1z = corners[row, 1, 0] - corners[row, 0, 0], corners[row, 1, 1] - corners[row, 0, 1], \
            corners[row, 1, 2] - corners[row, 0, 2]
        e2x, e2y, e2z = corners[row, 2, 0] - corners[row, 0, 0], corners[row, 2, 1] - corners[row, 0, 1], \
            corners[row, 2, 2] - corners[row, 0, 2]
        dx, dy, dz = points[row, 0] - corners[row, 0, 0], points[row, 1] - corners[row, 0, 1], \
            points[row, 2] - corners[row, 0, 2]
        d00 = e1x * e1x + e1y * e1y + e1z * e1z
        d01 = e1x * e2x + e1y * e2y + e1z * e2z
        d11 = e2x * e2x + e2y * e2y + e2z * e2z
        d20 = dx * e1x + dy * e1y + dz * e1z
        d21 = dx * e2x + dy * e2y + dz * e2z
        denominator = d00 * d11 - d01 * d01
        v = divided(d11 * d20 - d01 * d21, denominator)
        w = divided(d00 * d21 - d01 * d20, denominator)
        out[row, 0], out[row, 1], out[row, 2] = 1.0 - v - w, v, w
    return out


def _supports(surface, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The supports (see :class:`SurfacePath`) of points lying in the given faces."""
    corners = surface.triangles[faces]
    corner_points = surface.points[corners]
    return _support_rows(barycentric(points, corner_points), corners, corner_points, points, SNAP)


@kernel
def _support_rows(bary, corners, corner_points, points, snap):
    """The corners whose barycentric coordinates exceed ``snap``, increasing and padded with -1, row by row.

    A degenerate triangle (coordinates not finite) holds its point at its
    nearest corner; a point with no coordinate above ``snap`` at its largest
    one (first of equal ones).

    Parameters
    ----------
    bary : ndarray of shape (n, 3)
        :func:`barycentric` of each point in its triangle.
    corners : ndarray of shape (n, 3)
        The triangles' vertex ids.
    corner_points : ndarray of shape (n, 3, 3)
    points : ndarray of shape (n, 3)
    snap : float

    Returns
    -------
    ndarray of shape (n, 3)
    """
    n = len(bary)
    out = np.full((n, 3), -1, dtype=np.int64)
    weights = np.empty(3)
    for row in range(n):
        if np.isfinite(bary[row, 0]) and np.isfinite(bary[row, 1]) and np.isfinite(bary[row, 2]):
            for k in range(3):
                weights[k] = bary[row, k]
        else:
            nearest, best = 0, np.inf
            for k in range(3):
                dx = corner_points[row, k, 0] - points[row, 0]
                dy = corner_points[row, k, 1] - points[row, 1]
                dz = corner_points[row, k, 2] - points[row, 2]
                distance = np.sqrt(dx * dx + dy * dy + dz * dz)
                if distance < best:
                    nearest, best = k, distance
            for k in range(3):
                weights[k] = 1.0 if k == nearest else 0.0
        kept = 0
        for k in range(3):
            if weights[k] > snap:
                out[row, kept] = corners[row, k]
                kept += 1
        if kept == 0:
            largest = 0
            for k in range(1, 3):
                if weights[k] > weights[largest]:
                    largest = k
            out[row, 0] = corners[row, largest]
            kept = 1
        # Increasing (insertion sort of at most three).
        for k in range(1, kept):
            value = out[row, k]
            j = k
            while j > 0 and out[row, j - 1] > value:
                out[row, j] = out[row, j - 1]
                j -= 1
            out[row, j] = value
    return out


def _contains(triangles: np.ndarray, faces: np.ndarray, supports: np.ndarray) -> np.ndarray:
    """Whether each face has every vertex of the matching support."""
    corners = triangles[faces]
    return ((supports[:, :, None] == corners[:, None, :]).any(axis=2) | (supports < 0)).all(axis=1)


def locate_path(surface, points, faces=None) -> SurfacePath:
    """The :class:`SurfacePath` through points that lie on the surface, consecutive ones on a common triangle.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    points : array_like of shape (m, 3)
        Repeated consecutive points are dropped; the first and last are kept
        exactly.
    faces : array_like of shape (m,), optional
        A surface triangle holding each point, if known (then no
        closest-point query is made; the points must lie in them).

    Raises
    ------
    CurveError
        If a point is off the surface or two consecutive points share no
        triangle.
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        raise CurveError("a curve needs at least two points")
    keep = np.concatenate(([True], (points[1:] != points[:-1]).any(axis=1)))
    if not keep[-1]:
        keep[-1], keep[np.flatnonzero(keep)[-1]] = True, len(np.flatnonzero(keep)) == 1
    points = points[keep]
    if len(points) < 2:
        raise CurveError("a curve joins two different points")
    if faces is None:
        answer = surface.closest_points(points)
        if answer.distances.max() > ON_SURFACE * surface.mean_edge_length:
            raise CurveError("a side curve has points off the surface; trace the side again from its corners")
        faces = answer.triangles
    else:
        faces = np.asarray(faces, dtype=np.int64)[keep]
    supports = _supports(surface, points, faces)
    # A triangle holding each segment: the lowest-numbered one having every
    # vertex of both ends' supports, so that the choice does not depend on
    # which of several triangles (along an edge, at a vertex) a query found.
    union = np.concatenate([supports[:-1], supports[1:]], axis=1)
    segment_faces = _lowest_faces_with(connectivity(surface), union)
    if (segment_faces < 0).any():
        raise CurveError("a side curve leaves the surface between two of its points; "
                         "trace the side again from its corners")
    return SurfacePath(points, supports, segment_faces)


def _lowest_faces_with(topology, vertex_sets: np.ndarray) -> np.ndarray:
    """For each row of vertex ids (-1 ignored, repeats allowed), the lowest-numbered face having them all, or -1."""
    offsets, ids = topology.vertex_face_table
    return _lowest_faces_having(np.ascontiguousarray(vertex_sets, dtype=np.int64), offsets, ids, topology.triangles)


@kernel
def _lowest_faces_having(vertex_sets, fan_offsets, fan_faces, triangles):
    """See :func:`_lowest_faces_with`: -1 for a row of no vertex or of more than three distinct ones."""
    n, width = vertex_sets.shape
    out = np.full(n, -1, dtype=np.int64)
    wanted = np.empty(3, dtype=np.int64)
    for row in range(n):
        count = 0
        for k in range(width):
            v = vertex_sets[row, k]
            if v < 0:
                continue
            seen = False
            for m in range(min(count, 3)):
                if wanted[m] == v:
                    seen = True
            if not seen:
                if count < 3:
                    wanted[count] = v
                count += 1
        if count == 0 or count > 3:
            continue
        # The faces around one of them come in increasing order: the first having all is the lowest.
        first = wanted[0]
        for k in range(fan_offsets[first], fan_offsets[first + 1]):
            face = fan_faces[k]
            has_all = True
            for m in range(count):
                v = wanted[m]
                if triangles[face, 0] != v and triangles[face, 1] != v and triangles[face, 2] != v:
                    has_all = False
            if has_all:
                out[row] = face
                break
    return out


@kernel
def _edge_search(points, fan_offsets, fan_faces, triangles, marks, slots, stamp, source, target, a, b, bound,
                 shortest, source_limit, target_limit, capacity):
    """Dijkstra from both ends over the mesh's edges, among the vertices inside an ellipsoid.

    A vertex ``x`` takes part if ``|x - a| + |x - b| <= bound`` (the two
    ends always do); it is tested once, when a search first reaches it, so
    the search costs what the ellipsoid's reachable part holds.  An edge
    joins two vertices if a face has both as corners (in either direction),
    and is ``max(length, shortest)`` long (a zero-length edge is not free).
    Distances beyond a search's limit are left infinite.  The target's
    search runs only if the source's reached the target.

    Parameters
    ----------
    points : ndarray of shape (n_points, 3)
    fan_offsets, fan_faces : ndarray of int
        The faces around each vertex (:attr:`Connectivity.vertex_face_table`).
    triangles : ndarray of shape (n_faces, 3)
    marks, slots : ndarray of int64, shape (n_points,)
        Scratch (:class:`~quadcore.network.connectivity.Scratch`): ``marks``
        gets ``stamp`` on every vertex tested, ``slots`` its local id (-1
        outside the ellipsoid).
    stamp : int
        Not used by an earlier search.
    source, target : int
    a, b : ndarray of shape (3,)
        The ellipsoid's foci.
    bound, shortest, source_limit, target_limit : float
    capacity : int
        Local vertices the search may hold.  Its arrays are made once, at
        this size: arrays that grow inside the loop would cost numba's
        reference counting on every use.

    Returns
    -------
    vertices : ndarray of int64
        Mesh vertex of each local id, in the order the searches reached them
        (the source, the target, then the rest); empty if more than
        ``capacity`` took part (search again with more).
    from_source, from_target : ndarray of float
        Edge-path distance of each local vertex from each end (infinite
        beyond the limit; ``from_target`` all infinite if the target was not reached).
    path : ndarray of int64
        Local ids along a shortest path from the source to the target (empty if the target was not reached).
    """
    vertices = np.empty(capacity, dtype=np.int64)
    distances = np.full((2, capacity), np.inf)
    predecessors = np.full(capacity, -1, dtype=np.int64)
    # A binary heap of local ids keyed by distance, and each id's place in it (-1 out, -2 settled).
    heap = np.empty(capacity, dtype=np.int64)
    places = np.full((2, capacity), -1, dtype=np.int64)
    nothing = np.empty(0, dtype=np.int64)
    count = 0
    for end in (source, target):
        if marks[end] != stamp:
            marks[end] = stamp
            slots[end] = count
            vertices[count] = end
            count += 1
    for run in range(2):
        start = slots[source] if run == 0 else slots[target]
        limit = source_limit if run == 0 else target_limit
        if run == 1 and distances[0, slots[target]] == np.inf:
            break
        keys = distances[run]
        place = places[run]
        keys[start] = 0.0
        heap[0] = start
        place[start] = 0
        size = 1
        while size > 0:
            node = heap[0]
            place[node] = -2
            size -= 1
            if size > 0:
                # The last entry sinks from the root to its place.
                moved = heap[size]
                moved_key = keys[moved]
                hole = 0
                while True:
                    child = 2 * hole + 1
                    if child >= size:
                        break
                    if child + 1 < size and keys[heap[child + 1]] < keys[heap[child]]:
                        child += 1
                    if keys[heap[child]] >= moved_key:
                        break
                    heap[hole] = heap[child]
                    place[heap[hole]] = hole
                    hole = child
                heap[hole] = moved
                place[moved] = hole
            key = keys[node]
            u = vertices[node]
            for k in range(fan_offsets[u], fan_offsets[u + 1]):
                face = fan_faces[k]
                for j in range(3):
                    if triangles[face, j] != u:
                        continue
                    for step in range(1, 3):
                        w = triangles[face, (j + step) % 3]
                        if marks[w] != stamp:
                            marks[w] = stamp
                            ax, ay, az = points[w, 0] - a[0], points[w, 1] - a[1], points[w, 2] - a[2]
                            bx, by, bz = points[w, 0] - b[0], points[w, 1] - b[1], points[w, 2] - b[2]
                            if np.sqrt(ax * ax + ay * ay + az * az) + np.sqrt(bx * bx + by * by + bz * bz) <= bound:
                                if count == capacity:
                                    return nothing, keys[:0], keys[:0], nothing
                                slots[w] = count
                                vertices[count] = w
                                count += 1
                            else:
                                slots[w] = -1
                        other = slots[w]
                        if other < 0 or place[other] == -2:
                            continue
                        dx = points[u, 0] - points[w, 0]
                        dy = points[u, 1] - points[w, 1]
                        dz = points[u, 2] - points[w, 2]
                        reached = key + max(np.sqrt(dx * dx + dy * dy + dz * dz), shortest)
                        if reached <= limit and reached < keys[other]:
                            keys[other] = reached
                            if run == 0:
                                predecessors[other] = node
                            hole = place[other]
                            if hole < 0:
                                hole = size
                                size += 1
                            # Rise towards the root.
                            while hole > 0 and keys[heap[(hole - 1) // 2]] > reached:
                                parent = (hole - 1) // 2
                                heap[hole] = heap[parent]
                                place[heap[hole]] = hole
                                hole = parent
                            heap[hole] = other
                            place[other] = hole
    end = slots[target]
    if distances[0, end] == np.inf:
        return vertices[:count], distances[0, :count], distances[1, :count], nothing
    steps = 1
    node = end
    while node != slots[source]:
        node = predecessors[node]
        steps += 1
    path = np.empty(steps, dtype=np.int64)
    node = end
    for k in range(steps - 1, -1, -1):
        path[k] = node
        node = predecessors[node]
    return vertices[:count], distances[0, :count], distances[1, :count], path


def _tree_order(surface) -> np.ndarray:
    """Each vertex's place in the leaf order of the surface's vertex tree (made once per surface).

    A piece of surface is given to the geodesic solver with its vertices in
    this order: neighbours in space come close together (as a ball query of
    the tree lists them), and the solver's answer, which depends on the
    order to rounding, stays what it was when pieces were found by ball queries.
    """
    with _TREE_ORDER_LOCK:
        order = _TREE_ORDERS.get(surface)
        if order is None:
            leaves = surface._ensure_vertex_tree().indices
            order = _TREE_ORDERS[surface] = np.empty(len(leaves), dtype=np.int64)
            order[leaves] = np.arange(len(leaves))
        return order


def _edge_path(surface, topology, source: int, target: int):
    """The shortest path along mesh edges, searched among the vertices near the two ends first.

    Every point of a path no longer than ``limit`` lies in the ellipsoid
    ``|x - source| + |x - target| <= limit``; the search
    (:func:`_edge_search`) keeps to it, and widens it if the path is longer,
    and at last searches the whole mesh.

    Returns
    -------
    vertices : ndarray
        The mesh vertices searched (the two ends first).
    from_source : ndarray
        Edge-path distance of each from the source (infinite beyond the
        ellipsoid's limit).
    from_target : ndarray
        Edge-path distance of each from the target, as far as the widest
        piece reaches (farther for the whole mesh).
    path : ndarray
        Positions in ``vertices`` along the path, source first.
    whole : bool
        Whether the whole mesh was searched (no ellipsoid held the path).
    """
    a, b = surface.points[source], surface.points[target]
    chord = float(np.linalg.norm(b - a))
    offsets, faces = topology.vertex_face_table
    shortest = 1e-12 * max(surface.diagonal, 1e-300)
    for factor in SEARCH_LIMITS + (None,):
        if factor is None:
            limit = bound = target_limit = np.inf
        else:
            limit = factor * chord + 4.0 * surface.mean_edge_length
            bound = limit * (1 + 1e-12) + 1e-12 * surface.diagonal
            # From the target as far as the widest piece can reach (an edge
            # path is at most ``limit`` long here), cut back to its own reach later.
            target_limit = max(limit, PIECE_REACHES[-1] * limit + PIECE_MARGIN * surface.mean_edge_length)
        capacity = min(SEARCH_CAPACITY, surface.n_points)
        while True:
            with topology.scratch() as work:
                vertices, from_source, from_target, path = _edge_search(
                    surface.points, offsets, faces, topology.triangles, work.vertex_marks, work.vertex_slots,
                    work.stamp(), source, target, a, b, bound, shortest, limit, target_limit, capacity)
            if len(vertices):
                break
            capacity = min(4 * capacity, surface.n_points)
        if len(path):
            return vertices, from_source, from_target, path, factor is None
    raise CurveError("the two corners lie on parts of the surface that are not connected")


def _manifold_piece(points: np.ndarray, faces: np.ndarray, source: int, target: int):
    """Cut a small triangle mesh open into a manifold one; keep the connected part around ``source``.

    Corners of triangles are glued across every edge that exactly two
    triangles share in opposite directions; each glued class of corners is a
    vertex of the result.

    Returns
    -------
    points, faces : ndarray
        The manifold piece.
    source, target : int
        Their new ids (``target`` -1 if it is not on the piece).
    """
    n = len(faces)
    starts = faces.ravel()
    ends = faces[:, [1, 2, 0]].ravel()
    keys = np.minimum(starts, ends) * np.int64(len(points)) + np.maximum(starts, ends)
    order, run_starts, run_lengths = equal_runs(keys)
    pairs = run_starts[run_lengths == 2]
    a, b = order[pairs], order[pairs + 1]
    glued = starts[a] == ends[b]
    a, b = a[glued], b[glued]
    # Half-edge h = 3 f + j runs from corner h to corner 3 f + (j + 1) % 3.
    next_a = 3 * (a // 3) + (a % 3 + 1) % 3
    next_b = 3 * (b // 3) + (b % 3 + 1) % 3
    corner_graph = scipy.sparse.coo_matrix((np.ones(2 * len(a)), (np.concatenate([a, next_a]), np.concatenate([next_b, b]))),
                                           shape=(3 * n, 3 * n))
    _, labels = scipy.sparse.csgraph.connected_components(corner_graph, directed=False)
    face_graph = scipy.sparse.coo_matrix((np.ones(len(a)), (a // 3, b // 3)), shape=(n, n))
    _, parts = scipy.sparse.csgraph.connected_components(face_graph, directed=False)
    source_corner = int(np.flatnonzero(starts == source)[0])
    kept = np.repeat(parts == parts[source_corner // 3], 3)
    used, compact = np.unique(labels[kept], return_inverse=True)
    corner_of_label = np.empty(len(used), dtype=np.int64)
    corner_of_label[compact[::-1]] = np.flatnonzero(kept)[::-1]
    target_corners = np.flatnonzero(kept & (starts == target))
    new_target = int(np.searchsorted(used, labels[target_corners[0]])) if len(target_corners) else -1
    return (points[starts[corner_of_label]], compact.reshape(-1, 3),
            int(np.searchsorted(used, labels[source_corner])), new_target)


@kernel
def _piece_mesh(points, fan_offsets, fan_faces, triangles, marks, slots, stamp, chosen, end_faces, end_corners, ends,
                supports):
    """The small mesh the geodesic solver gets: chosen vertices, their faces, and the two ends inserted as vertices.

    The piece's vertices are ``chosen``, then the corners of the ends'
    faces not among them (increasing), so that those faces are in the piece
    whole.  Its faces are those with all three corners in the piece, each
    listed from its first corner, in the order of the vertices and then of
    face ids.  Each end lying inside an edge or a face is inserted as a new
    vertex (after the piece's), and the faces holding it are split: a face
    in three around it, each face along an edge in two; the faces not split
    keep their order, the new ones follow.

    Parameters
    ----------
    points : ndarray of shape (n_points, 3)
    fan_offsets, fan_faces : ndarray of int
        The faces around each vertex (:attr:`Connectivity.vertex_face_table`).
    triangles : ndarray of shape (n_faces, 3)
    marks, slots : ndarray of int64, shape (n_points,)
        Scratch: ``marks`` gets ``stamp`` on the piece's vertices, ``slots`` their piece ids.
    stamp : int
    chosen : ndarray of int64
        Distinct mesh vertices.
    end_faces : ndarray of shape (2,)
        A face holding each end.
    end_corners : ndarray of shape (6,)
        Their corners, increasing (sorted by the caller: numba's sort takes seconds to compile).
    ends : ndarray of shape (2, 3)
    supports : ndarray of shape (2, 3)
        The mesh vertices spanning the element holding each end, padded with -1 (:class:`SurfacePath`).

    Returns
    -------
    vertices : ndarray of int64
        Mesh vertex of each piece vertex (the inserted ends not included).
    faces : ndarray of int64
        Mesh face of each of the piece's faces before the ends were inserted.
    local_points : ndarray of shape (m, 3)
    local_faces : ndarray of shape (k, 3)
    end_ids : ndarray of shape (2,)
        The two ends' vertex ids in the piece.
    """
    corners = end_corners
    count = len(chosen)
    for v in chosen:
        marks[v] = stamp
    extra = 0
    for k in range(6):
        if marks[corners[k]] != stamp and (k == 0 or corners[k] != corners[k - 1]):
            extra += 1
    vertices = np.empty(count + extra, dtype=np.int64)
    for i in range(count):
        vertices[i] = chosen[i]
    for k in range(6):
        if marks[corners[k]] != stamp:
            marks[corners[k]] = stamp
            vertices[count] = corners[k]
            count += 1
    room = 2
    for i in range(count):
        slots[vertices[i]] = i
        room += fan_offsets[vertices[i] + 1] - fan_offsets[vertices[i]]
    faces = np.empty(room, dtype=np.int64)
    n_faces = 0
    for i in range(count):
        v = vertices[i]
        for k in range(fan_offsets[v], fan_offsets[v + 1]):
            face = fan_faces[k]
            if triangles[face, 0] == v and marks[triangles[face, 1]] == stamp and marks[triangles[face, 2]] == stamp:
                faces[n_faces] = face
                n_faces += 1
    for e in range(2):
        missing = True
        for k in range(n_faces):
            if faces[k] == end_faces[e]:
                missing = False
        if missing:
            faces[n_faces] = end_faces[e]
            n_faces += 1
    faces = faces[:n_faces]
    inserted = 0
    for e in range(2):
        if supports[e, 1] >= 0:
            inserted += 1
    local_points = np.empty((count + inserted, 3))
    for i in range(count):
        for d in range(3):
            local_points[i, d] = points[vertices[i], d]
    local_faces = np.empty((n_faces, 3), dtype=np.int64)
    for k in range(n_faces):
        for j in range(3):
            local_faces[k, j] = slots[triangles[faces[k], j]]
    end_ids = np.empty(2, dtype=np.int64)
    new = count
    for e in range(2):
        size = 3 if supports[e, 2] >= 0 else (2 if supports[e, 1] >= 0 else 1)
        if size == 1:
            end_ids[e] = slots[supports[e, 0]]
            continue
        first, second, third = slots[supports[e, 0]], slots[supports[e, 1]], slots[supports[e, max(size - 1, 1)]]
        for d in range(3):
            local_points[new, d] = ends[e, d]
        split = np.zeros(len(local_faces), dtype=np.bool_)
        n_split = 0
        for k in range(len(local_faces)):
            a, b, c = local_faces[k, 0], local_faces[k, 1], local_faces[k, 2]
            if ((a == first or b == first or c == first) and (a == second or b == second or c == second)
                    and (a == third or b == third or c == third)):
                split[k] = True
                n_split += 1
        grown = np.empty((len(local_faces) + (size - 1) * n_split, 3), dtype=np.int64)
        row = 0
        for k in range(len(local_faces)):
            if not split[k]:
                for j in range(3):
                    grown[row, j] = local_faces[k, j]
                row += 1
        for k in range(len(local_faces)):
            if not split[k]:
                continue
            a, b, c = local_faces[k, 0], local_faces[k, 1], local_faces[k, 2]
            if size == 3:
                grown[row, 0], grown[row, 1], grown[row, 2] = a, b, new
                grown[row + 1, 0], grown[row + 1, 1], grown[row + 1, 2] = b, c, new
                grown[row + 2, 0], grown[row + 2, 1], grown[row + 2, 2] = c, a, new
                row += 3
            else:
                # Rotated so that the edge is the face's first, in its own direction.
                j = 0
                while j < 2 and not ((local_faces[k, j] == first and local_faces[k, (j + 1) % 3] == second)
                           or (local_faces[k, j] == second and local_faces[k, (j + 1) % 3] == first)):
                    j += 1
                x, y, z = local_faces[k, j], local_faces[k, (j + 1) % 3], local_faces[k, (j + 2) % 3]
                grown[row, 0], grown[row, 1], grown[row, 2] = x, new, z
                grown[row + 1, 0], grown[row + 1, 1], grown[row + 1, 2] = new, y, z
                row += 2
        local_faces = grown
        end_ids[e] = new
        new += 1
    return vertices, faces, local_points, local_faces, end_ids


def _faces_holding(surface, topology, points: np.ndarray) -> np.ndarray:
    """For points on the surface, a triangle holding each: one around its nearest vertex (-1 where none does).

    A point lies on the surface to rounding if it is within
    :data:`ON_SURFACE` mean edge lengths of a triangle's plane and inside
    it.  The nearest vertex is nearly always a corner of the triangle
    holding the point; the few others get -1 (the caller asks a
    closest-point query for those).
    """
    _, nearest = surface._ensure_vertex_tree().query(points)
    offsets, ids = topology.vertex_face_table
    candidates, owner, owner_points, corners = _fan_candidates(
        np.asarray(nearest, dtype=np.int64), offsets, ids, topology.triangles, surface.points, points)
    return _first_holding(points, candidates, owner, corners, barycentric(owner_points, corners),
                          ON_SURFACE * surface.mean_edge_length)


@kernel
def _fan_candidates(nearest, fan_offsets, fan_faces, triangles, surface_points, points):
    """The faces around each point's nearest vertex, with what :func:`_first_holding` reads of them.

    Returns
    -------
    candidates : ndarray of int64
        The faces, point after point (each point's in increasing order).
    owner : ndarray of int64
        The point each was tried for.
    owner_points : ndarray of shape (m, 3)
        That point.
    corners : ndarray of shape (m, 3, 3)
        The face's corner points.
    """
    m = 0
    for v in nearest:
        m += fan_offsets[v + 1] - fan_offsets[v]
    candidates = np.empty(m, dtype=np.int64)
    owner = np.empty(m, dtype=np.int64)
    owner_points = np.empty((m, 3))
    corners = np.empty((m, 3, 3))
    row = 0
    for point in range(len(nearest)):
        v = nearest[point]
        for k in range(fan_offsets[v], fan_offsets[v + 1]):
            face = fan_faces[k]
            candidates[row] = face
            owner[row] = point
            for d in range(3):
                owner_points[row, d] = points[point, d]
                for j in range(3):
                    corners[row, j, d] = surface_points[triangles[face, j], d]
            row += 1
    return candidates, owner, owner_points, corners


@kernel
def _first_holding(points, candidates, owner, corners, bary, tolerance):
    """For each point, the first candidate face that holds it (see :func:`_faces_holding`), or -1.

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    candidates : ndarray of shape (m,)
        Faces, grouped by the point they are tried for (``owner``, increasing).
    owner : ndarray of shape (m,)
    corners : ndarray of shape (m, 3, 3)
        Each candidate's corner points.
    bary : ndarray of shape (m, 3)
        :func:`barycentric` of the owner in each candidate.
    tolerance : float
        Largest distance from the face's plane.
    """
    out = np.full(len(points), -1, dtype=np.int64)
    for row in range(len(candidates)):
        point = owner[row]
        if out[point] >= 0:
            continue
        b0, b1, b2 = bary[row, 0], bary[row, 1], bary[row, 2]
        if not (np.isfinite(b0) and np.isfinite(b1) and np.isfinite(b2)) or min(b0, b1, b2) < -1e-7:
            continue
        offset = 0.0
        for d in range(3):
            projected = b0 * corners[row, 0, d] + b1 * corners[row, 1, d] + b2 * corners[row, 2, d]
            offset += (projected - points[point, d]) ** 2
        if np.sqrt(offset) <= tolerance:
            out[point] = candidates[row]
    return out


def trace_path(surface, start, end, *, start_face: int | None = None, end_face: int | None = None) -> SurfacePath:
    """The geodesic on the surface from ``start`` to ``end``.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    start, end : array_like of shape (3,)
        Points on the surface (corners); the path begins and ends exactly
        there.
    start_face, end_face : int, optional
        A surface triangle holding each point, if known (saves a
        closest-point query).

    Raises
    ------
    CurveError
        If the two points lie on parts of the surface that no mesh edge path
        joins.
    """
    start = np.asarray(start, dtype=np.float64)
    end = np.asarray(end, dtype=np.float64)
    ends = np.stack([start, end])
    if start_face is None or end_face is None:
        end_faces = surface.closest_points(ends).triangles
    else:
        end_faces = np.array([start_face, end_face], dtype=np.int64)
    supports = _supports(surface, ends, end_faces)
    support = [[int(v) for v in s if v >= 0] for s in supports]
    topology = connectivity(surface)
    union = sorted(set(support[0]) | set(support[1]))
    if len(union) <= 3 and topology.face_with(union) >= 0:
        return locate_path(surface, ends, end_faces)  # one triangle holds both: the straight segment
    # The edge path between the corners' nearest vertices (of the triangles they lie in).
    nearest = []
    for point, s in zip(ends, support):
        nearest.append(min(s, key=lambda v: float(np.linalg.norm(surface.points[v] - point))))
    vertices, from_source, from_target, edge_path, whole = _edge_path(surface, topology, nearest[0], nearest[1])
    local_target = edge_path[-1]
    edge_length = from_source[local_target]
    widest = PIECE_REACHES[-1] * edge_length + PIECE_MARGIN * surface.mean_edge_length
    from_target[from_target > widest] = np.inf
    # The pieces' vertex order: the two ends, then the rest as the vertex
    # tree lists them (see _tree_order); by vertex id when the whole mesh was searched.
    if whole:
        places = vertices
    else:
        places = _tree_order(surface)[vertices]
        places[:len({nearest[0], nearest[1]})] = -1  # the search put the ends first
    try:
        for factor in PIECE_REACHES:
            reach = factor * edge_length + PIECE_MARGIN * surface.mean_edge_length
            inside = np.flatnonzero(from_source + from_target <= reach)
            piece = vertices[inside[np.argsort(places[inside], kind="stable")]]
            path, pressed = _geodesic_in_piece(surface, topology, piece, ends, end_faces, support)
            if not pressed:
                break
        return path
    except (RuntimeError, ValueError, IndexError):
        # A piece the solver cannot take (or whose path it cannot follow):
        # the edge path is on the surface too, only not straightened.
        offsets, faces = topology.vertex_face_table
        along = vertices[edge_path]
        return locate_path(surface, np.vstack([start, surface.points[along], end]),
                           np.concatenate(([end_faces[0]], faces[offsets[along]], [end_faces[1]])))


def _geodesic_in_piece(surface, topology, piece_vertices: np.ndarray, ends: np.ndarray, end_faces: np.ndarray,
                       support: list) -> tuple[SurfacePath, bool]:
    """The geodesic between the two ends on the piece of surface the vertices span.

    Returns
    -------
    path : SurfacePath
    pressed : bool
        Whether the path runs through a vertex where the piece was cut out
        of the surface (a vertex with triangles outside the piece): there
        the piece's rim may have held the path back, and a wider piece may
        give a shorter one.
    """
    import potpourri3d

    # The corners' own triangles are in the piece whole, whatever the distances say (see _piece_mesh).
    offsets, fan_faces = topology.vertex_face_table
    padded = np.full((2, 3), -1, dtype=np.int64)
    for row, s in zip(padded, support):
        row[:len(s)] = s
    with topology.scratch() as work:
        piece_vertices, piece_faces, local_points, local_faces, ids = _piece_mesh(
            surface.points, offsets, fan_faces, topology.triangles, work.vertex_marks, work.vertex_slots,
            work.stamp(), piece_vertices, end_faces, np.sort(topology.triangles[end_faces].ravel()), ends, padded)
    try:
        # Most pieces are manifold already: geometry-central checks that
        # itself (and refuses the rest), so the cut is made only when needed.
        solver = potpourri3d.EdgeFlipGeodesicSolver(local_points, local_faces)
        source, target = int(ids[0]), int(ids[1])
    except RuntimeError:
        local_points, local_faces, source, target = _manifold_piece(local_points, local_faces, int(ids[0]),
                                                                     int(ids[1]))
        if target < 0:
            raise CurveError("the end corner is not on the piece around the start") from None
        solver = potpourri3d.EdgeFlipGeodesicSolver(local_points, local_faces)
    polyline = np.asarray(solver.find_geodesic_path(source, target), dtype=np.float64)
    if len(polyline) < 2 or not np.isfinite(polyline).all():
        raise CurveError("the geodesic solver gave no path")
    polyline[0], polyline[-1] = ends
    faces = _faces_holding(surface, topology, polyline)
    faces[0], faces[-1] = end_faces
    missing = np.flatnonzero(faces < 0)
    if len(missing):
        faces[missing] = surface.closest_points(polyline[missing]).triangles
    path = locate_path(surface, polyline, faces)
    with topology.scratch() as work:
        pressed = bool(_leaves_piece(path.supports, offsets, fan_faces, work.face_marks, work.stamp(), piece_faces))
    return path, pressed


@kernel
def _leaves_piece(supports, fan_offsets, fan_faces, face_marks, stamp, piece_faces):
    """Whether a face around any vertex of the supports (-1 ignored) is not one of the piece's faces.

    ``face_marks`` (scratch, one per mesh face) gets ``stamp`` on the piece's faces.
    """
    for face in piece_faces:
        face_marks[face] = stamp
    for v in supports.ravel():
        if v < 0:
            continue
        for k in range(fan_offsets[v], fan_offsets[v + 1]):
            if face_marks[fan_faces[k]] != stamp:
                return True
    return False


def sample_path(path: SurfacePath, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count + 1`` points at uniform arc length along a path, each on a known triangle.

    Parameters
    ----------
    path : SurfacePath
    count : int
        Number of edges.

    Returns
    -------
    points : ndarray of shape (count + 1, 3)
        First and last are exactly the path's ends.
    triangles : ndarray of shape (count + 1,)
        Surface triangle holding each point.
    """
    points = path.points
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    targets = np.linspace(0.0, arc[-1], count + 1)
    segment = np.clip(np.searchsorted(arc, targets, side="right") - 1, 0, len(steps) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = np.clip(np.where(steps[segment] > 0, (targets - arc[segment]) / steps[segment], 0.0), 0.0, 1.0)
    samples = points[segment] + fraction[:, None] * (points[segment + 1] - points[segment])
    samples[0], samples[-1] = points[0], points[-1]
    return samples, path.segment_faces[segment].copy()
