"""Mirror symmetry of a patch network: a plane, and every element paired with its mirror image.

With symmetry on (:meth:`PatchNetwork.set_symmetry`), the network keeps
*mirror pairs*: each corner, side and patch knows its mirror, which is itself
for a corner on the plane, a side along it, or a patch that straddles it.  One
half of the plane is the *source* half; every element of the other half is
*derived*: its geometry is the exact reflection of its partner's (a corner's
position, a side's curve and quad vertices, a patch's quads), made by
reflecting, never by tracing or embedding again.  So the two halves of the
welded mesh are mirror images to the last bit, and a mirrored edit costs the
edit plus a reflection.

Every edit the facade takes is routed here while symmetry is on and made on
both halves, whichever half it was given on: the same edit on the source
element, and its reflection on the derived one.  The rules at the plane:

* a corner placed within :data:`SNAP_DISTANCE` (of the surface's diagonal) of
  the plane is put on it, its plane coordinate exact, and stays on it when
  dragged; a corner off the plane cannot be dragged onto or across it (its
  mirror would meet it);
* a side whose corners lie on opposite halves is split where its curve
  crosses the plane, at a new corner on the plane (``add_side`` returns the
  piece from its start; ``add_patch`` takes the unsplit loop too);
* a side joining two corners on the plane runs along it (its points get the
  plane coordinate) and is its own mirror;
* a patch whose loop is its own mirror straddles the plane: it is filled with
  a fill whose layout is symmetric under the loop's reflection where one
  exists, and its quads are made exactly symmetric; otherwise the reason is
  one of :meth:`PatchNetwork.problems`.

The surface must be symmetric about the plane to within
:data:`SYMMETRY_TOLERANCE` of its diagonal (checked at every vertex and
triangle centre), so that reflected geometry lies on it;
:func:`find_symmetry` finds such a plane.  Pairs are not stored: they are
found again from the geometry (a derived element is the bitwise reflection of
its source), so sessions and undo records need nothing beyond the plane.
"""

from __future__ import annotations

import contextlib
import itertools
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InvalidSides
from ..patch.quad_patch import FillChoice, alternatives, quadrangulate
from ..patch.shapes import SHAPES
from .curves import SurfacePath, sample_path
from .embed import EmbeddedPatch
from .graph import Corner, NetworkError, Patch, Side, loop_directions, shown
from .side_curves import TRACED, DrawnCurve

__all__ = ["AXES", "SYMMETRY_TOLERANCE", "SNAP_DISTANCE", "SymmetryPlane", "find_symmetry", "surface_asymmetry",
           "mirror_fill", "Mirror", "CrossingStroke"]

#: The axes a symmetry plane is normal to.
AXES = ("x", "y", "z")

#: How far, relative to the surface's diagonal, the mirror image of a surface
#: vertex or triangle centre may lie from the surface for the surface to count
#: as symmetric (file rounding; a scan must be symmetrized first).
SYMMETRY_TOLERANCE = 1e-6

#: Where a surface that is only nearly symmetric is made symmetric, named by the errors that refuse it.
SYMMETRIZE_HOW = "(quadcore.symmetrized_surface, quadfill symmetrize, or the editor's Tools > Symmetrize Surface...)"

#: Corners placed this near the plane (relative to the surface's diagonal)
#: are put on it.
SNAP_DISTANCE = 0.01

#: Most fills tried for a patch that straddles the plane, looking for a symmetric one.
MAX_SYMMETRIC_SEARCH = 4096

#: The halves one can export: the sign of their side of the plane.
HALVES = {"positive": 1, "negative": -1}

#: Most surface points :func:`find_symmetry` screens a candidate plane with
#: before checking every vertex and triangle centre.
SCREEN_POINTS = 2000


@dataclass(frozen=True)
class SymmetryPlane:
    """The plane ``coordinate[axis] == offset`` and which half is the source.

    Attributes
    ----------
    axis : int
        0, 1 or 2 (x, y, z).
    offset : float
    source : int
        +1 if the source half is where the coordinate exceeds ``offset``, -1
        for the other.
    """

    axis: int
    offset: float
    source: int = 1

    @property
    def name(self) -> str:
        return AXES[self.axis]

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the plane, positive on the ``+axis`` side."""
        return np.asarray(points, dtype=np.float64)[..., self.axis] - self.offset

    def reflect(self, points: np.ndarray) -> np.ndarray:
        """The mirror images of points (a new array)."""
        mirrored = np.array(points, dtype=np.float64)
        mirrored[..., self.axis] = 2.0 * self.offset - mirrored[..., self.axis]
        return mirrored

    def onto(self, points: np.ndarray) -> np.ndarray:
        """Points with their plane coordinate set to the plane's exactly (a new array)."""
        flat = np.array(points, dtype=np.float64)
        flat[..., self.axis] = self.offset
        return flat

    def half(self, point: np.ndarray, snap: float) -> int:
        """+1 in the source half, -1 in the other, 0 within ``snap`` of the plane."""
        d = float(self.distance(point))
        return 0 if abs(d) <= snap else (1 if d > 0 else -1) * self.source

    def record(self) -> dict:
        return {"axis": self.name, "offset": float(self.offset), "source": "+" if self.source > 0 else "-"}

    @classmethod
    def from_record(cls, record) -> "SymmetryPlane":
        if not isinstance(record, dict) or set(record) - {"axis", "offset", "source"}:
            raise NetworkError(f"'symmetry' is {{'axis': 'x', 'offset': 0.0, 'source': '+'}}, got {shown(record)}")
        axis = checked_axis(record.get("axis"))
        offset = checked_offset(record.get("offset", 0.0))
        source = record.get("source", "+")
        if source not in ("+", "-"):
            raise NetworkError(f"'symmetry': 'source' is '+' or '-', got {shown(source)}")
        return cls(axis, offset, 1 if source == "+" else -1)


def checked_axis(axis) -> int:
    """An axis name as its index, or NetworkError saying what an axis is."""
    if not isinstance(axis, str) or axis.lower() not in AXES:
        raise NetworkError(f"a symmetry axis is 'x', 'y' or 'z' (None turns symmetry off), got {shown(axis)}")
    return AXES.index(axis.lower())


def finite_offset(offset) -> float | None:
    """A plane offset as a float, or None if it is not a finite number (a bool or a string is not one)."""
    try:
        value = float(offset)
    except (TypeError, ValueError, OverflowError):
        return None
    if isinstance(offset, (bool, str)) or not np.isfinite(value):
        return None
    return value


def checked_offset(offset) -> float:
    value = finite_offset(offset)
    if value is None:
        raise NetworkError(f"a symmetry plane's offset is a finite number, got {shown(offset)}")
    return value


# ------------------------------------------------------------------ the surface
def surface_asymmetry(surface, plane: SymmetryPlane, sample: int | None = None) -> float:
    """How far the mirror images of the surface's vertices and triangle centres lie from it, over its diagonal.

    ``sample``: check only about that many of them, evenly spread (a screen).
    """
    centres = surface.points[surface.triangles].mean(axis=1)
    points = np.concatenate([surface.points, centres])
    if sample is not None and len(points) > sample:
        points = points[:: len(points) // sample]
    return float(surface.closest_points(plane.reflect(points)).distances.max()) / surface.diagonal


def mirror_maps(surface, plane: SymmetryPlane, tolerance: float = SYMMETRY_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """The surface's reflection as vertex and triangle maps: vertex ``i``'s mirror is vertex ``vertices[i]``,
    triangle ``t``'s is triangle ``triangles[t]``.

    Raises
    ------
    NetworkError
        If a vertex's mirror image is farther than ``tolerance`` times the
        diagonal from every vertex, or a triangle's vertices' mirrors are
        not a triangle (the surface is not symmetric, or its triangulation
        is not).
    """
    points, triangles = surface.points, surface.triangles
    distance, vertices = cKDTree(points).query(plane.reflect(points))
    where = f"about {plane.name} = {plane.offset:g}"
    if distance.max() > tolerance * surface.diagonal:
        raise NetworkError(
            f"the surface is not symmetric {where}: mirror images of its vertices lie up to "
            f"{distance.max() / surface.diagonal:.2g} of its size from any vertex (at most {tolerance:g} may, "
            "quadcore.network.symmetry.SYMMETRY_TOLERANCE); symmetrize the surface first "
            f"{SYMMETRIZE_HOW}, or see PatchNetwork.suggested_symmetry()")
    keys = np.sort(triangles, axis=1)
    order = np.lexsort(keys.T[::-1])
    ordered = keys[order]
    wanted = np.sort(vertices[triangles], axis=1)
    # Binary search of each wanted triple among the ordered ones, one column at a time.
    low = np.zeros(len(wanted), dtype=np.int64)
    high = np.full(len(wanted), len(ordered), dtype=np.int64)
    for column in range(3):
        values = ordered[:, column]
        low = _bounded_search(values, wanted[:, column], low, high, "left")
        high = _bounded_search(values, wanted[:, column], low, high, "right")
    found = low < high
    if not found.all():
        raise NetworkError(
            f"the surface is not symmetric {where}: its vertices are, but {int((~found).sum())} of its triangles "
            f"have no mirror image (the triangulation is not mirrored); symmetrize the surface first {SYMMETRIZE_HOW}")
    return vertices, order[low]


def _bounded_search(values: np.ndarray, targets: np.ndarray, low: np.ndarray, high: np.ndarray, side: str):
    """Per target, ``np.searchsorted`` within ``values[low:high]`` (sorted there)."""
    low, high = low.copy(), high.copy()
    while True:
        active = low < high
        if not active.any():
            return low
        middle = (low + high) // 2
        probe = values[np.minimum(middle, len(values) - 1)]
        go_right = (probe < targets) if side == "left" else (probe <= targets)
        low = np.where(active & go_right, middle + 1, low)
        high = np.where(active & ~go_right, middle, high)


def find_symmetry(surface, tolerance: float = SYMMETRY_TOLERANCE) -> tuple[str, float] | None:
    """The plane the surface is mirror symmetric about, as ``(axis, offset)``, or ``None`` if there is none.

    Tried for each axis: the plane through the middle of the bounding box and
    the one through the mean of the vertices.  A plane counts when every
    vertex's and triangle centre's mirror image lies within ``tolerance``
    times the diagonal of the surface; of several, the most symmetric (x
    first on a tie).  Where vertices on the plane share one plane
    coordinate (a seam), the offset is that coordinate.  Nothing is turned on: pass the answer to
    :meth:`PatchNetwork.set_symmetry`.
    """
    points = surface.points
    best = None
    for axis in range(3):
        middle = 0.5 * (float(points[:, axis].min()) + float(points[:, axis].max()))
        for offset in dict.fromkeys((middle, float(points[:, axis].mean()))):
            plane = SymmetryPlane(axis, offset)
            if surface_asymmetry(surface, plane, SCREEN_POINTS) > tolerance:
                continue
            deviation = surface_asymmetry(surface, plane)
            if deviation <= tolerance and (best is None or deviation < best[0]):
                best = (deviation, AXES[axis], offset)
    if best is None:
        return None
    return best[1], _seam_offset(surface, AXES.index(best[1]), best[2], tolerance)


def _seam_offset(surface, axis: int, offset: float, tolerance: float) -> float:
    """The plane coordinate the surface's vertices on the plane share, where they do, else ``offset``.

    A symmetric surface welded along its plane (as
    :func:`~quadcore.network.symmetrize.symmetrized_surface` makes one) has a
    seam of vertices with one plane coordinate exactly; the middle of its
    bounding box can differ from it in the last bits (the reflection rounds),
    and a plane off its seam by that much would cut the seam's triangles.
    """
    points = surface.points
    near = points[np.abs(points[:, axis] - offset) <= tolerance * surface.diagonal, axis]
    if len(near) < 2:
        return offset
    values, counts = np.unique(near, return_counts=True)
    seam = float(values[np.argmax(counts)])
    if counts.max() < 2 or seam == offset:
        return offset
    return seam if surface_asymmetry(surface, SymmetryPlane(axis, seam)) <= tolerance else offset


def mirror_fill(fill: FillChoice, n_sides: int) -> FillChoice:
    """The fill of a mirror patch that lays the mirror image of ``fill``'s layout.

    A mirror patch's sides are its source's in reverse loop order, side 0
    kept (side ``i`` is the mirror of side ``-i``), so the pattern is placed
    mirrored, with the rotation negated; controls are in the pattern's own
    frame and stay.
    """
    return FillChoice(fill.pattern, None if fill.rotation is None else (-fill.rotation) % n_sides,
                      None if fill.mirrored is None else not fill.mirrored, dict(fill.controls))


class PlaneSection:
    """Where the surface meets the plane: a graph of segments, each inside one triangle, between points exactly on
    the plane (a mesh vertex on it, or where a mesh edge crosses it).

    Corners on the plane are put on it, and a side between two of them runs
    along it (the shortest way through the graph): a geodesic between two
    points of the plane may leave it (two mirror geodesics, each shorter
    than the section), the section never does.
    """

    def __init__(self, surface, plane: SymmetryPlane) -> None:
        self.surface, self.plane = surface, plane
        triangles = surface.triangles
        height = plane.distance(surface.points)
        sign = np.sign(height)[triangles]
        crossing = np.flatnonzero((sign.max(axis=1) >= 0) & (sign.min(axis=1) <= 0) & (np.abs(sign).sum(axis=1) < 3)
                                  | ((sign == 0).sum(axis=1) >= 2))
        nodes: dict = {}  # key -> node index
        positions, supports = [], []

        def node(a: int, b: int) -> int:
            key = (a, -1) if b < 0 else (min(a, b), max(a, b))
            if key not in nodes:
                nodes[key] = len(positions)
                if b < 0:
                    positions.append(plane.onto(surface.points[a]))
                    supports.append((a, -1, -1))
                else:
                    pa, pb = surface.points[key[0]], surface.points[key[1]]
                    t = height[key[0]] / (height[key[0]] - height[key[1]])
                    positions.append(plane.onto(pa + t * (pb - pa)))
                    supports.append((key[0], key[1], -1))
            return nodes[key]

        ends, faces, seen = [], [], set()
        for f in crossing.tolist():
            corners = triangles[f]
            here = [node(int(v), -1) for v in corners if height[v] == 0.0]
            for i in range(3):
                a, b = int(corners[i]), int(corners[(i + 1) % 3])
                if height[a] * height[b] < 0:
                    here.append(node(a, b))
            here = sorted(set(here))
            for i in range(len(here)):
                for j in range(i + 1, len(here)):
                    if (here[i], here[j]) not in seen:  # an edge on the plane is in two triangles
                        seen.add((here[i], here[j]))
                        ends.append((here[i], here[j]))
                        faces.append(f)
        self.positions = np.array(positions, dtype=np.float64).reshape(-1, 3)
        self.supports = np.array(supports, dtype=np.int64).reshape(-1, 3)
        self.ends = np.array(ends, dtype=np.int64).reshape(-1, 2)
        self.faces = np.array(faces, dtype=np.int64)
        self._midpoints = cKDTree(self.positions[self.ends].mean(axis=1)) if len(self.ends) else None

    def nearest(self, point: np.ndarray) -> tuple[np.ndarray, int]:
        """The point of the section nearest ``point`` (on the plane exactly) and the segment it lies on."""
        if self._midpoints is None:
            raise NetworkError(f"the surface does not meet the symmetry plane {self.plane.name} = "
                               f"{self.plane.offset:g}: no corner can lie on it")
        _, candidates = self._midpoints.query(point, k=min(16, len(self.ends)))
        candidates = np.atleast_1d(candidates)
        a, b = self.positions[self.ends[candidates, 0]], self.positions[self.ends[candidates, 1]]
        direction = b - a
        length2 = np.einsum("ij,ij->i", direction, direction)
        t = np.clip(np.einsum("ij,ij->i", point - a, direction) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
        on = a + t[:, None] * direction
        best = int(np.argmin(np.linalg.norm(on - point, axis=1)))
        return self.plane.onto(on[best]), int(candidates[best])

    def segment_of(self, point: np.ndarray) -> int:
        return self.nearest(point)[1]

    def point_supports(self, point: np.ndarray, segment: int) -> np.ndarray:
        """The smallest mesh element holding a point of a segment: a node's, the edge both its ends lie on, or
        the segment's triangle."""
        for node in self.ends[segment]:
            if np.array_equal(self.positions[node], point):
                return self.supports[node]
        both = {int(v) for v in self.supports[self.ends[segment]].ravel() if v >= 0}
        if len(both) == 2:
            return np.array(sorted(both) + [-1])
        return np.sort(self.surface.triangles[self.faces[segment]])

    def path(self, start: np.ndarray, end: np.ndarray) -> SurfacePath:
        """The shortest way along the section from one point of it to another (both from :meth:`nearest`)."""
        import scipy.sparse
        from scipy.sparse.csgraph import dijkstra

        first, last = self.segment_of(start), self.segment_of(end)
        if first == last:
            return SurfacePath(np.array([start, end]), np.vstack([self.point_supports(start, first),
                                                                  self.point_supports(end, first)]),
                               np.array([int(self.faces[first])]))
        n = len(self.positions)
        ends = np.vstack([self.ends, [[n, self.ends[first, 0]], [n, self.ends[first, 1]],
                                      [n + 1, self.ends[last, 0]], [n + 1, self.ends[last, 1]]]])
        faces = np.concatenate([self.faces, self.faces[[first, first, last, last]]])
        positions = np.vstack([self.positions, start, end])
        lengths = np.linalg.norm(positions[ends[:, 0]] - positions[ends[:, 1]], axis=1) + 1e-300
        graph = scipy.sparse.coo_matrix((lengths, (ends[:, 0], ends[:, 1])), shape=(n + 2, n + 2)).tocsr()
        distance, previous = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
        if not np.isfinite(distance[n + 1]):
            raise NetworkError("the two corners on the symmetry plane are on separate pieces of the surface's "
                               "section by it: no side along the plane joins them")
        chain = [n + 1]
        while chain[-1] != n:
            chain.append(int(previous[chain[-1]]))
        chain = chain[::-1]
        edge_face = {}
        for (a, b), f in zip(ends.tolist(), faces.tolist()):
            edge_face.setdefault((min(a, b), max(a, b)), f)
        segment_faces = np.array([edge_face[(min(a, b), max(a, b))] for a, b in zip(chain, chain[1:])])
        supports = np.vstack([self.point_supports(start, first), self.supports[chain[1:-1]],
                              self.point_supports(end, last)])
        return SurfacePath(positions[chain], supports, segment_faces)


class MirroredQuad:
    """A source patch's planar patch as its mirror patch names it: the same vertices and pattern, its sides,
    rotation and mirror in the mirror patch's loop order (side ``i`` is the source's side ``-i``).

    What an inspector reads (``sides``, ``rotation``, ``mirrored``, ``caller_side``) follows the mirror
    patch; everything else (faces, vertices, irregular vertices, controls) is the source's.
    """

    def __init__(self, quad) -> None:
        self._quad = quad
        n = len(quad.sides)
        self.sides = tuple(quad.sides[(-i) % n] for i in range(n))
        self.rotation = (-quad.rotation) % n
        self.mirrored = not quad.mirrored

    def caller_side(self, pattern_side: int) -> int:
        return (-self._quad.caller_side(pattern_side)) % len(self.sides)

    def __getattr__(self, name):
        return getattr(self._quad, name)


class MirroredTopology:
    """A source patch's layout seen from its mirror patch: the same vertices, sides in mirrored loop order.

    Has what the welding, records and views read from an
    :class:`~quadcore.network.embed.EmbeddingPrecompute`: ``patch``,
    ``faces`` (turned round, since a reflection reverses orientation),
    ``side_vertices``, ``interior``, ``n_vertices``.
    """

    def __init__(self, topology) -> None:
        self.source = topology
        self.patch = MirroredQuad(topology.patch)
        self.faces = topology.faces[:, ::-1].copy()
        n = len(topology.side_vertices)
        self.side_vertices = [topology.side_vertices[(-i) % n][::-1] for i in range(n)]
        self.interior = topology.interior
        self.n_vertices = topology.n_vertices


def mirrored_loop(patch: Patch, partner: dict) -> tuple[tuple, tuple]:
    """The sides and directions of the mirror image of a patch's loop, counter-clockwise, side 0 kept."""
    order = [0] + list(range(len(patch.sides) - 1, 0, -1))
    unpaired = [s for s in patch.sides if s not in partner]
    if unpaired:
        raise NetworkError(f"patch {patch.id} cannot be mirrored: side {unpaired[0]} has no mirror image (turn "
                           "symmetry off and on again to pair the network's elements anew)")
    return (tuple(partner[patch.sides[i]] for i in order), tuple(not patch.forward[i] for i in order))


@dataclass
class CrossingStroke:
    """The plan of a stroke across the symmetry plane (:meth:`PatchNetwork.plan_stroke` with symmetry on).

    The stroke is cut where its walk on the surface crosses the plane, at
    points of the surface's section by it; its parts on the half that holds
    more of its length are made (reflected onto the source half if need be)
    and mirrored, and the parts on the other half are left to the mirror.  So
    a stroke from one half to the other ends on the plane, and a loop across
    it becomes a patch that straddles it (its own mirror).

    Attributes
    ----------
    version : int
        The network's version it was planned on (applying it later is refused).
    parts : list of numpy.ndarray (n, 3)
        The kept parts, in drawing order, on the half they were drawn on;
        each starts or ends (or both) on the plane.
    plans : list of StrokePlan
        Each part's plan on the network as it is (the preview's corners).
    kept : int
        +1 if the parts are on the source half, -1 on the other.
    walk : SurfacePath
        The whole stroke's walk on the surface.
    """

    version: int
    parts: list
    plans: list
    kept: int
    snap: float
    walk: SurfacePath
    auto_patches: bool = True

    @property
    def touched(self) -> dict:
        """Every element the parts may remove (their plans' ``touched`` together)."""
        return {kind: sorted({key for plan in self.plans for key in plan.touched[kind]})
                for kind in ("corners", "sides", "patches")}

    @property
    def corner_points(self) -> np.ndarray:
        """Where the parts' corners will be (on the half drawn; their mirrors are made too), ``(k, 3)``."""
        return np.vstack([plan.corner_points for plan in self.plans]).reshape(-1, 3)

    @property
    def end_snaps(self) -> tuple:
        """How the first part's start and the last part's end meet the network (see ``StrokePlan.end_snaps``)."""
        return (self.plans[0].end_snaps[0], self.plans[-1].end_snaps[1])


# ------------------------------------------------------------------ the pairs
class Mirror:
    """A network's symmetry: the plane, the mirror pairs, and every edit made on both halves.

    Made by :meth:`PatchNetwork.set_symmetry`; the facade routes its edits
    here while it is on, and the mesher asks it for derived sides' samples
    and derived patches' quads.

    Parameters
    ----------
    network : PatchNetwork
    plane : SymmetryPlane
    """

    def __init__(self, network, plane: SymmetryPlane) -> None:
        self.network = network
        self.graph = network.graph
        self.mesher = network.mesher
        self.surface = network.surface
        self.plane = plane
        #: The surface's reflection: each vertex's and triangle's mirror (NetworkError if it has none).
        self.vertex_map, self.triangle_map = mirror_maps(self.surface, plane)
        self.snap = SNAP_DISTANCE * self.surface.diagonal
        #: kind -> element id -> its mirror's id (itself on the plane).
        self.partner = {"corner": {}, "side": {}, "patch": {}}
        #: kind -> ids of the derived elements (the reflections).
        self.derived = {"corner": set(), "side": set(), "patch": set()}
        #: The first piece of a side split at the plane -> the second piece.
        self.splits: dict[int, int] = {}
        self._symmetric_fills: dict = {}
        self._section: PlaneSection | None = None

    @property
    def section(self) -> PlaneSection:
        """Where the surface meets the plane (made at first use)."""
        if self._section is None:
            self._section = PlaneSection(self.surface, self.plane)
        return self._section

    # ----------------------------------------------------------- pairs
    def mirror_of(self, kind: str, key: int) -> int | None:
        return self.partner[kind].get(key)

    def is_derived(self, kind: str, key: int) -> bool:
        return key in self.derived[kind]

    def source_of(self, kind: str, key: int) -> int:
        return self.partner[kind][key] if key in self.derived[kind] else key

    def _link(self, kind: str, source: int, mirror: int) -> None:
        self.partner[kind][source] = mirror
        self.partner[kind][mirror] = source
        if mirror != source:
            self.derived[kind].add(mirror)

    def _forget(self, kind: str, key: int) -> None:
        other = self.partner[kind].pop(key, None)
        self.derived[kind].discard(key)
        if other is not None and other != key and self.partner[kind].get(other) == key:
            del self.partner[kind][other]
            self.derived[kind].discard(other)
        if kind == "side":
            self.splits.pop(key, None)

    def _closest_triangles(self, points: np.ndarray) -> np.ndarray:
        return self.surface.closest_points(np.asarray(points).reshape(-1, 3)).triangles

    def mirror_path(self, path: SurfacePath) -> SurfacePath:
        """The reflection of a path: its points reflected, on the mirror vertices and triangles."""
        supports = np.where(path.supports >= 0, self.vertex_map[np.maximum(path.supports, 0)], -1)
        big = np.iinfo(np.int64).max
        supports = np.sort(np.where(supports < 0, big, supports), axis=1)
        supports[supports == big] = -1
        return SurfacePath(self.plane.reflect(path.points), supports, self.triangle_map[path.segment_faces])

    # --------------------------------------------------------- attaching
    def attach(self) -> None:
        """Pair the network's elements with their mirror images, making the missing ones, as one change.

        Corners within the snap distance of the plane are moved onto it.
        Refused (NetworkError, nothing changed) if unpaired elements lie on
        both halves, or a side crosses the plane.
        """
        graph, plane = self.graph, self.plane
        self.pair(graph.corners, graph.sides, graph.patches)
        unpaired = [c for c in graph.corners if c not in self.partner["corner"]]
        halves = {c: plane.half(graph.corners[c].position, self.snap) for c in unpaired}
        signs = {h for h in halves.values() if h}
        if len(signs) == 2:
            a = min(c for c, h in halves.items() if h > 0)
            b = min(c for c, h in halves.items() if h < 0)
            raise NetworkError(
                f"cannot turn on symmetry about {plane.name} = {plane.offset:g}: corners {a} and {b} lie on "
                "opposite sides of the plane without mirror images; remove one half (the other is mirrored)")
        if signs == {-1}:
            self.plane = plane = SymmetryPlane(plane.axis, plane.offset, -plane.source)
            halves = {c: -h for c, h in halves.items()}
        for s, side in graph.sides.items():
            if s not in self.partner["side"] and {halves.get(c, 0) for c in side.corners} == {1, -1}:
                raise NetworkError(f"cannot turn on symmetry: side {s} crosses the plane; remove it first")
        network = self.network
        with network.batch():
            for c, h in halves.items():
                if h == 0:
                    network._move_corner_to(c, *self._on_plane(graph.corners[c].position))
                    self._link("corner", c, c)
            for c, h in halves.items():
                if h > 0:
                    self._add_mirror_corner(c)
            for s in [s for s in graph.sides if s not in self.partner["side"]]:
                if all(self.partner["corner"][c] == c for c in graph.sides[s].corners):
                    self._link("side", s, s)
                    self._keep_on_plane(s)
                else:
                    self._add_mirror_side(s)
            for p in [p for p in graph.patches if p not in self.partner["patch"]]:
                patch = graph.patches[p]
                if {self.partner["side"][s] for s in patch.sides} == set(patch.sides):
                    self._link("patch", p, p)
                    self.mesher.stale.add(p)
                else:
                    self._add_mirror_patch(p)

    def pair(self, corners, sides, patches) -> None:
        """Find the mirrors of these elements among the network's by their geometry (none are made)."""
        graph, plane = self.graph, self.plane
        by_position = {c.position.tobytes(): c.id for c in graph.corners.values()}
        # A derived corner is its source's reflection to the bit: found by the source's reflected position.
        by_reflection = {plane.reflect(c.position).tobytes(): c.id for c in graph.corners.values()
                         if plane.half(c.position, 0.0) > 0}
        for c in corners:
            if c in self.partner["corner"]:
                continue
            position = graph.corners[c].position
            if float(plane.distance(position)) == 0.0:
                self._link("corner", c, c)
                continue
            if plane.half(position, 0.0) > 0:
                source, other = c, by_position.get(plane.reflect(position).tobytes())
            else:
                source, other = by_reflection.get(position.tobytes()), c
            if source is not None and other is not None and source not in self.partner["corner"] \
                    and other not in self.partner["corner"]:
                self._link("corner", source, other)
        by_ends: dict = {}
        for s, side in graph.sides.items():
            by_ends.setdefault(frozenset(side.corners), []).append(s)
        for s in sides:
            if s in self.partner["side"]:
                continue
            side = graph.sides[s]
            ends = [self.partner["corner"].get(c) for c in side.corners]
            if None in ends:
                continue
            if tuple(ends) == side.corners and float(np.abs(plane.distance(side.curve)).max()) == 0.0:
                self._link("side", s, s)
                continue
            candidates = [graph.sides[o] for o in by_ends.get(frozenset(ends), ())
                          if o != s and o not in self.partner["side"] and graph.sides[o].corners == tuple(ends)]
            derived = self._derived_side(side, graph.corners)
            pairs = [(other, side) if derived else (side, other) for other in candidates]
            found = next(((mine, theirs) for mine, theirs in pairs
                          if _same_points(plane.reflect(mine.curve), theirs.curve)), None)
            if found is None:
                # Drawn as each other's mirror images but not reflections of each other to the bit (a session
                # saved when a mirror side could lose its pair, its curve traced again): the derived one is
                # made the reflection again.
                found = next(((mine, theirs) for mine, theirs in pairs if _mirrors(theirs.source, mine.source, self)),
                             None)
                if found is not None:
                    self._reflect_curve(found[0].id, found[1].id)
                    self.mesher.invalidate_sides([found[1].id])
            if found is not None:
                self._link("side", found[0].id, found[1].id)
        by_sides: dict = {}
        for p, patch in graph.patches.items():
            by_sides.setdefault(frozenset(patch.sides), []).append(p)
        for p in patches:
            if p in self.partner["patch"]:
                continue
            patch = graph.patches[p]
            mirrored = [self.partner["side"].get(s) for s in patch.sides]
            if None in mirrored:
                continue
            if set(mirrored) == set(patch.sides):
                self._link("patch", p, p)
                continue
            for o in by_sides.get(frozenset(mirrored), ()):
                if o not in self.partner["patch"]:
                    derived = o if any(s in self.derived["side"] for s in graph.patches[o].sides) else p
                    self._link("patch", p + o - derived, derived)
                    break

    # ------------------------------------------------- which of a pair is derived
    # Pairs are found again from the geometry (a restore, a session), so which of a pair is the derived one
    # must follow from the geometry too, whatever edit made it: the one on the derived half.  An edit made
    # on the source half with the routing off may still make an element on the other half (a stroke near the
    # plane splitting a derived side); :meth:`follow` then makes its mirror the source.
    def _derived_side(self, side: Side, corners: dict) -> bool:
        """Whether a side lies on the derived half: its first corner off the plane does, or, between two
        corners on the plane, its curve's point farthest from the plane does."""
        for c in side.corners:
            half = self.plane.half(corners[c].position, 0.0)
            if half:
                return half < 0
        height = self.plane.distance(side.curve) * self.plane.source
        return bool(height[int(np.argmax(np.abs(height)))] < 0)

    def _crosses_plane(self, side: Side, new_corners) -> bool:
        """Whether a side joins corners on opposite halves (its mirror would cross it); of ``new_corners``, those
        within the snap distance of the plane count as on it (they are put on it)."""
        return {self.plane.half(self.graph.corners[c].position, self.snap if c in new_corners else 0.0)
                for c in side.corners} >= {1, -1}

    def _make_derived(self, kind: str, key: int) -> None:
        """Make corner or side ``key``, which lies on the derived half, the derived one of the pair just made for it: its
        mirror (made as its reflection) becomes the source, and ``key`` the reflection of that."""
        mirror = self.partner[kind][key]
        self.derived[kind].discard(mirror)
        self.derived[kind].add(key)
        if kind == "corner":
            # Reflected back: bitwise the same where the plane's offset is 0, and the reflection of its source
            # to the bit in any case, as pairing by geometry needs.
            source, corner = self.graph.corners[mirror], self.graph.corners[key]
            corner.position = self.plane.reflect(source.position)
            corner.triangle = int(self.triangle_map[source.triangle])
        else:
            self.graph.sides[key].source = self._mirror_source(self.graph.sides[mirror].source)
            self._reflect_curve(mirror, key)

    # --------------------------------------------------------- all or nothing
    @contextlib.contextmanager
    def _all_or_nothing(self, edit: str):
        """Make an edit of several steps on both halves whole or not at all.

        Yields ``keep``: give it the records (:meth:`PatchNetwork.records`)
        of what a step may remove or recount, before the step.  If a step
        fails, what the edit added is removed, what it removed is restored
        from those records and the sides kept get their counts back, so the
        network is as it was; the error goes on as a
        :class:`NetworkError` (one of another kind, a fault here, is told as
        one, with what to do).
        """
        saved: dict = {"corners": {}, "sides": {}, "patches": {}}

        def keep(records: dict) -> None:
            for kind, items in records.items():
                for record in items:
                    saved[kind].setdefault(record["id"], record)

        with self.graph.collecting() as got:
            try:
                yield keep
            except Exception as error:
                self._put_back(got[0], saved)
                if isinstance(error, NetworkError):
                    raise
                raise NetworkError(f"{edit} could not be made on both halves of the symmetry plane "
                                   f"({type(error).__name__}: {error}); nothing was changed: draw it another way, "
                                   "or turn symmetry off and on again to pair the network anew") from error

    def _put_back(self, change, saved: dict) -> None:
        """Undo a part-made edit: remove what ``change`` added, restore what it removed from ``saved``."""
        network, graph = self.network, self.graph
        for kind, added, table, remove in (("patch", change.patches_added, graph.patches, network._remove_patch),
                                           ("side", change.sides_added, graph.sides, network._remove_side),
                                           ("corner", change.corners_added, graph.corners, network._remove_corner)):
            for key in sorted(added):
                if key in table:
                    remove(key)
            for key in list(self.partner[kind]):
                if key not in table:
                    self._forget(kind, key)
        removed = {"corners": change.corners_removed, "sides": change.sides_removed,
                   "patches": change.patches_removed}
        lost = [f"{kind[:-1]} {key}" for kind, keys in removed.items() for key in sorted(keys)
                if key not in saved[kind]]
        if lost:
            raise NetworkError(f"an edit failed part made and {lost[0]} cannot be put back: undo the last edit")
        network.restore({kind: [saved[kind][key] for key in sorted(keys)] for kind, keys in removed.items()})
        # Sides kept that are still there with another count (a patch evens its free sides' counts).
        recounted = [r for s, r in saved["sides"].items() if s in graph.sides and s not in removed["sides"] and
                     (graph.sides[s].count, graph.sides[s].count_is_default) != (r["count"],
                                                                                 r.get("count_is_default", False))]
        if recounted:
            network.restore_sides({"sides": recounted})

    # ----------------------------------------------------------- corners
    def _on_plane(self, position: np.ndarray) -> tuple[np.ndarray, int]:
        """The point where the surface meets the plane nearest ``position``, and its triangle."""
        point, segment = self.section.nearest(position)
        return point, int(self.section.faces[segment])

    def _on_plane_corner(self, position: np.ndarray) -> int:
        corner = self.network._add_corner_at(*self._on_plane(position))
        self._link("corner", corner, corner)
        return corner

    def _add_mirror_corner(self, source: int) -> int:
        corner = self.graph.corners[source]
        mirror = self.network._add_corner_at(self.plane.reflect(corner.position),
                                             int(self.triangle_map[corner.triangle]))
        self._link("corner", source, mirror)
        return mirror

    def add_corner(self, point) -> int:
        """A corner and its mirror (one corner on the plane); returns the one on the half ``point`` is on."""
        network, plane = self.network, self.plane
        position, triangle = network._on_surface(point)
        half = plane.half(position, self.snap)
        if half == 0:
            return self._on_plane_corner(position)
        if half < 0:
            position, triangle = network._on_surface(plane.reflect(position))
            if plane.half(position, self.snap) <= 0:
                return self._on_plane_corner(position)
        with network.batch():
            source = network._add_corner_at(position, triangle)
            mirror = self._add_mirror_corner(source)
        return source if half > 0 else mirror

    def move_corner(self, corner_id: int, point) -> None:
        """Move a corner and its mirror; one on the plane stays on it, one off it cannot reach it."""
        network, plane = self.network, self.plane
        if corner_id not in self.partner["corner"]:
            return network._move_corner_to(corner_id, *network._on_surface(point))
        derived = corner_id in self.derived["corner"]
        source = self.source_of("corner", corner_id)
        if derived:
            network._on_surface(point)  # refused as far from the surface as given, not as reflected
            point = plane.reflect(np.asarray(point, dtype=np.float64))
        position, triangle = network._on_surface(point)
        mirror = self.partner["corner"][source]
        if mirror == source:
            position, triangle = self._on_plane(position)
        elif plane.half(position, self.snap) <= 0:
            raise NetworkError(
                f"corner {corner_id} stays on its side of the symmetry plane ({plane.name} = {plane.offset:g}): "
                f"its mirror, corner {self.partner['corner'][corner_id]}, is on the other; to have a corner on "
                "the plane, place one there")
        self._move_pair(source, position, triangle)

    def _move_pair(self, source: int, position: np.ndarray, triangle: int) -> None:
        graph, mesher, plane = self.graph, self.mesher, self.plane
        mirror = self.partner["corner"][source]
        traced = sorted(s for s in graph.corner_sides[source] if s not in self.derived["side"])
        along = [s for s in traced if self.partner["side"].get(s) == s]
        moved = {source: Corner(source, position, triangle)}
        paths = self.network._curves_after_move(moved, [s for s in traced if s not in along])
        for s in along:
            paths[s] = self._plane_side_path(graph.sides[s], moved)
        if mirror != source:
            graph.corners[mirror].position = plane.reflect(position)
            graph.corners[mirror].triangle = int(self.triangle_map[triangle])
        graph.corners[source].position, graph.corners[source].triangle = position, triangle
        changed = set(traced)
        for s, path in paths.items():
            mesher.set_curve(graph.sides[s], path)
            other = self.partner["side"].get(s)
            if other is not None and other != s:
                self._reflect_curve(s, other)
                changed.add(other)
        changed |= set(graph.corner_sides[mirror])
        touched = mesher.invalidate_sides(changed)
        graph.emit(corners_moved={source, mirror}, sides_changed=changed, patches_changed=touched)

    def remove_corner(self, corner_id: int) -> None:
        network, graph = self.network, self.graph
        pair = {corner_id, self.partner["corner"].get(corner_id, corner_id)}
        with network.batch():
            for s in sorted({s for c in pair for s in graph.corner_sides[c]}):
                if s in graph.sides:
                    self.remove_side(s)
            for c in sorted(pair):
                network._remove_corner(c)
                self._forget("corner", c)

    def join_sides(self, corner_id: int):
        """Join the two sides at a corner and at its mirror (see :meth:`PatchNetwork.join_sides`): made on
        the source half, the mirror half following."""
        from .strokes import join_at_corner

        if self.partner["corner"].get(corner_id) == corner_id:
            raise NetworkError(f"corner {corner_id} is on the symmetry plane: a side across the plane has a corner "
                               "on it, so it stays (turn symmetry off to join its sides)")
        source = self.source_of("corner", corner_id)
        graph = self.graph
        with graph.collecting() as got, self._all_or_nothing("joining the sides") as keep:
            sides = sorted(graph.corner_sides.get(source, ()))
            keep(self.network.records([source], sides, sorted({p for s in sides for p in graph.side_patches[s]})))
            with _routing_off(self):
                change = join_at_corner(self.network, source)
            self.follow(change)
            self._patch_straddling_loops(got, self.network.auto_patches)
        return got[0]

    # ------------------------------------------------------------- sides
    def _check_near_plane(self, side_id: int, path: SurfacePath) -> None:
        """Refuse a curve between two corners on the plane that strays off it."""
        off = float(np.abs(self.plane.distance(path.points)).max())
        if off > self.snap:
            raise NetworkError(
                f"side {side_id} joins two corners on the symmetry plane but its curve leaves the plane by "
                f"{off:.3g} (more than the snap distance {self.snap:.3g}); put a corner on the plane between them")

    def _plane_side_path(self, side: Side, moved: dict | None = None) -> SurfacePath:
        """The curve of a side between two corners on the plane: along the section (a drawn one must keep near
        the plane: its points moved onto the plane would lie off the mesh edges they were walked across)."""
        a, b = ((moved or {}).get(c) or self.graph.corners[c] for c in side.corners)
        if side.source is not TRACED:
            self._check_near_plane(side.id, self.mesher.curve(side, a, b))
        return self.section.path(a.position, b.position)

    def _keep_on_plane(self, side_id: int) -> None:
        side = self.graph.sides[side_id]
        self.mesher.set_curve(side, self._plane_side_path(side))

    def _reflect_curve(self, source: int, mirror: int) -> None:
        side, other = self.graph.sides[source], self.graph.sides[mirror]
        self.mesher.set_curve(other, self.mirror_path(self.mesher.side_path(side)))
        other.curve, other.length = self.plane.reflect(side.curve), side.length

    def _mirror_source(self, source):
        if source is TRACED:
            return TRACED
        # Where the corners were when it was drawn, reflected too: a session writes them, and reading it back
        # would otherwise put them where the corners are then.
        rest_ends = None if source.rest_ends is None else self.plane.reflect(source.rest_ends)
        return DrawnCurve(self.plane.reflect(source.points), self.triangle_map[source.triangles], rest_ends)

    def _add_mirror_side(self, source: int) -> int:
        graph = self.graph
        side = graph.sides[source]
        ends = tuple(self.partner["corner"][c] for c in side.corners)
        curve_source = self._mirror_source(side.source)
        graph.check_join(*ends, curve_source)
        mirror = Side(graph.new_id("side"), ends, side.count, None, source=curve_source,
                      count_is_default=side.count_is_default)
        self.mesher.set_curve(mirror, self.mirror_path(self.mesher.side_path(side)))
        mirror.curve, mirror.length = self.plane.reflect(side.curve), side.length
        graph.insert(sides=[mirror])
        graph.emit(sides_added={mirror.id})
        self._link("side", source, mirror.id)
        return mirror.id

    def add_side(self, start: int, end: int, count, curve) -> int:
        network, graph, plane = self.network, self.graph, self.plane
        if start not in self.partner["corner"] or end not in self.partner["corner"]:
            return network._add_side(graph.corners[start], graph.corners[end], count,
                                     TRACED if curve is None else network.drawn_curve(curve))
        halves = [self._corner_half(c) for c in (start, end)]
        if halves[0] * halves[1] < 0:
            return self._add_crossing_side(start, end, count, curve)
        with self._all_or_nothing("the side"):
            if halves == [0, 0]:
                source = network.drawn_curve(curve) if curve is not None else TRACED
                probe = Side(-1, (start, end), 0, None, source=source)
                side = network._add_side(graph.corners[start], graph.corners[end], count, source,
                                         path=self._plane_side_path(probe))
                self._link("side", side, side)
                return side
            derived = -1 in halves
            a, b = (self.partner["corner"][c] if derived else c for c in (start, end))
            if curve is not None:
                curve = np.asarray(curve, dtype=np.float64)
                source = network.drawn_curve(plane.reflect(curve) if derived else curve)
            else:
                source = TRACED
            side = network._add_side(graph.corners[a], graph.corners[b], count, source)
            mirror = self._add_mirror_side(side)
        return mirror if derived else side

    def _corner_half(self, corner_id: int) -> int:
        if self.partner["corner"][corner_id] == corner_id:
            return 0
        return -1 if corner_id in self.derived["corner"] else 1

    def _add_crossing_side(self, start: int, end: int, count, curve) -> int:
        """A side between the halves: two sides meeting at a new corner where its curve crosses the plane."""
        network, graph, plane = self.network, self.graph, self.plane
        source = TRACED if curve is None else network.drawn_curve(curve)
        probe = Side(-1, (start, end), 0, None, source=source)
        path = self.mesher.curve(probe, graph.corners[start], graph.corners[end])
        d = plane.distance(path.points)
        k = int(np.flatnonzero(np.sign(d[1:]) != np.sign(d[0]))[0])
        t = d[k] / (d[k] - d[k + 1])
        crossing = path.points[k] + t * (path.points[k + 1] - path.points[k])
        before = float(np.linalg.norm(np.diff(path.points[: k + 1], axis=0), axis=1).sum()
                       + t * np.linalg.norm(path.points[k + 1] - path.points[k]))
        counts = (None, None)
        if count is not None:
            first = min(max(1, int(round(count * before / max(path.length, 1e-300)))), max(1, count - 1))
            counts = (first, max(1, count - first))
        pieces = (None, None)
        if curve is not None:
            drawn = np.asarray(curve, dtype=np.float64)
            near = plane.distance(drawn) * np.sign(d[0]) > 0
            pieces = (drawn[near] if near.any() else None, drawn[~near] if (~near).any() else None)
        with self._all_or_nothing("the side"):
            middle = self.add_corner(crossing)
            first = self.add_side(start, middle, counts[0], pieces[0])
            if self.partner["corner"][end] == start:
                second = self.partner["side"][first]
            else:
                second = self.add_side(middle, end, counts[1], pieces[1])
        self.splits[first] = second
        return first

    def set_count(self, side_id: int, count: int) -> None:
        network = self.network
        with network.batch():
            for s in dict.fromkeys((side_id, self.partner["side"].get(side_id, side_id))):
                network._set_count(self.graph.sides[s], count)

    def copy_counts(self, side_ids) -> None:
        """Give the mirrors of these sides (the source ones of them) their counts, defaults staying defaults."""
        changed = []
        for s in side_ids:
            other = self.partner["side"].get(s, s)
            if other == s or s in self.derived["side"]:
                continue
            side, mirror = self.graph.sides[s], self.graph.sides[other]
            if (mirror.count, mirror.count_is_default) != (side.count, side.count_is_default):
                mirror.count, mirror.count_is_default, mirror._samples = side.count, side.count_is_default, None
                changed.append(other)
        if changed:
            self.graph.emit(sides_changed=changed, patches_changed=self.mesher.invalidate_sides(changed))

    def mirrored_defaults(self, counts: dict) -> dict:
        """Default counts made the same on both sides of every pair (the source side's count wins)."""
        result = {}
        for s, count in counts.items():
            source = self.source_of("side", s) if s in self.partner["side"] else s
            result[source] = counts.get(source, count)
        for source in list(result):
            other = self.partner["side"].get(source, source)
            result[other] = result[source]
        return result

    def with_mirrors(self, counts: dict) -> dict:
        """Counts with every side's mirror given the same count (NetworkError if a pair is given two)."""
        expanded = dict(counts)
        for s, count in counts.items():
            other = self.partner["side"].get(s, s)
            if other != s and other in counts and counts[other] != count:
                raise NetworkError(f"sides {s} and {other} are mirror images (symmetry is on): give them the same "
                                   f"count, not {count} and {counts[other]}")
            expanded[other] = count
        return expanded

    def set_side_curve(self, side_id: int, points):
        """Oversketch a side and its mirror (the points given on either half)."""
        network, graph, plane = self.network, self.graph, self.plane
        if side_id not in self.partner["side"]:
            with _routing_off(self):
                return network.set_side_curve(side_id, points)
        points = np.asarray(points, dtype=np.float64)
        source = self.source_of("side", side_id)
        if source != side_id:
            points = plane.reflect(points)
        with graph.collecting() as got, _routing_off(self):
            network.set_side_curve(source, points)
            other = self.partner["side"][source]
            if other == source:
                self._keep_on_plane(source)
            else:
                graph.sides[other].source = self._mirror_source(graph.sides[source].source)
                self._reflect_curve(source, other)
                graph.emit(sides_changed={other}, patches_changed=self.mesher.invalidate_sides([other]))
        return got[0]

    def reflect_sides(self, side_ids) -> None:
        """Make the derived ones of these sides the reflections of their sources again."""
        for s in side_ids:
            if s in self.derived["side"]:
                source = self.partner["side"][s]
                self.graph.sides[s].source = self._mirror_source(self.graph.sides[source].source)
                self._reflect_curve(source, s)

    # ----------------------------------------------------------- strokes
    def plan_stroke(self, points, snap, auto_patches: bool):
        """A stroke's plan: a :class:`~quadcore.network.strokes.StrokePlan` for one on one half, a
        :class:`CrossingStroke` (cut at the plane) for one across it."""
        from .strokes import plan_stroke

        network = self.network
        plan = plan_stroke(network, points, snap=snap, auto_patches=auto_patches)
        height = self.plane.distance(plan.walk.points) * self.plane.source
        if not ((height > self.snap).any() and (height < -self.snap).any()):
            return plan
        parts, kept = self._parts_across(plan, height)
        if not parts:
            raise NetworkError("the stroke only wavers about the symmetry plane: draw it farther into one half, "
                               "or along the plane")
        plans = [plan_stroke(network, part, snap=plan.snap, auto_patches=auto_patches) for part in parts]
        return CrossingStroke(self.graph.version, parts, plans, kept, plan.snap, plan.walk, bool(auto_patches))

    def _parts_across(self, plan, height: np.ndarray) -> tuple[list, int]:
        """The pieces of a stroke's walk on the half that holds more of it, each from or to a point of the
        surface's section by the plane where the walk crosses it, in drawing order (on the half drawn), and that
        half (+1 the source half, -1 the other)."""
        walk, arc = plan.walk, plan.arc
        side = np.sign(height)
        for k in range(1, len(side)):  # a point exactly on the plane belongs to the stretch it ends
            if side[k] == 0:
                side[k] = side[k - 1]
        side[side == 0] = side[np.flatnonzero(side)[0]]
        steps = np.diff(arc)
        kept = 1.0 if steps[side[1:] > 0].sum() >= steps[side[1:] < 0].sum() else -1.0
        cuts = []  # (arc, point on the section) where the walk crosses the plane
        for k in np.flatnonzero(side[1:] != side[:-1]).tolist():
            t = height[k] / (height[k] - height[k + 1]) if height[k] != height[k + 1] else 0.0
            point = walk.points[k] + t * (walk.points[k + 1] - walk.points[k])
            cuts.append((arc[k] + t * steps[k], self.section.nearest(point)[0]))
        bounds = [(0.0, plan.through[0])] + cuts + [(float(arc[-1]), plan.through[-1])]
        starts_kept = side[0] == kept
        parts = []
        for i, ((a0, p0), (a1, p1)) in enumerate(zip(bounds, bounds[1:])):
            if (i % 2 == 0) != starts_kept:
                continue
            inner = plan.through[(plan.through_arc > a0) & (plan.through_arc < a1)]
            part = np.vstack([p0, inner, p1])
            if np.abs(self.plane.distance(part)).max() > self.snap:  # not a wiggle across the plane and back
                parts.append(part)
        closed = np.linalg.norm(plan.through[-1] - plan.through[0]) <= plan.snap
        if closed and len(parts) > 1 and starts_kept and side[-1] == kept:
            parts = [np.vstack([parts[-1], parts[0][1:]])] + parts[1:-1]  # round through the start, no corner there
        return parts, int(kept)

    def add_stroke(self, points, snap):
        """A stroke drawn on one half, made there and mirrored; one across the plane cut where it crosses
        it, the parts on one half made and mirrored (see :class:`CrossingStroke`)."""
        from .strokes import StrokePlan, apply_stroke, plan_stroke

        network, plane = self.network, self.plane
        if not isinstance(points, (StrokePlan, CrossingStroke)):
            points = network.plan_stroke(points, snap=snap)
        if isinstance(points, CrossingStroke):
            return self._add_crossing_stroke(points)
        plan = points
        height = self._one_half(plan.through)
        if (height < -self.snap).any():
            plan = plan_stroke(network, plane.reflect(plan.through), snap=plan.snap, auto_patches=plan.auto_patches)
        with self.graph.collecting() as got, self._all_or_nothing("the stroke") as keep:
            keep(network.records(**plan.touched))
            with _routing_off(self):
                change = apply_stroke(network, plan)
            self.follow(change)
            self._patch_straddling_loops(got, plan.auto_patches)
        return got[0]

    def _add_crossing_stroke(self, crossing: "CrossingStroke"):
        from .strokes import apply_stroke, plan_stroke

        network, graph = self.network, self.graph
        if crossing.version != graph.version:
            raise NetworkError("the network changed since this stroke was planned: plan it again (plan_stroke)")
        with graph.collecting() as got, self._all_or_nothing("the stroke") as keep:
            for part in crossing.parts:
                if crossing.kept < 0:
                    part = self.plane.reflect(part)
                plan = plan_stroke(network, part, snap=crossing.snap, auto_patches=crossing.auto_patches)
                keep(network.records(**plan.touched))
                with _routing_off(self):
                    change = apply_stroke(network, plan)
                self.follow(change)
            self._patch_straddling_loops(got, crossing.auto_patches)
        return got[0]

    def _patch_straddling_loops(self, collected: list, auto_patches: bool) -> None:
        """Patches in the loops a stroke closed only with its mirror (across the plane): the stroke's own
        patching saw one half."""
        from .strokes import _patch_loops

        if not auto_patches or not collected:
            return
        change = collected[0]
        new_sides = {s for s in change.sides_added if s in self.graph.sides}
        if any(self.partner["corner"].get(c) == c for s in new_sides for c in self.graph.sides[s].corners):
            _patch_loops(self.network, [], new_sides, True)

    def _one_half(self, points: np.ndarray) -> np.ndarray:
        """Heights of a stroke's points above the plane (towards the source half); NetworkError across it."""
        plane = self.plane
        height = plane.distance(points) * plane.source
        if (height > self.snap).any() and (height < -self.snap).any():
            raise NetworkError(f"the stroke crosses the symmetry plane ({plane.name} = {plane.offset:g}): plan it "
                               "with PatchNetwork.plan_stroke, which cuts it at the plane")
        return height

    def follow(self, change) -> None:
        """Make on the other half what an edit made with the routing off did on the source half: the partners
        of what it removed removed, mirrors made for what it added, counts copied.

        Raises
        ------
        NetworkError
            If the edit's mirror image cannot be made (it split a side and
            the side's mirror both, or its mirror does not fit); the caller
            puts the network back (:meth:`_all_or_nothing`).
        """
        both = sorted(s for s in change.sides_removed
                      if self.partner["side"].get(s) not in (None, s) and self.partner["side"][s] in change.sides_removed)
        if both:
            raise NetworkError(
                f"the stroke crosses side {both[0]} and its mirror image, side {self.partner['side'][both[0]]}, "
                "near the symmetry plane, where its mirror would cross them elsewhere: draw it right across the "
                "plane there, or farther from it")
        for s in sorted(change.sides_added - change.sides_removed):
            if s in self.graph.sides and self._crosses_plane(self.graph.sides[s], change.corners_added):
                there = [c for c in self.graph.sides[s].corners if c not in change.corners_added]
                named = f" (corner {there[0]})" if len(there) == 1 else ""
                raise NetworkError(
                    f"a side would join corners on opposite sides of the symmetry plane{named} without a corner on "
                    "the plane between them (it came within the snap distance of the other half): draw it farther "
                    "from the plane, or right across it")
        try:
            self._follow(change)
        except NetworkError as error:
            raise NetworkError(f"the edit cannot be mirrored onto the other half of the symmetry plane ({error}): "
                               "draw it farther from the plane, or right across it") from None

    def _follow(self, change) -> None:
        network, graph = self.network, self.graph
        for kind, removed, table, remove in (("patch", change.patches_removed, graph.patches, network._remove_patch),
                                             ("side", change.sides_removed, graph.sides, network._remove_side),
                                             ("corner", change.corners_removed, graph.corners,
                                              network._remove_corner)):
            for key in sorted(removed):
                other = self.partner[kind].get(key)
                self._forget(kind, key)
                if other is not None and other in table:
                    remove(other)
                    self._forget(kind, other)
        for c in sorted(change.corners_added - change.corners_removed):
            if c not in graph.corners or c in self.partner["corner"]:
                continue
            if self.plane.half(graph.corners[c].position, self.snap) == 0:
                network._move_corner_to(c, *self._on_plane(graph.corners[c].position))
                self._link("corner", c, c)
            else:
                self._add_mirror_corner(c)
                if self.plane.half(graph.corners[c].position, 0.0) < 0:
                    self._make_derived("corner", c)
        for s in sorted(change.sides_added - change.sides_removed):
            if s not in graph.sides or s in self.partner["side"]:
                continue
            side = graph.sides[s]
            # Between two corners on the plane a side runs along it, or leaves it into one half and comes back
            # (a stroke across the plane, cut there): that one has a mirror.
            if all(self.partner["corner"].get(c) == c for c in side.corners) and \
                    float(np.abs(self.plane.distance(side.curve)).max()) <= self.snap:
                self._keep_on_plane(s)
                self._link("side", s, s)
            else:
                self._add_mirror_side(s)
                if self._derived_side(side, graph.corners):
                    self._make_derived("side", s)
        self.copy_counts([s for s in change.sides_changed if s in graph.sides])
        self._follow_patches(sorted(change.patches_added - change.patches_removed))

    def _follow_patches(self, added: list) -> None:
        """Pair the patches an edit made with the routing off: those on the source half get mirrors; one it
        made on the mirror half (a loop closed by a mirror side it split) is made on the source half instead,
        mirrored, unless the source half's own patches took its place there."""
        network, graph, partner = self.network, self.graph, self.partner["side"]
        on_mirror_half = []
        for p in added:
            if p not in graph.patches or p in self.partner["patch"]:
                continue
            patch = graph.patches[p]
            if {partner.get(s) for s in patch.sides} == set(patch.sides):
                self._link("patch", p, p)
                continue
            halves = {s in self.derived["side"] for s in patch.sides if partner.get(s) != s}
            if halves == {False}:
                continue
            # Across the plane but not its own mirror, a patch would overlap its mirror there: the loop is left
            # open (as a stroke leaves a loop it cannot fill).
            network._remove_patch(p)
            if halves == {True}:
                on_mirror_half.append(patch)
        for p in added:
            if p in graph.patches and p not in self.partner["patch"]:
                self._add_mirror_patch(p)
        patched = {frozenset(q.sides) for q in graph.patches.values()}
        for patch in on_mirror_half:
            sides, forward = mirrored_loop(patch, partner)
            if frozenset(sides) in patched:
                continue
            try:
                graph.check_neighbours(zip(sides, forward), graph.users)
                graph.check_neighbours(zip(patch.sides, patch.forward), graph.users)
            except NetworkError:
                continue  # the source half's patches lie there
            source = Patch(graph.new_id("patch"), sides, forward, mirror_fill(patch.fill, len(sides)))
            graph.insert(patches=[source])
            self.mesher.stale.add(source.id)
            graph.emit(patches_added={source.id})
            self._add_mirror_patch(source.id)

    def remove_side(self, side_id: int) -> None:
        network, graph = self.network, self.graph
        pair = {side_id, self.partner["side"].get(side_id, side_id)}
        with network.batch():
            for s in sorted(pair):
                for p in list(graph.side_patches.get(s, ())):
                    if p in graph.patches:
                        self.remove_patch(p)
            for s in sorted(pair):
                network._remove_side(s)
                self._forget("side", s)

    def side_samples(self, side: Side):
        """A derived side's samples (the reflection of its source's) or a side on the plane's; else None."""
        other = self.partner["side"].get(side.id)
        if other is None:
            return None
        if other == side.id:
            points, triangles = sample_path(self.mesher.side_path(side), side.count)
            points[0] = self.graph.corners[side.corners[0]].position
            points[-1] = self.graph.corners[side.corners[1]].position
            points = self.plane.onto(points)
        elif side.id in self.derived["side"]:
            points, triangles = self.mesher.side_samples(self.graph.sides[other])
            points, triangles = self.plane.reflect(points), self.triangle_map[triangles]
        else:
            return None
        points.setflags(write=False)
        return points, triangles

    # ----------------------------------------------------------- patches
    def _closed_loop(self, side_ids: list) -> list:
        """The loop, with each side split at the plane given by its first piece replaced by both pieces."""
        sides = [self.graph.sides[s] for s in side_ids]
        try:
            loop_directions(sides)
            return list(side_ids)
        except NetworkError:
            if not any(s in self.splits for s in side_ids):
                raise
        return [piece for s in side_ids for piece in ((s, self.splits[s]) if s in self.splits else (s,))]

    def add_patch(self, side_ids: list, fill: FillChoice, make_even: bool, recountable: set | None = None) -> int:
        network, graph = self.network, self.graph
        side_ids = self._closed_loop(side_ids)
        partners = [self.partner["side"].get(s) for s in side_ids]
        if None in partners:
            return network._insert_patch([graph.sides[s] for s in side_ids], fill, make_even, recountable)
        if set(partners) == set(side_ids) and partners != side_ids:
            with network.batch():
                patch = network._insert_patch([graph.sides[s] for s in side_ids], fill, make_even, recountable)
                self._link("patch", patch, patch)
                self.copy_counts(graph.patches[patch].sides)
            return patch
        derived = [s in self.derived["side"] for s in side_ids]
        on_plane = [p == s for p, s in zip(partners, side_ids)]
        if any(derived) and not all(d or o for d, o in zip(derived, on_plane)):
            raise NetworkError("the patch reaches across the symmetry plane but is not its own mirror image: "
                               "make it symmetric (its corners mirrored about the plane) or keep it to one half")
        mirrored = any(derived)
        if mirrored:
            side_ids = [self.partner["side"][s] for s in side_ids]
            fill = mirror_fill(fill, len(side_ids))
            if recountable is not None:
                recountable = {self.partner["side"].get(s, s) for s in recountable}
        with self._all_or_nothing("the patch") as keep:
            keep(network.records(sides=side_ids))  # counts it may even out
            patch = network._insert_patch([graph.sides[s] for s in side_ids], fill, make_even, recountable)
            # Its free sides may have been given default or even counts: their mirrors get the same.
            self.copy_counts(graph.patches[patch].sides)
            mirror = self._add_mirror_patch(patch)
        return mirror if mirrored else patch

    def _add_mirror_patch(self, source: int) -> int:
        graph = self.graph
        patch = graph.patches[source]
        sides, forward = mirrored_loop(patch, self.partner["side"])
        graph.check_neighbours(zip(sides, forward), graph.users)
        mirror = Patch(graph.new_id("patch"), sides, forward, mirror_fill(patch.fill, len(sides)))
        graph.insert(patches=[mirror])
        self.mesher.stale.add(mirror.id)
        graph.emit(patches_added={mirror.id})
        self._link("patch", source, mirror.id)
        return mirror.id

    def set_fill(self, patch_id: int, fill: FillChoice) -> None:
        network, graph = self.network, self.graph
        other = self.partner["patch"].get(patch_id, patch_id)
        with network.batch():
            network._set_fill(graph.patches[patch_id], fill)
            if other != patch_id:
                network._set_fill(graph.patches[other], mirror_fill(fill, graph.patches[patch_id].n_sides))

    def remove_patch(self, patch_id: int) -> None:
        network = self.network
        with network.batch():
            for p in sorted({patch_id, self.partner["patch"].get(patch_id, patch_id)}):
                network._remove_patch(p)
                self._forget("patch", p)

    # ------------------------------------------------------------ meshes
    def derive(self, patch_id: int) -> bool:
        """Make a derived patch's quads, the reflection of its source's; False for any other patch."""
        if patch_id not in self.derived["patch"]:
            return False
        mesher = self.mesher
        source = self.partner["patch"][patch_id]
        mesh = mesher.mesh(source)
        problem = mesher.problems.get(source)
        if problem is not None:
            mesher.problems[patch_id] = f"mirror of patch {source}: {problem}"
        if mesh is None:
            return True
        from .mesher import PatchMesh

        points = self.plane.reflect(mesh.points)
        points.setflags(write=False)
        embedded = EmbeddedPatch(MirroredTopology(mesh.embedded.topology), points,
                                 self.triangle_map[mesh.embedded.triangles], mesh.embedded.jacobians)
        mesher.meshes[patch_id] = PatchMesh(patch_id, embedded)
        return True

    def fill_for(self, patch: Patch) -> FillChoice:
        """The fill a patch is built with: for a patch that straddles the plane, a symmetric one if any fits."""
        if self.partner["patch"].get(patch.id) != patch.id:
            return patch.fill
        counts = tuple(self.graph.sides[s].count for s in patch.sides)
        key = (counts, patch.fill, self._corner_map(patch))
        if key not in self._symmetric_fills:
            self._symmetric_fills[key] = self._find_symmetric_fill(list(counts), patch.fill, key[2])
        found = self._symmetric_fills[key]
        return patch.fill if found is None else found[0]

    def _corner_map(self, patch: Patch) -> tuple:
        """Where the reflection takes each corner of a patch that is its own mirror (by corner index)."""
        corners = self.graph.patch_corners(patch)
        return tuple(corners.index(self.partner["corner"][c]) for c in corners)

    def _find_symmetric_fill(self, counts: list, fill: FillChoice, corner_map: tuple):
        """The first fill (the given one, then every alternative that keeps its fixed fields) whose layout the
        reflection maps onto itself, with the vertex permutation; None if none does."""
        selection = self.network.selection
        try:
            candidates = [fill]
            for alternative in itertools.islice(alternatives(counts, all_controls=True), MAX_SYMMETRIC_SEARCH):
                choice = alternative.choice
                if all(getattr(fill, f) in (None, getattr(choice, f)) for f in ("pattern", "rotation", "mirrored")):
                    candidates.append(FillChoice(choice.pattern, choice.rotation, choice.mirrored,
                                                 {**choice.controls, **fill.controls}))
        except InvalidSides:
            return None
        for choice in candidates:
            try:
                quad = quadrangulate(counts, selection=selection, fill=choice)
            except InvalidSides:
                continue
            permutation = layout_symmetry(quad, corner_map)
            if permutation is not None:
                return choice, permutation
        return None

    def symmetrize(self, mesh, patch: Patch) -> str | None:
        """Make a straddling patch's quads exactly symmetric; the reason if its layout is not symmetric."""
        if self.partner["patch"].get(patch.id) != patch.id:
            return None
        permutation = layout_symmetry(mesh.quad, self._corner_map(patch))
        if permutation is None:
            return ("the patch straddles the symmetry plane but no fill its fill choice allows is symmetric: its "
                    "quads are not mirror images of each other; choose another alternative, or let the rule "
                    "decide (FillChoice())")
        points = np.array(mesh.points)
        height = self.plane.distance(points) * self.plane.source
        vertices = np.arange(len(points))
        on_plane = permutation == vertices
        # Of each pair the vertex farther into the source half is kept, its partner made its reflection.
        kept = ~on_plane & ((height > height[permutation]) | ((height == height[permutation]) & (vertices < permutation)))
        moved = permutation[kept]
        points[moved] = self.plane.reflect(points[kept])
        triangles = np.array(mesh.embedded.triangles)
        triangles[moved] = self.triangle_map[triangles[kept]]
        for v in np.flatnonzero(on_plane):
            # Onto the surface's section by the plane, so that it stays on the surface.
            points[v], triangles[v] = self._on_plane(points[v])
        points.setflags(write=False)
        mesh.embedded.points, mesh.embedded.triangles = points, triangles
        return None

    # ------------------------------------------------------------ parity
    def parity_fix(self) -> list[int]:
        """The fewest sides to change by one, mirror pairs together, so that every patch is even.

        Searched on the quotient of the network by the reflection: one node
        per source or straddling patch, one edge per pair of sides (weight 2)
        or side on the plane (weight 1), so the minimum is over symmetric
        fixes only.  A side class used twice by one patch (a straddling
        patch's mirrored sides) leaves its parity alone and is left out of it.
        """
        from .parity import minimal_parity_fix

        graph = self.graph
        side_class = {s: min(s, self.partner["side"].get(s, s)) for s in graph.sides}
        patch_classes = {}
        for p, patch in graph.patches.items():
            if p in self.derived["patch"]:
                continue
            odd: dict = {}
            for s in patch.sides:
                odd[side_class[s]] = not odd.get(side_class[s], False)
            patch_classes[p] = [c for c, is_odd in odd.items() if is_odd]
        weights: dict = {}
        for c in side_class.values():
            weights[c] = weights.get(c, 0) + 1
        # A pair's sides have one count, so a patch's parity is that of its odd classes' counts.
        counts = {c: graph.sides[c].count for c in weights}
        chosen = set(minimal_parity_fix(patch_classes, counts, weights))
        return sorted(s for s, c in side_class.items() if c in chosen)

    # ------------------------------------------------------------ export
    def half_mesh(self, half: str):
        """The welded mesh's faces on one side of the plane ("positive": the axis coordinate above the offset)."""
        from .weld import QuadMesh, weld

        if half not in HALVES:
            raise NetworkError(f"half is 'positive' or 'negative' (the side of the plane to write), got {shown(half)}")
        whole = weld(self.graph, self.mesher)
        height = self.plane.distance(whole.points) * HALVES[half]
        corners = height[whole.faces]
        across = np.flatnonzero((corners > 0).any(axis=1) & (corners < 0).any(axis=1))
        if len(across):
            patch = int(whole.face_patches[across[0]])
            raise NetworkError(
                f"patch {patch} straddles the symmetry plane with quads across it, so no half of the mesh ends "
                "on the plane: write the whole mesh, or change the patch's counts so that its fill has a row of "
                "edges on the plane")
        keep = (corners >= 0).all(axis=1) & (corners > 0).any(axis=1)
        faces = whole.faces[keep]
        used = np.zeros(len(whole.points), dtype=bool)
        used[faces.ravel()] = True
        remap = np.cumsum(used) - 1
        kept_ids = np.flatnonzero(keep)
        folded = np.flatnonzero(np.isin(kept_ids, whole.folded_faces))
        return QuadMesh(whole.points[used], remap[faces], whole.face_patches[keep], folded)

    # ----------------------------------------------------------- records
    def expand(self, kind: str, ids) -> list[int]:
        """Ids with their mirrors, in order."""
        ids = list(ids)
        return sorted(set(ids) | {self.partner[kind][i] for i in ids if i in self.partner[kind]})

    def trim_records(self, records: dict) -> dict:
        """Records without what derived elements are made of again (their curves, their quads): smaller, and
        never out of step with their sources."""
        for record in records["sides"]:
            if record["id"] in self.derived["side"]:
                record.pop("curve", None)
        for record in records["patches"]:
            if record["id"] in self.derived["patch"]:
                record.pop("quads", None)
        return records

    def prepare_restore(self, read) -> None:
        """Give restored derived sides (recorded without a curve) the reflection of their source's curve, and
        drop any quads recorded for derived patches."""
        corners = {**self.graph.corners, **{c.id: c for c in read.corners}}
        sides = {**self.graph.sides, **{s.id: s for s in read.sides}}
        derived = {c for c, corner in corners.items() if self.plane.half(corner.position, 0.0) < 0
                   and float(self.plane.distance(corner.position)) != 0.0}
        by_position = {self.plane.reflect(corner.position).tobytes(): c for c, corner in corners.items()
                       if c not in derived}
        by_ends: dict = {}
        for other in sides.values():
            by_ends.setdefault(other.corners, []).append(other)
        plane_corners = {c for c, corner in corners.items() if float(self.plane.distance(corner.position)) == 0.0}
        derived_sides = set(self.derived["side"])
        for side in read.sides:
            # A mirror side between two corners on the plane (a stroke across it) has no derived corner.
            across = set(side.corners) <= plane_corners
            if side.curve is not None or not (derived & set(side.corners) or across):
                if side.curve is not None and self._derived_side(side, corners):
                    derived_sides.add(side.id)
                continue
            ends = tuple(by_position.get(corners[c].position.tobytes(), c) if c in derived else c
                         for c in side.corners)
            for other in by_ends.get(ends, ()):
                if other.curve is not None and other.id not in derived_sides and not (
                        across and self._derived_side(other, corners)) and _mirrors(side.source, other.source, self):
                    self.mesher.set_curve(side, self.mirror_path(self.mesher.side_path(other)))
                    side.curve, side.length = self.plane.reflect(other.curve), other.length
                    derived_sides.add(side.id)
                    break
            else:
                if across:
                    continue  # a side along the plane with no curve recorded (an old session): traced
                raise NetworkError(f"side {side.id} is recorded without its curve, as the mirror image of a side, "
                                   "but no side it mirrors is there: the records are incomplete")
        for patch in read.patches:
            # A derived patch's quads are made again by reflection (as :meth:`derive` makes them).
            if derived_sides & set(patch.sides):
                read.quads.pop(patch.id, None)


class _routing_off:
    """While it lasts, the facade's edits act on the elements given only (as with symmetry off)."""

    def __init__(self, mirror: "Mirror") -> None:
        self.mirror = mirror

    def __enter__(self):
        self.mirror.network._mirror = None

    def __exit__(self, *exc) -> None:
        self.mirror.network._mirror = self.mirror


def _mirrors(source, other, mirror: "Mirror") -> bool:
    """Whether a derived side's curve source is the mirror of ``other``."""
    if source is TRACED or other is TRACED:
        return source is other
    return _same_points(source.points, mirror.plane.reflect(other.points))


def _same_points(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool((a == b).all())


def layout_symmetry(quad, corner_map: tuple) -> np.ndarray | None:
    """The vertex permutation of a planar layout under the reflection taking corner ``i`` to ``corner_map[i]``,
    or None if the layout is not symmetric under it."""
    n = len(quad.sides)
    reference = SHAPES[n].corners
    if n == 2:
        if tuple(corner_map) != (0, 1):
            return None
        linear, shift = np.diag([1.0, -1.0]), np.zeros(2)
    else:
        # The affine map taking each reference corner to its image.
        source = np.hstack([reference, np.ones((n, 1))])
        solution, *_ = np.linalg.lstsq(source, reference[list(corner_map)], rcond=None)
        linear, shift = solution[:2].T, solution[2]
        if not np.allclose(source @ solution, reference[list(corner_map)], atol=1e-9):
            return None
    uv = np.asarray(quad.uv, dtype=np.float64)
    image = uv @ linear.T + shift
    distance, nearest = cKDTree(uv).query(image)
    scale = float(np.ptp(reference, axis=0).max())
    if distance.max() > 1e-6 * scale or len(np.unique(nearest)) != len(uv):
        return None
    faces = np.asarray(quad.faces)
    mapped = {tuple(sorted(f)) for f in nearest[faces].tolist()}
    if mapped != {tuple(sorted(f)) for f in faces.tolist()}:
        return None
    return nearest
