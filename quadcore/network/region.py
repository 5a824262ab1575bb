"""The part of the surface a patch covers, and its map onto the patch's reference polygon.

A patch's sides form a closed loop of :class:`~quadcore.curves.SurfacePath`
curves on the surface.  :func:`patch_region` cuts the surface open along that
loop and keeps what lies on its left (the loop runs counter-clockwise about
the surface normal): the triangles the loop crosses are split along it, and
the triangles inside are found by a walk from the loop that never crosses it.

The per-triangle work is compiled loops (:mod:`~quadcore.network.compiled`):
a live corner drag re-cuts a few regions of some thousand triangles each,
and written as array code each step cost a few dozen numpy calls, whose
price per call was most of an edit.  A triangle that the loop crosses once
(in through one edge and out through another, or from a corner to the
opposite edge, nearly every crossed triangle) or passes through at a patch
corner is split in one loop over the touched triangles; only the few that
the loop crosses twice are split one by one, in Python.  The walk, the
numbering, the edges' twins and the mean-value system are a loop each.  No
loop sorts or searches (lookups go through the mesh-sized scratch or a
table the region's size), and each keeps the array code's order of faces
and of summing, so the regions are the same to the last bit.  So the cost
grows with the region's triangles (the walk and the map) plus the loop's
length in triangles, and not with the surface.

The region is then mapped one-to-one onto the reference polygon: its boundary
by arc length (side i onto polygon side i, corner i onto polygon corner i),
its inside by Floater's mean-value coordinates.  Their weights are positive,
so for a convex polygon the map is a bijection (Floater 2003): a point of the
polygon has exactly one point of the region, and the patch's planar layout
carried through the inverse map cannot land on another sheet of the surface
(the other wall of a thin part, a neighbouring finger), wherever that sheet
is.  Nothing about the map depends on the number of sides.

Open boundaries of the surface inside the loop (holes of a scan) are closed
for the map by a fan of triangles around each hole's centroid, and the region
says so (:attr:`PatchRegion.holes`); points that the map puts over a hole
lie on that fan, off the surface.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import scipy.linalg.lapack
import scipy.sparse.linalg

from .compiled import kernel
from .connectivity import connectivity, distinct, gather_rows, walk_tables
from ..errors import QuadcoreError

__all__ = ["RegionError", "PatchRegion", "patch_region"]

#: Barycentric coordinates down to minus this count as inside a face when locating points in the polygon.
INSIDE = 1e-9
#: Steps a point may walk from face to face towards its new position before the grid is asked instead.
WALK_STEPS = 6
#: Points without a hint, fewer than this fraction of a region's faces, are
#: located by walks instead of the bucket grid (whose making costs more than
#: the walks then): the first from the face of the nearest centroid, each
#: next from the face the one before it reached (a patch's layout lists its
#: vertices row by row, so that is a step or two away).
SEEDED_FRACTION = 0.1


class RegionError(QuadcoreError):
    """The sides of a patch do not enclose a disk of the surface."""


@dataclass(eq=False)
class PatchRegion:
    """The surface under one patch, mapped onto its reference polygon.

    Attributes
    ----------
    points : ndarray of shape (n, 3)
        Vertices of the cut region (surface vertices and points of the loop).
    faces : ndarray of shape (f, 3)
        Counter-clockwise about the surface normal.
    parents : ndarray of shape (f,)
        The surface triangle each face lies in (for a face of a hole's fan,
        the surface triangle along the hole's edge).
    uv : ndarray of shape (n, 2)
        Every vertex's image in the reference polygon.
    holes : int
        Open boundaries of the surface inside the loop (closed by fans).
    n_surface_faces : int
        Faces ``0 .. n_surface_faces - 1`` lie on the surface; the rest are fans.
    n_cut_faces : int
        Faces ``0 .. n_cut_faces - 1`` are pieces of the surface triangles the
        loop touches (split along it); the others up to ``n_surface_faces`` are
        whole surface triangles, each its own parent once.
    """

    points: np.ndarray
    faces: np.ndarray
    parents: np.ndarray
    uv: np.ndarray
    holes: int
    n_surface_faces: int
    n_cut_faces: int = 0
    # Built on first use by locate() and space_to_plane(): the bucket grid, a
    # search tree of the faces' centroids in the polygon, the faces across
    # each face's edges, the edges on the polygon's boundary, each face's map
    # from space to the plane (and which are made), each face's inverse
    # affine map from the plane to barycentric coordinates.
    _grid: tuple | None = field(default=None, init=False, repr=False)
    _across: np.ndarray | None = field(default=None, init=False, repr=False)
    _rim: np.ndarray | None = field(default=None, init=False, repr=False)
    _to_plane: np.ndarray | None = field(default=None, init=False, repr=False)
    _known: np.ndarray | None = field(default=None, init=False, repr=False)
    _affine: tuple | None = field(default=None, init=False, repr=False)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def space_to_plane(self, faces: np.ndarray) -> np.ndarray:
        """The linear part of the map from space to the polygon on each given face, (k, 2, 3).

        ``M @ d`` is the displacement in the polygon of a displacement ``d``
        in space (its component off the face's plane is ignored).
        """
        if self._to_plane is None:
            self._to_plane = np.zeros((len(self.faces), 2, 3))
            self._known = np.zeros(len(self.faces), dtype=bool)
        faces = np.asarray(faces, dtype=np.int64)
        todo = distinct(faces[~self._known[faces]])
        if len(todo):
            p = self.points[self.faces[todo]]
            q = self.uv[self.faces[todo]]
            edges = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)  # (k, 3, 2)
            images = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]], axis=2)  # (k, 2, 2)
            gram = np.einsum("fki,fkj->fij", edges, edges)
            det = gram[:, 0, 0] * gram[:, 1, 1] - gram[:, 0, 1] ** 2
            safe = np.where(np.abs(det) > 0, det, 1.0)
            inverse = np.stack([np.stack([gram[:, 1, 1], -gram[:, 0, 1]], axis=1),
                                np.stack([-gram[:, 1, 0], gram[:, 0, 0]], axis=1)], axis=1) / safe[:, None, None]
            inverse[np.abs(det) == 0] = 0.0
            self._to_plane[todo] = np.einsum("fij,fjk,flk->fil", images, inverse, edges)
            self._known[todo] = True
        return self._to_plane[faces]

    # ------------------------------------------------------------- locating
    def _build_grid(self) -> tuple:
        """Bucket the faces by a uniform grid over the polygon."""
        low = self.uv.min(axis=0)
        high = self.uv.max(axis=0)
        # About two cells per face: a cell then holds two or three candidates.
        cells = max(1, int(np.sqrt(2.0 * len(self.faces))))
        size = np.maximum((high - low) / cells, 1e-300)
        corners = self.uv[self.faces]
        first = np.clip(((corners.min(axis=1) - low) / size).astype(np.int64), 0, cells - 1)
        last = np.clip(((corners.max(axis=1) - low) / size).astype(np.int64), 0, cells - 1)
        spans = last - first + 1
        counts = spans[:, 0] * spans[:, 1]
        owner = np.repeat(np.arange(len(self.faces)), counts)
        offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        width = spans[owner, 0]
        cell = (first[owner, 1] + offset // width) * cells + first[owner, 0] + offset % width
        order = np.argsort(cell, kind="stable")
        offsets = np.concatenate(([0], np.cumsum(np.bincount(cell, minlength=cells * cells))))
        return low, size, cells, offsets, owner[order]

    def _build_across(self) -> np.ndarray:
        """The face across edge j (corner j to j + 1) of every face, -1 on the boundary."""
        twins, _ = _twins(self.faces, len(self.uv))
        return np.where(twins >= 0, twins // 3, -1).reshape(-1, 3)

    def _barycentric(self, uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
        """Barycentric coordinates of polygon points in the given faces (inverse maps kept from first use)."""
        ox, oy, a, b, c, d = self._inverse_maps()
        dx = uv[:, 0] - ox[faces]
        dy = uv[:, 1] - oy[faces]
        s = a[faces] * dx + b[faces] * dy
        t = c[faces] * dx + d[faces] * dy
        out = np.empty((len(s), 3))
        out[:, 0], out[:, 1], out[:, 2] = 1.0 - s - t, s, t
        return out

    def _inverse_maps(self) -> tuple:
        """Each face's map from the polygon to its (s, t): the origin's coordinates and the inverse's rows."""
        if self._affine is None:
            corners = self.uv[self.faces]
            origin = corners[:, 0]
            e1, e2 = corners[:, 1] - origin, corners[:, 2] - origin
            det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
            # Rows of the inverse of [e1 e2], so that (s, t) = rows @ (p - origin);
            # a degenerate face gets NaN and never holds a point.
            with np.errstate(invalid="ignore", divide="ignore"):
                inverse = 1.0 / det
                self._affine = (origin[:, 0].copy(), origin[:, 1].copy(), e2[:, 1] * inverse, -e2[:, 0] * inverse,
                                -e1[:, 1] * inverse, e1[:, 0] * inverse)
        return self._affine

    def locate(self, uv: np.ndarray, hint: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The face of the region under each point of the polygon, and the point's barycentric coordinates there.

        Parameters
        ----------
        uv : ndarray of shape (n, 2)
        hint : ndarray of shape (n,), optional
            A face near each point (where it was before a small move): the
            search walks from there, and asks the bucket grid only for points
            it does not reach in a few steps.  Without one, a few points
            (fewer than :data:`SEEDED_FRACTION` of the faces, as a patch's
            layout on a fine surface) walk one after another, each from the
            face the one before reached, so that no grid over the whole
            region is built for them.

        Returns
        -------
        faces : ndarray of shape (n,)
        bary : ndarray of shape (n, 3)
            A point outside the polygon gets the nearest point of the
            polygon's boundary.
        """
        uv = np.asarray(uv, dtype=np.float64)
        n = len(uv)
        faces = np.full(n, -1, dtype=np.int64)
        bary = np.zeros((n, 3))
        todo = np.arange(n)
        walk = None
        if hint is not None and n:
            walk = np.asarray(hint, dtype=np.int64), WALK_STEPS
        elif self._grid is None and 0 < n <= SEEDED_FRACTION * len(self.faces):
            # (A walk across the polygon visits fewer faces than it has; the cap is for a walk that circles.)
            walk = np.full(n, -1, dtype=np.int64), len(self.faces)
        if walk is not None:
            if self._across is None:
                self._across = self._build_across()
            _walk_to_faces(uv, walk[0], self.uv, self.faces, self._across, walk[1], INSIDE, faces, bary)
            todo = np.flatnonzero(faces < 0)
        if len(todo):
            found, found_bary = self._locate_by_grid(uv[todo])
            faces[todo], bary[todo] = found, found_bary
        bary = np.clip(bary, 0.0, None)
        bary /= np.maximum(bary.sum(axis=1, keepdims=True), 1e-300)
        return faces, bary

    def _locate_by_grid(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._grid is None:
            self._grid = self._build_grid()
        low, size, cells, offsets, cell_faces = self._grid
        cell = np.clip(((uv - low) / size).astype(np.int64), 0, cells - 1)
        candidate, owner = gather_rows(offsets, cell_faces, cell[:, 1] * cells + cell[:, 0])
        faces, bary, score = _best_candidates(self._barycentric(uv[owner], candidate), candidate, owner, len(uv))
        outside = score < -INSIDE
        if outside.any():
            # Outside the polygon (or in a cell no face reaches): the nearest
            # point of the polygon's boundary, on the face along it.
            if self._rim is None:
                if self._across is None:
                    self._across = self._build_across()
                self._rim = np.argwhere(self._across < 0)  # (face, edge) pairs
            far = np.flatnonzero(outside)
            rim_faces, rim_edges = self._rim[:, 0], self._rim[:, 1]
            a = self.uv[self.faces[rim_faces, rim_edges]]
            b = self.uv[self.faces[rim_faces, (rim_edges + 1) % 3]]
            d = b - a
            relative = uv[far, None, :] - a[None]
            t = np.clip((relative * d[None]).sum(axis=2) / np.maximum((d * d).sum(axis=1), 1e-300)[None], 0.0, 1.0)
            gap = ((relative - t[..., None] * d[None]) ** 2).sum(axis=2)
            nearest = gap.argmin(axis=1)
            t = t[np.arange(len(far)), nearest]
            faces[far] = rim_faces[nearest]
            bary[far] = 0.0
            bary[far, rim_edges[nearest]] = 1.0 - t
            bary[far, (rim_edges[nearest] + 1) % 3] = t
        return faces, bary

    def evaluate(self, faces: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """Points in space at barycentric coordinates of region faces."""
        return np.einsum("nk,nkd->nd", bary, self.points[self.faces[faces]])


@kernel
def _walk_to_faces(uv, hint, corners_uv, faces_of, across, steps, inside, faces, bary):
    """Walk each point from its hint face, at most ``steps`` faces, to the face holding it (``faces`` and
    ``bary`` are written where one is reached; the others stay -1, for the bucket grid).

    A hint of -1 walks from the face the point before reached (the first such point, from the face whose
    centroid is nearest).  Each step crosses the edge facing the corner whose barycentric coordinate is
    the most negative (the first such, and a NaN before any number, as numpy's argmin picks); a face
    degenerate in the polygon (NaN coordinates) holds no point.  A face's inverse map is worked out as it
    is visited, with the arithmetic of :meth:`PatchRegion._inverse_maps` (a walk visits a few dozen of a
    region's thousands of faces).  Compiled: numpy took ten calls a step for a patch's few dozen points,
    three times per smoothing round.
    """
    reached = -1
    for i in range(uv.shape[0]):
        current = hint[i]
        if current < 0:
            if reached < 0:
                closest = np.inf
                for f in range(faces_of.shape[0]):
                    cx = (corners_uv[faces_of[f, 0], 0] + corners_uv[faces_of[f, 1], 0]
                          + corners_uv[faces_of[f, 2], 0]) / 3.0 - uv[i, 0]
                    cy = (corners_uv[faces_of[f, 0], 1] + corners_uv[faces_of[f, 1], 1]
                          + corners_uv[faces_of[f, 2], 1]) / 3.0 - uv[i, 1]
                    if cx * cx + cy * cy < closest:
                        closest, reached = cx * cx + cy * cy, f
            current = reached
        for _ in range(steps):
            u0, u1, u2 = faces_of[current, 0], faces_of[current, 1], faces_of[current, 2]
            ox, oy = corners_uv[u0, 0], corners_uv[u0, 1]
            e1x, e1y = corners_uv[u1, 0] - ox, corners_uv[u1, 1] - oy
            e2x, e2y = corners_uv[u2, 0] - ox, corners_uv[u2, 1] - oy
            det = e1x * e2y - e1y * e2x
            # (numpy's 1 / 0 is an infinity of the zero's sign; a compiled division would raise.)
            inverse = 1.0 / det if det != 0.0 else np.copysign(np.inf, det)
            a, b, c, d = e2y * inverse, -e2x * inverse, -e1y * inverse, e1x * inverse
            dx = uv[i, 0] - ox
            dy = uv[i, 1] - oy
            s = a * dx + b * dy
            t = c * dx + d * dy
            first = 1.0 - s - t
            worst, value = 0, first
            if first == first:
                if s < value or s != s:
                    worst, value = 1, s
                if value == value and (t < value or t != t):
                    worst, value = 2, t
            if value >= -inside:
                faces[i] = current
                bary[i, 0], bary[i, 1], bary[i, 2] = first, s, t
                reached = current
                break
            following = across[current, (worst + 1) % 3]
            if following < 0:
                break
            current = following


def _best_candidates(bary: np.ndarray, candidate: np.ndarray, owner: np.ndarray, n: int):
    """For each of n points, the candidate face nearest to containing it (highest smallest barycentric coordinate).

    ``bary`` holds each candidate's coordinates; candidates come grouped by point (``owner`` non-decreasing).
    """
    faces = np.full(n, -1, dtype=np.int64)
    result = np.zeros((n, 3))
    score = np.full(n, -np.inf)
    if not len(candidate):
        return faces, result, score
    s = bary.min(axis=1)
    s = np.where(np.isfinite(s), s, -np.inf)
    new_group = np.concatenate(([True], owner[1:] != owner[:-1]))
    best = np.maximum.reduceat(s, np.flatnonzero(new_group))
    hits = np.flatnonzero(s == best[np.cumsum(new_group) - 1])
    first = hits[np.concatenate(([True], owner[hits][1:] != owner[hits][:-1]))]
    faces[owner[first]] = candidate[first]
    result[owner[first]] = bary[first]
    score[owner[first]] = s[first]
    return faces, result, score


# ------------------------------------------------------------ cutting the loop in
class _Loop:
    """The loop's points as vertices of the cut mesh (surface vertices keep their ids, others are numbered after them).

    Attributes
    ----------
    ids : ndarray of shape (m,)
        Cut-mesh vertex of each loop point, in loop order.
    supports : ndarray of shape (m, 3)
        As in :class:`~quadcore.curves.SurfacePath`.
    hosts : ndarray of shape (m,)
        A surface triangle holding the segment from point k to point k + 1.
    sides, arcs : ndarray of shape (m,)
        The patch side each point is on, and its arc length along it (0 to 1).
    extra_points : ndarray of shape (k, 3)
        Positions of the new vertices ``n_points .. n_points + k - 1``.
    """

    def __init__(self, surface, paths):
        self.surface = surface
        n_points = surface.n_points
        # Every side's points at once (a side's last point is the next one's first, kept once).
        points = np.concatenate([path.points for path in paths])
        lengths = np.array([len(path.points) for path in paths])
        ends = np.cumsum(lengths)
        first = np.ones(len(points), dtype=bool)
        first[ends - 1] = False  # rows of points that begin a segment of their side
        offset = points[1:] - points[:-1]
        self.positions = points[first]
        self.supports = np.concatenate([path.supports for path in paths])[first].astype(np.int64)
        self.hosts = np.concatenate([np.asarray(path.segment_faces, dtype=np.int64) for path in paths])
        self.sides = np.repeat(np.arange(len(paths)), lengths - 1)
        # (np.linalg.norm's own sum of squares; the arcs summed along each side as np.cumsum sums.)
        self.arcs = _side_arcs(np.sqrt((offset * offset).sum(axis=1)), lengths)
        self.n_support = (self.supports >= 0).sum(axis=1)
        new = self.n_support > 1
        self.ids = self.supports[:, 0].copy()
        self.ids[new] = n_points + np.arange(int(new.sum()))
        self.extra_points = self.positions[new]
        touching = RegionError("the patch's sides touch or cross each other; move its corners so that its sides "
                               "only meet at its corners")
        on_vertices = self.ids[~new]
        if len(distinct(on_vertices)) != len(on_vertices):
            raise touching
        if new.any():
            keys = np.hstack([self.supports[new], self.extra_points.view(np.int64)])
            ordered = keys[np.lexsort(keys.T)]
            if (ordered[1:] == ordered[:-1]).all(axis=1).any():
                raise touching
        self.n_vertices = n_points + len(self.extra_points)

    def __len__(self) -> int:
        return len(self.ids)

    def point_array(self, vertices: np.ndarray) -> np.ndarray:
        """Positions of cut-mesh vertices."""
        vertices = np.asarray(vertices, dtype=np.int64)
        n = self.surface.n_points
        out = np.empty(vertices.shape + (3,))
        original = vertices < n
        out[original] = self.surface.points[vertices[original]]
        out[~original] = self.extra_points[vertices[~original] - n]
        return out

    def coordinates(self, vertex: int) -> tuple:
        """Position of a vertex of the cut mesh as three floats."""
        n = self.surface.n_points
        point = self.surface.points[vertex] if vertex < n else self.extra_points[vertex - n]
        return tuple(point.tolist())


@kernel
def _side_arcs(steps, lengths):
    """Each segment start's arc length along its side over the side's length (1 for a side of no length).

    ``steps`` are the lengths of the segments between consecutive points of the sides' points joined
    end to end (so one step between each side's last point and the next side's first is skipped);
    ``lengths`` the points per side.
    """
    out = np.empty(int(lengths.sum()) - lengths.shape[0])
    row, at = 0, 0
    for side in range(lengths.shape[0]):
        count = lengths[side] - 1
        total = 0.0
        for k in range(count):
            out[row + k] = total
            total += steps[at + k]
        scale = total if total > 0 else 1.0
        for k in range(count):
            out[row + k] = out[row + k] / scale
        row += count
        at += count + 1
    return out


@dataclass
class _Band:
    """The surface triangles the loop touches, split along it."""

    touched: np.ndarray  # increasing surface face ids
    pieces: np.ndarray  # (p, 3) cut-mesh vertex ids, counter-clockwise like their face
    parents: np.ndarray  # (p,) surface face of each piece
    segments: np.ndarray  # (m, 2) the loop's directed segments as cut-mesh vertex ids


def _cut_band(surface, topology, loop: _Loop) -> _Band:
    """Split every surface triangle the loop touches along the loop."""
    offsets, face_ids = topology.vertex_face_table
    status, segments, chords, on_edge, edge_t, in_face, in_face_faces, wrong, by_edge = _band_outline(
        loop.ids, loop.supports, loop.hosts, loop.n_support, loop.positions, surface.points, surface.triangles,
        offsets, face_ids)
    if status:
        raise RegionError("a side of the patch leaves the surface between two of its points; trace it again")
    chord_faces = loop.hosts[chords]
    edge_ends = loop.supports[on_edge, :2]
    for k in np.flatnonzero(wrong):
        # A patch corner whose segment runs in a neighbouring triangle (rare): the triangle holding it.
        in_face_faces[k] = topology.face_with(loop.supports[in_face[k]])
    touched = distinct(np.concatenate([chord_faces, in_face_faces, by_edge]))
    with topology.scratch() as work:
        pieces, parents, rest, n_simple = _split_band(
            touched, surface.triangles, edge_ends, edge_t, loop.ids[on_edge], chord_faces, segments[chords],
            in_face_faces, loop.ids[in_face], surface.points, loop.extra_points, surface.face_normals,
            work.face_slots, work.vertex_marks, work.vertex_slots, work.stamp())
    if len(rest):
        extra, extra_parents = _cut_one_by_one(surface, loop, rest, on_edge, edge_ends, edge_t,
                                               in_face, in_face_faces, chords, chord_faces, segments)
        # The fans and these after the simple splits, together in the touched order (each face's own in order).
        tail_parents = np.concatenate([parents[n_simple:], extra_parents])
        order = np.argsort(tail_parents, kind="stable")
        pieces = np.vstack([pieces[:n_simple], np.vstack([pieces[n_simple:], extra])[order]])
        parents = np.concatenate([parents[:n_simple], tail_parents[order]])
    return _Band(touched, pieces, parents, segments)


@kernel
def _band_outline(ids, supports, hosts, n_support, positions, points, triangles, face_offsets, face_ids):
    """Where the loop runs through the surface's triangles: its segments, chords, points on edges and in faces.

    A segment whose two ends' supports span three vertices or fewer stays
    in one triangle: along an edge (two) or across a face (three: a chord);
    more, and the side leaves the surface.  A point supported by two
    vertices lies inside their edge (``t`` from the smaller end, as numpy
    sums ``(p - a) . (b - a) / |b - a|^2``: the three terms in order), by
    three inside a triangle (a patch corner), which the segment leaving it
    lies in unless ``wrong`` says otherwise.

    Parameters
    ----------
    ids, supports, hosts, n_support, positions
        As :class:`_Loop` holds them.
    points, triangles
        The surface's.
    face_offsets, face_ids
        :attr:`~quadcore.network.connectivity.Connectivity.vertex_face_table`.

    Returns
    -------
    status : int
        1 if a segment leaves the surface (nothing else is then made), else 0.
    segments : ndarray of shape (m, 2)
        The loop's directed segments as cut-mesh vertex ids.
    chords, on_edge, in_face : ndarray of int
        The segments across a face; the points inside an edge; the points inside a face.
    edge_t : ndarray of float
        Where along its edge each point of ``on_edge`` lies.
    in_face_faces : ndarray of int
        The host of each point of ``in_face``; ``wrong`` where its corners are not the point's supports.
    by_edge : ndarray of int
        Every face along an edge holding a loop point or a segment (with repeats).
    """
    m = len(ids)
    segments = np.empty((m, 2), dtype=np.int64)
    ends = np.empty((m, 2), dtype=np.int64)
    union = np.empty(m, dtype=np.int64)
    both = np.empty(6, dtype=np.int64)
    big = 9223372036854775807  # larger than any vertex id
    for k in range(m):
        after = (k + 1) % m
        segments[k, 0], segments[k, 1] = ids[k], ids[after]
        # The distinct vertices of the two ends' supports: how many, the smallest and the largest.
        for j in range(3):
            both[j] = supports[k, j] if supports[k, j] >= 0 else big
            both[3 + j] = supports[after, j] if supports[after, j] >= 0 else big
        # (Sorts by hand here and below: a library sort costs seconds of compiling.)
        for j in range(1, 6):
            value = both[j]
            i = j
            while i > 0 and both[i - 1] > value:
                both[i] = both[i - 1]
                i -= 1
            both[i] = value
        count = 0
        for j in range(6):
            if both[j] != big and (j == 0 or both[j] != both[j - 1]):
                count += 1
        if count > 3:
            none = np.empty(0, dtype=np.int64)
            return 1, segments, none, none, np.empty(0), none, none, np.zeros(0, dtype=np.bool_), none
        union[k] = count
        last = 0
        for j in range(6):
            if both[j] != big:
                last = j
        ends[k, 0], ends[k, 1] = both[0], both[last]
    n_chords = 0
    n_on_edge = 0
    n_in_face = 0
    for k in range(m):
        n_chords += union[k] > 2
        n_on_edge += n_support[k] == 2
        n_in_face += n_support[k] == 3
    chords = np.empty(n_chords, dtype=np.int64)
    on_edge = np.empty(n_on_edge, dtype=np.int64)
    in_face = np.empty(n_in_face, dtype=np.int64)
    n_chords = n_on_edge = n_in_face = 0
    for k in range(m):
        if union[k] > 2:
            chords[n_chords] = k
            n_chords += 1
        if n_support[k] == 2:
            on_edge[n_on_edge] = k
            n_on_edge += 1
        elif n_support[k] == 3:
            in_face[n_in_face] = k
            n_in_face += 1
    edge_t = np.empty(len(on_edge))
    for i in range(len(on_edge)):
        k = on_edge[i]
        a, b = supports[k, 0], supports[k, 1]
        d0, d1, d2 = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1], points[b, 2] - points[a, 2]
        along = ((positions[k, 0] - points[a, 0]) * d0 + (positions[k, 1] - points[a, 1]) * d1
                 + (positions[k, 2] - points[a, 2]) * d2)
        squared = d0 * d0 + d1 * d1 + d2 * d2
        # np.maximum, NaN included; a compiled division by zero would raise.
        squared = squared if squared >= 1e-300 or squared != squared else 1e-300
        edge_t[i] = along / squared
    in_face_faces = np.empty(len(in_face), dtype=np.int64)
    wrong = np.zeros(len(in_face), dtype=np.bool_)
    for i in range(len(in_face)):
        in_face_faces[i] = hosts[in_face[i]]
        a, b, c = triangles[in_face_faces[i], 0], triangles[in_face_faces[i], 1], triangles[in_face_faces[i], 2]
        low, high = min(a, b, c), max(a, b, c)
        wrong[i] = (low != supports[in_face[i], 0] or a + b + c - low - high != supports[in_face[i], 1]
                    or high != supports[in_face[i], 2])
    # The faces along each edge holding a loop point, then along each segment that runs along an edge.
    n_edges = len(on_edge)
    for k in range(m):
        if union[k] == 2:
            n_edges += 1
    edges = np.empty((n_edges, 2), dtype=np.int64)
    for i in range(len(on_edge)):
        edges[i, 0], edges[i, 1] = supports[on_edge[i], 0], supports[on_edge[i], 1]
    i = len(on_edge)
    for k in range(m):
        if union[k] == 2:
            edges[i, 0], edges[i, 1] = ends[k, 0], ends[k, 1]
            i += 1
    count = 0
    for i in range(n_edges):
        count += face_offsets[edges[i, 0] + 1] - face_offsets[edges[i, 0]]
    by_edge = np.empty(count, dtype=np.int64)
    count = 0
    for i in range(n_edges):
        for c in range(face_offsets[edges[i, 0]], face_offsets[edges[i, 0] + 1]):
            face = face_ids[c]
            if triangles[face, 0] == edges[i, 1] or triangles[face, 1] == edges[i, 1] or \
                    triangles[face, 2] == edges[i, 1]:
                by_edge[count] = face
                count += 1
    return 0, segments, chords, on_edge, edge_t, in_face, in_face_faces, wrong, by_edge[:count].copy()


@kernel
def _split_band(touched, triangles, edge_ends, edge_t, edge_ids, chord_faces, chord_ends, in_face_faces,
                in_face_ids, points, extra_points, normals, face_slots, vertex_marks, vertex_slots, stamp):
    """Split the touched triangles that the loop crosses once or passes through at a patch corner; list the others.

    A triangle the loop does not cross stays whole.  One crossed once, in
    through one edge and out through another (a loop point inside each,
    one chord), becomes the corner triangle between the two points and a
    quadrilateral, split by the diagonal whose worse triangle is better
    (quality: twice the area along the face's normal over the longest edge
    squared; neither diagonal will do if both leave a triangle facing
    away).  One crossed from a corner to the opposite edge becomes two
    triangles.  One holding a patch corner that every chord through it
    ends at (the loop only passes through) becomes the fan from the corner
    over its rim (its corners and the loop points on its edges, in order
    along each edge): the triangle is convex, so the fan is valid.  Any
    other (several crossings, several points on an edge, a chord that does
    not join the points) is left to :func:`_cut_one_by_one`.

    The pieces come in this order, each kind in the touched triangles'
    order: whole triangles; the corner triangles, the quadrilaterals' first
    and their second halves; the corner-to-edge splits' first and second
    halves; the fans (the region's face order, and so its numbering,
    follows it; the ones left over go among the fans, in the touched order).

    Parameters
    ----------
    touched : ndarray of shape (t,)
        Surface faces the loop touches, increasing.
    triangles : ndarray of shape (n_faces, 3)
    edge_ends : ndarray of shape (e, 2)
        Each loop point inside an edge: the edge's ends, the smaller first.
    edge_t : ndarray of shape (e,)
        Where along its edge each lies (0 at the smaller end).
    edge_ids : ndarray of shape (e,)
        Each loop point inside an edge: its cut-mesh vertex id.
    chord_faces : ndarray of shape (c,)
        The face each chord (a loop segment across a face) crosses (a touched face).
    chord_ends : ndarray of shape (c, 2)
        Each chord's two cut-mesh vertex ids.
    in_face_faces, in_face_ids : ndarray of shape (k,)
        The face holding each loop point inside a face (a patch corner; a
        touched face), and the point's cut-mesh vertex id.
    points, extra_points : ndarray of shape (n_points, 3), (x, 3)
        The surface's vertices, and the loop's new vertices (ids from ``n_points`` on).
    normals : ndarray of shape (n_faces, 3)
        The surface's unit face normals.
    face_slots, vertex_marks, vertex_slots : ndarray of int64
        Mesh-sized scratch (:class:`~quadcore.network.connectivity.Scratch`);
        ``stamp`` is a number no earlier walk marked with.  Each touched
        face's number and each edge's chain of loop points are kept there,
        so that nothing is searched for (a compiled binary search costs
        tens of nanoseconds in mispredicted branches).

    Returns
    -------
    pieces : ndarray of shape (p, 3)
        Cut-mesh vertex ids, counter-clockwise like their face.
    parents : ndarray of shape (p,)
    rest : ndarray of int
        The touched faces left to split one by one, increasing.
    n_simple : int
        The pieces before the fans.
    """
    n_points = points.shape[0]

    def nan_max(a, b):
        # np.maximum: NaN wins.
        return a if a >= b or a != a else b

    def nan_min(a, b):
        return a if a <= b or a != a else b

    def coordinate(vertex, k):
        return points[vertex, k] if vertex < n_points else extra_points[vertex - n_points, k]

    n_touched = len(touched)
    for i in range(n_touched):
        face_slots[touched[i]] = i
    # Chords and patch corners per touched face (a chord's number matters only where it is alone).
    n_chords = np.zeros(n_touched, dtype=np.int64)
    chord_of = np.full(n_touched, -1, dtype=np.int64)  # the last; chained through the others
    chord_chain = np.empty(len(chord_faces), dtype=np.int64)
    for c in range(len(chord_faces)):
        i = face_slots[chord_faces[c]]
        n_chords[i] += 1
        chord_chain[c] = chord_of[i]
        chord_of[i] = c
    n_corners = np.zeros(n_touched, dtype=np.int64)
    corner_of = np.zeros(n_touched, dtype=np.int64)
    for c in range(len(in_face_faces)):
        n_corners[face_slots[in_face_faces[c]]] += 1
        corner_of[face_slots[in_face_faces[c]]] = in_face_ids[c]
    # The loop points inside edges, chained from each edge's smaller end.
    chained = np.empty(len(edge_ids), dtype=np.int64)
    for point in range(len(edge_ids)):
        low = edge_ends[point, 0]
        if vertex_marks[low] != stamp:
            vertex_marks[low] = stamp
            vertex_slots[low] = -1
        chained[point] = vertex_slots[low]
        vertex_slots[low] = point

    def points_on_edge(u, v, out):
        """The loop points inside the edge u-v into ``out``, as its chain lists them; returns how many."""
        low, high = min(u, v), max(u, v)
        found = 0
        if vertex_marks[low] == stamp:
            point = vertex_slots[low]
            while point >= 0:
                if edge_ends[point, 1] == high:
                    out[found] = point
                    found += 1
                point = chained[point]
        return found

    along = np.empty(len(edge_ids), dtype=np.int64)

    kind = np.zeros(n_touched, dtype=np.int64)  # 0 rest, 1 whole, 2 in and out, 3 corner to edge, 4 fan
    fan_size = np.zeros(n_touched, dtype=np.int64)
    point_id = np.full((n_touched, 3), -1, dtype=np.int64)
    on_edge = np.zeros((n_touched, 3), dtype=np.int64)
    second_half = np.zeros(n_touched, dtype=np.bool_)
    quad = np.empty(4, dtype=np.int64)
    p = np.empty((4, 3))
    # The quadrilateral's sides 01, 12, 23, 30 and diagonals 02, 13; its
    # triangles 012, 023 (one split), 123, 130 (the other), each with the
    # sides it has.  (Index arrays: a loop over a tuple of tuples compiles
    # to code ten times slower.)
    side_ends = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]])
    splits = np.array([[0, 1, 2, 0, 1, 4], [0, 2, 3, 4, 2, 3], [1, 2, 3, 1, 2, 5], [1, 3, 0, 5, 3, 0]])
    squared = np.empty(6)
    quality = np.empty(4)
    for i in range(n_touched):
        face = touched[i]
        total = 0
        most = 0
        for j in range(3):
            count = points_on_edge(triangles[face, j], triangles[face, (j + 1) % 3], along)
            point_id[i, j] = edge_ids[along[0]] if count == 1 else -1
            on_edge[i, j] = count
            total += count
            most = max(most, count)
        if total == 0 and n_chords[i] == 0 and n_corners[i] == 0:
            kind[i] = 1
            continue
        if n_corners[i] == 1:
            fan = True
            c = chord_of[i]
            while c >= 0:
                fan = fan and (chord_ends[c, 0] == corner_of[i] or chord_ends[c, 1] == corner_of[i])
                c = chord_chain[c]
            if fan:
                kind[i] = 4
                fan_size[i] = 3 + total
            continue
        if n_chords[i] != 1 or n_corners[i] != 0:
            continue
        chord = chord_of[i]
        a, b = min(chord_ends[chord, 0], chord_ends[chord, 1]), max(chord_ends[chord, 0], chord_ends[chord, 1])
        if total == 2 and most == 1:
            # In through edge k, out through edge k + 1 (the edge without a point is k - 1).
            missing = 0
            for j in range(3):
                if on_edge[i, j] < on_edge[i, missing]:
                    missing = j
            k = (missing + 1) % 3
            x1, x2 = point_id[i, k], point_id[i, (k + 1) % 3]
            if a != min(x1, x2) or b != max(x1, x2):
                continue
            # The quadrilateral x2, after, before, x1: each split's two triangles, their quality.
            quad[0], quad[1], quad[2], quad[3] = x2, triangles[face, (k + 2) % 3], triangles[face, k], x1
            for c in range(4):
                for d in range(3):
                    p[c, d] = coordinate(quad[c], d)
            for s in range(6):
                c0, c1 = side_ends[s, 0], side_ends[s, 1]
                dx, dy, dz = p[c1, 0] - p[c0, 0], p[c1, 1] - p[c0, 1], p[c1, 2] - p[c0, 2]
                squared[s] = dx * dx + dy * dy + dz * dz
            for t in range(4):
                o, q, r = splits[t, 0], splits[t, 1], splits[t, 2]
                s0, s1, s2 = splits[t, 3], splits[t, 4], splits[t, 5]
                ax, ay, az = p[q, 0] - p[o, 0], p[q, 1] - p[o, 1], p[q, 2] - p[o, 2]
                bx, by, bz = p[r, 0] - p[o, 0], p[r, 1] - p[o, 1], p[r, 2] - p[o, 2]
                signed = ((ay * bz - az * by) * normals[face, 0] + (az * bx - ax * bz) * normals[face, 1]
                          + (ax * by - ay * bx) * normals[face, 2])
                longest = nan_max(nan_max(squared[s0], squared[s1]), squared[s2])
                quality[t] = signed / longest if longest > 0 else 0.0
            first_split = nan_min(quality[0], quality[1])
            second_split = nan_min(quality[2], quality[3])
            if not nan_max(first_split, second_split) > 0:
                continue
            kind[i] = 2
            second_half[i] = second_split > first_split
        elif total == 1:
            # From the corner opposite edge e to the point on it.
            e = 0
            for j in range(3):
                if on_edge[i, j] > on_edge[i, e]:
                    e = j
            opposite = triangles[face, (e + 2) % 3]
            x = point_id[i, e]
            if a == min(opposite, x) and b == max(opposite, x):
                kind[i] = 3
    counts = np.zeros(5, dtype=np.int64)
    for i in range(n_touched):
        counts[kind[i]] += 1
    n_simple = counts[1] + 3 * counts[2] + 2 * counts[3]
    n_pieces = n_simple + fan_size.sum()
    pieces = np.empty((n_pieces, 3), dtype=np.int64)
    parents = np.empty(n_pieces, dtype=np.int64)
    # Where each kind's (and half's) pieces start.
    corner_at = counts[1]
    first_at = corner_at + counts[2]
    second_at = first_at + counts[2]
    apex_at = second_at + counts[2]
    apex_second_at = apex_at + counts[3]
    fan_at = n_simple
    rest = np.empty(counts[0], dtype=np.int64)
    ring = np.empty(3 + len(edge_ids), dtype=np.int64)
    whole_at = 0
    n_rest = 0
    for i in range(n_touched):
        face = touched[i]
        c0, c1, c2 = triangles[face, 0], triangles[face, 1], triangles[face, 2]
        if kind[i] == 0:
            rest[n_rest] = face
            n_rest += 1
        elif kind[i] == 1:
            pieces[whole_at, 0], pieces[whole_at, 1], pieces[whole_at, 2] = c0, c1, c2
            parents[whole_at] = face
            whole_at += 1
        elif kind[i] == 4:
            # The rim: each corner, then the points on the edge after it, in order along it
            # (a stable sort by where they lie, in the edge's direction: the points as the loop lists them first).
            n_ring = 0
            for j in range(3):
                u, v = triangles[face, j], triangles[face, (j + 1) % 3]
                ring[n_ring] = u
                n_ring += 1
                n_along = points_on_edge(u, v, along)
                for k in range(n_along // 2):  # the chain runs backwards
                    along[k], along[n_along - 1 - k] = along[n_along - 1 - k], along[k]
                sign = 1.0 if u < v else -1.0
                for k in range(1, n_along):
                    point = along[k]
                    m = k
                    while m > 0 and sign * edge_t[along[m - 1]] > sign * edge_t[point]:
                        along[m] = along[m - 1]
                        m -= 1
                    along[m] = point
                for k in range(n_along):
                    ring[n_ring] = edge_ids[along[k]]
                    n_ring += 1
            for k in range(n_ring):
                pieces[fan_at, 0], pieces[fan_at, 1], pieces[fan_at, 2] = corner_of[i], ring[k], ring[(k + 1) % n_ring]
                parents[fan_at] = face
                fan_at += 1
        elif kind[i] == 2:
            missing = 0
            for j in range(3):
                if on_edge[i, j] < on_edge[i, missing]:
                    missing = j
            k = (missing + 1) % 3
            x1, x2 = point_id[i, k], point_id[i, (k + 1) % 3]
            shared, after, before = triangles[face, (k + 1) % 3], triangles[face, (k + 2) % 3], triangles[face, k]
            pieces[corner_at, 0], pieces[corner_at, 1], pieces[corner_at, 2] = x1, shared, x2
            if second_half[i]:
                pieces[first_at, 0], pieces[first_at, 1], pieces[first_at, 2] = after, before, x1
                pieces[second_at, 0], pieces[second_at, 1], pieces[second_at, 2] = after, x1, x2
            else:
                pieces[first_at, 0], pieces[first_at, 1], pieces[first_at, 2] = x2, after, before
                pieces[second_at, 0], pieces[second_at, 1], pieces[second_at, 2] = x2, before, x1
            parents[corner_at] = parents[first_at] = parents[second_at] = face
            corner_at += 1
            first_at += 1
            second_at += 1
        else:
            e = 0
            for j in range(3):
                if on_edge[i, j] > on_edge[i, e]:
                    e = j
            opposite, x = triangles[face, (e + 2) % 3], point_id[i, e]
            pieces[apex_at, 0], pieces[apex_at, 1], pieces[apex_at, 2] = opposite, triangles[face, e], x
            pieces[apex_second_at, 0], pieces[apex_second_at, 1], pieces[apex_second_at, 2] = \
                opposite, x, triangles[face, (e + 1) % 3]
            parents[apex_at] = parents[apex_second_at] = face
            apex_at += 1
            apex_second_at += 1
    return pieces, parents, rest, n_simple


def _cut_one_by_one(surface, loop, faces, on_edge, edge_ends, edge_t, in_face, in_face_faces, chords, chord_faces,
                    segments):
    """Split the few touched triangles that :func:`_split_band` leaves (several crossings, chords that miss a
    corner inside), in Python."""
    # Only the loop points and chords of these faces, looked up by array before any Python loop.
    corners = surface.triangles[faces]
    n = surface.n_points
    keys = np.sort(np.minimum(corners, corners[:, [1, 2, 0]]) * n + np.maximum(corners, corners[:, [1, 2, 0]]), axis=None)
    on_these = _member(edge_ends[:, 0] * n + edge_ends[:, 1], keys)
    edge_points: dict = {}
    for k, (u, v), t in zip(on_edge[on_these].tolist(), edge_ends[on_these].tolist(), edge_t[on_these].tolist()):
        edge_points.setdefault((u, v), []).append((t, int(loop.ids[k])))
    ordered = np.sort(faces)
    face_points: dict = {}
    keep = _member(in_face_faces, ordered)
    for k, face in zip(in_face[keep].tolist(), in_face_faces[keep].tolist()):
        face_points.setdefault(face, []).append(int(loop.ids[k]))
    face_chords: dict = {}
    keep = _member(chord_faces, ordered)
    for k, face in zip(chords[keep].tolist(), chord_faces[keep].tolist()):
        face_chords.setdefault(face, []).append(tuple(int(v) for v in segments[k]))
    pieces, parents = [], []
    for face in faces.tolist():
        inside, chords_here = face_points.get(face, []), face_chords.get(face, [])
        triangles = _cut_face(surface, face, edge_points, inside, chords_here, loop)
        pieces += triangles
        parents += [face] * len(triangles)
    return np.asarray(pieces, dtype=np.int64).reshape(-1, 3), np.asarray(parents, dtype=np.int64)


def _rim(surface, face: int, edge_points: dict) -> list:
    """A triangle's corners and the loop points on its edges, counter-clockwise."""
    a, b, c = (int(v) for v in surface.triangles[face])
    ring = []
    for u, v in ((a, b), (b, c), (c, a)):
        ring.append(u)
        inner = edge_points.get((u, v) if u < v else (v, u))
        if inner:
            ring.extend(vertex for _, vertex in sorted(inner, key=lambda item: item[0] if u < v else -item[0]))
    return ring


def _area2(pa, pb, pc) -> float:
    return (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0])


def _ear_quality(pa, pb, pc) -> float:
    """Twice the area over the longest edge squared: 0 for a sliver, largest for an equilateral triangle."""
    longest = max((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2, (pc[0] - pb[0]) ** 2 + (pc[1] - pb[1]) ** 2,
                  (pa[0] - pc[0]) ** 2 + (pa[1] - pc[1]) ** 2)
    return _area2(pa, pb, pc) / longest if longest > 0 else 0.0


def _triangulate(polygon: list, coords: dict) -> list:
    """Ear-clip a simple counter-clockwise polygon of vertex ids with 2D coordinates, best-shaped ears first.

    Plain Python arithmetic: the polygons are the few pieces of one triangle.
    """
    ring = list(polygon)
    if len(ring) == 4:
        # Two ways to split a quadrilateral: the valid one with the better worse triangle.
        options = []
        for first, second in (((0, 1, 2), (0, 2, 3)), ((1, 2, 3), (1, 3, 0))):
            p1, p2 = [coords[ring[i]] for i in first], [coords[ring[i]] for i in second]
            if _area2(*p1) > 0 and _area2(*p2) > 0:
                options.append((min(_ear_quality(*p1), _ear_quality(*p2)), first, second))
        if options:
            _, first, second = max(options)
            return [tuple(ring[i] for i in first), tuple(ring[i] for i in second)]
    out = []
    while len(ring) > 3:
        best, best_quality = -1, 0.0
        n = len(ring)
        for i in range(n):
            a, b, c = ring[i - 1], ring[i], ring[(i + 1) % n]
            pa, pb, pc = coords[a], coords[b], coords[c]
            quality = _ear_quality(pa, pb, pc)
            if quality <= best_quality:
                continue
            if any(p not in (a, b, c) and _area2(pa, pb, coords[p]) >= 0 and _area2(pb, pc, coords[p]) >= 0
                   and _area2(pc, pa, coords[p]) >= 0 for p in ring):
                continue
            best, best_quality = i, quality
        if best < 0:
            raise RegionError("the patch's sides cross inside one surface triangle; move its corners so that "
                              "its sides only meet at its corners")
        n = len(ring)
        out.append((ring[best - 1], ring[best], ring[(best + 1) % n]))
        ring.pop(best)
    out.append(tuple(ring))
    return out


def _cut_face(surface, face: int, edge_points: dict, face_points: list, chords: list, loop: _Loop):
    """Split one surface triangle along the loop's chords through it.

    Returns the sub-triangles as vertex-id triples (counter-clockwise like the face).
    """
    a, b, c = (int(v) for v in surface.triangles[face])
    ring = _rim(surface, face, edge_points)
    if len(ring) == 3 and not chords:
        return [(a, b, c)]
    # 2D coordinates in the face's plane, in plain floats.
    ax, ay, az = loop.coordinates(a)
    bx, by, bz = loop.coordinates(b)
    cx, cy, cz = loop.coordinates(c)
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    wx, wy, wz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    lu = (ux * ux + uy * uy + uz * uz) ** 0.5 or 1.0
    lw = (wx * wx + wy * wy + wz * wz) ** 0.5 or 1.0
    coords = {}
    for vertex in ring + face_points:
        px, py, pz = loop.coordinates(vertex)
        px, py, pz = px - ax, py - ay, pz - az
        coords[vertex] = ((px * ux + py * uy + pz * uz) / lu, (px * wx + py * wy + pz * wz) / lw)
    # Join the chords into chains from ring to ring through points inside the face.
    inside = set(face_points)
    chains = []
    remaining = list(chords)
    while remaining:
        chain = list(remaining.pop(0))
        grown = True
        while grown:
            grown = False
            for k, (u, v) in enumerate(remaining):
                if u == chain[-1] and chain[-1] in inside:
                    chain.append(v)
                    remaining.pop(k)
                    grown = True
                    break
                if v == chain[0] and chain[0] in inside:
                    chain.insert(0, u)
                    remaining.pop(k)
                    grown = True
                    break
        chains.append(chain)
    pieces = [ring]
    for chain in chains:
        if chain[0] == chain[-1] and chain[0] in inside:
            # The whole loop lies in this face.
            pieces = [chain[:-1]]
            break
        for index, piece in enumerate(pieces):
            if chain[0] in piece and chain[-1] in piece:
                p, q = piece.index(chain[0]), piece.index(chain[-1])
                n = len(piece)
                forward = [piece[(p + k) % n] for k in range((q - p) % n + 1)]
                backward = [piece[(q + k) % n] for k in range((p - q) % n + 1)]
                middle = chain[1:-1]
                pieces[index:index + 1] = [forward + middle[::-1], backward + middle]
                break
        else:
            raise RegionError("the patch's sides cross inside one surface triangle; move its corners so that "
                              "its sides only meet at its corners")
    out = []
    for piece in pieces:
        if len(piece) == 3:
            out.append(tuple(piece))
        elif len(piece) > 3:
            out.extend(_triangulate(piece, coords))
    return out


def _inside_faces(surface, topology, loop: _Loop, band: _Band) -> tuple[np.ndarray, np.ndarray]:
    """The pieces of the band on the loop's left, and the whole surface triangles beyond them inside the loop.

    The pieces fall into connected groups (joined across piece edges that
    are not the loop); a group holding a piece with a loop segment on its
    left is inside, and so is every group that a walk over whole triangles
    from an inside group reaches (walks go across manifold edges only, and
    never into a touched triangle but through the piece along that edge).
    The walk is :func:`_inside_walk`.

    Returns
    -------
    pieces : ndarray of int
        Rows of ``band.pieces`` inside, increasing.
    whole : ndarray of int
        Surface faces inside, none of them touched, ring after ring of the
        walk (their order decides the region's face order).

    Raises
    ------
    RegionError
        If the loop has nothing on its left, or a group is on both sides of it.
    """
    triangles, corner_offsets, corner_ids, codes = walk_tables(topology)
    with topology.scratch() as work:
        status, pieces, whole = _inside_walk(
            band.pieces, band.parents, band.segments, band.touched, loop.n_vertices, surface.n_points,
            triangles, corner_offsets, corner_ids, codes, work.face_marks, work.touched_marks, work.face_slots,
            work.vertex_marks, work.vertex_slots, work.stamp())
    if status == _ENCLOSES_NOTHING:
        raise RegionError("the patch's sides enclose nothing on the surface")
    if status == _CROSSING:
        raise RegionError("the patch's sides cross each other, so they enclose no single region; move its "
                          "corners so that its sides only meet at its corners")
    return pieces, whole


#: What :func:`_inside_walk` found: the region, a loop with nothing on its left, a group on both of its sides.
_WALKED, _ENCLOSES_NOTHING, _CROSSING = 0, 1, 2


@kernel
def _inside_walk(pieces, parents, segments, touched, n_vertices, n_points, triangles, corner_offsets,
                 corner_ids, codes, marks, touched_marks, slots, vertex_marks, vertex_slots, stamp):
    """The inside of a cut loop: band pieces grouped across their shared edges, then a walk over whole triangles.

    Pieces sharing an edge that is not a loop segment are joined (only edges
    with exactly two uses join); a group holding a piece with a segment on
    its left is inside, one with a segment on its right outside.  From the
    inside groups' whole edges a walk goes out into untouched triangles ring
    by ring (the first ring in increasing face order, each next ring in the
    order its faces are reached, a face reached twice at the place of its
    last reach); where it runs into a touched triangle, through an edge some
    piece has alone, that piece's group is inside too, and the walk goes on
    from its edges once the rings run out.

    Face neighbours come from the surface's shared store of neighbour codes,
    worked out here (as :meth:`Connectivity.neighbours` would) for faces it
    lacks.

    Parameters
    ----------
    pieces, parents, segments, touched
        As :class:`_Band` holds them (no two segments start at one vertex, as
        :class:`_Loop` makes sure).
    n_vertices, n_points : int
        Vertices of the cut mesh, and of the surface.
    triangles, corner_offsets, corner_ids, codes
        :func:`~quadcore.network.connectivity.walk_tables`.
    marks, touched_marks, slots : ndarray of int64, shape (n_faces,)
        Mesh-sized scratch: faces seen and faces touched, stamped with
        ``stamp``; a number per face.
    vertex_marks, vertex_slots : ndarray of int64, shape (n_points,)
        Mesh-sized scratch for the pieces' vertices.
    stamp : int
        A number no earlier walk marked with.

    Returns
    -------
    status : int
        :data:`_WALKED`, :data:`_ENCLOSES_NOTHING` or :data:`_CROSSING`.
    inside_pieces : ndarray of int
        Rows of ``pieces`` inside, increasing.
    whole : ndarray of int
        The walk's faces, ring after ring.
    """

    def neighbour(face, j):
        # The face across edge j, -1 for none; codes as Connectivity._work_out makes them.
        if codes[face, 0] == 0 or codes[face, 1] == 0 or codes[face, 2] == 0:
            found = np.empty(3, dtype=np.int64)
            for e in range(3):
                start = triangles[3 * face + e]
                end = triangles[3 * face + (e + 1) % 3]
                n_opposite = 0
                n_same = 0
                glued = -1
                for c in range(corner_offsets[start], corner_offsets[start + 1]):
                    corner = corner_ids[c]
                    base = corner - corner % 3
                    if base // 3 == face:
                        continue
                    if triangles[base + (corner % 3 + 2) % 3] == end:
                        n_opposite += 1
                        glued = base // 3
                    if triangles[base + (corner % 3 + 1) % 3] == end:
                        n_same += 1
                if start == end:
                    found[e] = 2
                elif n_opposite == 1 and n_same == 0:
                    found[e] = 3 + glued
                elif n_opposite == 0 and n_same == 0:
                    found[e] = 1
                else:
                    found[e] = 2
            for e in range(3):
                codes[face, e] = found[e]
        code = codes[face, j]
        return code - 3 if code >= 3 else -1

    n_pieces = pieces.shape[0]
    n_edges = 3 * n_pieces
    empty = np.empty(0, dtype=np.int64)
    # The pieces' vertices numbered 0, 1, ... as first seen (surface
    # vertices through the mesh-sized scratch, the loop's new ones through a
    # table), so that per-vertex lists are small arrays: nothing is sorted or
    # searched for (a compiled binary search costs tens of nanoseconds in
    # mispredicted branches, more than the rest of an edge's work).
    new_numbers = np.full(n_vertices - n_points, -1, dtype=np.int64)
    numbers = np.empty(n_edges, dtype=np.int64)
    n_numbered = 0
    for e in range(n_edges):
        vertex = pieces[e // 3, e % 3]
        if vertex < n_points:
            if vertex_marks[vertex] != stamp:
                vertex_marks[vertex] = stamp
                vertex_slots[vertex] = n_numbered
                n_numbered += 1
            numbers[e] = vertex_slots[vertex]
        else:
            if new_numbers[vertex - n_points] < 0:
                new_numbers[vertex - n_points] = n_numbered
                n_numbered += 1
            numbers[e] = new_numbers[vertex - n_points]
    # The loop's next vertex after each (-1 off the loop).
    following = np.full(n_numbered, -1, dtype=np.int64)
    for k in range(segments.shape[0]):
        vertex = segments[k, 0]
        if vertex < n_points:
            number = vertex_slots[vertex] if vertex_marks[vertex] == stamp else -1
        else:
            number = new_numbers[vertex - n_points]
        if number >= 0:
            following[number] = segments[k, 1]
    # Each edge on the loop's left (bit 1: it runs as a segment does) or right
    # (bit 2: against one); and the edges chained from their lower-numbered end.
    side = np.zeros(n_edges, dtype=np.int8)
    low = np.empty(n_edges, dtype=np.int64)
    high = np.empty(n_edges, dtype=np.int64)
    chain_start = np.full(n_numbered, -1, dtype=np.int64)
    chained = np.empty(n_edges, dtype=np.int64)
    any_left = False
    for e in range(n_edges):
        after = e - e % 3 + (e % 3 + 1) % 3
        u, v = pieces[e // 3, e % 3], pieces[after // 3, after % 3]
        if following[numbers[e]] == v:
            side[e] |= 1
            any_left = True
        if following[numbers[after]] == u:
            side[e] |= 2
        low[e], high[e] = min(numbers[e], numbers[after]), max(numbers[e], numbers[after])
        chained[e] = chain_start[low[e]]
        chain_start[low[e]] = e
    if not any_left:
        return 1, empty, empty

    # Groups: pieces joined across edges with exactly two uses, off the loop
    # (union-find); edges with one use (singles) lead out of the band.
    root = np.arange(n_pieces)
    single = np.zeros(n_edges, dtype=np.bool_)
    for e in range(n_edges):
        uses = 0
        other = -1
        k = chain_start[low[e]]
        while k >= 0:
            if high[k] == high[e]:
                uses += 1
                if k != e:
                    other = k
            k = chained[k]
        if uses == 1:
            single[e] = True
        elif uses == 2 and other > e and side[e] == 0:
            a, b = e // 3, other // 3
            while root[a] != a:
                root[a] = root[root[a]]
                a = root[a]
            while root[b] != b:
                root[b] = root[root[b]]
                b = root[b]
            if a != b:
                root[max(a, b)] = min(a, b)
    for p in range(n_pieces):
        r = p
        while root[r] != r:
            r = root[r]
        root[p] = r
    inside = np.zeros(n_pieces, dtype=np.bool_)
    outside = np.zeros(n_pieces, dtype=np.bool_)
    for e in range(n_edges):
        if side[e] & 1:
            inside[root[e // 3]] = True
        if side[e] & 2:
            outside[root[e // 3]] = True
    for p in range(n_pieces):
        if inside[p] and outside[p]:
            return 2, empty, empty

    # Singles between surface vertices whose parent's neighbour across them
    # is untouched: the ways out of the band (exits).
    for f in touched:
        marks[f] = stamp
        touched_marks[f] = stamp
    exit_faces = np.empty(n_edges, dtype=np.int64)
    exit_groups = np.empty(n_edges, dtype=np.int64)
    n_exits = 0
    for e in range(n_edges):
        after = e - e % 3 + (e % 3 + 1) % 3
        u, v = pieces[e // 3, e % 3], pieces[after // 3, after % 3]
        if not single[e] or u >= n_points or v >= n_points:
            continue
        parent = parents[e // 3]
        local = 0
        for j in range(3):
            if triangles[3 * parent + j] == u and triangles[3 * parent + (j + 1) % 3] == v:
                local = j
                break
        beyond = neighbour(parent, local)
        if beyond >= 0 and touched_marks[beyond] != stamp:
            exit_faces[n_exits] = beyond
            exit_groups[n_exits] = root[e // 3]
            n_exits += 1

    whole = np.empty(max(16, n_pieces), dtype=np.int64)
    n_whole = 0
    fresh = inside.copy()
    reached = np.zeros(n_pieces, dtype=np.bool_)
    while True:
        frontier = np.empty(n_exits, dtype=np.int64)
        n_frontier = 0
        for k in range(n_exits):
            if fresh[exit_groups[k]] and marks[exit_faces[k]] != stamp:
                frontier[n_frontier] = exit_faces[k]
                n_frontier += 1
        # In increasing order, each once.  (A heap sort by hand: a library
        # sort costs seconds of compiling.)  Heaps are built from the last
        # parent down, then the largest moved to the end one at a time.
        for step in range(n_frontier // 2 + n_frontier - 1):
            if step < n_frontier // 2:
                top, size = n_frontier // 2 - 1 - step, n_frontier
            else:
                size = n_frontier - 1 - (step - n_frontier // 2)
                frontier[0], frontier[size] = frontier[size], frontier[0]
                top = 0
            while 2 * top + 1 < size:
                child = 2 * top + 1
                if child + 1 < size and frontier[child] < frontier[child + 1]:
                    child += 1
                if frontier[top] >= frontier[child]:
                    break
                frontier[top], frontier[child] = frontier[child], frontier[top]
                top = child
        kept = 0
        for k in range(n_frontier):
            if k == 0 or frontier[k] != frontier[k - 1]:
                frontier[kept] = frontier[k]
                kept += 1
        n_frontier = kept
        for k in range(n_frontier):
            marks[frontier[k]] = stamp
        while n_frontier:
            if n_whole + n_frontier > len(whole):
                grown = np.empty(2 * (n_whole + n_frontier), dtype=np.int64)
                for k in range(n_whole):
                    grown[k] = whole[k]
                whole = grown
            for k in range(n_frontier):
                whole[n_whole + k] = frontier[k]
            n_whole += n_frontier
            candidates = np.empty(3 * n_frontier, dtype=np.int64)
            n_candidates = 0
            for i in range(n_frontier):
                face = frontier[i]
                for j in range(3):
                    across = neighbour(face, j)
                    if across < 0:
                        continue
                    # (Touched triangles are marked seen too: never a candidate.)
                    if marks[across] != stamp:
                        candidates[n_candidates] = across
                        n_candidates += 1
                    elif touched_marks[across] == stamp:
                        # Into a touched triangle: through a single of one of its pieces?
                        u, v = triangles[3 * face + j], triangles[3 * face + (j + 1) % 3]
                        if vertex_marks[u] != stamp or vertex_marks[v] != stamp:
                            continue
                        first, last = min(vertex_slots[u], vertex_slots[v]), max(vertex_slots[u], vertex_slots[v])
                        k = chain_start[first]
                        while k >= 0:
                            if high[k] == last and single[k]:
                                reached[root[k // 3]] = True
                            k = chained[k]
            # Each face once, at the place of its last reach.
            for k in range(n_candidates):
                slots[candidates[k]] = k
            n_frontier = 0
            for k in range(n_candidates):
                if slots[candidates[k]] == k:
                    candidates[n_frontier] = candidates[k]
                    n_frontier += 1
            frontier = candidates
            for k in range(n_frontier):
                marks[frontier[k]] = stamp
        any_fresh = False
        for p in range(n_pieces):
            fresh[p] = reached[p] and not inside[p]
            if fresh[p]:
                inside[p] = True
                any_fresh = True
            reached[p] = False
        for p in range(n_pieces):
            if inside[p] and outside[p]:
                return 2, empty, empty
        if not any_fresh:
            break
    count = 0
    inside_pieces = np.empty(n_pieces, dtype=np.int64)
    for p in range(n_pieces):
        if inside[root[p]]:
            inside_pieces[count] = p
            count += 1
    return 0, inside_pieces[:count], whole[:n_whole].copy()


def _member(values: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """Whether each value is in a sorted array."""
    if not len(sorted_set):
        return np.zeros(len(values), dtype=bool)
    at = np.minimum(np.searchsorted(sorted_set, values), len(sorted_set) - 1)
    return sorted_set[at] == values


def patch_region(surface, paths: list, polygon: np.ndarray, arcs: np.ndarray | None = None) -> PatchRegion:
    """Cut out the surface a patch covers and map it onto its reference polygon.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    paths : list of SurfacePath
        The patch's sides in loop order, each running along the loop
        (counter-clockwise about the surface normal); each ends where the
        next begins.
    polygon : ndarray of shape (n_sides, 2)
        The reference polygon's corners, counter-clockwise, corner i starting side i.
    arcs : ndarray of shape (n_sides,), optional
        Sides that are circular arcs instead of straight: the angle each
        leaves its chord at, bulging outwards
        (:meth:`quadcore.shapes.Shape.caller_arcs`; the two-sided lens).

    Raises
    ------
    RegionError
        If the sides touch or cross each other, or do not enclose a disk of
        the surface (a handle inside the loop).
    """
    topology = connectivity(surface)
    loop = _Loop(surface, paths)
    band = _cut_band(surface, topology, loop)
    inside_pieces, whole = _inside_faces(surface, topology, loop, band)
    faces = np.vstack([band.pieces[inside_pieces], surface.triangles[whole]])
    parents = np.concatenate([band.parents[inside_pieces], whole])
    region = _mapped_region(surface, topology, loop, faces, parents, polygon, arcs)
    region.n_cut_faces = len(inside_pieces)
    return region


def _renumbered(topology, loop: _Loop, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct vertices of the faces (increasing), and the faces and the loop in positions among them.

    Raises
    ------
    RegionError
        If a loop point is on none of the faces.
    """
    # (numpy's sort: several times faster than a compiled one on these ids.)
    vertex_ids = distinct(faces)
    local, loop_local = _local_numbering(vertex_ids, faces, loop.ids)
    if (loop_local < 0).any():
        raise RegionError("the patch's sides do not enclose a region of the surface")
    return vertex_ids, local, loop_local


@kernel
def _local_numbering(vertex_ids, faces, loop_ids):
    """The faces and the loop ids as positions among the faces' distinct vertices.

    The positions are looked up in a hash table of the region's own size
    (open addressing, a few thousand slots that stay in the cache), not
    through mesh-sized arrays: a region's vertex ids spread over the whole
    mesh's numbering (a subdivided mesh numbers each level's new vertices
    after the old), and a cache miss per lookup cost more than the rest.

    Parameters
    ----------
    vertex_ids : ndarray of shape (n,)
        The faces' distinct vertices, increasing.
    faces : ndarray of shape (f, 3)
        Cut-mesh vertex ids.
    loop_ids : ndarray of shape (m,)

    Returns
    -------
    local : ndarray of shape (f, 3)
    loop_local : ndarray of shape (m,)
        -1 for a loop point on none of the faces.
    """
    size = 16
    while size < 2 * len(vertex_ids):
        size *= 2
    mask = size - 1
    keys = np.full(size, -1, dtype=np.int64)
    values = np.empty(size, dtype=np.int64)
    for i in range(len(vertex_ids)):
        slot = (vertex_ids[i] * 2654435761) & mask
        while keys[slot] >= 0:
            slot = (slot + 1) & mask
        keys[slot] = vertex_ids[i]
        values[slot] = i

    def position(vertex):
        slot = (vertex * 2654435761) & mask
        while keys[slot] >= 0:
            if keys[slot] == vertex:
                return values[slot]
            slot = (slot + 1) & mask
        return -1

    local = np.empty(faces.shape, dtype=np.int64)
    for f in range(faces.shape[0]):
        for j in range(3):
            local[f, j] = position(faces[f, j])
    loop_local = np.empty(len(loop_ids), dtype=np.int64)
    for k in range(len(loop_ids)):
        loop_local[k] = position(loop_ids[k])
    return local, loop_local


def _mapped_region(surface, topology, loop: _Loop, faces: np.ndarray, parents: np.ndarray,
                   polygon: np.ndarray, arcs: np.ndarray | None = None) -> PatchRegion:
    vertex_ids, local, loop_local = _renumbered(topology, loop, faces)
    points = loop.point_array(vertex_ids)
    n = len(vertex_ids)
    n_faces = len(local)
    # Boundary: directed edges with no opposite, on the loop or not.
    across, n_edges = _twins(local, n)
    n_on_loop, other, across_faces = _open_edges(local, across, loop_local)
    crossing = RegionError("the patch's sides cross an open boundary of the surface (a hole or its rim); move its "
                           "corners so that the hole lies wholly inside the patch or outside it")
    if n_on_loop != len(loop_local):
        raise crossing if len(other) else RegionError("the patch's sides do not enclose a region of the surface")
    holes = 0
    if len(other):
        starts = local.ravel()
        ends = local[:, [1, 2, 0]].ravel()
        following = {}
        for u, v in zip(starts[other].tolist(), ends[other].tolist()):
            if u in following:
                raise RegionError("the surface is pinched inside the patch (a non-manifold vertex)")
            following[u] = v
        edge_face = dict(zip(zip(starts[other].tolist(), ends[other].tolist()), (other // 3).tolist()))
        seen = set()
        new_points, new_faces, new_parents = [], [], []
        for start in list(following):
            if start in seen:
                continue
            cycle = [start]
            seen.add(start)
            while following.get(cycle[-1], start) != start:
                nxt = following.get(cycle[-1])
                if nxt is None or nxt in seen:
                    raise crossing
                cycle.append(nxt)
                seen.add(nxt)
            centre = len(points) + len(new_points)
            new_points.append(points[cycle].mean(axis=0))
            for i, u in enumerate(cycle):
                v = cycle[(i + 1) % len(cycle)]
                new_faces.append((v, u, centre))
                new_parents.append(parents[edge_face[(u, v)]])
            holes += 1
        points = np.vstack([points, np.asarray(new_points)])
        local = np.vstack([local, np.asarray(new_faces, dtype=np.int64)])
        parents = np.concatenate([parents, np.asarray(new_parents, dtype=np.int64)])
        n = len(points)
        n_edges += len(new_faces)  # a fan adds an edge to its centre for each edge of its hole
    if n - n_edges + len(local) != 1:
        raise RegionError("the patch's sides enclose a part of the surface that is not a disk (a handle or a "
                          "tunnel inside it); add sides across it")
    uv = _mean_value_map(points, local, loop_local, loop, polygon, arcs)
    region = PatchRegion(points, local, parents, uv, holes, n_faces)
    if not holes:
        # The faces across each face's edges, for walks in the polygon, while they are at hand.
        region._across = across_faces
    return region


@kernel
def _open_edges(faces, twins, loop):
    """The open edges of a region: how many run along the loop, which do not, and the faces across every edge.

    Parameters
    ----------
    faces : ndarray of shape (f, 3)
    twins : ndarray of shape (3 f,)
        :func:`_twins` of the faces.
    loop : ndarray of shape (m,)
        The loop's vertices in order (distinct, as :class:`_Loop` makes sure).

    Returns
    -------
    n_on_loop : int
        Open edges running from a loop vertex to the next (each segment once
        if the faces' boundary is the loop).
    other : ndarray of int
        The other open edges (``3 f + j``), increasing.
    across : ndarray of shape (f, 3)
        The face across each edge, -1 at an open one.
    """
    n_faces = faces.shape[0]
    following = np.full(faces.max() + 1 if n_faces else 0, -1, dtype=np.int64)
    for k in range(len(loop)):
        following[loop[k]] = loop[(k + 1) % len(loop)]
    across = np.empty((n_faces, 3), dtype=np.int64)
    other = np.empty(3 * n_faces, dtype=np.int64)
    n_other = 0
    n_on_loop = 0
    for f in range(n_faces):
        for j in range(3):
            twin = twins[3 * f + j]
            across[f, j] = twin // 3 if twin >= 0 else -1
            if twin < 0:
                if following[faces[f, j]] == faces[f, (j + 1) % 3]:
                    n_on_loop += 1
                else:
                    other[n_other] = 3 * f + j
                    n_other += 1
    return n_on_loop, other[:n_other].copy(), across


@kernel
def _twins(faces, n):
    """For each directed edge of the faces, the position of its reverse (-1 if none), and the number of edges.

    Edge ``3 f + j`` runs from corner j of face f to corner j + 1.  An edge
    pairs with its reverse only if the two are its only uses (a manifold
    edge; an edge from a vertex to itself pairs with nothing).  The uses
    are bucketed by their smaller end (a counting sort) and counted by
    their larger end within each bucket: no sort, no search.

    Parameters
    ----------
    faces : ndarray of shape (f, 3)
        Vertex ids below ``n``.
    n : int

    Returns
    -------
    twins : ndarray of shape (3 f,)
    n_edges : int
        Undirected edges (vertex pairs) among the faces.
    """
    n_directed = 3 * faces.shape[0]
    lows = np.empty(n_directed, dtype=np.int64)
    highs = np.empty(n_directed, dtype=np.int64)
    rising = np.empty(n_directed, dtype=np.bool_)
    offsets = np.zeros(n + 1, dtype=np.int64)
    for f in range(faces.shape[0]):
        for j in range(3):
            u, v = faces[f, j], faces[f, (j + 1) % 3]
            e = 3 * f + j
            lows[e], highs[e], rising[e] = min(u, v), max(u, v), u <= v
            offsets[lows[e] + 1] += 1
    for v in range(n):
        offsets[v + 1] += offsets[v]
    fill = offsets[:-1].copy()
    bucketed = np.empty(n_directed, dtype=np.int64)
    for e in range(n_directed):
        bucketed[fill[lows[e]]] = e
        fill[lows[e]] += 1
    twins = np.full(n_directed, -1, dtype=np.int64)
    # Per larger end, within the current bucket: uses each way, and the last of each.
    bucket_of = np.full(n, -1, dtype=np.int64)
    up_uses = np.zeros(n, dtype=np.int64)
    down_uses = np.zeros(n, dtype=np.int64)
    up_edge = np.zeros(n, dtype=np.int64)
    down_edge = np.zeros(n, dtype=np.int64)
    n_edges = 0
    for low in range(n):
        for k in range(offsets[low], offsets[low + 1]):
            e = bucketed[k]
            high = highs[e]
            if bucket_of[high] != low:
                bucket_of[high] = low
                up_uses[high] = 0
                down_uses[high] = 0
                n_edges += 1
            if rising[e]:
                up_uses[high] += 1
                up_edge[high] = e
            else:
                down_uses[high] += 1
                down_edge[high] = e
        for k in range(offsets[low], offsets[low + 1]):
            e = bucketed[k]
            high = highs[e]
            if high != low and up_uses[high] == 1 and down_uses[high] == 1:
                twins[e] = down_edge[high] if rising[e] else up_edge[high]
    return twins, n_edges


#: The mean-value system is solved as a band matrix (LAPACK's band LU, after
#: a bandwidth-reducing renumbering) while its size times its bandwidth
#: squared stays below this, by a sparse LU beyond.  The regions patches cover
#: (a few thousand unknowns, bandwidths of a few dozen) solve two to four
#: times faster as bands; the two cost the same at about 2e7 on this
#: project's machine, and the band loses fast beyond (its dense band leaves
#: the caches).
BAND_SOLVE_LIMIT = 1.2e7


@kernel
def _mean_value_system(points, faces, row_of, uv, n_interior):
    """The mean-value system of a disk's interior vertices: its entries, its diagonal, its right-hand side.

    Corner j of a face weighs its neighbours ahead (j + 1) and behind
    (j - 1) by tan(angle / 2) over the edge's length, where tan(angle / 2)
    is |a x b| / (|a||b| + a.b) for the edges a, b leaving the corner
    (|a x b|, twice the face's area, is the same at every corner; bounded for
    degenerate corners, non-finite weights dropped).  The arithmetic is
    numpy's, operation for operation (a three-term dot product as numpy's
    einsum sums it: terms 0 and 2, then 1), and every sum runs in the order
    of the entries, slot after slot (corner 0 ahead, corner 0 behind,
    corner 1 ahead, ...) and face after face within a slot, as
    ``np.bincount`` summed them when this was array code: the maps stay the
    same to the last bit.

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    faces : ndarray of shape (f, 3)
    row_of : ndarray of shape (n,)
        Each vertex's row among the interior vertices, -1 on the boundary.
    uv : ndarray of shape (n, 2)
        The boundary vertices' images (the rest is not read).
    n_interior : int

    Returns
    -------
    rows, cols, weights : ndarray of shape (k,)
        The entries between interior vertices, in the order above (the
        matrix holds ``-weights`` there).
    totals : ndarray of shape (n_interior,)
        Each row's sum of weights (its diagonal).
    rhs : ndarray of shape (n_interior, 2)
        The weighted images of each row's boundary neighbours.
    offsets, indices : ndarray of int32
        The entries' pattern as compressed rows, each row's entries in the
        order above (for reverse Cuthill-McKee).
    """
    n_faces = faces.shape[0]
    lengths = np.empty((3, n_faces))
    half = np.empty((3, n_faces))
    edge = np.empty((3, 3))
    for f in range(n_faces):
        for j in range(3):
            a = faces[f, j]
            b = faces[f, (j + 1) % 3]
            for k in range(3):
                edge[j, k] = points[b, k] - points[a, k]
        for j in range(3):
            lengths[j, f] = np.sqrt((edge[j, 0] * edge[j, 0] + edge[j, 2] * edge[j, 2]) + edge[j, 1] * edge[j, 1])
        ax, ay, az = edge[0, 0], edge[0, 1], edge[0, 2]
        bx, by, bz = edge[1, 0], edge[1, 1], edge[1, 2]
        cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        doubled_area = np.sqrt((cx * cx + cy * cy) + cz * cz)
        for j in range(3):
            p = (j + 2) % 3  # the edge arriving at corner j
            span = lengths[j, f] * lengths[p, f]
            dot = -((edge[j, 0] * edge[p, 0] + edge[j, 2] * edge[p, 2]) + edge[j, 1] * edge[p, 1])
            # np.maximum and np.minimum, NaN included.
            floor = span if span >= 1e-300 or span != span else 1e-300
            floor = 1e-30 * floor
            denominator = span + dot
            denominator = denominator if denominator >= floor or denominator != denominator else floor
            # (A compiled division by zero raises where numpy's gives inf or NaN: a
            # corner with both edges of length zero has a floor of zero too.)
            if denominator == 0.0:
                ratio = np.inf if doubled_area > 0.0 else np.nan
            else:
                ratio = doubled_area / denominator
            half[j, f] = ratio if ratio <= 1e12 or ratio != ratio else 1e12
    totals = np.zeros(n_interior)
    rhs = np.zeros((n_interior, 2))
    rows = np.empty(6 * n_faces, dtype=np.int64)
    cols = np.empty(6 * n_faces, dtype=np.int64)
    weights = np.empty(6 * n_faces)
    count = 0
    for slot in range(6):
        corner = slot // 2
        # Ahead: the neighbour j + 1 along edge j; behind: j - 1 along edge j - 1.
        other = (corner + 1) % 3 if slot % 2 == 0 else (corner + 2) % 3
        along = corner if slot % 2 == 0 else (corner + 2) % 3
        for f in range(n_faces):
            row = row_of[faces[f, corner]]
            if row < 0:
                continue
            length = lengths[along, f]
            length = length if length >= 1e-300 or length != length else 1e-300
            weight = half[corner, f] / length
            if not np.isfinite(weight):
                weight = 0.0
            totals[row] += weight
            neighbour = faces[f, other]
            col = row_of[neighbour]
            if col < 0:
                rhs[row, 0] += weight * uv[neighbour, 0]
                rhs[row, 1] += weight * uv[neighbour, 1]
            else:
                rows[count] = row
                cols[count] = col
                weights[count] = weight
                count += 1
    rows, cols, weights = rows[:count], cols[:count], weights[:count]
    # Compressed rows by a counting sort, which keeps each row's entries in order.
    offsets = np.zeros(n_interior + 1, dtype=np.int32)
    for k in range(count):
        offsets[rows[k] + 1] += 1
    for r in range(n_interior):
        offsets[r + 1] += offsets[r]
    fill = offsets[:-1].copy()
    indices = np.empty(count, dtype=np.int32)
    for k in range(count):
        indices[fill[rows[k]]] = cols[k]
        fill[rows[k]] += 1
    return rows, cols, weights, totals, rhs, offsets, indices


@kernel
def _band_system(order, rows, cols, weights, totals, limit):
    """The mean-value system renumbered by ``order``, and laid out as LAPACK's band LU reads it if narrow enough.

    Parameters
    ----------
    order : ndarray of int
        The renumbering: row ``i`` of the renumbered system is row ``order[i]``.
    rows, cols, weights, totals
        As :func:`_mean_value_system` gives them.
    limit : float
        The band layout is made only while the size times the bandwidth
        squared stays at most this (:data:`BAND_SOLVE_LIMIT`).

    Returns
    -------
    ranked_rows, ranked_cols : ndarray of int
        The entries' rows and columns renumbered.
    band : int
        The widest distance of an entry from the diagonal.
    bands : ndarray of shape (n_interior, 3 band + 1), or (0, 0) beyond the limit
        Row j is column j of LAPACK's band storage (entry (i, j) at
        ``2 band + i - j``; the top band rows are room for the pivoting's
        fill), so its transpose is the Fortran-ordered array LAPACK takes
        without a copy (given rows one after the other, the wrapper copies
        the whole band into that order first, which costs as much as the
        solve).  Entries are summed in their order, then the diagonal added.
    """
    n = len(order)
    rank = np.empty(n, dtype=np.int64)
    for i in range(n):
        rank[order[i]] = i
    count = len(rows)
    ranked_rows = np.empty(count, dtype=np.int64)
    ranked_cols = np.empty(count, dtype=np.int64)
    band = 0
    for k in range(count):
        ranked_rows[k] = rank[rows[k]]
        ranked_cols[k] = rank[cols[k]]
        band = max(band, abs(ranked_rows[k] - ranked_cols[k]))
    if n * band * band > limit:
        return ranked_rows, ranked_cols, band, np.zeros((0, 0))
    bands = np.zeros((n, 3 * band + 1))
    for k in range(count):
        bands[ranked_cols[k], 2 * band + ranked_rows[k] - ranked_cols[k]] += -weights[k]
    for i in range(n):
        bands[i, 2 * band] += totals[order[i]]
    return ranked_rows, ranked_cols, band, bands


def _mean_value_map(points: np.ndarray, faces: np.ndarray, boundary: np.ndarray, loop: _Loop,
                    polygon: np.ndarray, arcs: np.ndarray | None = None) -> np.ndarray:
    """Floater's mean-value map of a disk onto a convex polygon, boundary by arc length along each side.

    The interior's system (a row per interior vertex, an entry per interior
    neighbour) is built straight from the triangles' corner weights,
    renumbered by reverse Cuthill-McKee, and solved once (see
    :data:`BAND_SOLVE_LIMIT`).
    """
    n = len(points)
    n_sides = len(polygon)
    uv = np.zeros((n, 2))
    start = polygon[loop.sides]
    end = polygon[(loop.sides + 1) % n_sides]
    uv[boundary] = start + loop.arcs[:, None] * (end - start)
    if arcs is not None:
        # An arc side: the point turned about the arc's centre (left of the
        # chord) by its share of the arc's angle, twice the bend.
        bend = np.asarray(arcs, dtype=np.float64)[loop.sides]
        a, b = start[:, 0] + 1j * start[:, 1], end[:, 0] + 1j * end[:, 1]
        curved = bend != 0.0
        centre = (a + b) / 2 + 1j * (b - a) * 0.5 / np.tan(np.where(curved, bend, 1.0))
        on_arc = centre + (a - centre) * np.exp(1j * 2.0 * bend * loop.arcs)
        uv[boundary[curved]] = np.column_stack([on_arc.real, on_arc.imag])[curved]
    row_of = np.zeros(n, dtype=np.int64)
    row_of[boundary] = -1
    interior = np.flatnonzero(row_of == 0)
    n_interior = len(interior)
    if not n_interior:
        return uv
    row_of[interior] = np.arange(n_interior)
    rows, cols, weights, totals, rhs, offsets, indices = _mean_value_system(points, faces, row_of, uv, n_interior)
    # The matrix is diagonally dominant with a symmetric pattern: renumbered
    # by reverse Cuthill-McKee (on that pattern, entries repeated where two
    # faces give them) its band is narrow.
    pattern = scipy.sparse.csr_matrix((np.ones(len(rows)), indices, offsets), shape=(n_interior, n_interior))
    order = scipy.sparse.csgraph.reverse_cuthill_mckee(pattern, symmetric_mode=True)
    ranked_rows, ranked_cols, band, bands = _band_system(order, rows, cols, weights, totals, BAND_SOLVE_LIMIT)
    if len(bands):
        # (height, n_interior) in Fortran order, as LAPACK reads it (see _band_system).
        matrix = bands.T
        _, _, solution, info = scipy.linalg.lapack.dgbsv(band, band, matrix, np.asfortranarray(rhs[order]),
                                                         overwrite_ab=1, overwrite_b=1)
        if info == 0:
            uv[interior[order]] = solution
            return uv
    diagonal = np.arange(n_interior)
    system = scipy.sparse.csc_matrix(
        (np.concatenate([totals[order], -weights]),
         (np.concatenate([diagonal, ranked_rows]), np.concatenate([diagonal, ranked_cols]))),
        shape=(n_interior, n_interior))
    # No pivoting is needed, and minimum degree on the symmetric pattern,
    # after the renumbering, fills in about half as much as the default
    # column ordering.
    factor = scipy.sparse.linalg.splu(system, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                      options=dict(SymmetricMode=True))
    uv[interior[order]] = factor.solve(rhs[order])
    return uv
