"""The patch network's mesher: from the graph's patches to quads on the surface, each patch only when out of date.

It keeps, per side, the curve's place on the mesh and its samples (one set of
points per count, so both patches on a side get exactly the same points), per
patch its region of the surface (kept while its sides keep their curves), its
quads and its problem, and the set of patches whose quads are out of date; and
one cache of quad-layout precomputations shared by every patch with the same
counts and fill.  Quad layouts come from :func:`quadcore.quadrangulate`, their
embedding on the surface from :mod:`quadcore.embed` through the patch's region
(:mod:`quadcore.region`).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from ..errors import InvalidSides
from ..patch.quad_patch import FillChoice, quadrangulate
from ..patch.shapes import SHAPES
from .curves import CurveError, SurfacePath, barycentric, locate_path, sample_path
from .embed import EmbeddedPatch, EmbeddingPrecompute, _embedded, embed_in_region, embed_patch
from .graph import NetworkError, NetworkGraph, Patch, Side
from .overlap import Coverage, Extent, OverlapIndex, extent, quad_coverage, region_coverage
from .region import PatchRegion, RegionError, patch_region

__all__ = ["PatchMesh", "PatchMesher", "fold_reason", "hole_reason", "PRECOMPUTE_CACHE_SIZE"]

#: Embedding precomputes kept (one per distinct counts and fill).
PRECOMPUTE_CACHE_SIZE = 512


@dataclass
class PatchMesh:
    """The quads of one patch on the surface.

    Attributes
    ----------
    patch_id : int
    quad : object
        The planar patch from :func:`quadcore.quadrangulate` (``pattern``,
        ``params``, ``controls``, ``irregular``, ``uv``...).
    points : ndarray of shape (n_vertices, 3)
        On the surface; boundary points are exactly those of the sides.
    faces : ndarray of shape (n_faces, 4)
    min_scaled_jacobian, mean_scaled_jacobian : float
        Quality measured on the surface.
    folded_faces : ndarray of int
        Quads that fold over or flip against the surface normal (scaled
        Jacobian <= 0); a patch with any is listed by
        :meth:`PatchNetwork.problems`.
    """

    patch_id: int
    embedded: EmbeddedPatch = field(repr=False)

    @property
    def quad(self):
        return self.embedded.topology.patch

    @property
    def points(self) -> np.ndarray:
        return self.embedded.points

    @property
    def faces(self) -> np.ndarray:
        return self.embedded.faces

    @property
    def pattern(self) -> str:
        return self.quad.pattern

    @property
    def params(self) -> dict:
        return dict(self.quad.params)

    @property
    def irregular(self) -> tuple:
        return tuple(self.quad.irregular)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def min_scaled_jacobian(self) -> float:
        return self.embedded.min_scaled_jacobian

    @property
    def mean_scaled_jacobian(self) -> float:
        return self.embedded.mean_scaled_jacobian

    @property
    def folded_faces(self) -> np.ndarray:
        return self.embedded.folded_faces

    @property
    def n_folded(self) -> int:
        return len(self.folded_faces)


def fold_reason(mesh: PatchMesh) -> str:
    """Why a filled patch is not usable as it is: its folded quads, and what to do."""
    return (f"{mesh.n_folded} of {mesh.n_faces} quads fold over or flip against the surface "
            f"(scaled Jacobian down to {mesh.min_scaled_jacobian:.2f}); move its corners apart "
            "or change its counts so that its sides do not cross")


def hole_reason(holes: int) -> str:
    """Why a patch over an open boundary of the surface needs a look."""
    what = "an open boundary (a hole)" if holes == 1 else f"{holes} open boundaries (holes)"
    return (f"the patch covers {what} of the surface: its quads span the hole, off the surface there; "
            "fill the hole in the surface or move the patch's sides around it")


class PatchMesher:
    """Quads for the patches of one graph on one surface, made lazily and kept until an edit makes them stale.

    Parameters
    ----------
    graph : NetworkGraph
    surface : Surface
    smoothing_rounds : int
    selection : str
        The selection rule of :func:`quadcore.quadrangulate`.
    """

    def __init__(self, graph: NetworkGraph, surface, smoothing_rounds: int, selection: str) -> None:
        self.graph = graph
        self.surface = surface
        self.smoothing_rounds = smoothing_rounds
        self.selection = selection
        self.meshes: dict[int, PatchMesh] = {}
        self.problems: dict[int, str] = {}
        self.regions: dict[int, tuple] = {}
        #: Patch id to (the region or quads it was made from, the Coverage), see :meth:`coverage`.
        self.coverages: dict[int, tuple] = {}
        self.stale: set[int] = set()
        self.precomputes: OrderedDict = OrderedDict()
        #: Patches regenerated since the list was last cleared (for tests and benchmarks).
        self.regenerated: list[int] = []
        #: The network's symmetry (quadcore.network.symmetry.Mirror) while it is on: it makes the mirror
        #: half's samples and quads by reflection, and straddling patches symmetric.
        self.mirror = None
        #: Which patches lie over one another (checked again for the patches regenerated, at :meth:`update`).
        self.overlaps = OverlapIndex(surface, self.coverage, self.extent)

    # ------------------------------------------------------------------ sides
    def curve(self, side: Side, start, end) -> SurfacePath:
        """The curve ``side``'s source makes between two corners (NetworkError if it cannot)."""
        try:
            return side.source.curve(self.surface, start, end)
        except CurveError as error:
            raise NetworkError(str(error)) from error

    def set_curve(self, side: Side, path: SurfacePath) -> None:
        side.curve, side.length, side._samples, side._path = path.points, path.length, None, path
        if self.graph.sides.get(side.id) is side:
            self.graph.curve_changed(side.id)

    def side_path(self, side: Side) -> SurfacePath:
        # A side made from stored points (a session) finds the mesh elements
        # under them once; a traced side has them already.
        if side._path is None:
            try:
                side._path = locate_path(self.surface, side.curve)
            except CurveError as error:
                raise NetworkError(f"side {side.id}: {error}") from error
        return side._path

    def side_samples(self, side: Side):
        """The ``count + 1`` points along a side and their triangles, computed once per side and count."""
        if side._samples is None and self.mirror is not None:
            side._samples = self.mirror.side_samples(side)
        if side._samples is None:
            points, triangles = sample_path(self.side_path(side), side.count)
            points[0] = self.graph.corners[side.corners[0]].position
            points[-1] = self.graph.corners[side.corners[1]].position
            points.setflags(write=False)
            side._samples = (points, triangles)
        return side._samples

    def facing(self, sides: Sequence[Side], forward: Sequence[bool]) -> float:
        """Sign of a loop's vector area along the mean surface normal on it (NetworkError if it has none)."""
        loop = np.vstack([s.curve[:-1] if f else s.curve[::-1][:-1] for s, f in zip(sides, forward)])
        relative = loop - loop.mean(axis=0)
        area = 0.5 * np.cross(relative, np.roll(relative, -1, axis=0)).sum(axis=0)
        # Every point of a side's path lies on a known triangle: no query needed.
        faces = np.concatenate([self.side_path(s).point_faces for s in sides])
        sign = float(area @ self.surface.face_normals[faces].sum(axis=0))
        if sign == 0.0:
            raise NetworkError("cannot tell which way the patch faces: its sides enclose no area")
        return sign

    # ---------------------------------------------------------------- staleness
    def invalidate_sides(self, side_ids: Iterable[int]) -> set:
        """Mark the patches on these sides out of date; return them."""
        touched = {p for s in side_ids for p in self.graph.side_patches.get(s, ())}
        self.stale |= touched
        return touched

    def forget(self, patch_id: int) -> None:
        """Drop everything kept for a removed patch."""
        for table in (self.meshes, self.regions, self.problems, self.coverages):
            table.pop(patch_id, None)
        self.stale.discard(patch_id)
        self.overlaps.forget(patch_id)

    def up_to_date_mesh(self, patch_id: int) -> PatchMesh | None:
        """A patch's quads if they are up to date (nothing is made)."""
        return None if patch_id in self.stale else self.meshes.get(patch_id)

    # ------------------------------------------------------------------ meshes
    def precompute(self, counts: Sequence[int], fill: FillChoice) -> EmbeddingPrecompute:
        key = (tuple(counts), fill)
        precompute = self.precomputes.get(key)
        if precompute is None:
            precompute = EmbeddingPrecompute(quadrangulate(list(counts), selection=self.selection, fill=fill))
            self.precomputes[key] = precompute
            if len(self.precomputes) > PRECOMPUTE_CACHE_SIZE:
                self.precomputes.popitem(last=False)
        else:
            self.precomputes.move_to_end(key)
        return precompute

    def regenerate(self, patch_id: int) -> None:
        patch = self.graph.patches[patch_id]
        self.stale.discard(patch_id)
        self.meshes.pop(patch_id, None)
        self.problems.pop(patch_id, None)
        self.regenerated.append(patch_id)
        self.overlaps.touch([patch_id])
        if self.mirror is not None and self.mirror.derive(patch_id):
            return
        counts = [self.graph.sides[s].count for s in patch.sides]
        if sum(counts) % 2:
            self.problems[patch_id] = (f"the side counts {counts} add up to an odd total "
                                       f"({sum(counts)}); no quad mesh fills the patch")
            return
        try:
            topology = self.precompute(counts, patch.fill if self.mirror is None else self.mirror.fill_for(patch))
        except InvalidSides as error:
            self.problems[patch_id] = str(error)
            return
        points, triangles = [], []
        for s, f in zip(patch.sides, patch.forward):
            side_points, side_triangles = self.side_samples(self.graph.sides[s])
            points.append(side_points if f else side_points[::-1])
            triangles.append(side_triangles if f else side_triangles[::-1])
        region = self.region(patch)
        if isinstance(region, PatchRegion):
            embedded = embed_in_region(topology, points, triangles, region, self.surface,
                                       rounds=self.smoothing_rounds)
        else:
            # No region to map through: the sides cross or enclose no disk.
            # The quads are still made (the artist sees where), by projection.
            embedded = embed_patch(topology, points, self.surface, side_triangles=triangles,
                                   rounds=self.smoothing_rounds)
        mesh = self.meshes[patch_id] = PatchMesh(patch_id, embedded)
        reasons = [] if self.mirror is None else list(filter(None, [self.mirror.symmetrize(mesh, patch)]))
        if isinstance(region, RegionError):
            reasons.append(str(region))
        elif region.holes:
            reasons.append(hole_reason(region.holes))
        if mesh.n_folded:
            # Still drawn and exported (the artist sees where), but never silently.
            reasons.append(fold_reason(mesh))
        if reasons:
            self.problems[patch_id] = "; ".join(reasons)

    def region(self, patch: Patch):
        """The patch's :class:`PatchRegion` (or the :class:`RegionError` saying why there is none).

        Kept while the patch's side curves stay the same objects: a count
        step reuses it, a moved corner (new curves) makes it again.
        """
        paths = tuple(self.side_path(self.graph.sides[s]) for s in patch.sides)
        cached = self.regions.get(patch.id)
        if cached is not None and cached[1] == patch.forward and all(a is b for a, b in zip(cached[0], paths)):
            return cached[2]
        oriented = [p if f else p.reversed() for p, f in zip(paths, patch.forward)]
        try:
            shape = SHAPES[len(paths)]
            region = patch_region(self.surface, oriented, shape.corners, shape.caller_arcs(0, False))
        except RegionError as error:
            region = error
        self.regions[patch.id] = (paths, patch.forward, region)
        return region

    def update(self) -> list[int]:
        """Regenerate every out-of-date patch now, and check the regenerated ones for overlaps; return them."""
        stale = sorted(self.stale)
        for p in stale:
            if p in self.stale:  # a mirror patch regenerates its source first
                self.regenerate(p)
        self.overlaps.refresh()
        return stale

    def coverage(self, patch_id: int) -> Coverage:
        """The surface a filled patch lies on (see :mod:`quadcore.network.overlap`).

        A patch whose quads came from a record (a session, an undo) has its
        region cut here, once: it is kept for its next regeneration.
        """
        region = self.region(self.graph.patches[patch_id])
        # Kept with what it was made from, and the same object while that stays (OverlapIndex relies on it).
        source = region if isinstance(region, PatchRegion) else self.meshes[patch_id].embedded
        kept = self.coverages.get(patch_id)
        if kept is not None and kept[0] is source:
            return kept[1]
        coverage = (region_coverage(region, self.surface) if source is region
                    else quad_coverage(source, self.surface))
        self.coverages[patch_id] = (source, coverage)
        return coverage

    def extent(self, patch_id: int) -> Extent | None:
        """A box around the surface a patch may cover, from its quads and side curves; None if it has no quads."""
        mesh = self.meshes.get(patch_id)
        if mesh is None:
            return None
        sides = [self.graph.sides[s] for s in self.graph.patches[patch_id].sides]
        return extent(mesh.points, mesh.faces, [s.curve for s in sides],
                      2.0 * max(s.length / s.count for s in sides))

    def recorded_overlaps(self, patch_id: int) -> list | None:
        """The overlaps a record of an up-to-date patch carries (see :meth:`OverlapIndex.record`), else None."""
        if self.up_to_date_mesh(patch_id) is None:
            return None
        self.overlaps.refresh()
        return self.overlaps.record(patch_id)

    def problem(self, patch_id: int) -> str | None:
        """A patch's own problem and its overlaps with others, as of the last :meth:`update`."""
        reasons = [r for r in (self.problems.get(patch_id), self.overlaps.reason(patch_id)) if r]
        return "; ".join(reasons) if reasons else None

    def all_problems(self) -> dict:
        """Patch id to :meth:`problem`, for every patch that has one."""
        ids = sorted(set(self.problems) | set(self.overlaps.partners))
        return {p: reason for p in ids if (reason := self.problem(p))}

    def mesh(self, patch_id: int) -> PatchMesh | None:
        """A patch's quads, regenerated first if out of date (None if it cannot be filled)."""
        if patch_id in self.stale:
            self.regenerate(patch_id)
        return self.meshes.get(patch_id)

    def install(self, stored: dict, tolerance: float, trust_overlaps: bool = False) -> None:
        """Give restored patches their recorded quads where those fit their layout and lie on the surface
        (within ``tolerance``) in their triangles; with ``trust_overlaps`` (the records of a whole network),
        their recorded overlaps too.

        Recorded quads are derived data: where they do not fit (counts
        edited, another surface, a patch spanning a hole whose quads leave
        the surface by design), the patch stays out of date and is meshed
        again from its sides.
        """
        fitting = []
        for patch_id, (interior, triangles, problem, _) in stored.items():
            patch = self.graph.patches[patch_id]
            counts = [self.graph.sides[s].count for s in patch.sides]
            try:
                topology = None if sum(counts) % 2 else self.precompute(counts, patch.fill)
            except InvalidSides:
                topology = None
            if topology is None or len(interior) != len(topology.interior) or len(triangles) != topology.n_vertices:
                continue
            points = np.empty((topology.n_vertices, 3))
            for ids, s, f in zip(topology.side_vertices, patch.sides, patch.forward):
                side_points = self.side_samples(self.graph.sides[s])[0]
                points[ids] = side_points if f else side_points[::-1]
            points[topology.interior] = interior
            fitting.append((patch_id, topology, points, triangles, problem, stored[patch_id][3]))
        if not fitting:
            return
        # Every vertex on the surface, and in (the closure of) the triangle recorded for it.
        points = np.concatenate([f[2] for f in fitting])
        triangles = np.concatenate([f[3] for f in fitting])
        on = self.surface.closest_points(points).distances <= tolerance
        with np.errstate(invalid="ignore"):
            on &= (barycentric(points, self.surface.points[self.surface.triangles[triangles]]) >= -1e-6).all(axis=1)
        ends = np.cumsum([len(f[2]) for f in fitting])
        installed = {}
        for (patch_id, topology, points, triangles, problem, overlaps), end in zip(fitting, ends):
            if not on[end - len(points):end].all():
                continue
            points.setflags(write=False)
            self.meshes[patch_id] = PatchMesh(patch_id, _embedded(topology, points, triangles, self.surface))
            if problem is not None:
                self.problems[patch_id] = problem
            self.stale.discard(patch_id)
            installed[patch_id] = overlaps
        # Recorded overlaps are taken as they are only from a whole network's records (a session), and only
        # when they name patches recorded with theirs; others are checked again.
        for patch_id, overlaps in installed.items():
            if trust_overlaps and overlaps is not None and all(installed.get(q) is not None for q, _ in overlaps):
                self.overlaps.install(patch_id, overlaps)
            else:
                self.overlaps.touch([patch_id])
