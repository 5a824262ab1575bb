"""Embedding a planar quad patch onto a triangle surface.

The network embeds through the patch's region (:func:`embed_in_region`): the
planar layout is carried through the inverse of the region's one-to-one map
onto the reference polygon (:mod:`quadcore.region`), smoothing moves
vertices within the polygon with a guard against folds, and an untangling
search moves the vertices of any quad still folded: one vertex at a time,
then, if a fold the boundary does not decide is left, the vertices around
it together (:func:`_untangle_together`).  :func:`embed_patch`,
described below, projects onto the closest point anywhere; the network falls
back on it only for a patch whose sides enclose no disk of the surface.

A quad patch from :func:`quadcore.quadrangulate` is a planar layout in the
reference square or triangle.  :class:`EmbeddingPrecompute` precomputes, once per
patch topology (side counts and pattern controls), everything that does not
depend on where the patch lies on the surface:

* which layout vertices sit on which side, in order;
* a sparse linear map from the boundary positions to initial interior
  positions (a transfinite interpolant: the Coons patch for rectangles,
  Nielson's side-vertex interpolant for triangles), so "the planar layout
  mapped into the patch" costs one sparse product;
* the factorised matrix of one implicit Laplacian smoothing step with the
  boundary fixed.

:func:`embed_patch` then places the boundary (given, shared with the
neighbours), interpolates the interior, and alternates smoothing with
projection onto the surface, as Sketch Retopo does.  Every output vertex lies
on the surface (in a surface triangle, to rounding).

Closest-point projection folds quads over sharp creases: every point in the
wedge of a crease has its closest point on the crease line, so the points of
a patch that straddles one pile up there (on Fandisk, scaled Jacobians down
to about -0.9), and smoothing cannot spread them again because each round
projects them back.  A patch that comes out folded is therefore embedded a
second time, projecting along a normal field (the boundary's surface
normals carried inside by the same transfinite interpolant) with more
smoothing rounds, and the better of the two is kept.  Patches that do not
fold, nearly all on smooth surfaces, pay nothing for this.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from .compiled import kernel
from .connectivity import distinct
from ..patch.shapes import SHAPES

__all__ = ["EmbeddingPrecompute", "EmbeddedPatch", "embed_patch", "embed_in_region", "scaled_jacobians", "pinned_quads",
           "quad_normals", "DEFAULT_SMOOTHING_ROUNDS", "DEFAULT_SMOOTHING_STEP"]

#: Number of smooth-then-project rounds after the initial projection.
DEFAULT_SMOOTHING_ROUNDS = 2
#: Implicit step size of one smoothing round, relative to the uniform
#: Laplacian normalised by vertex degree (1 moves a vertex about half way to
#: the average of its neighbours' new positions).
DEFAULT_SMOOTHING_STEP = 1.0

_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
_TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3.0) / 2.0]])


def _mean_value_coordinates(points: np.ndarray, polygon: np.ndarray, block: int = 1024) -> np.ndarray:
    """Floater's mean-value coordinates of points strictly inside a counter-clockwise polygon, ``(n, m)``.

    Rows sum to one and reproduce linear functions; computed ``block``
    points at a time to bound the scratch memory.
    """
    weights = np.empty((len(points), len(polygon)))
    for first in range(0, len(points), block):
        d = polygon[None] - points[first:first + block, None]
        r = np.sqrt((d * d).sum(axis=2))
        ahead, r_ahead = np.roll(d, -1, axis=1), np.roll(r, -1, axis=1)
        cross = d[..., 0] * ahead[..., 1] - d[..., 1] * ahead[..., 0]
        # tan of half the angle each polygon edge subtends at the point.
        tan_half = (r * r_ahead - (d * ahead).sum(axis=2)) / np.maximum(cross, 1e-300)
        w = (np.roll(tan_half, 1, axis=1) + tan_half) / np.maximum(r, 1e-300)
        weights[first:first + block] = w / w.sum(axis=1, keepdims=True)
    return weights


def _side_lookup(params: np.ndarray, columns: np.ndarray, t: np.ndarray):
    """Sparse weights that evaluate a piecewise-linear side curve at ``t``.

    Parameters
    ----------
    params : ndarray of shape (m,)
        Increasing reference parameter of the side's vertices, 0 to 1.
    columns : ndarray of shape (m,)
        Layout vertex id of each of those vertices.
    t : ndarray of shape (n,)
        Where to evaluate, clipped to [0, 1].

    Returns
    -------
    cols : ndarray of shape (n, 2)
    weights : ndarray of shape (n, 2)
    """
    t = np.clip(t, 0.0, 1.0)
    segment = np.clip(np.searchsorted(params, t, side="right") - 1, 0, len(params) - 2)
    span = params[segment + 1] - params[segment]
    fraction = np.where(span > 0, (t - params[segment]) / np.where(span > 0, span, 1.0), 0.0)
    cols = np.stack([columns[segment], columns[segment + 1]], axis=1)
    weights = np.stack([1.0 - fraction, fraction], axis=1)
    return cols, weights


class EmbeddingPrecompute:
    """Everything about one quad patch that its position on the surface does not change.

    Parameters
    ----------
    patch : object
        The result of :func:`quadcore.quadrangulate` (``faces``, ``uv``,
        ``boundary``, ``corners``).
    step : float
        Implicit smoothing step (see :data:`DEFAULT_SMOOTHING_STEP`).

    Attributes
    ----------
    patch : object
        The quad patch itself.
    side_vertices : list of ndarray
        For side i, the layout vertex ids from corner i to corner i+1.
    interior : ndarray
        Layout vertex ids not on the boundary.
    """

    def __init__(self, patch, step: float = DEFAULT_SMOOTHING_STEP) -> None:
        self.patch = patch
        faces = np.asarray(patch.faces, dtype=np.int64)
        uv = np.asarray(patch.uv, dtype=np.float64)
        boundary = np.asarray(patch.boundary, dtype=np.int64)
        corners = np.asarray(patch.corners, dtype=np.int64)
        n_vertices = len(uv)
        n_sides = len(corners)
        self.n_vertices = n_vertices
        self.faces = faces

        position = {int(v): k for k, v in enumerate(boundary)}
        reference = SHAPES[n_sides].corners
        self.side_vertices = []
        side_params = []
        for i in range(n_sides):
            start = position[int(corners[i])]
            stop = position[int(corners[(i + 1) % n_sides])]
            if stop <= start:
                stop += len(boundary)
            ids = boundary[np.arange(start, stop + 1) % len(boundary)]
            a, b = reference[i], reference[(i + 1) % n_sides]
            t = (uv[ids] - a) @ (b - a) / float((b - a) @ (b - a))
            t[0], t[-1] = 0.0, 1.0
            self.side_vertices.append(ids)
            side_params.append(np.maximum.accumulate(np.clip(t, 0.0, 1.0)))

        is_boundary = np.zeros(n_vertices, dtype=bool)
        is_boundary[boundary] = True
        self.interior = np.flatnonzero(~is_boundary)
        self.boundary_mask = is_boundary
        n_interior = len(self.interior)
        self._side_params = side_params
        self._corners = corners
        self._layout = uv
        #: Each quad's corners rotated by one either way (for scaled Jacobians).
        self.next_corners = faces[:, [1, 2, 3, 0]]
        self.previous_corners = faces[:, [3, 0, 1, 2]]
        #: For every layout vertex, its row among the interior vertices (-1 on the boundary).
        self.interior_rows = np.full(n_vertices, -1, dtype=np.int64)
        self.interior_rows[self.interior] = np.arange(n_interior)

        # Uniform graph Laplacian over quad edges.
        ends = np.concatenate([faces, self.next_corners], axis=0).reshape(2, -1)
        low, high = np.minimum(ends[0], ends[1]), np.maximum(ends[0], ends[1])
        keys = distinct(low * n_vertices + high)
        low, high = keys // n_vertices, keys % n_vertices
        adjacency = scipy.sparse.csr_matrix(
            (np.ones(2 * len(keys)), (np.concatenate([low, high]), np.concatenate([high, low]))),
            shape=(n_vertices, n_vertices))
        degree = np.asarray(adjacency.sum(axis=1)).ravel()
        self.step = float(step)
        self._degree_interior = degree[self.interior][:, None]
        rows_interior = adjacency[self.interior]
        keep_boundary = scipy.sparse.diags(is_boundary.astype(np.float64))
        # Interior-to-boundary couplings, applied to full position arrays.
        self._coupling_boundary = (rows_interior @ keep_boundary).tocsr() * self.step
        if n_interior:
            system = (scipy.sparse.diags((1.0 + self.step) * degree[self.interior])
                      - self.step * rows_interior[:, self.interior]).tocsc()
            self._factor = scipy.sparse.linalg.splu(system)
        else:
            self._factor = None

    @functools.cached_property
    def interpolation(self) -> scipy.sparse.csr_matrix:
        """Sparse map from boundary positions to initial interior positions (a transfinite interpolant).

        The Coons patch for rectangles, Nielson's side-vertex interpolant
        for triangles, mean-value coordinates on the layout's boundary for
        the other shapes (:attr:`quadcore.shapes.Shape.interpolant`); rows
        are interior vertices, columns layout vertices.
        Built on first use (only the projection embedding needs it).
        """
        n_interior = len(self.interior)
        corners = self._corners
        side_params = self._side_params
        p = self._layout[self.interior]
        rows, cols, weights = [], [], []

        def add(columns, w):
            # columns and w: (n_interior, k) vertex ids and their weights.
            rows.append(np.repeat(np.arange(n_interior), columns.shape[1]))
            cols.append(columns.ravel())
            weights.append(w.ravel())

        interpolant = SHAPES[len(corners)].interpolant
        if interpolant == "mean-value":
            boundary = np.asarray(self.patch.boundary, dtype=np.int64)
            add(np.broadcast_to(boundary, (n_interior, len(boundary))),
                _mean_value_coordinates(p, self._layout[boundary]))
        elif interpolant == "coons":
            u, v = p[:, 0], p[:, 1]
            lookups = [(0, u, 1.0 - v), (1, v, u), (2, 1.0 - u, v), (3, 1.0 - v, 1.0 - u)]
            for side, t, blend in lookups:
                c, w = _side_lookup(side_params[side], self.side_vertices[side], t)
                add(c, w * blend[:, None])
            corner_blend = [(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v]
            for k in range(4):
                add(np.full((n_interior, 1), corners[k]), -corner_blend[k][:, None])
        else:
            # Barycentric coordinates in the reference triangle.
            e1, e2 = _TRIANGLE[1] - _TRIANGLE[0], _TRIANGLE[2] - _TRIANGLE[0]
            inverse = np.linalg.inv(np.stack([e1, e2], axis=1))
            local = (p - _TRIANGLE[0]) @ inverse.T
            bary = np.clip(np.stack([1.0 - local[:, 0] - local[:, 1], local[:, 0], local[:, 1]], axis=1),
                           0.0, 1.0)
            bary /= bary.sum(axis=1, keepdims=True)
            # Nielson's side-vertex interpolant: from each corner k, the line
            # through the point meets the opposite side; interpolate linearly
            # between the corner and that side point, and blend the three with
            # weights that make side i reproduce exactly on side i.
            products = np.stack([bary[:, 1] * bary[:, 2], bary[:, 2] * bary[:, 0], bary[:, 0] * bary[:, 1]],
                                axis=1) ** 2
            blend = products / products.sum(axis=1, keepdims=True)
            for k in range(3):
                side = (k + 1) % 3  # side opposite corner k runs from corner k+1 to k+2
                b_k = bary[:, k]
                rest = np.maximum(1.0 - b_k, 1e-300)
                t = bary[:, (k + 2) % 3] / rest
                c, w = _side_lookup(side_params[side], self.side_vertices[side], t)
                add(c, w * (blend[:, k] * (1.0 - b_k))[:, None])
                add(np.full((n_interior, 1), corners[k]), (blend[:, k] * b_k)[:, None])
        return scipy.sparse.csr_matrix(
            (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
            shape=(n_interior, self.n_vertices))

    @property
    def n_faces(self) -> int:
        """Number of quads."""
        return len(self.faces)

    def smooth(self, positions: np.ndarray) -> np.ndarray:
        """One implicit Laplacian smoothing step of the interior, boundary fixed.

        Parameters
        ----------
        positions : ndarray of shape (n_vertices, 3)
            Current positions (boundary rows are read, interior rows are the
            starting point).

        Returns
        -------
        ndarray of shape (n_interior, 3)
            New interior positions.
        """
        rhs = self._degree_interior * positions[self.interior] + self._coupling_boundary @ positions
        return self._factor.solve(rhs)


@dataclass
class EmbeddedPatch:
    """A quad patch placed on the surface.

    Attributes
    ----------
    topology : EmbeddingPrecompute
        The shared precomputation (and through it the planar patch).
    points : ndarray of shape (n_vertices, 3)
        Vertex positions, all on the surface.
    triangles : ndarray of shape (n_vertices,)
        Surface triangle under each vertex.
    jacobians : ndarray of shape (n_faces,)
        Scaled Jacobian of every quad (minimum over its corners) measured
        against the surface normal.
    """

    topology: EmbeddingPrecompute
    points: np.ndarray
    triangles: np.ndarray
    jacobians: np.ndarray = field(repr=False)

    @property
    def faces(self) -> np.ndarray:
        """Quads as (n_faces, 4) vertex ids, counter-clockwise seen from outside."""
        return self.topology.faces

    @property
    def min_scaled_jacobian(self) -> float:
        """Worst quad of the patch (1 is a perfect square corner, <= 0 a fold)."""
        return float(self.jacobians.min()) if len(self.jacobians) else 1.0

    @property
    def mean_scaled_jacobian(self) -> float:
        """Average quad of the patch."""
        return float(self.jacobians.mean()) if len(self.jacobians) else 1.0

    @property
    def folded_faces(self) -> np.ndarray:
        """Ids of the quads that fold over or flip against the surface (scaled Jacobian <= 0)."""
        return np.flatnonzero(self.jacobians <= 0)


def scaled_jacobians(points: np.ndarray, faces: np.ndarray, normals: np.ndarray, *, next_corners=None,
                     previous_corners=None) -> np.ndarray:
    """Scaled Jacobian of quads on a surface.

    At each corner, the sine of the angle between its two edges, signed by
    the surface normal; the quad's value is the minimum over its corners.

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    faces : ndarray of shape (f, 4)
    normals : ndarray of shape (f, 3)
        Surface normal to measure each quad against.
    next_corners, previous_corners : ndarray of shape (f, 4), optional
        ``faces`` rotated by one corner either way, if already at hand.

    Returns
    -------
    ndarray of shape (f,)
        In [-1, 1]; negative means the quad is folded against the surface.
    """
    if len(faces) == 0:
        return np.empty(0)
    if next_corners is None:
        next_corners, previous_corners = faces[:, [1, 2, 3, 0]], faces[:, [3, 0, 1, 2]]
    return _smallest_corner_sines(np.ascontiguousarray(points, dtype=np.float64), faces, next_corners,
                                  previous_corners, np.ascontiguousarray(normals, dtype=np.float64))


@kernel
def _smallest_corner_sines(points, faces, next_corners, previous_corners, normals):
    """The smallest signed corner sine of each quad (see :func:`scaled_jacobians`): one compiled loop, where
    numpy took some thirty calls on a patch's few dozen quads, three times per smoothing round."""
    out = np.empty(faces.shape[0])
    for f in range(faces.shape[0]):
        nx, ny, nz = normals[f, 0], normals[f, 1], normals[f, 2]
        smallest = np.inf
        for k in range(faces.shape[1]):
            c, a, b = faces[f, k], next_corners[f, k], previous_corners[f, k]
            cx, cy, cz = points[c, 0], points[c, 1], points[c, 2]
            fx, fy, fz = points[a, 0] - cx, points[a, 1] - cy, points[a, 2] - cz
            px, py, pz = points[b, 0] - cx, points[b, 1] - cy, points[b, 2] - cz
            signed = (fy * pz - fz * py) * nx + (fz * px - fx * pz) * ny + (fx * py - fy * px) * nz
            squared = (fx * fx + fy * fy + fz * fz) * (px * px + py * py + pz * pz)
            # (A corner with a zero-length edge counts as folded.)
            value = signed / np.sqrt(squared) if squared > 0 else -1.0
            if value < smallest or value != value:
                smallest = value
        out[f] = smallest
    return out


def embed_patch(topology: EmbeddingPrecompute, side_points, surface, *, side_triangles=None,
                rounds: int = DEFAULT_SMOOTHING_ROUNDS) -> EmbeddedPatch:
    """Place a quad patch on the surface within its boundary.

    Parameters
    ----------
    topology : EmbeddingPrecompute
    side_points : sequence of ndarray
        For each side i of the patch, its ``sides[i] + 1`` boundary points
        from corner i to corner i+1, already on the surface.
    surface : quadcore.surface.Surface
    side_triangles : sequence of ndarray, optional
        Surface triangle under each of those points; looked up when omitted.
    rounds : int
        Smoothing-then-projection rounds after the initial projection.

    Returns
    -------
    EmbeddedPatch
    """
    positions = np.empty((topology.n_vertices, 3))
    for ids, points in zip(topology.side_vertices, side_points):
        if len(points) != len(ids):
            raise ValueError(f"side has {len(ids) - 1} edges in the patch but {len(points) - 1} points were given")
        positions[ids] = points
    triangles = np.full(topology.n_vertices, -1, dtype=np.int64)
    # The boundary is on the surface already; its triangle ids are needed
    # for the quality normals and the projection directions.
    if side_triangles is None:
        boundary = np.flatnonzero(topology.boundary_mask)
        triangles[boundary] = surface.closest_points(positions[boundary]).triangles
    else:
        for ids, side in zip(topology.side_vertices, side_triangles):
            triangles[ids] = side
    interior = topology.interior
    if not len(interior):
        return _embedded(topology, positions, triangles, surface)
    start = topology.interpolation @ positions
    positions[interior] = start
    for round_index in range(rounds + 1):
        if round_index:
            positions[interior] = topology.smooth(positions)
        positions[interior], triangles[interior] = surface.project(positions[interior])
    embedded = _embedded(topology, positions, triangles, surface)
    if embedded.min_scaled_jacobian > 0:
        return embedded
    # Closest points fold the patch.  Across a crease they pile up on the
    # crease line (every point in the crease's wedge has its closest point on
    # it), and smoothing cannot pull them apart again because each round
    # projects them back there.  Project along a normal field instead: the
    # surface normals of the boundary carried into the interior by the same
    # transfinite interpolant as the positions, so the lines of projection
    # turn gradually from one face's normal to the other's and spread the
    # points over both faces.  Keep whichever embedding is better.
    field = np.zeros((topology.n_vertices, 3))
    boundary = topology.boundary_mask
    field[boundary] = surface.face_normals[triangles[boundary]]
    directions = topology.interpolation @ field
    positions = positions.copy()
    triangles = triangles.copy()
    positions[interior] = start
    # Only folded patches get here: afford more rounds, since the smoothing
    # is what pulls apart points that a crease had gathered.
    for round_index in range(UNFOLD_ROUNDS_FACTOR * max(rounds, 1) + 1):
        if round_index:
            positions[interior] = topology.smooth(positions)
        positions[interior], triangles[interior] = _project_along(surface, positions[interior], directions)
    along = _embedded(topology, positions, triangles, surface)
    return along if along.min_scaled_jacobian > embedded.min_scaled_jacobian else embedded


#: Rounds of the embedding along the normal field, per round of the
#: closest-point embedding it replaces.
UNFOLD_ROUNDS_FACTOR = 5

#: How much farther than the closest point a projection along the normal
#: field may move a point (beyond that, the closest point is used).
PROJECTION_REACH = 3.0


def _project_along(surface, points: np.ndarray, directions: np.ndarray):
    """Project points onto the surface along their directions, by closest point where that finds nothing."""
    closest = surface.closest_points(points)
    reach = PROJECTION_REACH * closest.distances + 1e-6 * surface.mean_edge_length
    along, triangles, found = surface.project_along(points, directions, reach)
    along[~found] = closest.points[~found]
    triangles[~found] = closest.triangles[~found]
    return along, triangles


def _jacobians(topology: EmbeddingPrecompute, positions: np.ndarray, triangles: np.ndarray, surface) -> np.ndarray:
    """Scaled Jacobians of the patch's quads against the mean surface normal under each quad's corners."""
    return scaled_jacobians(positions, topology.faces, quad_normals(topology, triangles, surface),
                            next_corners=topology.next_corners,
                            previous_corners=topology.previous_corners)


def _embedded(topology: EmbeddingPrecompute, positions: np.ndarray, triangles: np.ndarray, surface) -> EmbeddedPatch:
    return EmbeddedPatch(topology, positions, triangles, _jacobians(topology, positions, triangles, surface))


#: Passes of the fold guard per smoothing round (each puts back the vertices
#: of quads that the round folded).
GUARD_PASSES = 8


def embed_in_region(topology: EmbeddingPrecompute, side_points, side_triangles, region, surface, *,
                    rounds: int = DEFAULT_SMOOTHING_ROUNDS) -> EmbeddedPatch:
    """Place a quad patch on the surface through its region's map onto the reference polygon.

    The planar layout is carried through the inverse of the region's map
    (:class:`quadcore.region.PatchRegion`), so every vertex lands in the
    region: on the part of the surface the patch covers, never on another
    sheet.  Smoothing moves vertices in the polygon (a displacement in space
    turned into one in the plane by the map's local linear part), so they
    stay in the region too, and a move that would fold a quad is taken back.

    Parameters
    ----------
    topology : EmbeddingPrecompute
    side_points, side_triangles : sequence of ndarray
        For each side i, its ``sides[i] + 1`` points on the surface and their
        surface triangles, from corner i to corner i+1.
    region : quadcore.region.PatchRegion
        The region the sides enclose (its boundary through these points).
    surface : quadcore.surface.Surface
    rounds : int
        Smoothing rounds.

    Returns
    -------
    EmbeddedPatch
    """
    positions = np.empty((topology.n_vertices, 3))
    triangles = np.full(topology.n_vertices, -1, dtype=np.int64)
    for ids, points, side in zip(topology.side_vertices, side_points, side_triangles):
        if len(points) != len(ids):
            raise ValueError(f"side has {len(ids) - 1} edges in the patch but {len(points) - 1} points were given")
        positions[ids] = points
        triangles[ids] = side
    interior = topology.interior
    if not len(interior):
        return _embedded(topology, positions, triangles, surface)
    uv = topology._layout[interior].copy()
    faces, bary = region.locate(uv)
    positions[interior] = region.evaluate(faces, bary)
    triangles[interior] = region.parents[faces]
    jacobians = _jacobians(topology, positions, triangles, surface)
    rows = topology.interior_rows
    for _ in range(rounds):
        target = topology.smooth(positions)
        step = np.einsum("nij,nj->ni", region.space_to_plane(faces), target - positions[interior])
        old = (uv, faces, bary, positions[interior], triangles[interior])
        uv = uv + step
        faces, bary = region.locate(uv, hint=faces)
        positions[interior] = region.evaluate(faces, bary)
        triangles[interior] = region.parents[faces]
        for _ in range(GUARD_PASSES):
            candidate = _jacobians(topology, positions, triangles, surface)
            worse = (candidate <= 0) & (candidate < jacobians)
            if not worse.any():
                jacobians = candidate
                break
            # Take back the moves of every vertex of a quad the round folded.
            back = rows[distinct(topology.faces[worse])]
            back = back[back >= 0]
            uv[back], faces[back], bary[back] = old[0][back], old[1][back], old[2][back]
            positions[interior[back]], triangles[interior[back]] = old[3][back], old[4][back]
        else:
            uv, faces, bary = old[0], old[1], old[2]
            positions[interior], triangles[interior] = old[3], old[4]
    if (jacobians <= 0).any():
        _untangle(topology, region, surface, uv, faces, bary, positions, triangles, jacobians)
        jacobians = _jacobians(topology, positions, triangles, surface)
    if (jacobians <= 0).any():
        # The one-vertex search is stuck where a whole row of vertices has
        # to move together (a thin strip of quads pressed against a side);
        # move them all at once, then let the search polish the result.
        if _untangle_together(topology, region, surface, uv, faces, bary, positions, triangles, jacobians):
            _untangle(topology, region, surface, uv, faces, bary, positions, triangles, jacobians)
            jacobians = _jacobians(topology, positions, triangles, surface)
    return EmbeddedPatch(topology, positions, triangles, jacobians)


#: Passes of the untangling search over the vertices of folded quads.
UNTANGLE_PASSES = 12
#: Candidate moves of a vertex per pass: directions, and step lengths in
#: units of its quads' size in the polygon.
UNTANGLE_DIRECTIONS = 12
UNTANGLE_STEPS = (0.05, 0.15, 0.3, 0.6)
#: Once a patch has a folded quad, the search goes on until every quad's
#: scaled Jacobian is above this (or no move helps): a quad just short of
#: folding is no better to an artist.
UNTANGLE_TARGET = 0.2


def pinned_quads(topology: EmbeddingPrecompute, positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Quads whose fold the boundary decides: all corners on the boundary, or a flat or reversed corner there.

    A corner whose three vertices are all on the patch's boundary is fixed
    by the boundary points: a side vertex of valence 2 (the layout puts two
    edges of one quad along the side: a 180 degree corner on a straight
    side, whichever way rounding and curvature turn it), or any corner of a
    quad of boundary vertices only.  No placement of the interior changes
    it, so a fold there is the layout's or the boundary's, not the
    embedding's.

    Parameters
    ----------
    topology : EmbeddingPrecompute
    positions : ndarray of shape (n_vertices, 3)
    normals : ndarray of shape (n_faces, 3)
        The normal each quad is measured against (as for :func:`scaled_jacobians`).

    Returns
    -------
    ndarray of bool, shape (n_faces,)
    """
    corner = positions[topology.faces]
    following = positions[topology.next_corners] - corner
    preceding = positions[topology.previous_corners] - corner
    turn = (np.cross(following, preceding) * normals[:, None, :]).sum(axis=2)
    scale = np.sqrt((following * following).sum(axis=2) * (preceding * preceding).sum(axis=2))
    edge = topology.boundary_mask
    fixed = edge[topology.faces] & edge[topology.next_corners] & edge[topology.previous_corners]
    return ((turn <= PINNED_FLATNESS * scale) & fixed).any(axis=1) | edge[topology.faces].all(axis=1)


def quad_normals(topology: EmbeddingPrecompute, triangles: np.ndarray, surface) -> np.ndarray:
    """The mean surface normal under each quad's corners: what its scaled Jacobian is measured against."""
    normals = surface.face_normals[triangles[topology.faces]].sum(axis=1)
    normals /= np.maximum(np.sqrt((normals * normals).sum(axis=1, keepdims=True)), 1e-300)
    return normals


#: A boundary-fixed corner whose sine is below this counts as flat (pinned), whichever way rounding turns it.
PINNED_FLATNESS = 1e-3


def _vertex_quads(topology: EmbeddingPrecompute) -> tuple[np.ndarray, np.ndarray]:
    """The quads around each layout vertex, as CSR offsets and quad ids."""
    cached = getattr(topology, "_vertex_quads", None)
    if cached is None:
        flat = topology.faces.ravel()
        order = np.argsort(flat, kind="stable")
        offsets = np.r_[0, np.cumsum(np.bincount(flat, minlength=topology.n_vertices))]
        cached = topology._vertex_quads = (offsets, order // 4)
    return cached


def _untangle(topology, region, surface, uv, faces, bary, positions, triangles, jacobians) -> None:
    """Move interior vertices of folded quads, one at a time, to where their quads fold least.

    A derivative-free local search in the polygon (so every candidate stays
    in the region): each vertex of a folded quad tries moves in several
    directions and lengths and keeps the one that raises the smallest
    scaled Jacobian of its quads the most.  Updates the arrays in place.
    """
    offsets, quad_ids = _vertex_quads(topology)
    rows = topology.interior_rows
    quad_faces = topology.faces
    angles = np.arange(UNTANGLE_DIRECTIONS) * 2 * np.pi / UNTANGLE_DIRECTIONS
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    layout = np.asarray(topology.patch.uv, dtype=np.float64)
    for _ in range(UNTANGLE_PASSES):
        folded = np.flatnonzero(jacobians < UNTANGLE_TARGET)
        if not len(folded):
            return
        vertices = [v for v in distinct(quad_faces[folded]).tolist() if rows[v] >= 0]
        moved = False
        for vertex in vertices:
            row = rows[vertex]
            quads = quad_ids[offsets[vertex]:offsets[vertex + 1]]
            corners = quad_faces[quads]
            size = np.linalg.norm(np.diff(layout[corners], axis=1), axis=2).mean()
            candidates = uv[row] + (np.asarray(UNTANGLE_STEPS)[:, None, None] * size
                                    * directions[None]).reshape(-1, 2)
            cand_faces, cand_bary = region.locate(candidates, hint=np.full(len(candidates), faces[row]))
            cand_points = region.evaluate(cand_faces, cand_bary)
            cand_triangles = region.parents[cand_faces]
            # Every candidate's quads: corners with the vertex put at the candidate.
            n_candidates = len(candidates)
            points = np.broadcast_to(positions[corners], (n_candidates,) + corners.shape + (3,)).copy()
            tris = np.broadcast_to(triangles[corners], (n_candidates,) + corners.shape).copy()
            at = corners == vertex
            points[:, at] = cand_points[:, None]
            tris[:, at] = cand_triangles[:, None]
            normals = surface.face_normals[tris].sum(axis=2).reshape(-1, 3)
            values = scaled_jacobians(points.reshape(-1, 3), np.arange(points.shape[0] * points.shape[1] * 4)
                                      .reshape(-1, 4), normals).reshape(n_candidates, len(quads))
            scores = values.min(axis=1)
            best = int(np.argmax(scores))
            if scores[best] > jacobians[quads].min():
                uv[row], faces[row], bary[row] = candidates[best], cand_faces[best], cand_bary[best]
                positions[vertex], triangles[vertex] = cand_points[best], cand_triangles[best]
                jacobians[quads] = values[best]
                moved = True
        if not moved:
            return


#: The corner sines the joint untangling asks for, one after the other, each
#: run starting where the last one ended (one margin, a little above a fold:
#: the normals move with the vertices, and the one-vertex search then
#: polishes further; more margins cost more than they gain).
UNTANGLE_TOGETHER_MARGINS = (0.05,)
#: Quasi-Newton runs per margin (each new run picks up the surface normals
#: where the vertices have gone) and their iterations in all (about 3
#: energy evaluations each): a patch whose boundary leaves no fold-free
#: embedding costs at most this much per update.
UNTANGLE_TOGETHER_RUNS = 3
UNTANGLE_TOGETHER_ITERATIONS = 50
#: Rings of quads around the folded ones whose interior vertices move, and
#: at most how many vertices (BFGS keeps a dense matrix of twice as many
#: rows and columns: 8 MB at this size).
UNTANGLE_TOGETHER_RINGS = 4
UNTANGLE_TOGETHER_MOST_VERTICES = 500


def _plane_to_space(region, faces: np.ndarray) -> np.ndarray:
    """How a point of each given region face moves in space per unit move in the polygon, (k, 3, 2)."""
    p = region.points[region.faces[faces]]
    q = region.uv[region.faces[faces]]
    edges = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)
    images = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]], axis=2)
    det = images[:, 0, 0] * images[:, 1, 1] - images[:, 0, 1] * images[:, 1, 0]
    safe = np.where(det != 0, det, 1.0)
    inverse = np.stack([np.stack([images[:, 1, 1], -images[:, 0, 1]], axis=1),
                        np.stack([-images[:, 1, 0], images[:, 0, 0]], axis=1)], axis=1) / safe[:, None, None]
    inverse[det == 0] = 0.0
    return edges @ inverse


def _quads_of(topology: EmbeddingPrecompute, vertices: np.ndarray) -> np.ndarray:
    """The quads that use any of the given vertices."""
    offsets, quad_ids = _vertex_quads(topology)
    return distinct(np.concatenate([quad_ids[offsets[v]:offsets[v + 1]] for v in vertices.tolist()]))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products along the last axis (np.cross is several times slower on small arrays)."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


class _JointUntangling:
    """The energy :func:`_untangle_together` minimises, over the polygon places of some interior vertices.

    ``sum over corners of max(0, margin - sine)**2``, where a corner's sine
    is the one its quad's scaled Jacobian takes the minimum of, with the
    exact gradient through the region's piecewise-linear map (the surface
    normals held fixed within one run).
    """

    def __init__(self, topology, region, positions, triangles, moving, hint):
        self.region = region
        self.moving = moving
        quads = _quads_of(topology, moving)
        self.quads = quads
        self.corners = topology.faces[quads]
        self.following = topology.next_corners[quads]
        self.preceding = topology.previous_corners[quads]
        # Gradients gathered per moving vertex: a corner's terms go to its
        # three vertices; those of fixed vertices are dropped.
        slot = np.full(topology.n_vertices, len(moving), dtype=np.int64)
        slot[moving] = np.arange(len(moving))
        self.slots = np.concatenate([slot[self.following].ravel(), slot[self.preceding].ravel(),
                                     slot[self.corners].ravel()])
        self.positions = positions.copy()
        self.triangles = triangles.copy()
        self.hint = hint.copy()

    def place(self, x: np.ndarray):
        """Put the moving vertices at polygon places ``x`` (flattened); their region faces and barycentrics."""
        faces, bary = self.region.locate(x.reshape(-1, 2), hint=self.hint)
        self.hint = faces  # the next place is near: a short walk from here
        self.positions[self.moving] = self.region.evaluate(faces, bary)
        self.triangles[self.moving] = self.region.parents[faces]
        return faces, bary

    def __call__(self, x: np.ndarray, margin: float, normals: np.ndarray):
        faces, _ = self.place(x)
        corner = self.positions[self.corners]
        u = self.positions[self.following] - corner
        w = self.positions[self.preceding] - corner
        squared_u = np.maximum((u * u).sum(axis=2, keepdims=True), 1e-300)
        squared_w = np.maximum((w * w).sum(axis=2, keepdims=True), 1e-300)
        scale = np.sqrt(squared_u * squared_w)
        sine = (_cross(u, w) * normals).sum(axis=2, keepdims=True) / scale
        short = np.maximum(margin - sine, 0.0)
        weight = -2.0 * short
        d_u = (_cross(w, normals) / scale - sine * u / squared_u) * weight
        d_w = (_cross(normals, u) / scale - sine * w / squared_w) * weight
        terms = np.concatenate([d_u.reshape(-1, 3), d_w.reshape(-1, 3), -(d_u + d_w).reshape(-1, 3)])
        n = len(self.moving) + 1
        gradient = np.stack([np.bincount(self.slots, terms[:, k], minlength=n)[:-1] for k in range(3)], axis=1)
        in_plane = np.einsum("kij,ki->kj", _plane_to_space(self.region, faces), gradient)
        return float((short * short).sum()), in_plane.ravel()


def _untangle_together(topology, region, surface, uv, faces, bary, positions, triangles, jacobians) -> bool:
    """Move the interior vertices around the folded quads jointly until no corner folds, if they can.

    Minimises :class:`_JointUntangling`'s energy over the vertices' places
    in the polygon (so they stay in the region) by BFGS: scipy's L-BFGS-B
    spent more time in its threaded linear algebra than in the energy on
    the tens of variables this has, on a busy machine.  Folds that no
    single vertex can undo, such as a row of vertices pressed against a
    side, come undone this way.  The arrays are updated in place, and only
    if the patch's smallest scaled Jacobian improves.

    Returns
    -------
    bool
        Whether anything moved.
    """
    import scipy.optimize  # only folded patches get here: its import is paid on the first

    folded = np.flatnonzero(jacobians <= 0)
    normals = quad_normals(topology, triangles, surface)
    if pinned_quads(topology, positions, normals)[folded].all():
        return False  # the boundary decides every fold: no interior move undoes one
    moving = distinct(topology.faces[folded])
    for _ in range(UNTANGLE_TOGETHER_RINGS):
        wider = distinct(topology.faces[_quads_of(topology, moving)])
        if len(wider) > UNTANGLE_TOGETHER_MOST_VERTICES:
            break
        moving = wider
    moving = moving[topology.interior_rows[moving] >= 0]
    if not 0 < len(moving) <= UNTANGLE_TOGETHER_MOST_VERTICES:
        return False  # nothing to move, or folds all over a big patch (left to the one-vertex search)
    rows = topology.interior_rows[moving]
    energy = _JointUntangling(topology, region, positions, triangles, moving, faces[rows])
    start = best = float(jacobians.min())
    best_x = x = uv[rows].ravel().copy()
    budget = UNTANGLE_TOGETHER_ITERATIONS
    for margin in UNTANGLE_TOGETHER_MARGINS:
        for _ in range(UNTANGLE_TOGETHER_RUNS):
            if budget <= 0:
                break
            energy.place(x)
            normals = quad_normals(topology, energy.triangles, surface)[energy.quads][:, None, :]
            result = scipy.optimize.minimize(energy, x, args=(margin, normals), jac=True, method="BFGS",
                                             options=dict(maxiter=budget))
            budget -= result.nit
            still = np.array_equal(result.x, x)
            x = result.x
            energy.hint = energy.place(x)[0]
            # Measured with the normals where the vertices are now.
            value = float(_jacobians(topology, energy.positions, energy.triangles, surface).min())
            if still or value > 0:
                break
        if value > best:
            best, best_x = value, x.copy()
        if best <= 0 or budget <= 0:
            break  # no fold-free places even for the smallest margin, or out of time
        x = best_x.copy()
    if best <= start:
        return False
    energy.hint = faces[rows]
    faces[rows], bary[rows] = energy.place(best_x)
    uv[rows] = best_x.reshape(-1, 2)
    positions[moving], triangles[moving] = energy.positions[moving], energy.triangles[moving]
    jacobians[:] = _jacobians(topology, positions, triangles, surface)
    return True
