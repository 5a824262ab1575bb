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

__all__ = ["Surface", "SurfaceError", "ClosestPoints", "RayHits", "file_sha256"]


class SurfaceError(ValueError):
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


def _spatial_chunks(centroids: np.ndarray, size: int) -> list[np.ndarray]:
    """Triangle ids split by median cuts along the longest axis into groups of at most ``size``."""
    out, todo = [], [np.arange(len(centroids))]
    while todo:
        ids = todo.pop()
        if len(ids) <= size:
            out.append(np.sort(ids))
            continue
        part = centroids[ids]
        axis = int(np.argmax(part.max(axis=0) - part.min(axis=0)))
        half = len(ids) // 2
        order = np.argpartition(part[:, axis], half)
        todo += [ids[order[half:]], ids[order[:half]]]
    return out


def _group_by(keys: np.ndarray):
    """``(key, positions)`` for every distinct key, positions in increasing order."""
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

    A big surface gets one tree per spatial chunk of triangles (see
    :data:`SINGLE_STRUCTURE_MAX`).  A query first asks the chunk of its
    nearest mesh vertex, which almost always holds the answer; then only the
    chunks whose bounding box is nearer than that answer.  So a batch of
    queries costs a few tree calls, not one per chunk.  Among equally near
    triangles the first chunk asked wins; the closest point on a given
    triangle is what one tree gives.
    """

    def __init__(self, points: np.ndarray, triangles: np.ndarray, chunks, vertex_tree=None) -> None:
        import igl

        self._points = points
        self._triangles = triangles
        self._vertex_tree = vertex_tree
        _LIVE_IGL_QUERIES.add(self)
        if chunks is None:
            self._tree = igl.AABB()
            self._tree.init(points, triangles)
            self._chunks = None
            return
        self._tree = None
        self._chunks = []
        lows, highs = [], []
        self._vertex_chunk = np.zeros(len(points), dtype=np.int64)
        for k, ids in enumerate(chunks):
            sub = np.ascontiguousarray(triangles[ids])
            corners = points[sub.ravel()]
            self._vertex_chunk[sub.ravel()] = k
            tree = igl.AABB()
            tree.init(points, sub)  # holds the GIL, but briefly
            self._chunks.append((ids, sub, tree))
            lows.append(corners.min(axis=0))
            highs.append(corners.max(axis=0))
        self._lows, self._highs = np.array(lows), np.array(highs)

    def closest(self, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._chunks is None:
            squared, faces, closest = self._tree.squared_distance(self._points, self._triangles, queries)
            return closest, faces.astype(np.int64), np.sqrt(np.maximum(squared, 0.0))
        n = len(queries)
        best = np.full(n, np.inf)
        faces = np.zeros(n, dtype=np.int64)
        closest = np.array(queries, dtype=np.float64)
        _, nearest = self._vertex_tree().query(queries)
        home = self._vertex_chunk[nearest]
        for chunk, ask in _group_by(home):
            self._ask(chunk, ask, queries, best, faces, closest)
        # Other chunks can only do better where their box is nearer than the
        # answer so far (in blocks, so that the query-by-chunk table stays small).
        block = max(1, (1 << 18) // len(self._chunks))
        pairs_q, pairs_c = [], []
        for start in range(0, n, block):
            q = queries[start:start + block, None, :]
            gap = np.maximum(np.maximum(self._lows[None] - q, q - self._highs[None]), 0.0)
            near = np.einsum("qcd,qcd->qc", gap, gap) < best[start:start + block, None]
            near[np.arange(len(near)), home[start:start + block]] = False
            rows, cols = np.nonzero(near)
            pairs_q.append(rows + start)
            pairs_c.append(cols)
        pairs_q, pairs_c = np.concatenate(pairs_q), np.concatenate(pairs_c)
        for chunk, where in _group_by(pairs_c):
            self._ask(chunk, pairs_q[where], queries, best, faces, closest)
        return closest, faces, np.sqrt(np.maximum(best, 0.0))

    def _ask(self, chunk, ask, queries, best, faces, closest) -> None:
        ids, sub, tree = self._chunks[chunk]
        squared, found, points = tree.squared_distance(self._points, sub, queries[ask])
        better = squared < best[ask]
        ask = ask[better]
        best[ask] = squared[better]
        faces[ask] = ids[found[better]]
        closest[ask] = points[better]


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
    """First hits of rays: Embree finds candidates, a double-precision watertight test decides.

    Embree (through ``embreex``) works in single precision, and even in its
    robust mode it lets a ray through a mesh vertex or edge slip between the
    triangles there now and then (then it reports a far-side hit or none).
    So every ray is cast with four parallel neighbours :data:`PROBE_OFFSET`
    away, which land inside the triangles around such a vertex or edge; the
    triangles sharing a vertex with any triangle they hit are the candidates,
    and :func:`watertight_ray_triangle` on the ray itself, in double
    precision, picks the nearest.  Rays are started where they enter the
    surface's bounding box and Embree sees coordinates centred and scaled to
    it, so that single precision is spent on the surface's own extent.
    """

    #: Rounds of casting on from a candidate that the exact test refused.
    ROUNDS = 4

    def __init__(self, points: np.ndarray, triangles: np.ndarray, chunks) -> None:
        from embreex import mesh_construction, rtcore_scene

        self._points = points
        self._triangles = triangles
        low, high = points.min(axis=0), points.max(axis=0)
        self._low, self._high = low, high
        self._centre = 0.5 * (low + high)
        diagonal = float(np.linalg.norm(high - low))
        self._scale = 0.5 * diagonal if diagonal > 0 else 1.0
        self._offset = PROBE_OFFSET * (diagonal if diagonal > 0 else 1.0)
        local = ((points - self._centre) / self._scale).astype(np.float32)
        self._scenes = []
        for ids in [np.arange(len(triangles))] if chunks is None else chunks:
            used, compact = np.unique(triangles[ids], return_inverse=True)
            scene = rtcore_scene.EmbreeScene(robust=True)
            mesh_construction.TriangleMesh(scene, local[used], compact.reshape(-1, 3).astype(np.int32))
            # The first run builds the scene's tree: here (in the loading
            # thread, a chunk at a time) rather than on the first click.
            scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
            self._scenes.append((ids, scene))
        # Triangles around each vertex, for the candidates' neighbourhoods.
        corners = triangles.ravel()
        self._ring_order = np.argsort(corners, kind="stable") // 3
        self._ring_start = np.concatenate([[0], np.cumsum(np.bincount(corners, minlength=len(points)))])

    def _embree_first(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Embree's nearest triangle and ray parameter for every ray (-1 and inf for none)."""
        local_origins = ((origins - self._centre) / self._scale).astype(np.float32)
        local_directions = directions.astype(np.float32)
        best = np.full(len(origins), np.inf)
        faces = np.full(len(origins), -1, dtype=np.int64)
        for ids, scene in self._scenes:
            answer = scene.run(local_origins, local_directions, output=1)
            found = answer["primID"] >= 0
            t = np.where(found, answer["tfar"].astype(np.float64) * self._scale, np.inf)
            nearer = t < best
            best[nearer] = t[nearer]
            faces[nearer] = ids[answer["primID"][nearer]]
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

    def first_hits(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = len(origins)
        faces = np.full(n, -1, dtype=np.int64)
        distances = np.full(n, np.inf)
        # Where each ray enters the (slightly padded) bounding box, if it does.
        pad = 2 * self._offset + 1e-9 * self._scale
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse = 1.0 / directions
            t1 = (self._low - pad - origins) * inverse
            t2 = (self._high + pad - origins) * inverse
        t1 = np.where(np.isnan(t1), -np.inf, t1)  # a ray parallel to a slab, inside it
        t2 = np.where(np.isnan(t2), np.inf, t2)
        enter = np.minimum(t1, t2).max(axis=1)
        leave = np.maximum(t1, t2).min(axis=1)
        todo = np.flatnonzero((enter <= leave) & (leave >= 0))
        start = np.maximum(enter[todo], 0.0)
        # Two unit vectors across each ray, for its four neighbours.
        d = directions[todo]
        helper = np.where((np.abs(d[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        across = np.cross(d, helper)
        across /= np.linalg.norm(across, axis=1)[:, None]
        across = [across, np.cross(d, across)]
        offsets = [self._offset * sign * axis for axis in across for sign in (1.0, -1.0)]
        for _ in range(self.ROUNDS):
            if len(todo) == 0:
                break
            o, d = origins[todo], directions[todo]
            base = o + start[:, None] * d
            probe_origins = np.concatenate([base] + [base + offset for offset in offsets])
            probe_faces, probe_t = self._embree_first(probe_origins, np.tile(d, (5, 1)))
            owners = np.tile(np.arange(len(todo)), 5)
            seen = probe_faces >= 0
            if not seen.any():
                break
            owner, candidate = self._ring(probe_faces[seen], owners[seen])
            t = watertight_ray_triangle(o[owner], d[owner], *(self._points[self._triangles[candidate, k]]
                                                                for k in range(3)))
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
            retry = np.zeros(len(todo), dtype=bool)
            retry[owners[seen]] = True
            retry[done] = False
            nearest = np.full(len(todo), np.inf)
            np.minimum.at(nearest, owners[seen], probe_t[seen])
            start = np.where(retry, start + nearest + pad, start)
            keep = retry & (start <= leave[todo])
            todo, start = todo[keep], start[keep]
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
        self._triangle_tree = None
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
        picking) and the first side traced (vertex tree and edge graph) do not
        pay for it.  Each structure is otherwise built on the first query
        that needs it, and only that one.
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
                self._queries = _IglQueries(self.points, self.triangles, self._chunks, self._ensure_vertex_tree)
                return
            except ImportError:
                if self._backend_name == "igl":
                    raise
        self._queries = _VtkQueries(self.to_polydata())

    def _ensure_ray_queries(self) -> _EmbreeRays:
        if self._ray_queries is None:
            self._ray_queries = _EmbreeRays(self.points, self.triangles, self._chunks)
        return self._ray_queries

    @functools.cached_property
    def _chunks(self) -> list[np.ndarray] | None:
        """Triangle ids of each spatial chunk of a big surface, or ``None`` below :data:`SINGLE_STRUCTURE_MAX`."""
        if self.n_triangles <= SINGLE_STRUCTURE_MAX:
            return None
        t = self.triangles
        centroids = self.points[t[:, 0]] + self.points[t[:, 1]] + self.points[t[:, 2]]
        return _spatial_chunks(centroids, CHUNK_TRIANGLES)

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

    def _ensure_triangle_tree(self):
        """KD-tree of triangle centroids and the largest centroid-to-corner distance."""
        if self._triangle_tree is None:
            corners = self.points[self.triangles]
            centroids = corners.mean(axis=1)
            reach = float(np.linalg.norm(corners - centroids[:, None], axis=2).max())
            self._triangle_tree = (cKDTree(centroids), reach)
        return self._triangle_tree

    def project_along(self, queries, directions, max_distance) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Move points onto the surface along given lines instead of to the closest point.

        Each query moves along the line through it with its direction (either
        way) to the nearest surface point where the surface faces that
        direction (the triangle's normal and the direction make an angle under
        about 84 degrees), no farther than ``max_distance``.  Near a crease
        this spreads points over both faces where closest points would pile
        them up on the crease.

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
        reach = np.where(lengths > 0, reach, 0.0)
        points, triangles = queries.copy(), np.full(n, -1, dtype=np.int64)
        if n == 0:
            return points, triangles, np.zeros(0, dtype=bool)
        tree, triangle_reach = self._ensure_triangle_tree()
        candidates = tree.query_ball_point(queries, reach + triangle_reach)
        counts = np.fromiter((len(c) for c in candidates), dtype=np.int64, count=n)
        if counts.sum() == 0:
            return points, triangles, np.zeros(n, dtype=bool)
        faces = np.fromiter((f for c in candidates for f in c), dtype=np.int64, count=int(counts.sum()))
        owners = np.repeat(np.arange(n), counts)
        d = unit[owners]
        facing = (self._face_normals[faces] * d).sum(axis=1) > 0.1
        faces, owners, d = faces[facing], owners[facing], d[facing]
        # Moeller-Trumbore, on the whole line through the query.
        a, b, c = (self.points[self.triangles[faces, k]] for k in range(3))
        e1, e2 = b - a, c - a
        p = np.cross(d, e2)
        det = (e1 * p).sum(axis=1)
        ok = np.abs(det) > 1e-300
        inverse = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = queries[owners] - a
        u = (s * p).sum(axis=1) * inverse
        q = np.cross(s, e1)
        v = (d * q).sum(axis=1) * inverse
        t = (e2 * q).sum(axis=1) * inverse
        tolerance = 1e-9
        hit = ok & (u >= -tolerance) & (v >= -tolerance) & (u + v <= 1 + tolerance) & (np.abs(t) <= reach[owners])
        if not hit.any():
            return points, triangles, np.zeros(n, dtype=bool)
        faces, owners, u, v, t = faces[hit], owners[hit], u[hit], v[hit], t[hit]
        # Nearest hit of every query along its line.
        order = np.lexsort((np.abs(t), owners))
        first = order[np.r_[True, owners[order][1:] != owners[order][:-1]]]
        owner, face = owners[first], faces[first]
        u, v = np.clip(u[first], 0.0, 1.0), np.clip(v[first], 0.0, 1.0)
        total = u + v
        scale = np.where(total > 1.0, 1.0 / np.where(total > 1.0, total, 1.0), 1.0)
        u, v = u * scale, v * scale
        corners = self.points[self.triangles[face]]
        points[owner] = corners[:, 0] + u[:, None] * (corners[:, 1] - corners[:, 0]) \
            + v[:, None] * (corners[:, 2] - corners[:, 0])
        triangles[owner] = face
        found = np.zeros(n, dtype=bool)
        found[owner] = True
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
        vertices = np.union1d(ball[inside], [a, b])
        graph = self.edge_graph[vertices][:, vertices].tocsr()
        return graph, vertices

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
