"""The triangle surface that a patch network lives on.

A :class:`Surface` holds a triangle mesh and answers the spatial questions the
network and the editor ask of it, many at a time:

* closest point on the surface, with the id of the triangle it lies in
  (used for projecting corners, side curves and every output vertex);
* first hit of a ray (used by the editor for picking);
* nearest mesh vertex and the mesh's edge graph, whole or near two vertices
  (used to trace side curves).

The query structures are compiled and are built at most once per surface,
lazily, on first use.  Closest-point queries use libigl's AABB tree when the
``libigl`` wheel is importable (vectorised in C++, a few microseconds per
query); otherwise they fall back to VTK's ``vtkStaticCellLocator``, which
answers one query per Python call and is several times slower.  Rays go to
Embree (``embreex``) for candidates and are decided by a watertight test in
double precision (:func:`watertight_ray_triangle`): neither libigl's
``intersect_ray_first`` nor VTK's locator is watertight (both let rays
through mesh edges and vertices slip through to a far-side hit), and
Embree's own single-precision test does so too, more rarely.

A big surface (above :data:`SINGLE_STRUCTURE_MAX` triangles) gets one tree
and one ray scene per spatial chunk, so that building them never holds the
GIL for long; a query asks only the chunks that can hold its answer.

Query points are refused (:class:`SurfaceError`) when they are not finite
or lie beyond :data:`MAX_COORDINATE`, so that no query returns garbage.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import math
import os
import warnings
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
from scipy.spatial import cKDTree

from ..errors import QuadcoreError

__all__ = ["Surface", "SurfaceError", "ClosestPoints", "RayHits", "file_sha256"]


class SurfaceError(QuadcoreError):
    """A surface could not be read or is not a usable triangle mesh, or a query it cannot answer."""


@dataclass(frozen=True)
class ClosestPoints:
    """Answer to :meth:`Surface.closest_points`.

    Attributes
    ----------
    points : ndarray of shape (n, 3)
        The closest point on the surface for every query.
    triangles : ndarray of shape (n,)
        The id of the triangle each closest point lies in.
    distances : ndarray of shape (n,)
        Euclidean distance from each query to its closest point.
    """

    points: np.ndarray
    triangles: np.ndarray
    distances: np.ndarray


@dataclass(frozen=True)
class RayHits:
    """Answer to :meth:`Surface.ray_pick`.

    Attributes
    ----------
    hit : ndarray of bool, shape (n,)
        Whether each ray meets the surface.
    points : ndarray of shape (n, 3)
        First hit point of each ray (NaN where there is none).
    triangles : ndarray of shape (n,)
        Triangle hit first (-1 where there is none).
    distances : ndarray of shape (n,)
        Ray parameter of the hit in units of the (normalised) direction, i.e.
        the distance from the origin (``inf`` where there is none).
    """

    hit: np.ndarray
    points: np.ndarray
    triangles: np.ndarray
    distances: np.ndarray


def file_sha256(path: str | os.PathLike) -> str:
    """Return the hexadecimal SHA-256 digest of a file's bytes.

    Parameters
    ----------
    path : path-like
        The file to hash.

    Returns
    -------
    str
        64 lowercase hexadecimal characters.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _query_points(values, name: str = "queries") -> np.ndarray:
    """``values`` as a C-contiguous ``(n, 3)`` float array, or :class:`SurfaceError` saying what is wrong.

    Refuses what no query can answer meaningfully: anything but 3D points,
    non-finite coordinates and coordinates beyond :data:`MAX_COORDINATE`
    (whose squared distances would overflow).
    """
    try:
        points = np.ascontiguousarray(np.atleast_2d(values), dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise SurfaceError(f"{name} must be 3D points (numbers), got {_shown(values)}") from None
    if points.ndim != 2 or points.shape[1] != 3:
        raise SurfaceError(f"{name} must have shape (n, 3) or (3,), got {np.shape(values)}")
    if not np.isfinite(points).all():
        raise SurfaceError(f"{name} must be finite, got {_shown(values)}")
    if len(points) and np.abs(points).max() > MAX_COORDINATE:
        raise SurfaceError(f"{name} must be within {MAX_COORDINATE:g} of the origin "
                           f"(quadcore.surface.MAX_COORDINATE), got a coordinate of {np.abs(points).max():.3g}")
    return points


def _shown(value, limit: int = 80) -> str:
    """A short repr of a value for an error message."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _weld(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices with identical coordinates and drop collapsed triangles.

    Readers split vertices along texture or normal seams (an OBJ with
    per-corner texture coordinates becomes a triangle soup along the seams);
    side curves are traced along mesh edges, so the mesh must be connected
    where the geometry is.
    """
    if not np.isfinite(points).all():
        raise SurfaceError("surface has non-finite vertex coordinates")
    n = len(points)
    if n < 2:
        return points, triangles
    # Adding 0.0 turns -0.0 into 0.0 so that both weld together.  Byte-swapped
    # to integers, the coordinates compare equal exactly when their bits do,
    # and sort in the byte order of the (x, y, z) record, so the welded
    # vertices come out in the order np.unique on a 24-byte void view gives
    # (the weld this replaces).  Numeric sorts release the GIL, so a big
    # load in a worker thread does not freeze the window; unique on void
    # keys is also several times slower.
    keys = np.ascontiguousarray(points + 0.0).view(np.uint64).byteswap()
    order = np.lexsort((keys[:, 2], keys[:, 1], keys[:, 0]))  # stable
    ordered = keys[order]
    starts = np.empty(n, dtype=bool)
    starts[0] = True
    np.any(ordered[1:] != ordered[:-1], axis=1, out=starts[1:])
    if starts.all():
        return points, triangles
    # The first of each run of equal keys is its smallest vertex id (stable sort).
    first = order[starts]
    inverse = np.empty(n, dtype=np.int64)
    inverse[order] = np.cumsum(starts) - 1
    welded = inverse[triangles]
    keep = (welded[:, 0] != welded[:, 1]) & (welded[:, 1] != welded[:, 2]) & (welded[:, 2] != welded[:, 0])
    return points[first], welded[keep]


#: Above this many triangles the search structures (libigl's closest-point
#: tree, Embree's ray scene) are built as several, one per spatially compact
#: chunk of at most :data:`CHUNK_TRIANGLES` triangles: building either holds
#: the GIL (libigl about 1 s per million triangles, Embree about 0.6 s), which
#: would freeze the editor's window while its worker thread loads a big
#: surface; one chunk holds it for some 30 ms.
SINGLE_STRUCTURE_MAX = 1 << 17
CHUNK_TRIANGLES = 1 << 15

#: Largest coordinate magnitude of a surface vertex or a query point.  Far
#: beyond any unit system in use, and small enough that every squared
#: distance and cross product the queries form stays a finite float (at
#: 1e155 a squared distance overflows and libigl returns uninitialised memory).
MAX_COORDINATE = 1e50

#: The file suffixes :meth:`Surface.save` writes: formats whose VTK readers
#: and writers keep double precision.
SAVE_SUFFIXES = (".obj", ".vtp")


class _SpatialChunks:
    """Triangles split by median cuts of their centroids, along the longest axis, into cells of at most ``size``.

    The cells (kd-tree leaves) partition space, and every triangle lies
    within :attr:`reach` of its cell (the largest distance from a centroid
    to a corner).  Each chunk also has a wider set of triangles,
    :attr:`near`: every triangle that comes within :attr:`margin` of its
    cell.  So for a point in a cell, any triangle within ``margin`` of it
    is in that cell's wider set, and a closest point found there no farther
    than ``margin`` is the closest point on the whole surface.

    Attributes
    ----------
    triangles : list of ndarray
        Triangle ids of each chunk (increasing), each triangle in one chunk.
    near : list of ndarray
        Triangle ids within :attr:`margin` of each chunk's cell (increasing).
    reach, margin : float
    """

    #: The margin, in units of the median triangle's size (centroid to
    #: farthest corner): wide enough for the closest points of points near
    #: the surface (side curves, smoothed patches), narrow enough that the
    #: wider sets are some 20% larger than the chunks on a 2.5M-triangle scan.
    MARGIN = 2.0

    def __init__(self, points: np.ndarray, triangles: np.ndarray, size: int) -> None:
        centroids = (points[triangles[:, 0]] + points[triangles[:, 1]] + points[triangles[:, 2]]) / 3.0
        squared = np.zeros(len(triangles))
        for k in range(3):
            offset = points[triangles[:, k]] - centroids
            np.maximum(squared, np.einsum("ij,ij->i", offset, offset), out=squared)
        extents = np.sqrt(squared)
        self.reach = float(extents.max())
        self.triangles = []
        axes, values, children, lows, highs = [], [], [], [], []
        bottom, top = centroids.min(axis=0), centroids.max(axis=0)
        # (triangle ids, cell low corner, cell high corner, parent node, which child)
        todo = [(np.arange(len(centroids)), np.full(3, -np.inf), np.full(3, np.inf), -1, 0)]
        while todo:
            ids, low, high, parent, side = todo.pop()
            if len(ids) <= size:
                node = -len(self.triangles) - 1
                self.triangles.append(np.sort(ids))
                lows.append(low)
                highs.append(high)
            else:
                # Cut across the cell's longest side (within the centroids' range).
                axis = int(np.argmax(np.minimum(high, top) - np.maximum(low, bottom)))
                coordinate = centroids[ids, axis]
                half = len(ids) // 2
                order = np.argpartition(coordinate, half)
                value = float(coordinate[order[half]])  # at most every lower one, at least every upper one
                node = len(axes)
                axes.append(axis)
                values.append(value)
                children.append([0, 0])
                below, above = high.copy(), low.copy()
                below[axis] = above[axis] = value
                todo += [(ids[order[half:]], above, high, node, 1), (ids[order[:half]], low, below, node, 0)]
            if parent >= 0:
                children[parent][side] = node
        self._axes = np.array(axes, dtype=np.int64)
        self._values = np.array(values, dtype=np.float64)
        self._children = np.array(children, dtype=np.int64).reshape(-1, 2)
        self._lows, self._highs = np.array(lows), np.array(highs)
        # A triangle comes within the margin of a cell only if its centroid
        # is within margin + reach of it: that is every triangle of the cell,
        # and those of others whose centroid lies near their own cell's
        # border, tested against the cells near that one.
        self.margin = self.MARGIN * float(np.median(extents))
        widen = self.margin + self.reach
        own = np.empty(len(centroids), dtype=np.int64)
        for k, ids in enumerate(self.triangles):
            own[ids] = k
        depth = np.minimum(centroids - self._lows[own], self._highs[own] - centroids).min(axis=1)
        border = np.flatnonzero(depth <= widen)
        cell_gaps = np.maximum(np.maximum(self._lows[:, None] - self._highs[None], self._lows[None] - self._highs[:, None]), 0.0)
        neighbours = np.linalg.norm(cell_gaps, axis=2) <= widen
        np.fill_diagonal(neighbours, False)
        extra = [[] for _ in self.triangles]
        for k, where in _group_by(own[border]):
            ids = border[where]
            for j in np.flatnonzero(neighbours[k]):
                gap = np.maximum(np.maximum(self._lows[j] - centroids[ids], centroids[ids] - self._highs[j]), 0.0)
                extra[j].append(ids[np.einsum("ij,ij->i", gap, gap) <= widen * widen])
        self.near = [np.sort(np.concatenate([ids] + more)) for ids, more in zip(self.triangles, extra)]
        #: The chunk the last query asked first (a hint for the next one).
        self.last = 0
        if len(axes) == 0:  # one chunk: no cut to descend
            self._axes, self._values = np.zeros(1, dtype=np.int64), np.full(1, np.inf)
            self._children = np.array([[-1, -1]])

    def __len__(self) -> int:
        return len(self.triangles)

    def cells(self, points: np.ndarray) -> np.ndarray:
        """The chunk whose cell holds each point (a cell holds its lower bounds, not its upper ones)."""
        if len(points) * len(self.triangles) <= 1 << 12:
            # A few points: every cell at once is cheaper than the descent.
            inside = ((self._lows <= points[:, None]) & (points[:, None] < self._highs)).all(axis=2)
            return inside.argmax(axis=1)
        node = np.zeros(len(points), dtype=np.int64)
        index = np.arange(len(points))
        while True:
            inner = np.flatnonzero(node >= 0)
            if len(inner) == 0:
                return -node - 1
            at = node[inner]
            upper = points[index[inner], self._axes[at]] >= self._values[at]
            node[inner] = self._children[at, upper.astype(np.int64)]

    def distances(self, points: np.ndarray, cell: int) -> np.ndarray:
        """Distance from each point to one cell (0 inside it)."""
        gap = np.maximum(np.maximum(self._lows[cell] - points, points - self._highs[cell]), 0.0)
        return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def _group_by(keys: np.ndarray):
    """``(key, positions)`` for every distinct key, positions in increasing order."""
    if len(keys) == 0:
        return
    if (keys == keys[0]).all():
        yield int(keys[0]), np.arange(len(keys))
        return
    order = np.argsort(keys, kind="stable")
    ordered = keys[order]
    cuts = np.flatnonzero(ordered[1:] != ordered[:-1]) + 1
    for start, stop in zip(np.r_[0, cuts], np.r_[cuts, len(order)]):
        yield int(ordered[start]), order[start:stop]


#: Every live libigl query object, so that their trees can be freed at exit.
_LIVE_IGL_QUERIES: "weakref.WeakSet[_IglQueries]" = weakref.WeakSet()


@atexit.register
def _free_igl_trees() -> None:
    # libigl's bindings (nanobind) print a page of "leaked instance" warnings
    # when AABB trees are still alive as the interpreter shuts down, which
    # buries the last lines of every test run; dropping them first is enough.
    for queries in list(_LIVE_IGL_QUERIES):
        queries._tree = None
        queries._chunks = None


class _IglQueries:
    """Closest points through libigl's AABB tree.

    A big surface gets one tree per spatial chunk (see
    :data:`SINGLE_STRUCTURE_MAX` and :class:`_SpatialChunks`), over the
    chunk's wider set of triangles.  A query asks the chunk whose cell holds
    it; an answer within the chunks' margin is final, and only a query
    farther from the surface also asks the chunks whose bounding box is
    nearer than its answer.  So a batch of queries near the surface costs
    one tree call per cell it touches.  Among equally near triangles the
    first chunk asked wins; the closest point on a given triangle is what
    one tree gives.
    """

    def __init__(self, points: np.ndarray, triangles: np.ndarray, chunks: "_SpatialChunks | None") -> None:
        import igl

        self._points = points
        self._triangles = triangles
        _LIVE_IGL_QUERIES.add(self)
        if chunks is None:
            self._tree = igl.AABB()
            self._tree.init(points, triangles)
            self._chunks = None
            return
        self._tree = None
        self._cells = chunks
        self._chunks = []
        lows, highs = [], []
        for ids in chunks.near:
            # Each tree gets its own compact vertices: a chunk's queries then
            # touch a small block of memory.
            used, compact = np.unique(triangles[ids], return_inverse=True)
            local_points = np.ascontiguousarray(points[used])
            local_triangles = np.ascontiguousarray(compact.reshape(-1, 3))
            tree = igl.AABB()
            tree.init(local_points, local_triangles)  # holds the GIL, but briefly
            self._chunks.append((ids, local_points, local_triangles, tree))
            lows.append(local_points.min(axis=0))
            highs.append(local_points.max(axis=0))
        self._lows, self._highs = np.array(lows), np.array(highs)

    def closest(self, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._chunks is None:
            squared, faces, closest = self._tree.squared_distance(self._points, self._triangles, queries)
            return closest, faces.astype(np.int64), np.sqrt(np.maximum(squared, 0.0))
        n = len(queries)
        margin = self._cells.margin
        # Queries come in runs from one place (a curve, a patch): first ask
        # the chunk of the last call.  Its answer is final wherever the
        # distance found plus the query's distance from that chunk's cell is
        # within the margin (every nearer triangle is in the chunk's wider set).
        guess = self._cells.last
        offside = self._cells.distances(queries, guess)
        if (offside < margin).all():
            ids, local_points, local_triangles, tree = self._chunks[guess]
            best, found, closest = tree.squared_distance(local_points, local_triangles, queries)
            faces = ids[found]
            settled = np.sqrt(np.maximum(best, 0.0)) + offside <= margin
            if settled.all():
                return closest, faces, np.sqrt(np.maximum(best, 0.0))
            rest = np.flatnonzero(~settled)
        else:
            best = np.full(n, np.inf)
            faces = np.zeros(n, dtype=np.int64)
            closest = np.array(queries, dtype=np.float64)
            rest = np.arange(n)
        # The others: the chunk whose cell holds them, final within the margin.
        home = np.full(n, -1, dtype=np.int64)
        home[rest] = self._cells.cells(queries[rest])
        self._cells.last = int(home[rest[0]])
        for chunk, where in _group_by(home[rest]):
            self._ask(chunk, rest[where], queries, best, faces, closest)
        # Farther from the surface than the margin: ask every other chunk
        # whose box is nearer than the answer so far (in blocks, so that the
        # query-by-chunk table stays small).
        unsure = rest[best[rest] > margin ** 2]
        if len(unsure) == 0:
            return closest, faces, np.sqrt(np.maximum(best, 0.0))
        pairs_q, pairs_c = [], []
        block = max(1, (1 << 18) // len(self._chunks))
        for start in range(0, len(unsure), block):
            rows = unsure[start:start + block]
            q = queries[rows, None, :]
            gap = np.maximum(np.maximum(self._lows[None] - q, q - self._highs[None]), 0.0)
            near = np.einsum("qcd,qcd->qc", gap, gap) < best[rows, None]
            near[np.arange(len(rows)), home[rows]] = False  # asked already
            found_q, found_c = np.nonzero(near)
            pairs_q.append(rows[found_q])
            pairs_c.append(found_c)
        pairs_q, pairs_c = np.concatenate(pairs_q), np.concatenate(pairs_c)
        for chunk, where in _group_by(pairs_c):
            self._ask(chunk, pairs_q[where], queries, best, faces, closest)
        return closest, faces, np.sqrt(np.maximum(best, 0.0))

    def _ask(self, chunk, ask, queries, best, faces, closest) -> None:
        ids, local_points, local_triangles, tree = self._chunks[chunk]
        squared, found, points = tree.squared_distance(local_points, local_triangles, queries[ask])
        better = squared < best[ask]
        if not better.all():
            ask, squared, found, points = ask[better], squared[better], found[better], points[better]
        best[ask] = squared
        faces[ask] = ids[found]
        closest[ask] = points


class _VtkQueries:
    """Closest points through VTK's static cell locator.

    VTK answers one query per call, so this is the slow path; it exists so the
    package works without the libigl wheel.
    """

    def __init__(self, polydata) -> None:
        import vtk

        self._vtk = vtk
        self._locator = vtk.vtkStaticCellLocator()
        self._locator.SetDataSet(polydata)
        self._locator.BuildLocator()

    def closest(self, queries: np.ndarray):
        vtk = self._vtk
        n = len(queries)
        closest = np.empty((n, 3))
        faces = np.empty(n, dtype=np.int64)
        squared = np.empty(n)
        point = [0.0, 0.0, 0.0]
        cell = vtk.reference(0)
        sub_id = vtk.reference(0)
        dist2 = vtk.reference(0.0)
        find = self._locator.FindClosestPoint
        for i, query in enumerate(queries.tolist()):
            find(query, point, cell, sub_id, dist2)
            closest[i] = point
            faces[i] = cell.get()
            squared[i] = dist2.get()
        return closest, faces, np.sqrt(np.maximum(squared, 0.0))


#: Sideways offset, relative to the surface's diagonal, of the four nearby
#: parallel rays cast with every pick (see :class:`_EmbreeRays`): some 70
#: float32 rounding steps of Embree's coordinates, and far below any edge length.
PROBE_OFFSET = 4e-6


#: Rounding allowance of a sheared corner, relative to its distance from the ray's origin.
_EDGE_SLACK = 64 * np.finfo(np.float64).eps


def watertight_ray_triangle(origins, directions, a, b, c):
    """Ray parameters at which rays meet triangles, by the watertight test of Woop, Benthin and Wald (2013).

    In double precision.  A ray through an edge or a vertex shared by
    triangles meets at least one of them (each edge's sign test is the exact
    negation of its neighbour's), so no ray slips between triangles; a ray
    within rounding of a triangle's edge meets it (so an open boundary's
    edge is hit too).

    Parameters
    ----------
    origins, directions : ndarray of shape (n, 3)
        One ray per triangle.
    a, b, c : ndarray of shape (n, 3)
        The triangles' corners.

    Returns
    -------
    ndarray of shape (n,)
        The ray parameter ``t >= 0`` of each hit (in units of the direction's
        length), ``inf`` where the ray misses; a degenerate triangle (no
        area seen along the ray) is never hit.
    """
    n = len(origins)
    rows = np.arange(n)
    kz = np.abs(directions).argmax(axis=1)
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    flip = directions[rows, kz] < 0  # keep the winding: swap the other two axes
    kx, ky = np.where(flip, ky, kx), np.where(flip, kx, ky)
    dz = directions[rows, kz]
    shear_x, shear_y, shear_z = directions[rows, kx] / dz, directions[rows, ky] / dz, 1.0 / dz
    sheared = []
    reach = np.zeros(n)
    for corner in (a, b, c):
        relative = corner - origins
        reach = np.maximum(reach, np.abs(relative).max(axis=1))
        rz = relative[rows, kz]
        sheared.append((relative[rows, kx] - shear_x * rz, relative[rows, ky] - shear_y * rz, shear_z * rz))
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = sheared
    u = cx * by - cy * bx
    v = ax * cy - ay * cx
    w = bx * ay - by * ax
    # Closed to within rounding: a ray along an open boundary's edge (no
    # neighbour to take the tie) still hits it.  The sheared corners are
    # off by about eps times their distance from the origin; each edge
    # function by that times the size of its two corners.
    blur = _EDGE_SLACK * reach
    slack_u = blur * (np.abs(bx) + np.abs(by) + np.abs(cx) + np.abs(cy))
    slack_v = blur * (np.abs(cx) + np.abs(cy) + np.abs(ax) + np.abs(ay))
    slack_w = blur * (np.abs(ax) + np.abs(ay) + np.abs(bx) + np.abs(by))
    outside = (((u < -slack_u) | (v < -slack_v) | (w < -slack_w))
               & ((u > slack_u) | (v > slack_v) | (w > slack_w)))
    det = u + v + w
    scaled = u * az + v * bz + w * cz
    with np.errstate(divide="ignore", invalid="ignore"):
        t = scaled / det
    hit = ~outside & (det != 0) & (t >= 0) & np.isfinite(t)
    return np.where(hit, t, np.inf)


class _EmbreeRays:
    """Rays through Embree: exact first hits for picks, nearest facing hits for projections.

    Embree (through ``embreex``) works in single precision, and even in its
    robust mode it lets a ray through a mesh vertex or edge slip between the
    triangles there now and then (then it reports a far-side hit or none).
    So a pick is cast with four parallel neighbours :data:`PROBE_OFFSET`
    away, which land inside the triangles around such a vertex or edge; the
    triangles sharing a vertex with any triangle they hit are the candidates,
    and :func:`watertight_ray_triangle` on the ray itself, in double
    precision, picks the nearest.  Embree sees coordinates centred and scaled
    to the surface's bounding box, and rays started where they enter it, so
    that single precision is spent on the surface's own extent; a ray is
    only given to the scenes (chunks) whose box it crosses.
    """

    #: Rounds of casting on from a candidate that the exact test (or the facing test) refused.
    ROUNDS = 4

    def __init__(self, points: np.ndarray, triangles: np.ndarray, normals: np.ndarray, chunks) -> None:
        from embreex import mesh_construction, rtcore_scene

        self._points = points
        self._triangles = triangles
        self._normals = normals
        low, high = points.min(axis=0), points.max(axis=0)
        self._centre = 0.5 * (low + high)
        diagonal = float(np.linalg.norm(high - low))
        self._scale = 0.5 * diagonal if diagonal > 0 else 1.0
        self._offset = PROBE_OFFSET * (diagonal if diagonal > 0 else 1.0)
        self._pad = 2 * self._offset + 1e-9 * self._scale
        local = ((points - self._centre) / self._scale).astype(np.float32)
        self._scenes, lows, highs = [], [], []
        for ids in [np.arange(len(triangles))] if chunks is None else chunks.triangles:
            used, compact = np.unique(triangles[ids], return_inverse=True)
            scene = rtcore_scene.EmbreeScene(robust=True)
            mesh_construction.TriangleMesh(scene, local[used], compact.reshape(-1, 3).astype(np.int32))
            # The first run builds the scene's tree: here (in the loading
            # thread, a chunk at a time) rather than on the first click.
            scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
            self._scenes.append((ids, scene))
            lows.append(points[used].min(axis=0) - self._pad)
            highs.append(points[used].max(axis=0) + self._pad)
        self._lows, self._highs = np.array(lows), np.array(highs)
        # Triangles around each vertex, for the candidates' neighbourhoods.
        corners = triangles.ravel()
        self._ring_order = np.argsort(corners, kind="stable") // 3
        self._ring_start = np.concatenate([[0], np.cumsum(np.bincount(corners, minlength=len(points)))])

    def _crossings(self, origins, directions, start, stop, short: bool = False) -> np.ndarray:
        """Whether each ray's segment from ``start`` to ``stop`` may cross each scene's box, ``(n, scenes)``.

        Exact by slabs; for ``short`` segments (projections) the cheaper
        test of the segment's own bounding box, which may let a few more
        through.
        """
        out = np.zeros((len(origins), len(self._scenes)), dtype=bool)
        if short:
            ends = [origins + t[:, None] * directions for t in (start, stop)]
            low, high = np.minimum(*ends), np.maximum(*ends)
            # First the scenes near the whole batch (usually a few), then each segment against those.
            near = np.flatnonzero(((low.min(axis=0) <= self._highs) & (high.max(axis=0) >= self._lows)).all(axis=1))
            out[:, near] = ((low[:, None] <= self._highs[near]) & (high[:, None] >= self._lows[near])).all(axis=2)
            return out
        block = max(1, (1 << 17) // len(self._scenes))
        for first in range(0, len(origins), block):
            rows = slice(first, first + block)
            with np.errstate(divide="ignore", invalid="ignore"):
                o, inverse = origins[rows, None], 1.0 / directions[rows, None]
                t1, t2 = (self._lows[None] - o) * inverse, (self._highs[None] - o) * inverse
            # A ray parallel to a slab: inside it for good, or never.
            t1, t2 = np.where(np.isnan(t1), -np.inf, t1), np.where(np.isnan(t2), np.inf, t2)
            enter = np.minimum(t1, t2).max(axis=2)
            leave = np.maximum(t1, t2).min(axis=2)
            out[rows] = (enter <= leave) & (leave >= start[rows, None]) & (enter <= stop[rows, None])
        return out

    def _embree_nearest(self, origins, directions, start, stop, crossing) -> tuple[np.ndarray, np.ndarray]:
        """Embree's nearest triangle between ``start`` and ``stop`` along each ray (-1 and inf for none)."""
        base = origins + start[:, None] * directions
        local_origins = ((base - self._centre) / self._scale).astype(np.float32)
        local_directions = directions.astype(np.float32)
        length = ((stop - start) / self._scale).astype(np.float32)
        best = np.full(len(origins), np.inf)
        faces = np.full(len(origins), -1, dtype=np.int64)
        for k in np.flatnonzero(crossing.any(axis=0)):
            ids, scene = self._scenes[k]
            rows = np.flatnonzero(crossing[:, k])
            answer = scene.run(local_origins[rows], local_directions[rows], dists=length[rows].copy(), output=1)
            found = answer["primID"] >= 0
            t = np.where(found, start[rows] + answer["tfar"].astype(np.float64) * self._scale, np.inf)
            nearer = t < best[rows]
            best[rows[nearer]] = t[nearer]
            faces[rows[nearer]] = ids[answer["primID"][nearer]]
        return faces, best

    def _ring(self, faces: np.ndarray, owners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(owner, triangle)`` pairs for every triangle sharing a vertex with each owner's faces, deduplicated."""
        vertices = self._triangles[faces].ravel()
        owners = np.repeat(owners, 3)
        counts = self._ring_start[vertices + 1] - self._ring_start[vertices]
        starts = np.repeat(self._ring_start[vertices], counts)
        steps = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        ring = self._ring_order[starts + steps]
        keys = np.unique(np.repeat(owners, counts) * np.int64(len(self._triangles)) + ring)
        return keys // len(self._triangles), keys % len(self._triangles)

    def _corners(self, faces: np.ndarray):
        return tuple(self._points[self._triangles[faces, k]] for k in range(3))

    def _segment_in_box(self, origins, directions, reach) -> tuple[np.ndarray, np.ndarray]:
        """Where each ray is inside the surface's (padded) box, cut at ``reach``: ``start > stop`` for none."""
        low, high = self._lows.min(axis=0), self._highs.max(axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse = 1.0 / directions
            t1, t2 = (low - origins) * inverse, (high - origins) * inverse
        t1, t2 = np.where(np.isnan(t1), -np.inf, t1), np.where(np.isnan(t2), np.inf, t2)
        start = np.maximum(np.minimum(t1, t2).max(axis=1), 0.0)
        stop = np.minimum(np.maximum(t1, t2).min(axis=1), reach)
        return start, stop

    def first_hits(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The exact first hit of each ray at or beyond its origin: triangle (-1 for none) and distance."""
        n = len(origins)
        faces = np.full(n, -1, dtype=np.int64)
        distances = np.full(n, np.inf)
        start, stop = self._segment_in_box(origins, directions, np.inf)
        todo = np.flatnonzero(start <= stop)
        start, stop = start[todo], stop[todo]
        # Two unit vectors across each ray, for its four neighbours.
        d = directions[todo]
        helper = np.where((np.abs(d[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        across = np.cross(d, helper)
        across /= np.linalg.norm(across, axis=1)[:, None]
        offsets = [self._offset * sign * axis for axis in (across, np.cross(d, across)) for sign in (1.0, -1.0)]
        for _ in range(self.ROUNDS):
            if len(todo) == 0:
                break
            o, d = origins[todo], directions[todo]
            crossing = np.tile(self._crossings(o, d, start - self._pad, stop + self._pad), (5, 1))
            probe_faces, probe_t = self._embree_nearest(
                np.concatenate([o] + [o + offset for offset in offsets]), np.tile(d, (5, 1)),
                np.tile(start, 5), np.tile(stop + 2 * self._pad, 5), crossing)
            owners = np.tile(np.arange(len(todo)), 5)
            seen = probe_faces >= 0
            if not seen.any():
                break
            owner, candidate = self._ring(probe_faces[seen], owners[seen])
            t = watertight_ray_triangle(o[owner], d[owner], *self._corners(candidate))
            hit = np.isfinite(t) & (t >= start[owner])
            owner, candidate, t = owner[hit], candidate[hit], t[hit]
            # The nearest hit of each ray; equal distances go to the lowest triangle id.
            order = np.lexsort((candidate, t, owner))
            first = order[np.r_[True, owner[order][1:] != owner[order][:-1]]] if len(order) else order
            done = owner[first]
            faces[todo[done]] = candidate[first]
            distances[todo[done]] = t[first]
            # A ray whose probes hit something but whose exact test refused
            # every candidate (a float32 graze): cast on from past that point.
            nearest = np.full(len(todo), np.inf)
            np.minimum.at(nearest, owners[seen], probe_t[seen])
            retry = np.isfinite(nearest)
            retry[done] = False
            start = np.where(retry, nearest + self._pad, start)
            keep = retry & (start <= stop)
            todo, start, stop = todo[keep], start[keep], stop[keep]
        return faces, distances

    def nearest_facing(self, origins: np.ndarray, directions: np.ndarray, reach: np.ndarray,
                       facing) -> tuple[np.ndarray, np.ndarray]:
        """The nearest hit within ``reach`` on a triangle whose normal makes ``facing * cos`` > 0.1 with the ray
        (``facing``: +1 or -1, one for all rays or one a ray).

        For projections along lines rather than picks: no neighbour rays
        (a generic line meets an edge exactly with probability zero, and
        a miss only leaves the point to the caller's fallback); the hit
        distance is recomputed in double precision on Embree's triangle.

        Returns
        -------
        faces : ndarray of int
            -1 where nothing facing lies within reach.
        distances : ndarray
        """
        n = len(origins)
        facing = np.broadcast_to(np.asarray(facing, dtype=np.float64), (n,))
        faces = np.full(n, -1, dtype=np.int64)
        distances = np.full(n, np.inf)
        start, stop = self._segment_in_box(origins, directions, reach)
        todo = np.flatnonzero(start <= stop)
        start, stop = start[todo], stop[todo]
        for _ in range(self.ROUNDS):
            if len(todo) == 0:
                break
            o, d = origins[todo], directions[todo]
            crossing = self._crossings(o, d, start - self._pad, stop + self._pad, short=True)
            found, t_embree = self._embree_nearest(o, d, start, stop + self._pad, crossing)
            seen = found >= 0
            t = np.full(len(todo), np.inf)
            if seen.any():
                a, b, c = self._corners(found[seen])
                normal = np.cross(b - a, c - a)
                with np.errstate(divide="ignore", invalid="ignore"):
                    t[seen] = ((a - o[seen]) * normal).sum(axis=1) / (d[seen] * normal).sum(axis=1)
            facing_ok = np.zeros(len(todo), dtype=bool)
            facing_ok[seen] = facing[todo[seen]] * (self._normals[found[seen]] * d[seen]).sum(axis=1) > 0.1
            done = seen & facing_ok & np.isfinite(t) & (t >= 0) & (t <= reach[todo])
            faces[todo[done]] = found[done]
            distances[todo[done]] = t[done]
            retry = seen & ~done
            start = np.where(retry, t_embree + self._pad, start)
            keep = retry & (start <= stop)
            todo, start, stop = todo[keep], start[keep], stop[keep]
        return faces, distances


class Surface:
    """A triangle mesh with compiled spatial queries.

    Parameters
    ----------
    points : array_like of shape (n_points, 3)
        Vertex positions; must all be finite.
    triangles : array_like of shape (n_triangles, 3)
        Vertex ids of each triangle.  Vertices used by no triangle are
        dropped (and the ids renumbered).
    path : path-like, optional
        The file the surface was read from, if any.
    content_hash : str, optional
        SHA-256 of that file's bytes (see :func:`file_sha256`).
    backend : {"auto", "igl", "vtk"}
        Which compiled library answers closest-point and ray queries.
        ``"auto"`` uses libigl when it imports, VTK otherwise.

    Raises
    ------
    SurfaceError
        If there are no triangles, a coordinate is not finite, or a triangle
        refers to a vertex that does not exist.
    """

    def __init__(self, points, triangles, *, path=None, content_hash=None, backend="auto") -> None:
        try:
            points = np.ascontiguousarray(points, dtype=np.float64)
            given = np.asarray(triangles)
        except (TypeError, ValueError, OverflowError) as error:
            raise SurfaceError(f"surface points must be numbers and triangles vertex ids: {error}") from None
        if points.ndim != 2 or points.shape[1] != 3:
            raise SurfaceError(f"surface points must have shape (n, 3), got {points.shape}")
        if given.ndim != 2 or given.shape[1] != 3 or len(given) == 0:
            raise SurfaceError("surface has no triangles")
        if given.dtype.kind not in "iu":
            # A float id would be truncated to another vertex without a word.
            raise SurfaceError(f"surface triangles must be whole vertex ids, got {given.dtype} values")
        triangles = np.ascontiguousarray(given, dtype=np.int64)
        if not np.isfinite(points).all():
            raise SurfaceError("surface has non-finite vertex coordinates")
        if np.abs(points).max() > MAX_COORDINATE:
            raise SurfaceError(f"surface coordinates reach {np.abs(points).max():.3g}, beyond "
                               f"{MAX_COORDINATE:g} (quadcore.surface.MAX_COORDINATE): scale the mesh down")
        if triangles.min() < 0 or triangles.max() >= len(points):
            raise SurfaceError("surface triangles refer to vertices that do not exist")
        if backend not in ("auto", "igl", "vtk"):
            raise SurfaceError(f"unknown query backend {backend!r}: use 'auto', 'igl' or 'vtk'")
        used = np.zeros(len(points), dtype=bool)
        used[triangles.ravel()] = True
        if not used.all():
            # Vertices of no triangle (scans often carry some) would attract
            # nearest-vertex queries to points off the surface's edge graph.
            remap = np.cumsum(used) - 1
            points, triangles = points[used], remap[triangles]
        points.setflags(write=False)
        triangles.setflags(write=False)
        self.points = points
        self.triangles = triangles
        self.path = None if path is None else Path(path)
        self.content_hash = content_hash
        self._backend_name = backend
        self._queries = None
        self._ray_queries = None
        self._vertex_tree = None
        self._edge_graph = None
        self._face_normals = None
        corners = points[triangles]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        self._face_areas2 = np.linalg.norm(normals, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = normals / self._face_areas2[:, None]
        # Degenerate triangles get a zero normal rather than NaN, so averages
        # over neighbourhoods stay finite.
        unit[~np.isfinite(unit).all(axis=1)] = 0.0
        unit.setflags(write=False)
        self._face_normals = unit
        edges = np.concatenate([corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 1],
                                corners[:, 0] - corners[:, 2]])
        self.mean_edge_length = float(np.linalg.norm(edges, axis=1).mean())
        low, high = points.min(axis=0), points.max(axis=0)
        self.bounds = np.stack([low, high])
        self.diagonal = float(np.linalg.norm(high - low))

    # ------------------------------------------------------------------ I/O
    @classmethod
    def load(cls, path: str | os.PathLike, *, backend: str = "auto") -> "Surface":
        """Read a surface from any file format pyvista/VTK reads.

        Polygons and triangle strips are triangulated; lines and points are
        dropped; a volume mesh contributes its outer surface.

        Parameters
        ----------
        path : path-like
            The mesh file (OBJ, PLY, STL, VTK, VTP, ...).
        backend : {"auto", "igl", "vtk"}
            See :class:`Surface`.

        Returns
        -------
        Surface
            With :attr:`path` and :attr:`content_hash` set.

        Raises
        ------
        SurfaceError
            If the file is missing, unreadable, empty or has non-finite points.
        """
        import pyvista as pv

        try:
            path = Path(path)
        except TypeError:
            raise SurfaceError(f"a surface file is named by a path, got {_shown(path)}") from None
        if not path.exists():
            raise SurfaceError(f"surface file {str(path)!r} does not exist")
        if not path.is_file():
            raise SurfaceError(f"{str(path)!r} is not a mesh file (a folder or a device?)")
        try:
            content_hash = file_sha256(path)
        except OSError as error:
            raise SurfaceError(f"cannot read surface file {str(path)!r}: {error}") from error
        try:
            # A VTK reader that fails on malformed content only warns and
            # returns an empty mesh: record that, so that the error says the
            # file could not be read rather than that it holds no triangles.
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                mesh = pv.read(path)
        except Exception as error:  # VTK/pyvista raise many types for bad files
            raise SurfaceError(f"cannot read surface file {str(path)!r}: {error}") from error
        reader_failed = False
        for w in caught:
            if "raised an error while reading" in str(w.message):
                reader_failed = True
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        if mesh is None:
            raise SurfaceError(f"cannot read surface file {str(path)!r}: unknown format")
        if reader_failed and (mesh.n_cells == 0 or mesh.n_points == 0):
            raise SurfaceError(f"cannot read surface file {str(path)!r} as a mesh: the file is malformed")
        try:
            if isinstance(mesh, pv.MultiBlock):
                mesh = mesh.combine()
            if not isinstance(mesh, pv.PolyData):
                mesh = mesh.extract_surface()
            if mesh.n_cells == 0 or mesh.n_points == 0:
                raise SurfaceError(f"surface file {str(path)!r} holds no triangles")
            mesh = mesh.triangulate()
        except SurfaceError:
            raise
        except Exception as error:
            raise SurfaceError(f"cannot use surface file {str(path)!r}: {error}") from error
        faces = np.asarray(mesh.faces)
        if faces.size == 0:
            raise SurfaceError(f"surface file {str(path)!r} holds no triangles")
        points, triangles = _weld(np.asarray(mesh.points, dtype=np.float64), faces.reshape(-1, 4)[:, 1:])
        if len(triangles) == 0:
            raise SurfaceError(f"surface file {str(path)!r} holds only degenerate triangles")
        return cls(points, triangles, path=path.resolve(),
                   content_hash=content_hash, backend=backend)

    def save(self, path: str | os.PathLike) -> "Surface":
        """Write the surface to a mesh file and return it as read back from there (with its path and hash).

        Sessions name their surface by file and content hash, so a surface
        made in memory (:func:`~quadcore.network.symmetrize.symmetrized_surface`)
        is saved before a session on it.  Only the formats in
        :data:`SAVE_SUFFIXES` are written: their readers give every
        coordinate back bit for bit (VTK's PLY and STL writers round to
        single precision, which would break an exactly symmetric surface's
        symmetry).

        Parameters
        ----------
        path : path-like
            Ends in ``.obj`` or ``.vtp``; an existing file is replaced.

        Returns
        -------
        Surface
            The file's surface: the same points and triangles, ``path`` and
            ``content_hash`` set.

        Raises
        ------
        SurfaceError
            If the suffix is another, or the file cannot be written.
        """
        path = Path(path)
        if path.suffix.lower() not in SAVE_SUFFIXES:
            raise SurfaceError(f"a surface is saved as {' or '.join(SAVE_SUFFIXES)} (they keep every coordinate "
                               f"exactly), got {str(path)!r}")
        try:
            self.to_polydata().save(str(path))
        except (OSError, ValueError, RuntimeError) as error:
            raise SurfaceError(f"cannot write surface file {str(path)!r}: {error}") from error
        if not path.is_file():
            raise SurfaceError(f"cannot write surface file {str(path)!r} (is its folder there and writable?)")
        saved = Surface.load(path, backend=self._backend_name)
        if not (np.array_equal(saved.points, self.points) and np.array_equal(saved.triangles, self.triangles)):
            raise SurfaceError(f"surface file {str(path)!r} does not read back as the surface written")
        return saved

    def to_polydata(self):
        """Return the surface as a :class:`pyvista.PolyData` (a new object)."""
        import pyvista as pv

        cells = np.hstack([np.full((len(self.triangles), 1), 3, dtype=np.int64), self.triangles])
        return pv.PolyData(np.array(self.points), cells.ravel())

    # ------------------------------------------------------------ properties
    @property
    def n_points(self) -> int:
        """Number of mesh vertices."""
        return len(self.points)

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return len(self.triangles)

    @functools.cached_property
    def boundary_edges(self) -> np.ndarray:
        """Edges used by one triangle only (open boundaries: holes, a sheet's rim), ``(k, 2)`` vertex ids."""
        t = self.triangles
        edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
        keys = edges[:, 0] * np.int64(self.n_points) + edges[:, 1]
        unique, first, uses = np.unique(keys, return_index=True, return_counts=True)
        return edges[first[uses == 1]]

    @functools.cached_property
    def n_boundary_loops(self) -> int:
        """How many separate open boundaries (holes, rims) the surface has; 0 for a closed surface."""
        edges = self.boundary_edges
        if len(edges) == 0:
            return 0
        vertices, local = np.unique(edges, return_inverse=True)
        local = local.reshape(-1, 2)
        graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (local[:, 0], local[:, 1])),
                                        shape=(len(vertices), len(vertices)))
        return int(scipy.sparse.csgraph.connected_components(graph, directed=False)[0])

    @functools.cached_property
    def face_areas(self) -> np.ndarray:
        """Area of every triangle, (n_triangles,)."""
        areas = 0.5 * self._face_areas2
        areas.setflags(write=False)
        return areas

    @property
    def face_normals(self) -> np.ndarray:
        """Unit normal of every triangle, (n_triangles, 3); zero for degenerate ones."""
        return self._face_normals

    @property
    def backend(self) -> str:
        """The library answering closest-point and ray queries: ``"igl"`` or ``"vtk"``."""
        self._ensure_queries()
        return "igl" if isinstance(self._queries, _IglQueries) else "vtk"

    # --------------------------------------------------------------- queries
    def build_queries(self) -> None:
        """Build every query structure now instead of on first use.

        Useful before an interactive session so that the first click (ray
        picking), the first side traced (vertex tree and edge graph) and the
        first patch embedded (closest points; Embree's scenes serve
        :meth:`project_along` too) do not pay for it: the editor calls it in
        the thread that loads the surface.  Each structure is otherwise built on
        the first query that needs it, and only that one.
        """
        self._ensure_queries()
        self._ensure_ray_queries()
        self._ensure_vertex_tree()
        self.edge_graph

    def _ensure_queries(self) -> None:
        if self._queries is not None:
            return
        if self._backend_name in ("auto", "igl"):
            try:
                self._queries = _IglQueries(self.points, self.triangles, self._chunks)
                return
            except ImportError:
                if self._backend_name == "igl":
                    raise
        self._queries = _VtkQueries(self.to_polydata())

    def _ensure_ray_queries(self) -> _EmbreeRays:
        if self._ray_queries is None:
            self._ray_queries = _EmbreeRays(self.points, self.triangles, self._face_normals, self._chunks)
        return self._ray_queries

    @functools.cached_property
    def _chunks(self) -> "_SpatialChunks | None":
        """The spatial chunks of a big surface's search structures, or ``None`` below :data:`SINGLE_STRUCTURE_MAX`."""
        if self.n_triangles <= SINGLE_STRUCTURE_MAX:
            return None
        return _SpatialChunks(self.points, self.triangles, CHUNK_TRIANGLES)

    def _ensure_vertex_tree(self) -> cKDTree:
        if self._vertex_tree is None:
            self._vertex_tree = cKDTree(self.points)
        return self._vertex_tree

    def closest_points(self, queries) -> ClosestPoints:
        """Closest surface point, its triangle and its distance for many queries.

        Parameters
        ----------
        queries : array_like of shape (n, 3) or (3,)
            Points in space.

        Returns
        -------
        ClosestPoints
            Arrays with a leading dimension of n (1 for a single point).

        Raises
        ------
        SurfaceError
            If a query is not a finite 3D point within :data:`MAX_COORDINATE`.
        """
        queries = _query_points(queries)
        if len(queries) == 0:
            return ClosestPoints(np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty(0))
        self._ensure_queries()
        points, triangles, distances = self._queries.closest(queries)
        return ClosestPoints(points, triangles, distances)

    def project(self, queries) -> tuple[np.ndarray, np.ndarray]:
        """Move points onto the surface.

        Parameters
        ----------
        queries : array_like of shape (n, 3)

        Returns
        -------
        points : ndarray of shape (n, 3)
            The closest surface points.
        triangles : ndarray of shape (n,)
            The triangle each lies in.
        """
        answer = self.closest_points(queries)
        return answer.points, answer.triangles

    def project_along(self, queries, directions, max_distance) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Move points onto the surface along given lines instead of to the closest point.

        Each query moves along the line through it with its direction (either
        way) to the nearest surface point where the surface faces that
        direction (the triangle's normal and the direction make an angle under
        about 84 degrees), no farther than ``max_distance``.  Near a crease
        this spreads points over both faces where closest points would pile
        them up on the crease.  Cast through Embree's ray scenes, so its
        cost does not grow with the distance or the mesh's density.

        Parameters
        ----------
        queries : array_like of shape (n, 3)
        directions : array_like of shape (n, 3)
            Need not be normalised; a zero direction finds nothing.
        max_distance : float or array_like of shape (n,)
            How far each query may move.

        Returns
        -------
        points : ndarray of shape (n, 3)
            Hit points, exactly in their triangle (the query itself where
            there is no hit).
        triangles : ndarray of shape (n,)
            Triangle hit, -1 where there is none.
        found : ndarray of bool, shape (n,)
        """
        queries = _query_points(queries)
        n = len(queries)
        try:
            directions = np.asarray(directions, dtype=np.float64).reshape(queries.shape)
            reach = np.broadcast_to(np.asarray(max_distance, dtype=np.float64), (n,))
        except (TypeError, ValueError, OverflowError):
            raise SurfaceError(f"project_along needs one direction and one distance per query ({n})") from None
        if not np.isfinite(directions).all():
            raise SurfaceError("project_along's directions must be finite")
        if not (np.isfinite(reach).all() and (reach >= 0).all()):
            raise SurfaceError("project_along's max_distance must be finite and not negative")
        with np.errstate(over="ignore", under="ignore"):
            largest = np.abs(directions).max(axis=1) if n else np.zeros(0)
            directions = directions / np.where(largest > 0, largest, 1.0)[:, None]
        lengths = np.linalg.norm(directions, axis=1)
        unit = directions / np.where(lengths > 0, lengths, 1.0)[:, None]
        points, triangles = queries.copy(), np.full(n, -1, dtype=np.int64)
        if n == 0:
            return points, triangles, np.zeros(0, dtype=bool)
        # Both ways along the line; the nearer hit wins (forward on a tie).
        rays = self._ensure_ray_queries()
        moving = np.flatnonzero(lengths > 0)
        # Both ways in one batch (each ray is cast on its own; one batch halves the calls' overhead).
        m = len(moving)
        both, both_t = rays.nearest_facing(np.concatenate([queries[moving], queries[moving]]),
                                           np.concatenate([unit[moving], -unit[moving]]),
                                           np.concatenate([reach[moving], reach[moving]]),
                                           np.repeat([1.0, -1.0], m))
        ahead, ahead_t, behind, behind_t = both[:m], both_t[:m], both[m:], both_t[m:]
        back = behind_t < ahead_t
        face = np.where(back, behind, ahead)
        hit = face >= 0
        owner, face = moving[hit], face[hit]
        t = np.where(back, -behind_t, ahead_t)[hit]
        found = np.zeros(n, dtype=bool)
        found[owner] = True
        # The hit point in its triangle's own coordinates, kept inside it.
        a, b, c = (self.points[self.triangles[face, k]] for k in range(3))
        e1, e2 = b - a, c - a
        hit = queries[owner] + t[:, None] * unit[owner]
        gram = np.stack([np.stack([(e1 * e1).sum(1), (e1 * e2).sum(1)], 1),
                         np.stack([(e1 * e2).sum(1), (e2 * e2).sum(1)], 1)], 1)
        rhs = np.stack([((hit - a) * e1).sum(1), ((hit - a) * e2).sum(1)], 1)
        uv = np.linalg.solve(gram, rhs[..., None])[..., 0] if len(face) else np.zeros((0, 2))
        u, v = np.clip(uv[:, 0], 0.0, 1.0), np.clip(uv[:, 1], 0.0, 1.0)
        total = u + v
        shrink = np.where(total > 1.0, 1.0 / np.where(total > 1.0, total, 1.0), 1.0)
        u, v = u * shrink, v * shrink
        points[owner] = a + u[:, None] * e1 + v[:, None] * e2
        triangles[owner] = face
        return points, triangles, found

    def ray_pick(self, origins, directions) -> RayHits:
        """First intersection of rays with the surface.

        Exact at mesh edges and vertices: a ray through an edge or a vertex
        hits a triangle there, never one behind it (see :class:`_EmbreeRays`).
        Only hits at or beyond the origin count, so a ray starting inside a
        closed surface hits its inside, and one starting behind the surface
        and pointing away misses.  Degenerate (zero-area) triangles are never
        hit; the triangles around them are.

        Parameters
        ----------
        origins, directions : array_like of shape (n, 3) or (3,)
            Rays; directions need not be normalised.  One direction may serve
            every origin.

        Returns
        -------
        RayHits

        Raises
        ------
        SurfaceError
            If an origin is not finite or beyond :data:`MAX_COORDINATE`, or
            a direction is zero or not finite.
        """
        origins = _query_points(origins, "ray origins")
        try:
            directions = np.atleast_2d(np.asarray(directions, dtype=np.float64))
            directions = np.broadcast_to(directions, origins.shape)
        except (TypeError, ValueError, OverflowError):
            raise SurfaceError(f"ray directions must be {len(origins)} finite 3D vectors, one per origin "
                               f"(or one for all)") from None
        with np.errstate(invalid="ignore", over="ignore"):
            largest = np.abs(directions).max(axis=1) if len(directions) else np.zeros(0)
            if not (np.isfinite(largest).all() and (largest > 0).all()):
                raise SurfaceError("ray directions must be finite and non-zero")
            # Scaled first so that neither a huge nor a tiny direction over- or underflows.
            directions = directions / largest[:, None]
        directions = np.ascontiguousarray(directions / np.linalg.norm(directions, axis=1)[:, None])
        if len(origins) == 0:
            return RayHits(np.zeros(0, dtype=bool), np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty(0))
        faces, distances = self._ensure_ray_queries().first_hits(origins, directions)
        hit = faces >= 0
        points = np.where(hit[:, None], origins + directions * np.where(hit, distances, 0.0)[:, None], np.nan)
        return RayHits(hit, points, faces, distances)

    def nearest_vertices(self, queries) -> np.ndarray:
        """Id of the mesh vertex nearest to each query point.

        Raises
        ------
        SurfaceError
            If a query is not a finite 3D point within :data:`MAX_COORDINATE`.
        """
        queries = _query_points(queries)
        _, ids = self._ensure_vertex_tree().query(queries)
        return np.asarray(ids, dtype=np.int64)

    def nearest_triangle_vertices(self, queries) -> np.ndarray:
        """For each query, the nearest corner of the triangle holding its closest surface point.

        Unlike :meth:`nearest_vertices` this needs only the closest-point
        structure, not a vertex tree; for points on the surface it is the
        nearest vertex of the face they lie in.
        """
        queries = _query_points(queries)
        answer = self.closest_points(queries)
        corners = self.triangles[answer.triangles]
        distances = np.linalg.norm(self.points[corners] - queries[:, None], axis=2)
        return corners[np.arange(len(queries)), distances.argmin(axis=1)]

    def edge_graph_near(self, a: int, b: int, reach: float):
        """The mesh edges that a path of length at most ``reach`` from vertex ``a`` to ``b`` can use.

        Every point of such a path satisfies ``|x - a| + |x - b| <= reach``,
        so the edges with both ends in that ellipsoid hold the shortest path
        whenever it is no longer than ``reach``.  On a large surface this is
        a small graph (cut from :attr:`edge_graph` through the vertex tree,
        both built once), so a shortest-path search on it does not touch the
        whole mesh.

        Returns
        -------
        graph : scipy.sparse.csr_matrix
            Symmetric edge lengths between the selected vertices.
        vertices : ndarray of int
            Mesh vertex id of each row of ``graph`` (increasing).

        Raises
        ------
        SurfaceError
            If ``a`` or ``b`` is not a vertex id or ``reach`` is not a finite
            number of at least 0.
        """
        a, b = self._vertex_id(a), self._vertex_id(b)
        try:
            reach = float(reach)
        except (TypeError, ValueError, OverflowError):
            reach = math.nan
        if not (math.isfinite(reach) and reach >= 0):
            raise SurfaceError(f"the reach must be a finite distance of at least 0, got {reach!r}")
        pa, pb = self.points[a], self.points[b]
        # The ellipsoid lies in the ball of radius reach / 2 about the midpoint.
        ball = np.asarray(self._ensure_vertex_tree().query_ball_point(0.5 * (pa + pb), 0.5 * reach * (1 + 1e-12)),
                          dtype=np.int64)
        near = self.points[ball]
        inside = (np.linalg.norm(near - pa, axis=1) + np.linalg.norm(near - pb, axis=1)
                  <= reach * (1 + 1e-12) + 1e-12 * self.diagonal)
        whole = self.edge_graph
        vertices = np.sort(np.concatenate([ball[inside], [a, b]]).astype(whole.indices.dtype))
        vertices = vertices[np.r_[True, vertices[1:] != vertices[:-1]]]
        # The rows of the selected vertices, keeping the edges to selected
        # vertices (by hand: scipy's column indexing costs ten times more).
        starts = whole.indptr[vertices]
        counts = whole.indptr[vertices + 1] - starts
        entries = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        neighbours = whole.indices[entries]
        local = np.minimum(np.searchsorted(vertices, neighbours), len(vertices) - 1)
        keep = vertices[local] == neighbours
        rows = np.repeat(np.arange(len(vertices)), counts)[keep]
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=len(vertices)))])
        graph = scipy.sparse.csr_matrix((whole.data[entries[keep]], local[keep], indptr),
                                        shape=(len(vertices), len(vertices)))
        return graph, vertices.astype(np.int64)

    def _vertex_id(self, value) -> int:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
                or not 0 <= value < self.n_points:
            raise SurfaceError(f"a vertex id is a whole number in 0..{self.n_points - 1}, got {_shown(value)}")
        return int(value)

    def _length_graph(self, rows, cols, n, remap=None) -> scipy.sparse.csr_matrix:
        lengths = np.linalg.norm(self.points[rows] - self.points[cols], axis=1)
        # Zero-length edges would read as "no edge" in a sparse matrix.
        lengths = np.maximum(lengths, 1e-12 * max(self.diagonal, 1e-300))
        if remap is not None:
            rows, cols = remap[rows], remap[cols]
        graph = scipy.sparse.coo_matrix((lengths, (rows, cols)), shape=(n, n)).tocsr()
        return graph.maximum(graph.T).tocsr()

    @property
    def edge_graph(self) -> scipy.sparse.csr_matrix:
        """Symmetric sparse matrix of mesh edge lengths (built once)."""
        if self._edge_graph is None:
            t = self.triangles
            rows = np.concatenate([t[:, 0], t[:, 1], t[:, 2]])
            cols = np.concatenate([t[:, 1], t[:, 2], t[:, 0]])
            self._edge_graph = self._length_graph(rows, cols, self.n_points)
        return self._edge_graph

    def __repr__(self) -> str:
        name = self.path.name if self.path else "in memory"
        return f"Surface({name}, {self.n_points} points, {self.n_triangles} triangles)"
