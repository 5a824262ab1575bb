"""Making a nearly symmetric surface exactly symmetric: finding its plane, cutting it there, mirroring one half.

Mirror symmetry (:mod:`.symmetry`) needs a surface that is symmetric bit for
bit, its triangulation included: a derived element is the reflection of its
source, laid on the mirror triangles of the surface.  A scan never is, even
when its shape is (Spot's vertices are symmetric about x = 0, 108 of its
triangles have no mirror image).  Two steps make one that is:

* :func:`find_near_symmetry` finds the x, y or z plane the surface is
  *nearly* symmetric about: most of its vertices' mirror images lie within
  :data:`NEAR_SYMMETRY_TOLERANCE` of its diagonal from the surface;
* :func:`symmetrized_surface` keeps one half of the surface, cut exactly at the
  plane, and welds it to its reflection along the plane.

The result is a new :class:`~.surface.Surface` with no file; sessions name
their surface by file and hash, so write it (:meth:`Surface.save
<quadcore.network.surface.Surface.save>`) before saving a session on it.
"""

from __future__ import annotations

import numpy as np

from .surface import Surface, SurfaceError
from .symmetry import AXES, HALVES, SymmetryPlane, finite_offset

__all__ = ["NEAR_SYMMETRY_TOLERANCE", "NEAR_SYMMETRY_QUANTILE", "PLANE_SNAP", "find_near_symmetry",
           "near_asymmetry", "symmetrized_surface"]

#: How far (relative to the diagonal) the mirror images of a surface's
#: vertices may lie from it, at the :data:`NEAR_SYMMETRY_QUANTILE`, for the
#: surface to count as nearly symmetric about a plane: scan noise and a
#: triangulation of its own pass, an asymmetric shape does not (the bunny's
#: and Fandisk's best planes are at 0.1 and more).
NEAR_SYMMETRY_TOLERANCE = 0.01

#: The share of the vertices whose mirror images must lie within the
#: tolerance: a few stray scan points (a speck, a spike) do not spoil it.
NEAR_SYMMETRY_QUANTILE = 0.99

#: Vertices this near the plane, relative to the surface's mean edge length,
#: are moved onto it before it cuts the triangles, so that no cut lands
#: closer than this to a vertex (no sliver triangles at the seam).
PLANE_SNAP = 0.05

#: Most rounds of moving pinched vertices off the plane (see :func:`symmetrized_surface`).
MAX_LIFTS = 8

#: Most vertices :func:`find_near_symmetry` measures a candidate plane with.
NEAR_SAMPLE = 20000

#: A candidate plane further from symmetric than this many times the
#: tolerance, before its offset is refined, is not refined (a plane off by
#: scan noise is well within it; the bunny's planes and Spot's wrong axes
#: are 10 times the tolerance and more).
SCREEN_FACTOR = 8

#: Gauss-Newton steps refining a candidate plane's offset.
REFINE_STEPS = 4


def _plane(axis, offset, keep="positive") -> tuple[SymmetryPlane, int]:
    """The plane and the sign of the kept half, or SurfaceError saying what the arguments are."""
    if not isinstance(axis, str) or axis.lower() not in AXES:
        raise SurfaceError(f"the symmetry axis is 'x', 'y' or 'z', got {axis!r}")
    value = finite_offset(offset)
    if value is None:
        raise SurfaceError(f"the symmetry plane's offset is a finite number, got {offset!r}")
    if keep not in HALVES:
        raise SurfaceError(f"keep is 'positive' or 'negative' (the half of the surface kept), got {keep!r}")
    return SymmetryPlane(AXES.index(axis.lower()), value), HALVES[keep]


# ------------------------------------------------------------------ finding the plane
def near_asymmetry(surface: Surface, axis: str, offset: float, sample: int | None = NEAR_SAMPLE) -> float:
    """How far the mirror images of the surface's vertices lie from it, relative to its diagonal.

    The :data:`NEAR_SYMMETRY_QUANTILE` of the distances from each vertex's
    mirror image to the surface (0 for a surface whose vertices are
    symmetric, whatever its triangles).

    Parameters
    ----------
    surface : Surface
    axis : {"x", "y", "z"}
    offset : float
        The plane ``axis = offset``.
    sample : int or None
        Measure about that many vertices, evenly spread; None: all of them.
    """
    plane, _ = _plane(axis, offset)
    points = _sample(surface.points, sample)
    distances = surface.closest_points(plane.reflect(points)).distances
    return float(np.quantile(distances, NEAR_SYMMETRY_QUANTILE)) / surface.diagonal


def _sample(points: np.ndarray, sample: int | None) -> np.ndarray:
    if sample is None or len(points) <= sample:
        return points
    return points[:: len(points) // sample]


def _refined_offset(surface: Surface, axis: int, offset: float, points: np.ndarray) -> float:
    """The offset moved to where the mirror images of ``points`` fit the surface best (point to plane).

    Moving the plane by ``d`` moves every mirror image by ``2 d`` along the
    axis; each step solves for the ``d`` that brings the images onto the
    tangent planes at their closest points, in the least-squares sense, with
    the farthest tenth of the images (parts with no mirror) left out.
    """
    for _ in range(REFINE_STEPS):
        images = SymmetryPlane(axis, offset).reflect(points)
        closest = surface.closest_points(images)
        normals = surface.face_normals[closest.triangles]
        residual = np.einsum("ij,ij->i", images - closest.points, normals)
        slope = 2.0 * normals[:, axis]
        fits = closest.distances <= np.quantile(closest.distances, 0.9)
        weight = float(slope[fits] @ slope[fits])
        if weight <= 0.0:
            break
        step = -float(slope[fits] @ residual[fits]) / weight
        offset += step
        if abs(step) <= 1e-12 * surface.diagonal:
            break
    return offset


def find_near_symmetry(surface: Surface, tolerance: float = NEAR_SYMMETRY_TOLERANCE,
                       axis: str | None = None) -> tuple[str, float] | None:
    """The x, y or z plane a surface is nearly mirror symmetric about, as ``(axis, offset)``, or None.

    For each axis (only ``axis`` if given) the planes through the middle of
    the bounding box and through the mean of the vertices are tried; each
    that is not far from symmetric (:data:`SCREEN_FACTOR`) is refined to
    where the vertices' mirror images fit the surface best; a plane counts when
    :func:`near_asymmetry` is within ``tolerance``.  Of several, the most
    symmetric.  A surface symmetric to the last bit gets its plane too, but
    for that one :func:`~.symmetry.find_symmetry` gives the exact offset.
    Nothing is changed: pass the plane to :func:`symmetrized_surface`.
    """
    axes = range(3) if axis is None else [_plane(axis, 0.0)[0].axis]
    points = surface.points
    screen = _sample(points, 2000)
    best = None
    for k in axes:
        middle = 0.5 * (float(points[:, k].min()) + float(points[:, k].max()))
        for start in dict.fromkeys((middle, float(points[:, k].mean()))):
            if near_asymmetry(surface, AXES[k], start, len(screen)) > SCREEN_FACTOR * tolerance:
                continue  # far from symmetric even before refining: not worth it
            offset = _refined_offset(surface, k, start, screen)
            if not np.isfinite(offset) or near_asymmetry(surface, AXES[k], offset, 2000) > 2 * tolerance:
                continue
            deviation = near_asymmetry(surface, AXES[k], offset)
            if deviation <= tolerance and (best is None or deviation < best[0]):
                best = (deviation, AXES[k], offset)
    return None if best is None else (best[1], best[2])


# ------------------------------------------------------------------ cutting and mirroring
def symmetrized_surface(surface: Surface, axis: str, offset: float = 0.0, keep: str = "positive") -> Surface:
    """One half of a surface, cut at the plane ``axis = offset`` and welded to its mirror image.

    The triangles on the kept side are kept as they are; those crossing the
    plane are cut along it (each cut point shared by the two triangles of
    its edge, so the half has no crack); the rest go.  The half's mirror
    image, its triangles turned round, is welded to it along the cut.  So
    the result is symmetric to the last bit, triangulation included
    (:meth:`PatchNetwork.set_symmetry` takes it), its seam vertices have the
    plane coordinate exactly, and it is manifold and consistently oriented
    where the input was, facing the way the kept half faced.

    Before cutting, a vertex within :data:`PLANE_SNAP` of the mean edge
    length of the plane is moved onto it (along the axis), so that no cut
    runs closer than that to a vertex.  A vertex where the surface only
    touches the plane (on it, none of its neighbours beyond it, and not on
    an open boundary) is moved that distance into the kept half instead:
    welded to its mirror, it would join the two halves at a point; so is one
    on the plane where the half would be pinched (two fans of its triangles
    meeting there, as scan noise makes: its neighbours beyond the plane and
    not, by turns), and the cut then goes round it.  So no vertex moves by
    more than twice that distance.
    Triangles lying in the plane go (they would be inside the result).

    Parameters
    ----------
    surface : Surface
    axis : {"x", "y", "z"}
    offset : float
        The plane ``axis = offset`` (see :func:`find_near_symmetry`).
    keep : {"positive", "negative"}
        The half kept: where the axis coordinate is above the offset, or below.

    Returns
    -------
    Surface
        A new surface, with no file (see :meth:`Surface.save`).

    Raises
    ------
    SurfaceError
        If the axis, offset or half is not one, the plane does not cut the
        surface (an open surface whose rim lies on it counts as cut: the rim
        is welded to its mirror), nothing of the surface is on the kept half,
        the surface is still pinched after :data:`MAX_LIFTS` rounds, or it
        runs along the plane on both sides of an edge (the result would not
        be manifold there: move the plane).
    """
    plane, sign = _plane(axis, offset, keep)
    k, offset = plane.axis, plane.offset
    where = f"{plane.name} = {offset:g}"
    heights = (surface.points[:, k] - offset) * sign
    snap = PLANE_SNAP * surface.mean_edge_length
    low, high = float(surface.points[:, k].min()), float(surface.points[:, k].max())
    if heights.max() <= snap:
        raise SurfaceError(
            f"no part of the surface lies on the {keep} side of the plane {where} (its {plane.name} runs from "
            f"{low:g} to {high:g}): keep the other half, or move the plane")
    misses = (f"the plane {where} does not cut the surface (its {plane.name} runs from {low:g} to {high:g}), so "
              "there is no half to weld to its mirror: give an offset between those, or see find_near_symmetry()")
    if heights.min() > snap:
        raise SurfaceError(misses)

    points = _snapped(surface, plane, sign, heights, snap)
    for lift in range(MAX_LIFTS + 1):
        heights = (points[:, k] - offset) * sign  # exactly 0 on the plane
        half_points, half_triangles, sources = _kept_half(points, surface.triangles, heights, plane)
        pinched = _pinched(half_points, half_triangles, k, offset)
        if not len(pinched):
            break
        if lift == MAX_LIFTS:
            raise SurfaceError(
                f"the surface crosses the plane {where} back and forth at {len(pinched)} vertices even after "
                f"{MAX_LIFTS} rounds of moving such vertices off it, so the halves would be welded at points: "
                "move the plane a little, or smooth the surface near it")
        # Two fans of the half meet at a vertex on the plane (scan noise: its neighbours beyond the plane and
        # not, by turns): welded to the mirror it would join four. Off the plane, the cut goes round it.
        moved = sources[pinched]
        points[moved[moved < len(points)], k] = offset + sign * snap  # (a cut point is never pinched: 2 edges)
    on_plane = half_points[:, k] == offset
    if not on_plane.any():
        raise SurfaceError(misses)  # it only touched the plane, and was lifted off it there
    # The mirror half: the off-plane vertices' reflections after the half's; the plane's are shared.
    mirror_of = np.arange(len(half_points))
    off = np.flatnonzero(~on_plane)
    mirror_of[off] = len(half_points) + np.arange(len(off))
    all_points = np.vstack([half_points, plane.reflect(half_points[off])])
    triangles = np.vstack([half_triangles, mirror_of[half_triangles][:, ::-1]])
    _check_manifold_seam(surface, half_points, half_triangles, plane, where)
    return Surface(all_points, triangles, backend=surface._backend_name)


def _snapped(surface: Surface, plane: SymmetryPlane, sign: int, heights: np.ndarray, snap: float) -> np.ndarray:
    """The surface's vertices, those within ``snap`` of the plane on it (or lifted off it where it only touches)."""
    points = np.array(surface.points)
    near = np.abs(heights) <= snap
    points[near, plane.axis] = plane.offset
    level = np.where(near, 0.0, heights)
    # Where the surface touches the plane without crossing it: no neighbour beyond the plane.
    t = surface.triangles
    a, b = np.concatenate([t[:, 0], t[:, 1], t[:, 2], t[:, 1], t[:, 2], t[:, 0]]), \
        np.concatenate([t[:, 1], t[:, 2], t[:, 0], t[:, 0], t[:, 1], t[:, 2]])
    beyond = np.zeros(len(points), dtype=bool)
    beyond[a[level[b] < 0]] = True
    rim = np.zeros(len(points), dtype=bool)
    rim[surface.boundary_edges.ravel()] = True
    touching = near & ~beyond & ~rim
    points[touching, plane.axis] = plane.offset + sign * snap
    return points


def _seam_edges(points: np.ndarray, triangles: np.ndarray, axis: int, offset: float):
    """The half's edges with both ends on the plane, once each ``(k, 2)``, and how many of its triangles use each."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.sort(edges[(points[edges, axis] == offset).all(axis=1)], axis=1)
    keys, uses = np.unique(edges[:, 0] * np.int64(len(points)) + edges[:, 1], return_counts=True)
    return np.stack([keys // len(points), keys % len(points)], axis=1), uses


def _pinched(points: np.ndarray, triangles: np.ndarray, axis: int, offset: float) -> np.ndarray:
    """The half's vertices on the plane where more than one fan of its triangles meets (more than two of its
    open edges along the plane)."""
    edges, uses = _seam_edges(points, triangles, axis, offset)
    return np.flatnonzero(np.bincount(edges[uses == 1].ravel(), minlength=len(points)) > 2)


def _kept_half(points: np.ndarray, triangles: np.ndarray, heights: np.ndarray, plane: SymmetryPlane):
    """The triangles on the kept side (``heights > 0``), those across the plane cut along it; unused vertices gone.

    Returns the half's points and triangles, and for each of its points the
    index it had among ``points`` (a cut point: ``len(points)`` and over).

    A triangle's part on the kept side is its corners there and the points
    where its edges cross the plane, in its own order (so it keeps its
    orientation): a triangle, or a quadrilateral split along its shorter
    diagonal.
    """
    side = np.sign(heights)[triangles]
    whole = (side >= 0).all(axis=1) & (side > 0).any(axis=1)
    crossing = np.flatnonzero((side > 0).any(axis=1) & (side < 0).any(axis=1))
    new_points: list[np.ndarray] = []
    cuts: dict[tuple[int, int], int] = {}
    n = len(points)

    def cut(a: int, b: int) -> int:
        key = (a, b) if a < b else (b, a)
        if key not in cuts:
            p, q = points[key[0]], points[key[1]]
            t = heights[key[0]] / (heights[key[0]] - heights[key[1]])
            point = p + t * (q - p)
            point[plane.axis] = plane.offset
            cuts[key] = n + len(new_points)
            new_points.append(point)
        return cuts[key]

    pieces = []
    for corners in triangles[crossing].tolist():
        polygon = []
        for i in range(3):
            a, b = corners[i], corners[(i + 1) % 3]
            if heights[a] >= 0:
                polygon.append(a)
            if heights[a] * heights[b] < 0:
                polygon.append(cut(a, b))
        pieces.append(polygon)
    extended = np.vstack([points, np.array(new_points).reshape(-1, 3)])
    made = []
    for polygon in pieces:
        if len(polygon) == 3:
            made.append(polygon)
            continue
        p0, p1, p2, p3 = polygon
        if np.linalg.norm(extended[p0] - extended[p2]) <= np.linalg.norm(extended[p1] - extended[p3]):
            made += [[p0, p1, p2], [p0, p2, p3]]
        else:
            made += [[p1, p2, p3], [p1, p3, p0]]
    kept = np.vstack([triangles[whole], np.array(made, dtype=np.int64).reshape(-1, 3)])
    used = np.zeros(len(extended), dtype=bool)
    used[kept.ravel()] = True
    remap = np.cumsum(used) - 1
    return extended[used], remap[kept], np.flatnonzero(used)


def _check_manifold_seam(surface: Surface, points: np.ndarray, triangles: np.ndarray, plane: SymmetryPlane,
                         where: str) -> None:
    """SurfaceError if an edge along the plane has two triangles of the half (four once mirrored), where the input
    had no edge of more than two.  Elsewhere the mirror adds no triangle to any edge of the half."""
    edges, uses = _seam_edges(points, triangles, plane.axis, plane.offset)
    if not (uses > 1).any():
        return
    given = surface.triangles
    original = np.sort(np.concatenate([given[:, [0, 1]], given[:, [1, 2]], given[:, [2, 0]]]), axis=1)
    if np.unique(original[:, 0] * np.int64(surface.n_points) + original[:, 1], return_counts=True)[1].max() > 2:
        return  # not manifold to begin with
    raise SurfaceError(
        f"the surface runs along the plane {where} with surface on both sides of it, so the two halves would meet "
        f"at {int((uses > 1).sum())} edges of four triangles: move the plane a little")
