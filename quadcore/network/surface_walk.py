"""Straight walks on the surface between nearby points: the curve a stroke or a drawn side takes between its points.

Between two points on the surface a few triangles apart, the walk follows
the section of the surface by the plane through both points that contains
their mean surface normal, from triangle to neighbouring triangle across
the edges the plane cuts, until it reaches the triangle of the end point.
It never leaves the surface (every point is on a mesh edge, every segment in
a triangle) nor jumps to another sheet (it only crosses edges into the face
across them), and it costs one small step per triangle crossed, where a
geodesic solve (:func:`quadcore.network.curves.trace_path`) costs a
millisecond or more even for a short hop.  For nearby points on a surface
that bends little between them the section is the straight line a geodesic
would be; a hop that is long, meets an open or non-manifold edge, or
misses its end triangle is traced as a geodesic instead.
"""

from __future__ import annotations

import numpy as np

from .connectivity import connectivity
from .curves import SNAP, SurfacePath, barycentric, locate_path, trace_path

__all__ = ["walk_path", "inside_faces", "MAX_WALK_EDGES", "MAX_WALK_STEPS"]

#: Hops longer than this many mean edge lengths are traced as geodesics (a plane section that far may stray).
MAX_WALK_EDGES = 12.0
#: Barycentric slack for the end point to count as inside the face a walk reached.
INSIDE = 1e-9
#: How far (in mean edge lengths) the end point may lie off the plane of the face a walk reached and still be in
#: it: a point of another sheet may project inside a face (a thin fold, a scan's crease) without being on it.
ON_FACE = 1e-6
#: How far inside its face (in barycentric terms) a drawn point is moved (:func:`inside_faces`).
INSIDE_SHIFT = 1e-6
#: Triangles a walk may cross before it is given up (and the hop traced as a geodesic).
MAX_WALK_STEPS = 200
#: The next corner of a triangle after each of its three (what ``np.roll(..., -1, axis=1)`` gives, without its
#: cost on every round of a walk).
_NEXT = np.array([1, 2, 0])


def _walk_hops(surface, starts: np.ndarray, start_faces: np.ndarray, ends: np.ndarray, end_faces: np.ndarray):
    """Walk every hop at once, one triangle a round.

    Returns
    -------
    owner, step, crossing, entered : ndarrays
        For every edge crossed: its hop, its rank within the hop, the
        crossing point and the face entered there.
    failed : ndarray of bool, shape (n,)
        Hops whose walk did not reach their end triangle.
    reached : ndarray of int, shape (n,)
        The face each hop's walk ended in, which holds its end point (within
        :data:`INSIDE`; the end's own face may be a neighbour, the point
        being on or a hair off their edge).
    """
    topology = connectivity(surface)
    triangles, points = surface.triangles, surface.points
    n = len(starts)
    chords = ends - starts
    lengths2 = np.einsum("ij,ij->i", chords, chords)
    cuts = np.cross(chords, surface.face_normals[start_faces] + surface.face_normals[end_faces])
    failed = (lengths2 == 0.0) | ~cuts.any(axis=1)
    active = np.flatnonzero((start_faces != end_faces) & ~failed)
    faces = start_faces.copy()
    entry = np.full((n, 2), -1, dtype=np.int64)
    found = []
    on_face = ON_FACE * surface.mean_edge_length
    # Degenerate triangles (no barycentric coordinates) and edges the plane does not cross (no fraction) give
    # NaN and inf, which the tests below refuse: one errstate for all the rounds rather than two a round.
    with np.errstate(invalid="ignore", divide="ignore"):
        for step in range(MAX_WALK_STEPS):
            if len(active):
                # Done where the end point lies in the face reached (on an edge it lies in both faces there):
                # inside it seen along its normal, and on its plane.
                reached = faces[active]
                corners = triangles[reached]                                     # (m, 3)
                corner_points = points[corners]                                  # (m, 3, 3)
                inside = (barycentric(ends[active], corner_points) >= -INSIDE).all(axis=1)
                off_plane = np.einsum("ij,ij->i", ends[active] - corner_points[:, 0],
                                      surface.face_normals[reached])
                going_on = ~((inside & (np.abs(off_plane) <= on_face)
                               & _on_shared(surface, ends[active], reached, end_faces[active]))
                              | (reached == end_faces[active]))
                active, corners, corner_points = active[going_on], corners[going_on], corner_points[going_on]
            if not len(active):
                break
            offsets = corner_points - starts[active, None]                      # (m, 3, 3)
            heights = np.einsum("ijk,ik->ij", offsets, cuts[active])            # (m, 3)
            above = heights >= 0.0
            # Column j of a face's corners, and of what is worked out at them, is its edge from corner j to
            # corner j + 1.
            following = corners[:, _NEXT]
            crosses = above != above[:, _NEXT]
            came_in = (((corners == entry[active, :1]) & (following == entry[active, 1:])) |
                       ((corners == entry[active, 1:]) & (following == entry[active, :1])))
            usable = crosses & ~came_in
            ha, hb = heights, heights[:, _NEXT]
            fraction = np.where(usable, ha / np.where(usable, ha - hb, 1.0), 0.0)
            a, b = corner_points, corner_points[:, _NEXT]
            at = a + fraction[..., None] * (b - a)                                # (m, 3, 3)
            along = np.einsum("ijk,ik->ij", at - starts[active, None], chords[active]) / lengths2[active, None]
            along = np.where(usable, along, -np.inf)
            best = along.argmax(axis=1)
            rows = np.arange(len(active))
            best_along = along[rows, best]
            across = topology.neighbours(faces[active])[rows, best]
            lost = ~np.isfinite(best_along) | (best_along > 1.0 + 1e-9) | (across < 0)
            failed[active[lost]] = True
            going = ~lost
            hops = active[going]
            found.append((hops, np.full(len(hops), step), at[rows[going], best[going]], across[going]))
            entry[hops, 0] = corners[rows[going], best[going]]
            entry[hops, 1] = following[rows[going], best[going]]
            faces[hops] = across[going]
            active = hops
    failed[active] = True
    if not found:
        return (np.empty(0, dtype=np.int64),) * 2 + (np.empty((0, 3)), np.empty(0, dtype=np.int64), failed, faces)
    owner, step, crossing, entered = (np.concatenate(parts) for parts in zip(*found))
    return owner, step, crossing, entered, failed, faces


def _on_shared(surface, points: np.ndarray, reached: np.ndarray, own: np.ndarray) -> np.ndarray:
    """Whether each point, as its own face sees it, lies on the part of it the reached face shares (an edge or a
    vertex): only then is it in the reached face for every later reading.  At a crease a point a hair inside
    its own face can still project inside the neighbour's; located there it would be on their edge, and read
    back from its closest point (a session) inside its own face, with no face shared with the walk before it."""
    corners = surface.triangles[own]
    with np.errstate(invalid="ignore", divide="ignore"):
        weights = barycentric(points, surface.points[corners])
    shared = (corners[:, :, None] == surface.triangles[reached][:, None, :]).any(axis=2)
    return (shared | ~(weights > SNAP)).all(axis=1)


def inside_faces(surface, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The points moved off the edges and vertices of their faces, just inside them (by :data:`INSIDE_SHIFT`).

    A walk that starts exactly at a vertex or on an edge has no one face to
    start in; a drawn point can be anywhere, so it is moved inside.
    """
    corners = surface.points[surface.triangles[faces]]
    with np.errstate(invalid="ignore", divide="ignore"):
        weights = barycentric(points, corners)
    weights = np.where(np.isfinite(weights), weights, 1.0 / 3.0)
    weights = np.clip(weights, 0.0, None) + INSIDE_SHIFT
    weights /= weights.sum(axis=1, keepdims=True)
    return np.einsum("ij,ijk->ik", weights, corners)


def walk_path(surface, points: np.ndarray, faces: np.ndarray) -> SurfacePath:
    """The surface path through the given points, walking straight between consecutive ones.

    Parameters
    ----------
    surface : Surface
    points : ndarray of shape (k, 3)
        Points on the surface, at least two, consecutive ones distinct.
    faces : ndarray of shape (k,)
        The triangle holding each point.

    Returns
    -------
    SurfacePath
        Through every given point, in order.

    Raises
    ------
    CurveError
        If two consecutive points lie on parts of the surface no path joins.
    """
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    starts, ends = points[:-1], points[1:]
    far = np.linalg.norm(ends - starts, axis=1) > MAX_WALK_EDGES * surface.mean_edge_length
    owner, step, crossing, entered, failed, reached = _walk_hops(surface, starts, faces[:-1], ends, faces[1:])
    failed |= far
    keep = ~failed[owner]
    owner, step, crossing, entered = owner[keep], step[keep], crossing[keep], entered[keep]
    # Each hop's crossings, then its end point: ordered by hop, then by rank (the end point ranks last).
    pieces_owner = [owner, np.arange(len(starts))]
    pieces_rank = [step, np.full(len(starts), MAX_WALK_STEPS)]
    pieces_points = [crossing, ends]
    # An end is located in the face its hop reached, so that it shares that face with the hop's last crossing.
    pieces_faces = [entered, np.where(failed, faces[1:], reached)]
    for k in np.flatnonzero(failed):
        traced = trace_path(surface, starts[k], ends[k], start_face=int(faces[k]), end_face=int(faces[k + 1]))
        inner = len(traced.points) - 2
        if inner > 0:
            pieces_owner.append(np.full(inner, k))
            pieces_rank.append(np.arange(inner))
            pieces_points.append(traced.points[1:-1])
            pieces_faces.append(traced.segment_faces[1:])
    owner, rank = np.concatenate(pieces_owner), np.concatenate(pieces_rank)
    order = np.lexsort((rank, owner))
    chain = np.concatenate([points[:1], np.concatenate(pieces_points)[order]])
    chain_faces = np.concatenate([faces[:1], np.concatenate(pieces_faces)[order]])
    return locate_path(surface, chain, chain_faces)
