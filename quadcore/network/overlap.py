"""Patches that lie over one another on the surface.

Each patch's problems are worked out on their own (:mod:`quadcore.network.mesher`);
an overlap is between two patches: a corner moved across a neighbour, or a
side drawn over one, makes a patch whose region covers part of another's,
and the welded mesh then has quads lying on top of other quads although
neither patch folds.

A patch's *coverage* is the surface it lies on: the surface triangles under
its region, its area in each, and, in the triangles one of its sides
crosses (covered in part), the pieces it has there.  Two patches share a
triangle both cover wholly, the part of it the other covers where one
covers it wholly, and where both cover it in part, the area of their
pieces' intersections (convex clipping in the triangle's plane).  So the
area two patches share is exact, and patches that meet along a side (cut
along the very same chords) or around a corner share none, to rounding.
Comparing surface triangles, not points in space, keeps the two walls of a
thin part apart.

The check is incremental: :class:`OverlapIndex` keeps every patch's box
(from its quads and sides, :class:`Extent`) and the pairs that overlap, and
a refresh compares only the patches regenerated since the last one (marked
by :meth:`OverlapIndex.touch`) with the patches whose boxes meet theirs;
a coverage is made only for a patch in such a pair.  A session records each
patch's pairs, so opening one cuts no region.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from .compiled import kernel
from .connectivity import connectivity

__all__ = ["Coverage", "Shared", "Extent", "OverlapIndex", "region_coverage", "quad_coverage", "shared", "extent",
           "overlap_reason", "SHARED_TOLERANCE"]

#: Area two patches share in one triangle, relative to the triangle's, that
#: counts as overlap rather than rounding (pieces that only touch share about 1e-16).
SHARED_TOLERANCE = 1e-6
#: More touched patches than this are compared with every patch in one batch, without box scans.
WHOLE_CHECK = 64
#: A patch's area in a triangle below this fraction of the triangle's is "in part".
_WHOLE = 1.0 - 1e-9


@dataclass(frozen=True)
class Coverage:
    """The surface one patch lies on.

    Attributes
    ----------
    triangles : ndarray of shape (k,)
        Distinct surface triangle ids (the ones cut first, increasing, then the whole ones).
    areas : ndarray of shape (k,)
        The patch's area in each of them.
    whole : ndarray of shape (k,)
        Each triangle's own area.
    pieces : ndarray of shape (p, 3, 3)
        The patch's pieces of the triangles it covers in part, ordered by
        ``piece_triangles``.
    piece_triangles : ndarray of shape (p,)
    """

    triangles: np.ndarray
    areas: np.ndarray
    whole: np.ndarray
    pieces: np.ndarray
    piece_triangles: np.ndarray

    @property
    def area(self) -> float:
        return float(self.areas.sum())


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of rows of vectors (np.cross costs several times more on the small arrays here)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _triangle_areas(corners: np.ndarray) -> np.ndarray:
    """Areas of triangles given as (k, 3, 3) corner points."""
    normal = _cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    return 0.5 * np.sqrt(np.einsum("kd,kd->k", normal, normal))


def _coverage(surface, parents: np.ndarray, pieces: np.ndarray, whole_triangles: np.ndarray) -> Coverage:
    """The coverage of pieces (k, 3, 3) lying in the surface triangles ``parents``, and of whole surface
    triangles (their areas are the surface's own: nothing to compute for the thousands inside a patch)."""
    order = np.argsort(parents)  # (the order of one triangle's pieces does not matter)
    parents, pieces = parents[order], pieces[order]
    starts = np.flatnonzero(np.concatenate(([True], parents[1:] != parents[:-1]))) if len(parents) else \
        np.empty(0, dtype=np.int64)
    cut = parents[starts]
    cut_areas = np.add.reduceat(_triangle_areas(pieces), starts) if len(starts) else np.empty(0)
    cut_whole = surface.face_areas[cut]
    in_part = np.repeat(cut_areas < _WHOLE * cut_whole, np.diff(np.append(starts, len(parents))))
    whole_areas = surface.face_areas[whole_triangles]
    return Coverage(np.concatenate([cut, whole_triangles]), np.concatenate([cut_areas, whole_areas]),
                    np.concatenate([cut_whole, whole_areas]), pieces[in_part], parents[in_part])


def region_coverage(region, surface) -> Coverage:
    """The coverage of a patch mapped through its :class:`~quadcore.network.region.PatchRegion` (hole fans
    left out: they are off the surface).  Only the pieces of the triangles its sides cut are sorted; the
    whole triangles inside are taken as they are."""
    cut, n = region.n_cut_faces, region.n_surface_faces
    # (Corners from the region's own compact points: gathering them from a large surface costs more.)
    return _coverage(surface, region.parents[:cut], region.points[region.faces[:cut]], region.parents[cut:n])


def quad_coverage(embedded, surface) -> Coverage:
    """The coverage of a patch with no region (its sides cross; its quads were projected).

    Every triangle under one of its interior vertices, as a whole: such a
    patch has a problem of its own already, and this only tells which
    patches its quads lie over.
    """
    triangles = np.unique(np.asarray(embedded.triangles)[embedded.topology.interior])
    return _coverage(surface, triangles[:0], np.empty((0, 3, 3)), triangles)


@kernel
def _shared_piece_areas(triangles: np.ndarray, firsts: np.ndarray, seconds: np.ndarray) -> np.ndarray:
    """Areas of the intersections of pairs of pieces (triangles in space, (k, 3, 3) each) lying in the plane
    of ``triangles`` (k, 3, 3): the pieces are put in the triangle's plane (counter-clockwise about its
    normal as in space) and ``firsts[k]`` is clipped by the three edges of ``seconds[k]`` in turn
    (Sutherland-Hodgman: at most 6 vertices after the three).

    Compiled (:func:`~quadcore.network.compiled.kernel`): a few dozen pairs around a corner cost a
    microsecond each, where whole-array numpy steps cost a hundred calls per batch.
    """
    k = triangles.shape[0]
    out = np.zeros(k)
    subject = np.empty((3, 2))
    clip = np.empty((3, 2))
    polygon = np.empty((9, 2))
    emitted = np.empty((9, 2))
    for row in range(k):
        # The plane's frame: u along the first edge, v = (normal x u), each made a unit vector.
        o0, o1, o2 = triangles[row, 0, 0], triangles[row, 0, 1], triangles[row, 0, 2]
        u0, u1, u2 = triangles[row, 1, 0] - o0, triangles[row, 1, 1] - o1, triangles[row, 1, 2] - o2
        w0, w1, w2 = triangles[row, 2, 0] - o0, triangles[row, 2, 1] - o1, triangles[row, 2, 2] - o2
        n0, n1, n2 = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
        v0, v1, v2 = n1 * u2 - n2 * u1, n2 * u0 - n0 * u2, n0 * u1 - n1 * u0
        length = max(np.sqrt(u0 * u0 + u1 * u1 + u2 * u2), 1e-300)
        u0, u1, u2 = u0 / length, u1 / length, u2 / length
        length = max(np.sqrt(v0 * v0 + v1 * v1 + v2 * v2), 1e-300)
        v0, v1, v2 = v0 / length, v1 / length, v2 / length
        for c in range(3):
            r0, r1, r2 = firsts[row, c, 0] - o0, firsts[row, c, 1] - o1, firsts[row, c, 2] - o2
            subject[c, 0], subject[c, 1] = r0 * u0 + r1 * u1 + r2 * u2, r0 * v0 + r1 * v1 + r2 * v2
            r0, r1, r2 = seconds[row, c, 0] - o0, seconds[row, c, 1] - o1, seconds[row, c, 2] - o2
            clip[c, 0], clip[c, 1] = r0 * u0 + r1 * u1 + r2 * u2, r0 * v0 + r1 * v1 + r2 * v2
        for c in range(3):
            polygon[c, 0], polygon[c, 1] = subject[c, 0], subject[c, 1]
        count = 3
        for e in range(3):
            a0, a1 = clip[e, 0], clip[e, 1]
            edge0, edge1 = clip[(e + 1) % 3, 0] - a0, clip[(e + 1) % 3, 1] - a1
            kept = 0
            for s in range(count):
                nxt = s + 1 if s + 1 < count else 0
                # Left of the edge (inside a counter-clockwise triangle) is positive.
                side = edge0 * (polygon[s, 1] - a1) - edge1 * (polygon[s, 0] - a0)
                side_next = edge0 * (polygon[nxt, 1] - a1) - edge1 * (polygon[nxt, 0] - a0)
                if side >= 0 and kept < 9:
                    emitted[kept, 0], emitted[kept, 1] = polygon[s, 0], polygon[s, 1]
                    kept += 1
                if ((side >= 0 and side_next < 0) or (side < 0 and side_next >= 0)) and kept < 9:
                    t = side / (side - side_next)
                    emitted[kept, 0] = polygon[s, 0] + t * (polygon[nxt, 0] - polygon[s, 0])
                    emitted[kept, 1] = polygon[s, 1] + t * (polygon[nxt, 1] - polygon[s, 1])
                    kept += 1
            for s in range(kept):
                polygon[s, 0], polygon[s, 1] = emitted[s, 0], emitted[s, 1]
            count = kept
        if count >= 3:
            twice = 0.0
            for s in range(count):
                nxt = s + 1 if s + 1 < count else 0
                twice += polygon[s, 0] * polygon[nxt, 1] - polygon[s, 1] * polygon[nxt, 0]
            out[row] = 0.5 * twice
    return out


@dataclass(frozen=True)
class Shared:
    """Where two patches overlap: the triangles they share beyond rounding and the area shared there.

    ``triangles`` is None for a pair as a session recorded it (worked out when needed).
    """

    triangles: np.ndarray | None
    area: float


def shared_pairs(coverages: dict, moved: set, surface) -> dict:
    """Every pair of the given patches, one of them in ``moved``, that overlaps: {(a, b): Shared}, a < b.

    All pairs at once: the coverages' triangles are sorted together, so
    the patches on each triangle are found by one sort, and every pair of
    pieces to clip is clipped in one batch.
    """
    ids = sorted(coverages)
    if len(ids) < 2:
        return {}
    # Of the patches that did not move, only their triangles under moved ones (marked in the mesh-sized
    # scratch array): a sort of what could overlap, not of all their area.  (Joined first and masked once:
    # a few calls on all of them, not a few per patch.)
    listed = [coverages[p] for p in ids]
    is_moved = np.array([p in moved for p in ids])
    owner = np.repeat(np.arange(len(ids)), [len(c.triangles) for c in listed])
    triangles = np.concatenate([c.triangles for c in listed])
    with connectivity(surface).scratch() as work:
        stamp = work.stamp()
        for c, was_moved in zip(listed, is_moved):
            if was_moved:
                work.face_marks[c.triangles] = stamp
        keep = np.flatnonzero(is_moved[owner] | (work.face_marks[triangles] == stamp))
    owner, triangles = owner[keep], triangles[keep]
    areas = np.concatenate([c.areas for c in listed])[keep]
    whole = np.concatenate([c.whole for c in listed])[keep]
    order = np.argsort(triangles)
    ordered = triangles[order]
    # Entries k and k + step on the same triangle, for every step up to the most patches on one triangle.
    firsts, seconds = [], []
    step = 1
    while step < len(order):
        same = np.flatnonzero(ordered[step:] == ordered[:-step])
        if not len(same):
            break
        firsts.append(order[same])
        seconds.append(order[same + step])
        step += 1
    if not firsts:
        return {}
    first, second = np.concatenate(firsts), np.concatenate(seconds)
    keep = (is_moved[owner[first]] | is_moved[owner[second]]) & (owner[first] != owner[second])
    first, second = first[keep], second[keep]
    a, b, full = areas[first], areas[second], whole[first]
    partial_a, partial_b = a < _WHOLE * full, b < _WHOLE * full
    area = np.where(partial_a, a, b)  # one of them whole: the other's part (both whole: the triangle)
    # Both in part: pieces that add up to the triangle are the two sides of one cut (neighbours along a
    # side, nearly every shared triangle) and share nothing; the others (around a corner, or crossing) are
    # clipped against each other.
    both = partial_a & partial_b
    complementary = np.abs(a + b - full) <= SHARED_TOLERANCE * full
    area[both & complementary] = 0.0
    clip = np.flatnonzero(both & ~complementary)
    if len(clip):
        area[clip] = _pieces_shared([coverages[p] for p in ids], owner[first[clip]], owner[second[clip]],
                                    triangles[first[clip]], surface)
    over = np.flatnonzero(area > SHARED_TOLERANCE * full)
    if not len(over):
        return {}
    low = np.minimum(owner[first[over]], owner[second[over]])
    high = np.maximum(owner[first[over]], owner[second[over]])
    key = low * len(ids) + high
    by_pair = np.argsort(key, kind="stable")
    key, where = key[by_pair], triangles[first[over]][by_pair]
    totals = area[over][by_pair]
    starts = np.flatnonzero(np.concatenate(([True], key[1:] != key[:-1])))
    ends = np.append(starts[1:], len(key))
    sums = np.add.reduceat(totals, starts)
    return {(ids[int(key[s]) // len(ids)], ids[int(key[s]) % len(ids)]): Shared(np.sort(where[s:e]), float(t))
            for s, e, t in zip(starts.tolist(), ends.tolist(), sums.tolist())}


def _pieces_shared(coverages: list, first: np.ndarray, second: np.ndarray, triangles: np.ndarray,
                   surface) -> np.ndarray:
    """The area the pieces of ``coverages[first[k]]`` and ``coverages[second[k]]`` share in ``triangles[k]``."""
    # Pieces of the coverages in these pairs (a few of the dozen or so compared), ordered by (coverage,
    # triangle): one search finds a coverage's pieces on a triangle.
    n = max(int(surface.n_triangles), 1)
    involved = np.unique(np.concatenate([first, second])).tolist()
    keys = np.concatenate([i * n + coverages[i].piece_triangles for i in involved])
    pieces = np.concatenate([coverages[i].pieces for i in involved])

    def ranges(owner):
        wanted = owner * n + triangles
        return np.searchsorted(keys, wanted, side="left"), np.searchsorted(keys, wanted, side="right")

    lo1, hi1 = ranges(first)
    lo2, hi2 = ranges(second)
    n1, n2 = hi1 - lo1, hi2 - lo2
    pairs = n1 * n2
    row = np.repeat(np.arange(len(triangles)), pairs)
    rank = np.arange(pairs.sum()) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    i = lo1[row] + rank // n2[row]
    j = lo2[row] + rank % n2[row]
    corners = surface.points[surface.triangles[triangles]][row]
    areas = _shared_piece_areas(corners, pieces[i], pieces[j])
    return np.bincount(row, np.maximum(areas, 0.0), minlength=len(triangles))


def shared(first: Coverage, second: Coverage, surface) -> Shared | None:
    """Where two coverages overlap, or None."""
    return shared_pairs({0: first, 1: second}, {0}, surface).get((0, 1))


def _listed(ids: list[int]) -> str:
    if len(ids) == 1:
        return f"patch {ids[0]}"
    return "patches " + ", ".join(str(i) for i in ids[:-1]) + f" and {ids[-1]}"


def overlap_reason(own_area: float, partners: dict[int, "Shared"]) -> str:
    """Why a patch that lies over others needs a look, and what to do."""
    area = sum(s.area for s in partners.values())
    share = f"{min(area / own_area, 1.0):.0%}" if own_area > 0 else "part"
    return (f"the patch overlaps {_listed(sorted(partners))} on the surface ({share} of its area lies under both): "
            "their quads lie on top of one another in the exported mesh; move the corner that was dragged across "
            "back, or move its sides, so that neighbouring patches only meet along the sides they share")


def quad_area(points: np.ndarray, faces: np.ndarray) -> float:
    """The area of a patch's quads (each as two triangles)."""
    corners = points[faces]
    return float(_triangle_areas(corners[:, :3]).sum() + _triangle_areas(corners[:, [0, 2, 3]]).sum())


@dataclass(frozen=True)
class Extent:
    """A box holding all the surface a patch may cover, found from its quads and sides (no region needed).

    Its quads' vertices and its sides' curves, widened by ``pad`` (twice
    its longest side edge): the surface between a patch's vertices stays
    within about an edge of them.
    """

    low: np.ndarray
    high: np.ndarray
    #: The area of the patch's quads (the reason's share is of it).
    area: float


def extent(points: np.ndarray, faces: np.ndarray, curves: Iterable[np.ndarray], pad: float) -> Extent:
    """The :class:`Extent` of a patch with quads ``points[faces]`` and side ``curves``."""
    everything = np.vstack([points, *curves])
    return Extent(everything.min(axis=0) - pad, everything.max(axis=0) + pad, quad_area(points, faces))


class OverlapIndex:
    """The pairs of patches that overlap, kept up to date patch by patch.

    Parameters
    ----------
    surface : Surface
    coverage_of : callable
        ``coverage_of(patch_id)``: the filled patch's :class:`Coverage`,
        asked when a pair needs it; the same object again as long as the
        patch covers the same surface (its pairs are kept then).
    extent_of : callable
        ``extent_of(patch_id)``: its :class:`Extent`, or None if it has no quads.
    """

    def __init__(self, surface, coverage_of: Callable[[int], Coverage], extent_of: Callable[[int], Extent | None]):
        self.surface = surface
        self.coverage_of = coverage_of
        self.extent_of = extent_of
        self.coverages: dict[int, Coverage] = {}
        self.extents: dict[int, Extent] = {}
        #: Patch id to {overlapping patch id: Shared}; symmetric.
        self.partners: dict[int, dict[int, Shared]] = {}
        self.dirty: set[int] = set()
        self._lows = np.full((0, 3), np.inf)
        self._highs = np.full((0, 3), -np.inf)

    # ------------------------------------------------------------ marking
    def touch(self, patch_ids: Iterable[int]) -> None:
        """Patches whose quads changed: compared again at the next :meth:`refresh`."""
        self.dirty.update(patch_ids)

    def forget(self, patch_id: int) -> None:
        """A removed patch: its coverage and its pairs go."""
        self.dirty.discard(patch_id)
        self._drop(patch_id)

    def install(self, patch_id: int, overlaps: list) -> None:
        """A patch whose quads and overlaps came from a session: ``overlaps`` is ``[[other, area], ...]``
        (:meth:`record` of each), taken as they are (added to what patches installed before it gave)."""
        self.coverages.pop(patch_id, None)
        self.dirty.discard(patch_id)
        self._place(patch_id, self.extent_of(patch_id))
        for other, area in overlaps:
            found = Shared(None, float(area))
            self.partners.setdefault(patch_id, {})[other] = found
            self.partners.setdefault(other, {})[patch_id] = found

    def _drop(self, patch_id: int) -> None:
        self.coverages.pop(patch_id, None)
        self.extents.pop(patch_id, None)
        for other in self.partners.pop(patch_id, {}):
            self.partners.get(other, {}).pop(patch_id, None)
        if patch_id < len(self._lows):
            self._lows[patch_id], self._highs[patch_id] = np.inf, -np.inf

    def _place(self, patch_id: int, found: Extent | None) -> None:
        if found is None:
            return
        self.extents[patch_id] = found
        if patch_id >= len(self._lows):
            size = max(2 * len(self._lows), patch_id + 1, 64)
            lows, highs = np.full((size, 3), np.inf), np.full((size, 3), -np.inf)
            lows[: len(self._lows)], highs[: len(self._highs)] = self._lows, self._highs
            self._lows, self._highs = lows, highs
        self._lows[patch_id], self._highs[patch_id] = found.low, found.high

    def _coverage(self, patch_id: int) -> Coverage:
        coverage = self.coverages.get(patch_id)
        if coverage is None:
            coverage = self.coverages[patch_id] = self.coverage_of(patch_id)
        return coverage

    # ------------------------------------------------------------ checking
    def refresh(self) -> set[int]:
        """Compare every touched patch with the patches whose extents meet its own; return the patches whose
        overlaps changed."""
        if not self.dirty:
            return set()
        dirty, self.dirty = sorted(self.dirty), set()
        before = {p: set(self.partners.get(p, ())) for p in dirty}
        moved = []
        for p in dirty:
            old = self.coverages.get(p)
            box = self.extent_of(p)
            if old is not None and box is not None and self.coverage_of(p) is old:
                # The same surface as before (a count step keeps a patch's region): the same pairs.
                self._place(p, box)
                continue
            self._drop(p)
            self._place(p, box)
            moved.append(p)
        # The moved patches and every patch whose box meets one of theirs, compared in one batch.
        involved = set(moved)
        others = self.extents.keys() - involved
        if len(moved) > WHOLE_CHECK and others <= self.coverages.keys():
            # Most of a network at once (its first meshing, a session written before the check): every
            # patch, in the one batch, costs less than a box scan per patch, which grows with patches squared.
            involved |= others
        else:
            for p in moved:
                box = self.extents.get(p)
                if box is not None:
                    meets = (self._lows <= box.high).all(axis=1) & (self._highs >= box.low).all(axis=1)
                    involved.update(np.flatnonzero(meets).tolist())
        involved = {p for p in involved if p in self.extents}
        found = shared_pairs({p: self._coverage(p) for p in involved}, set(moved), self.surface)
        for (p, q), pair in found.items():
            self.partners.setdefault(p, {})[q] = pair
            self.partners.setdefault(q, {})[p] = pair
        changed = set()
        for p in dirty:
            now = set(self.partners.get(p, ()))
            if now != before[p]:
                changed |= {p} | (now ^ before[p])
        return changed

    # ------------------------------------------------------------ reading
    def reason(self, patch_id: int) -> str | None:
        """Why the patch needs a look for lying over others (None if it does not)."""
        partners = self.partners.get(patch_id)
        if not partners:
            return None
        return overlap_reason(self.extents[patch_id].area, partners)

    def overlapping(self, patch_id: int) -> list[int]:
        """The patches this one overlaps, in increasing order."""
        return sorted(self.partners.get(patch_id, ()))

    def record(self, patch_id: int) -> list:
        """``[[other, shared area], ...]`` for a session (see :meth:`install`)."""
        return [[int(q), float(s.area)] for q, s in sorted(self.partners.get(patch_id, {}).items())]

    def faces(self, patch_id: int, embedded) -> np.ndarray:
        """The patch's quads that lie over another patch: those with a vertex on a shared triangle (if none
        has one, the overlap is smaller than a quad: the quads at the vertex nearest to it)."""
        partners = self.partners.get(patch_id)
        if not partners:
            return np.empty(0, dtype=np.int64)
        for q, found in list(partners.items()):
            if found.triangles is None:  # as a session gave it: worked out now
                again = shared(self._coverage(patch_id), self._coverage(q), self.surface)
                partners[q] = self.partners[q][patch_id] = again or Shared(np.empty(0, dtype=np.int64), found.area)
        triangles = np.unique(np.concatenate([s.triangles for s in partners.values()]))
        if not len(triangles):
            return np.empty(0, dtype=np.int64)
        under = np.asarray(embedded.triangles)
        at = np.minimum(np.searchsorted(triangles, under), len(triangles) - 1)
        faces = embedded.faces
        hit = np.flatnonzero((triangles[at] == under)[faces].any(axis=1))
        if len(hit):
            return hit
        centre = self.surface.points[self.surface.triangles[triangles]].reshape(-1, 3).mean(axis=0)
        nearest = int(np.argmin(((np.asarray(embedded.points) - centre) ** 2).sum(axis=1)))
        return np.flatnonzero((faces == nearest).any(axis=1))
