"""The patch network: corners, sides and patches on a surface, and their quads.

The model, with no window:

* a **corner** is a point on the surface;
* a **side** joins two corners with a curve on the surface (see
  :mod:`quadcore.curves`) and carries one edge count, shared by the patches
  on both sides of it;
* a **patch** is a closed loop of sides (3 or 4:
  :data:`quadcore.shapes.NETWORK_SIDES`), stored counter-clockwise around
  the surface normal, with its :class:`~quadcore.FillChoice`; a side borders
  at most two patches, which run along it in opposite directions.

Every mutation tells the subscribed listeners what changed with one
:class:`NetworkChange`; patches whose quads are out of date are listed in
``patches_changed`` and are regenerated lazily, the next time their mesh is
asked for (:meth:`PatchNetwork.patch_mesh`, :meth:`PatchNetwork.update`,
:meth:`PatchNetwork.welded_mesh`).  Only those patches are regenerated; the
rest is reused.

Quad layouts come from :func:`quadcore.quadrangulate`; their embedding on the
surface from :mod:`quadcore.embed`.  :meth:`PatchNetwork.to_dict` and
:meth:`PatchNetwork.records` give the network, or some of its elements, as
JSON-ready records (:mod:`quadcore.records`); :meth:`PatchNetwork.from_dict`
and :meth:`PatchNetwork.restore` bring them back under their ids.
"""

from __future__ import annotations

import contextlib
import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from .curves import CurveError, SurfacePath, locate_path, sample_path, trace_path
from .embed import DEFAULT_SMOOTHING_ROUNDS, EmbeddedPatch, PatchTopology, _embedded, embed_in_region, embed_patch
from .errors import InvalidSides, QuadcoreError
from .layout import reference_polygon
from .region import PatchRegion, RegionError, patch_region
from .parity import minimal_parity_fix, odd_patches
from .patch import MAX_FACES, FillChoice
from .selection import SELECTIONS
from .shapes import NETWORK_SIDES
from .surface import MAX_COORDINATE, Surface

#: The sides a patch may have, in words (for messages).
_SIDES_ALLOWED = " or ".join(map(str, NETWORK_SIDES))

__all__ = ["PatchNetwork", "NetworkError", "NetworkChange", "Corner", "Side", "Patch", "TracedCurve",
           "CURVE_SOURCES", "PatchMesh", "QuadMesh", "MAX_SMOOTHING_ROUNDS", "MAX_CORNER_DISTANCE",
           "MAX_SIDE_COUNT"]

#: Distinct patch topologies whose precomputation is kept.
TOPOLOGY_CACHE_SIZE = 512

#: A corner point this close to the surface (relative to the larger of the
#: surface's diagonal and the point's largest coordinate) is kept as given
#: rather than replaced by its closest point; see ``PatchNetwork._on_surface``.
ON_SURFACE_TOLERANCE = 1e-12


#: How far from the surface a point given for a corner may be, relative to
#: the surface's bounding-box diagonal: nearer points are moved to their
#: closest surface point, farther ones refused (a point 2% of the model's
#: size away is most likely in other units or meant for another model).
MAX_CORNER_DISTANCE = 0.02

#: Most edges a side may have: quadcore.MAX_FACES, since a patch with a side
#: of n edges has at least n - 1 quads.  A count beyond any patch's reach
#: would otherwise allocate its samples (10**9 edges: 7.45 GiB per array).
MAX_SIDE_COUNT = MAX_FACES

#: Most smoothing rounds a network takes (the default is 2). Each round smooths
#: and projects every vertex onto the surface, the costliest step of an update,
#: so an unchecked count from a session file could freeze the editor.
MAX_SMOOTHING_ROUNDS = 100


class NetworkError(QuadcoreError):
    """An edit that would make the network invalid; the network is unchanged."""


@dataclass(frozen=True)
class NetworkChange:
    """What one edit (or one batch of edits) changed.

    Each field is a frozenset of ids.  ``sides_changed`` lists sides whose
    count or curve changed; ``patches_changed`` lists patches whose quads must
    be fetched again (a view redraws exactly those).
    """

    corners_added: frozenset = frozenset()
    corners_removed: frozenset = frozenset()
    corners_moved: frozenset = frozenset()
    sides_added: frozenset = frozenset()
    sides_removed: frozenset = frozenset()
    sides_changed: frozenset = frozenset()
    patches_added: frozenset = frozenset()
    patches_removed: frozenset = frozenset()
    patches_changed: frozenset = frozenset()

    def merged(self, other: "NetworkChange") -> "NetworkChange":
        """Both changes as one, as if made in sequence."""
        def union(name):
            return getattr(self, name) | getattr(other, name)

        removed_corners = union("corners_removed")
        removed_sides = union("sides_removed")
        removed_patches = union("patches_removed")
        return NetworkChange(
            corners_added=union("corners_added") - removed_corners,
            corners_removed=removed_corners,
            corners_moved=union("corners_moved") - removed_corners,
            sides_added=union("sides_added") - removed_sides,
            sides_removed=removed_sides,
            sides_changed=union("sides_changed") - removed_sides,
            patches_added=union("patches_added") - removed_patches,
            patches_removed=removed_patches,
            patches_changed=union("patches_changed") - removed_patches,
        )

    def __bool__(self) -> bool:
        return any(getattr(self, name) for name in self.__dataclass_fields__)


@dataclass
class Corner:
    """A point on the surface.

    Attributes
    ----------
    id : int
    position : ndarray of shape (3,)
    triangle : int
        Surface triangle the corner lies in.
    """

    id: int
    position: np.ndarray
    triangle: int


class TracedCurve:
    """A side's curve is the geodesic between its corners, traced again whenever one of them moves.

    A curve source makes a side's curve from its corners
    (:meth:`curve`) and writes what it needs besides the curve into the
    side's record (:meth:`record`, read back by :meth:`from_record`).  A new
    kind of side curve is one more class in :data:`CURVE_SOURCES`.
    """

    kind = "traced"

    def curve(self, surface, start: Corner, end: Corner) -> SurfacePath:
        """The curve from ``start`` to ``end`` (see :func:`quadcore.curves.trace_path`)."""
        try:
            return trace_path(surface, start.position, end.position, start_face=start.triangle,
                              end_face=end.triangle)
        except CurveError as error:
            raise NetworkError(str(error)) from error

    def record(self) -> dict:
        """Fields of a side record besides its curve: none for the default source."""
        return {}

    @classmethod
    def from_record(cls, record: dict, where: str) -> "TracedCurve":
        return TRACED


#: The one traced-curve source every traced side shares (it holds nothing).
TRACED = TracedCurve()

#: Curve sources by the ``source`` of a side record (a record without one is traced).
CURVE_SOURCES = {TracedCurve.kind: TracedCurve}


@dataclass
class Side:
    """A curve on the surface between two corners, with an edge count.

    Attributes
    ----------
    id : int
    corners : tuple of int
        (start, end); the curve runs from start to end.
    count : int
        Number of quad edges along the side.
    curve : ndarray of shape (m, 3)
        The curve (see :mod:`quadcore.curves`), made by ``source``.
    length : float
        Arc length of the curve.
    source : TracedCurve
        What makes the curve (:data:`CURVE_SOURCES`).
    """

    id: int
    corners: tuple
    count: int
    curve: np.ndarray = field(repr=False)
    length: float = 0.0
    source: TracedCurve = field(default=TRACED, repr=False)
    _samples: tuple | None = field(default=None, repr=False)
    _path: SurfacePath | None = field(default=None, repr=False)


@dataclass
class Patch:
    """A closed loop of sides, counter-clockwise about the surface normal.

    Attributes
    ----------
    id : int
    sides : tuple of int
        Side ids in loop order; side i of the patch is side i of its quad
        layout ([bottom, right, top, left] or [bottom, right, left]).
    forward : tuple of bool
        Whether the loop runs along each side's curve from its start corner.
    fill : FillChoice
        How :func:`quadcore.quadrangulate` fills it.
    """

    id: int
    sides: tuple
    forward: tuple
    fill: FillChoice = field(default_factory=FillChoice)

    @property
    def n_sides(self) -> int:
        """One of :data:`quadcore.shapes.NETWORK_SIDES`."""
        return len(self.sides)

    @property
    def controls(self) -> dict:
        """Deprecated: :attr:`fill` as keywords of :func:`quadcore.quadrangulate`."""
        return self.fill.as_keywords()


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


@dataclass
class QuadMesh:
    """A welded quad mesh: one vertex per position shared by patches.

    Attributes
    ----------
    points : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, 4)
    face_patches : ndarray of shape (n_faces,)
        Patch id of every face.
    folded_faces : ndarray of int
        Faces that fold over or flip against the surface (scaled Jacobian
        <= 0 in their patch); an exporter should warn when there are any.
    """

    points: np.ndarray
    faces: np.ndarray
    face_patches: np.ndarray
    folded_faces: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))

    @property
    def n_folded(self) -> int:
        return len(self.folded_faces)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_vertices(self) -> int:
        return len(self.points)

    def save(self, path, **options) -> None:
        """Write the mesh as OBJ or PLY, chosen by the file suffix (see :mod:`quadcore.export`), atomically.

        Raises
        ------
        ExportError
            For another suffix, a folder that does not exist or a file that
            cannot be written; the message says what to change, and the
            file on disk is untouched.
        """
        from .export import ExportError, write_mesh

        path = Path(path)
        if not path.parent.is_dir():
            raise ExportError(f"cannot save the mesh to {str(path)!r}: the folder {str(path.parent)!r} does not "
                              "exist; create it or choose another folder")
        try:
            write_mesh(path, self.points, self.faces, **options)
        except OSError as error:
            raise ExportError(f"cannot write the mesh {str(path)!r}: {error.strerror or error}; "
                              "choose a file you can write") from error

    def to_polydata(self):
        """The mesh as a :class:`pyvista.PolyData` of quads, with a ``patch`` cell array."""
        import pyvista as pv

        cells = np.hstack([np.full((len(self.faces), 1), 4, dtype=np.int64), self.faces]).ravel()
        mesh = pv.PolyData(np.array(self.points), cells)
        mesh.cell_data["patch"] = self.face_patches
        return mesh


def _shown(value, limit: int = 60) -> str:
    """A short repr for an error message (a 400-digit count is named by its size)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"a number of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _checked_fill(fill) -> FillChoice:
    """A patch's fill choice; a dict is read as keywords of quadrangulate (deprecated)."""
    if fill is None or isinstance(fill, FillChoice):
        return fill or FillChoice()
    if not isinstance(fill, Mapping):
        raise NetworkError(f"a patch's fill is a quadcore.FillChoice (or, deprecated, a dict of control names "
                           f"to whole numbers), got {_shown(fill)}")
    try:
        return FillChoice.from_keywords(fill)
    except InvalidSides as error:
        raise NetworkError(str(error)) from None


class PatchNetwork:
    """Corners, sides and patches on one surface, and the quads they produce.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    target_edge_length : float, optional
        Length of quad edges that default counts aim at; by default 1/40 of
        the surface's bounding box diagonal, and at least the diagonal over
        :data:`MAX_SIDE_COUNT`.
    smoothing_rounds : int
        Smoothing-then-projection rounds of the embedding, 0 to
        :data:`MAX_SMOOTHING_ROUNDS`.
    selection : {"quality", "paper"}
        How each patch's fill is chosen (see :func:`quadcore.quadrangulate`):
        by default quality first, or the paper's rule.

    Notes
    -----
    Ids are never reused within one network, so a listener can keep its own
    per-id state.
    """

    def __init__(self, surface, *, target_edge_length: float | None = None,
                 smoothing_rounds: int = DEFAULT_SMOOTHING_ROUNDS, selection: str = "quality") -> None:
        if not isinstance(surface, Surface):
            raise NetworkError(f"a patch network lives on a quadcore.Surface (Surface.load(path)), "
                               f"got {_shown(surface)}")
        self.surface = surface
        if target_edge_length is None:
            target_edge_length = surface.diagonal / 40.0
        try:
            length = float(target_edge_length)  # first: np.isfinite refuses a Python int beyond int64
        except (TypeError, ValueError, OverflowError):
            length = math.nan
        if isinstance(target_edge_length, (bool, str)) or not (math.isfinite(length) and length > 0):
            raise NetworkError(f"the target edge length must be a positive number, got {_shown(target_edge_length)}")
        shortest = surface.diagonal / MAX_SIDE_COUNT
        if length < shortest:
            raise NetworkError(
                f"the target edge length {length:g} would give sides of more than {MAX_SIDE_COUNT:,} edges "
                f"(quadcore.network.MAX_SIDE_COUNT) on this surface: use at least {shortest:.3g}, "
                f"its diagonal over {MAX_SIDE_COUNT:,}")
        if (
            isinstance(smoothing_rounds, bool)
            or not isinstance(smoothing_rounds, (int, np.integer))
            or not 0 <= smoothing_rounds <= MAX_SMOOTHING_ROUNDS
        ):
            raise NetworkError(
                f"smoothing rounds must be a whole number in 0..{MAX_SMOOTHING_ROUNDS}, got {smoothing_rounds!r}"
            )
        if not isinstance(selection, str) or selection not in SELECTIONS:
            raise NetworkError(f"selection must be 'quality' or 'paper', got {selection!r}")
        self.target_edge_length = length
        self.smoothing_rounds = int(smoothing_rounds)
        self.selection = selection
        self._corners: dict[int, Corner] = {}
        self._sides: dict[int, Side] = {}
        self._patches: dict[int, Patch] = {}
        self._corner_sides: dict[int, set] = {}
        self._side_patches: dict[int, list] = {}
        self._next_id = {"corner": 0, "side": 0, "patch": 0}
        self._meshes: dict[int, PatchMesh] = {}
        self._problems: dict[int, str] = {}
        self._regions: dict[int, tuple] = {}
        self._stale: set[int] = set()
        self._topologies: OrderedDict = OrderedDict()
        self._listeners: list[Callable[[NetworkChange], None]] = []
        self._batch_depth = 0
        self._pending = NetworkChange()
        #: Patches regenerated since the counter was last reset (for tests and benchmarks).
        self.regenerated: list[int] = []

    # ------------------------------------------------------------ read access
    @property
    def corners(self) -> dict:
        """Corner id to :class:`Corner` (a copy of the mapping; do not mutate the values)."""
        return dict(self._corners)

    @property
    def sides(self) -> dict:
        """Side id to :class:`Side`."""
        return dict(self._sides)

    @property
    def patches(self) -> dict:
        """Patch id to :class:`Patch`."""
        return dict(self._patches)

    def corner(self, corner_id: int) -> Corner:
        return self._lookup(self._corners, corner_id, "corner")

    def side(self, side_id: int) -> Side:
        return self._lookup(self._sides, side_id, "side")

    def patch(self, patch_id: int) -> Patch:
        return self._lookup(self._patches, patch_id, "patch")

    def side_patches(self, side_id: int) -> tuple:
        """The one or two patches bordering a side (empty if none)."""
        self.side(side_id)
        return tuple(self._side_patches.get(side_id, ()))

    def corner_sides(self, corner_id: int) -> tuple:
        """Sides ending at a corner."""
        self.corner(corner_id)
        return tuple(sorted(self._corner_sides.get(corner_id, ())))

    def patch_counts(self, patch_id: int) -> list[int]:
        """Edge counts of a patch's sides, in its loop order."""
        return [self._sides[s].count for s in self.patch(patch_id).sides]

    def patch_corners(self, patch_id: int) -> list[int]:
        """Corner ids of a patch, corner i starting side i."""
        patch = self.patch(patch_id)
        return [self._sides[s].corners[0 if f else 1] for s, f in zip(patch.sides, patch.forward)]

    @staticmethod
    def _lookup(table, key, kind):
        # A bool or a float would find the item of the equal whole number.
        if isinstance(key, (bool, np.bool_)) or not isinstance(key, (int, np.integer)):
            raise NetworkError(f"{kind} ids are whole numbers, got {_shown(key)}")
        try:
            return table[key]
        except KeyError:
            raise NetworkError(f"there is no {kind} {_shown(key)}") from None

    # -------------------------------------------------------------- listeners
    def subscribe(self, listener: Callable[[NetworkChange], None]) -> Callable[[], None]:
        """Call ``listener(change)`` after every edit.

        Returns
        -------
        callable
            Call it to unsubscribe.

        Raises
        ------
        NetworkError
            If ``listener`` is not callable (it would fail every later edit
            after the edit was made).
        """
        if not callable(listener):
            raise NetworkError(f"a listener is a function taking a NetworkChange, got {_shown(listener)}")
        self._listeners.append(listener)

        def unsubscribe() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return unsubscribe

    @contextlib.contextmanager
    def batch(self):
        """Group edits so listeners hear one merged :class:`NetworkChange` at the end."""
        self._batch_depth += 1
        try:
            yield self
        finally:
            self._batch_depth -= 1
            if self._batch_depth == 0:
                change, self._pending = self._pending, NetworkChange()
                if change:
                    self._notify(change)

    def _emit(self, **fields) -> NetworkChange:
        change = NetworkChange(**{k: frozenset(v) for k, v in fields.items()})
        if self._batch_depth:
            self._pending = self._pending.merged(change)
        else:
            self._notify(change)
        return change

    def _notify(self, change: NetworkChange) -> None:
        for listener in list(self._listeners):
            listener(change)

    def _new_id(self, kind: str) -> int:
        value = self._next_id[kind]
        self._next_id[kind] = value + 1
        return value

    # ---------------------------------------------------------------- corners
    def add_corner(self, point) -> int:
        """Add a corner at the surface point closest to ``point``.

        A point already on the surface (to rounding) is kept exactly.  A
        point farther from the surface than :data:`MAX_CORNER_DISTANCE` times
        its diagonal is refused.

        Returns
        -------
        int
            The new corner's id.
        """
        position, triangle = self._on_surface(point)
        corner_id = self._new_id("corner")
        self._corners[corner_id] = Corner(corner_id, position, triangle)
        self._corner_sides[corner_id] = set()
        self._emit(corners_added={corner_id})
        return corner_id

    def _on_surface(self, point):
        """The corner position for ``point`` and the triangle it lies in.

        A point already on the surface (no farther from its closest point
        than rounding, :data:`ON_SURFACE_TOLERANCE` relative to the surface's
        size and the point's magnitude) is kept exactly as given: projecting
        is not idempotent to the last bit, and re-placing a corner where it
        was (undo, redo) must give back exactly the same corner.  A point
        farther than :data:`MAX_CORNER_DISTANCE` times the diagonal is
        refused rather than snapped to wherever is closest.
        """
        given = point
        try:
            point = np.asarray(point, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise NetworkError(f"a corner needs a finite 3D point, got {_shown(given)}") from None
        if point.shape != (3,) or not np.isfinite(point).all():
            raise NetworkError(f"a corner needs a finite 3D point, got {_shown(given)}")
        if np.abs(point).max() > MAX_COORDINATE:
            raise NetworkError(f"a corner's coordinates must be within {MAX_COORDINATE:g} "
                               f"(quadcore.surface.MAX_COORDINATE), got {_shown(given)}")
        answer = self.surface.closest_points(point)
        distance = float(answer.distances[0])
        limit = MAX_CORNER_DISTANCE * self.surface.diagonal
        if distance > limit:
            raise NetworkError(
                f"the point {_shown(point.tolist())} is {distance:.3g} from the surface, farther than the "
                f"{limit:.3g} a corner may be ({MAX_CORNER_DISTANCE:.0%} of the surface's size, "
                "quadcore.network.MAX_CORNER_DISTANCE): place corners on the surface, for example with "
                "Surface.project or Surface.ray_pick")
        scale = max(self.surface.diagonal, float(np.abs(point).max()))
        if distance <= ON_SURFACE_TOLERANCE * scale:
            return point.copy(), int(answer.triangles[0])
        return answer.points[0].copy(), int(answer.triangles[0])

    def move_corner(self, corner_id: int, point) -> None:
        """Move a corner to the surface point closest to ``point``.

        A point already on the surface (to rounding) is kept exactly, so
        moving a corner back to a position it had restores it bit for bit.
        A point farther from the surface than :data:`MAX_CORNER_DISTANCE`
        times its diagonal is refused, and the corner stays.

        Its sides are traced again (counts kept) and their patches regenerated.
        """
        corner = self.corner(corner_id)
        position, triangle = self._on_surface(point)
        sides = sorted(self._corner_sides[corner_id])
        moved = Corner(corner_id, position, triangle)
        paths = {}
        for s in sides:
            side = self._sides[s]
            paths[s] = side.source.curve(self.surface, *(moved if c == corner_id else self._corners[c]
                                                         for c in side.corners))
        corner.position, corner.triangle = position, triangle
        for s, path in paths.items():
            side = self._sides[s]
            side.curve, side.length, side._samples, side._path = path.points, path.length, None, path
        touched = self._invalidate_sides(sides)
        self._emit(corners_moved={corner_id}, sides_changed=sides, patches_changed=touched)

    def remove_corner(self, corner_id: int) -> None:
        """Remove a corner with its sides and every patch using them."""
        self.corner(corner_id)
        with self.batch():
            for s in sorted(self._corner_sides[corner_id]):
                self.remove_side(s)
            del self._corners[corner_id]
            del self._corner_sides[corner_id]
            self._emit(corners_removed={corner_id})

    # ------------------------------------------------------------------ sides
    def _side_path(self, side: Side) -> SurfacePath:
        # A side made from stored points (a session) finds the mesh elements
        # under them once; a traced side has them already.
        if side._path is None:
            try:
                side._path = locate_path(self.surface, side.curve)
            except CurveError as error:
                raise NetworkError(f"side {side.id}: {error}") from error
        return side._path

    def default_count(self, length: float) -> int:
        """Edge count giving edges closest to the target edge length (1 to :data:`MAX_SIDE_COUNT`)."""
        try:
            length = float(length)
        except (TypeError, ValueError, OverflowError):
            length = math.nan
        if not (math.isfinite(length) and length >= 0):
            raise NetworkError(f"a side length is a finite number of at least 0, got {_shown(length)}")
        return min(MAX_SIDE_COUNT, max(1, int(round(length / self.target_edge_length))))

    def add_side(self, start: int, end: int, count: int | None = None) -> int:
        """Join two corners with a side.

        Parameters
        ----------
        start, end : int
            Corner ids; the side's curve runs from ``start`` to ``end``.
        count : int, optional
            Edge count; by default from the curve's length and the target
            edge length.

        Returns
        -------
        int
            The new side's id.
        """
        a, b = self.corner(start), self.corner(end)
        start, end = a.id, b.id
        if start == end:
            raise NetworkError("a side joins two different corners")
        for s in self._corner_sides[start] & self._corner_sides[end]:
            raise NetworkError(f"corners {start} and {end} are already joined by side {s}")
        if count is not None:
            count = self._check_count(count)
        path = TRACED.curve(self.surface, a, b)
        length = path.length
        side_id = self._new_id("side")
        self._sides[side_id] = Side(side_id, (start, end), count or self.default_count(length), path.points, length,
                                    _path=path)
        self._corner_sides[start].add(side_id)
        self._corner_sides[end].add(side_id)
        self._side_patches[side_id] = []
        self._emit(sides_added={side_id})
        return side_id

    @staticmethod
    def _check_count(count) -> int:
        if isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)) or count < 1:
            raise NetworkError(f"an edge count is a whole number of at least 1, got {_shown(count)}")
        if count > MAX_SIDE_COUNT:
            raise NetworkError(
                f"an edge count is at most {MAX_SIDE_COUNT:,} (quadcore.network.MAX_SIDE_COUNT: a patch with a "
                f"longer side has more than quadcore.MAX_FACES quads), got {_shown(count)}; use fewer edges")
        return int(count)

    def set_count(self, side_id: int, count: int) -> None:
        """Set a side's edge count; regenerates the one or two patches on it."""
        side = self.side(side_id)
        count = self._check_count(count)
        if count == side.count:
            return
        side.count, side._samples = count, None
        self._emit(sides_changed={side_id}, patches_changed=self._invalidate_sides([side_id]))

    def set_counts(self, counts: dict) -> None:
        """Set several counts at once (one change event)."""
        if not isinstance(counts, Mapping):
            raise NetworkError(f"counts are a dict of side ids to edge counts, got {_shown(counts)}")
        for side_id, count in counts.items():
            self.side(side_id)
            self._check_count(count)
        with self.batch():
            for side_id, count in counts.items():
                self.set_count(side_id, count)

    def remove_side(self, side_id: int) -> None:
        """Remove a side and the patches using it."""
        side = self.side(side_id)
        with self.batch():
            for p in list(self._side_patches[side_id]):
                self.remove_patch(p)
            for c in side.corners:
                self._corner_sides[c].discard(side_id)
            del self._sides[side_id]
            del self._side_patches[side_id]
            self._emit(sides_removed={side_id})

    def side_points(self, side_id: int) -> np.ndarray:
        """The ``count + 1`` quad vertices along a side, from its start corner."""
        return self._side_samples(self.side(side_id))[0]

    def _side_samples(self, side: Side):
        # Computed once per side and count, so that both patches on the side
        # get exactly the same points.
        if side._samples is None:
            points, triangles = sample_path(self._side_path(side), side.count)
            points[0] = self._corners[side.corners[0]].position
            points[-1] = self._corners[side.corners[1]].position
            points.setflags(write=False)
            side._samples = (points, triangles)
        return side._samples

    def _invalidate_sides(self, side_ids: Iterable[int]) -> set:
        touched = {p for s in side_ids for p in self._side_patches.get(s, ())}
        self._stale |= touched
        return touched

    # ---------------------------------------------------------------- patches
    def add_patch(self, side_ids: Sequence[int], fill: FillChoice | None = None, *,
                  make_even: bool = True) -> int:
        """Add a patch bounded by 3 or 4 sides (:data:`quadcore.shapes.NETWORK_SIDES`).

        Parameters
        ----------
        side_ids : sequence of int
            The sides in loop order (either direction); the first becomes the
            patch's side 0 (the layout's bottom).  The loop is reversed if
            needed so that it runs counter-clockwise about the surface normal.
        fill : FillChoice, optional
            How to fill it; by default the network's selection rule decides
            everything. (A dict of keywords of :func:`quadcore.quadrangulate`
            is read as a fill choice, deprecated.)
        make_even : bool
            If the counts add up to an odd total and a side borders no other
            patch yet, change that side by one (the one whose edges then come
            closest to the target length) so the patch can be filled.

        Returns
        -------
        int
            The new patch's id.

        Raises
        ------
        NetworkError
            If ``side_ids`` is not a list of 3 or 4 existing side ids forming
            a loop that fits beside the patches already there, or ``fill`` is
            not a fill choice; the network is unchanged.
        """
        if isinstance(side_ids, (str, bytes)) or not isinstance(side_ids, (Sequence, np.ndarray)):
            raise NetworkError(f"a patch is made of a list of {_SIDES_ALLOWED} side ids, got {_shown(side_ids)}")
        sides = [self.side(s) for s in side_ids]
        side_ids = [s.id for s in sides]
        self._check_loop_size(side_ids)
        forward = self._loop_directions(sides)
        self._check_corners(sides, forward)
        if self._loop_normal_sign(sides, forward) < 0:
            # Keep side 0 first, walk the loop the other way.
            order = [0] + list(range(len(sides) - 1, 0, -1))
            side_ids = [side_ids[i] for i in order]
            sides = [sides[i] for i in order]
            forward = [not forward[i] for i in order]
        self._check_neighbours(zip(side_ids, forward), self._users)
        fill = _checked_fill(fill)
        changed_counts = {}
        if make_even and sum(s.count for s in sides) % 2:
            free = [s for s in sides if not self._side_patches[s.id]]
            if free:
                side, count = min(((s, c) for s in free for c in (s.count - 1, s.count + 1) if c >= 1),
                                  key=lambda sc: abs(sc[0].length / sc[1] - self.target_edge_length))
                changed_counts[side.id] = count
        patch_id = self._new_id("patch")
        for side_id, count in changed_counts.items():
            self._sides[side_id].count, self._sides[side_id]._samples = count, None
        self._patches[patch_id] = Patch(patch_id, tuple(side_ids), tuple(forward), fill)
        for s in side_ids:
            self._side_patches[s].append(patch_id)
        touched = self._invalidate_sides(changed_counts) | {patch_id}
        self._stale |= touched
        self._emit(sides_changed=changed_counts, patches_added={patch_id},
                   patches_changed=touched - {patch_id})
        return patch_id

    @staticmethod
    def _check_loop_size(side_ids: Sequence[int]) -> None:
        if len(side_ids) not in NETWORK_SIDES:
            raise NetworkError(f"a patch has {_SIDES_ALLOWED} sides, got {len(side_ids)}")
        if len(set(side_ids)) != len(side_ids):
            raise NetworkError("a patch uses each side once")

    @staticmethod
    def _check_corners(sides: Sequence[Side], forward: Sequence[bool]) -> None:
        corner_ids = [s.corners[0] if f else s.corners[1] for s, f in zip(sides, forward)]
        if len(set(corner_ids)) != len(corner_ids):
            raise NetworkError("a patch's corners must all be different")

    def _users(self, side_id: int) -> list[tuple[int, bool]]:
        """(patch, whether it runs along the side's curve) for the patches on a side."""
        return [(p, self._patches[p].forward[self._patches[p].sides.index(side_id)])
                for p in self._side_patches[side_id]]

    @staticmethod
    def _check_neighbours(loop: Iterable[tuple[int, bool]], users: Callable) -> None:
        """Refuse a loop of (side, forward) that would be a third patch on a side or overlap a neighbour."""
        for s, f in loop:
            on_side = users(s)
            if len(on_side) >= 2:
                raise NetworkError(f"side {s} already borders two patches")
            for other, other_forward in on_side:
                if other_forward == f:
                    raise NetworkError(
                        f"the patch would overlap patch {other} along side {s}: neighbouring "
                        "patches must lie on opposite sides of a side")

    @staticmethod
    def _loop_directions(sides: Sequence[Side]) -> list[bool]:
        """Direction of every side along the loop, or raise if it is not a loop."""
        for first_forward in (True, False):
            forward = [first_forward]
            at = sides[0].corners[1 if first_forward else 0]
            for side in sides[1:]:
                if side.corners[0] == at:
                    forward.append(True)
                    at = side.corners[1]
                elif side.corners[1] == at:
                    forward.append(False)
                    at = side.corners[0]
                else:
                    break
            else:
                start = sides[0].corners[0 if first_forward else 1]
                if at == start:
                    return forward
        raise NetworkError("the sides do not form a closed loop in the order given")

    def _loop_normal_sign(self, sides: Sequence[Side], forward: Sequence[bool]) -> float:
        """Sign of the loop's vector area along the mean surface normal on it."""
        loop = np.vstack([s.curve[:-1] if f else s.curve[::-1][:-1] for s, f in zip(sides, forward)])
        centre = loop.mean(axis=0)
        relative = loop - centre
        area = 0.5 * np.cross(relative, np.roll(relative, -1, axis=0)).sum(axis=0)
        # Every point of a side's path lies on a known triangle: no query needed.
        faces = np.concatenate([self._side_path(s).point_faces for s in sides])
        normal = self.surface.face_normals[faces].sum(axis=0)
        sign = float(area @ normal)
        if sign == 0.0:
            raise NetworkError("cannot tell which way the patch faces: its sides enclose no area")
        return sign

    def set_fill(self, patch_id: int, fill: FillChoice) -> None:
        """Replace how a patch is filled; regenerates only that patch.

        A choice that does not fit the patch's counts (a pattern that
        cannot fill them, a control out of range) leaves it without quads,
        with the reason as its :meth:`problem`.
        """
        patch = self.patch(patch_id)
        if not isinstance(fill, FillChoice):
            raise NetworkError(f"a patch's fill is a quadcore.FillChoice, got {_shown(fill)}")
        patch.fill = fill
        self._stale.add(patch_id)
        self._emit(patches_changed={patch_id})

    def set_controls(self, patch_id: int, controls: dict) -> None:
        """Deprecated: :meth:`set_fill` with ``FillChoice.from_keywords(controls)``."""
        self.patch(patch_id)
        self.set_fill(patch_id, _checked_fill(controls))

    def remove_patch(self, patch_id: int) -> None:
        """Remove a patch (its sides and corners stay)."""
        patch = self.patch(patch_id)
        for s in patch.sides:
            self._side_patches[s].remove(patch_id)
        del self._patches[patch_id]
        self._meshes.pop(patch_id, None)
        self._regions.pop(patch_id, None)
        self._problems.pop(patch_id, None)
        self._stale.discard(patch_id)
        self._emit(patches_removed={patch_id})

    # ---------------------------------------------------------------- records
    def to_dict(self) -> dict:
        """The whole network as JSON-ready data: settings, next ids and every element's record.

        What a session file holds besides its envelope; :meth:`from_dict`
        reads it back (see :mod:`quadcore.records` for the format).
        """
        return {"target_edge_length": self.target_edge_length, "smoothing_rounds": self.smoothing_rounds,
                "selection": self.selection, "next_ids": dict(self._next_id),
                **self.records(self._corners, self._sides, self._patches)}

    @classmethod
    def from_dict(cls, data: dict, surface: Surface) -> "PatchNetwork":
        """A new network on ``surface`` from :meth:`to_dict`'s data, every element under its id.

        Recorded curves are used as they are (not traced again), and
        recorded quads where they fit their patch and lie on the surface.

        Raises
        ------
        NetworkError
            If the data is malformed, does not belong to this surface or
            does not make a valid network (the message names the record).
        """
        from .records import read_records, read_settings

        settings, next_ids = read_settings(data)
        network = cls(surface, **settings)
        read = read_records(data, surface, {})
        for kind, items in (("corner", read.corners), ("side", read.sides), ("patch", read.patches)):
            if items and next_ids[kind] <= max(item.id for item in items):
                raise NetworkError(f"'next_ids': {kind} {next_ids[kind]} would reuse an existing id")
        network._next_id = next_ids
        network._restore(read)
        return network

    def records(self, corners: Iterable[int] = (), sides: Iterable[int] = (), patches: Iterable[int] = ()) -> dict:
        """The records of some corners, sides and patches, for :meth:`restore` (JSON-ready).

        Only the elements listed: a corner's sides and a side's patches are
        not added (list what you remove).  An up-to-date patch's record
        carries its quads, so restoring it embeds nothing.
        """
        from .records import corner_record, patch_record, side_record

        def record(p):
            patch = self.patch(p)
            up_to_date = p not in self._stale
            return patch_record(patch, self._meshes.get(p) if up_to_date else None, self._problems.get(p))

        return {"corners": [corner_record(self.corner(c)) for c in corners],
                "sides": [side_record(self.side(s)) for s in sides],
                "patches": [record(p) for p in patches]}

    def restore(self, records: dict) -> None:
        """Add recorded corners, then sides, then patches back under their recorded ids, as one change.

        Each element goes through the checks of :meth:`add_corner`,
        :meth:`add_side` and :meth:`add_patch`, but is put back exactly as
        recorded: a corner where it was, a side with its curve and count, a
        patch with its sides, directions, fill and (when recorded) quads.

        Raises
        ------
        NetworkError
            If a record is malformed or does not fit the network (an id in
            use, or one this network never gave out: ids are never given to
            another element); the network is unchanged.
        """
        from .records import read_records

        self._restore(read_records(records, self.surface, self._corners))

    def _restore(self, read) -> None:
        for kind, table, items in (("corner", self._corners, read.corners), ("side", self._sides, read.sides),
                                   ("patch", self._patches, read.patches)):
            for item in items:
                if item.id in table:
                    raise NetworkError(f"{kind} {item.id} exists: only removed elements can be restored")
                if item.id >= self._next_id[kind]:
                    raise NetworkError(f"{kind} {item.id} was never made by this network (its ids so far are "
                                       f"below {self._next_id[kind]}): ids are never given to another element")
        corner_sides = {c.id: set() for c in read.corners}
        for side in read.sides:
            start, end = side.corners
            joined = (self._corner_sides.get(start, set()) | corner_sides.get(start, set())) & \
                (self._corner_sides.get(end, set()) | corner_sides.get(end, set()))
            for s in joined:
                raise NetworkError(f"corners {start} and {end} are already joined by side {s}")
            for c in side.corners:
                corner_sides.setdefault(c, set()).add(side.id)
        sides = {**self._sides, **{s.id: s for s in read.sides}}
        users = {}
        for patch in read.patches:
            if not all(s in sides for s in patch.sides):
                raise NetworkError(f"patch {patch.id}: its sides must all exist, got {list(patch.sides)}")
            self._check_loop_size(patch.sides)
            loop = [sides[s] for s in patch.sides]
            ends = [s.corners if f else s.corners[::-1] for s, f in zip(loop, patch.forward)]
            if any(ends[i][1] != ends[(i + 1) % len(ends)][0] for i in range(len(ends))):
                raise NetworkError(f"patch {patch.id}: its sides do not form a closed loop in the directions given")
            self._check_corners(loop, patch.forward)
            for s in patch.sides:
                if s not in users:
                    users[s] = self._users(s) if s in self._sides else []
            self._check_neighbours(zip(patch.sides, patch.forward), users.__getitem__)
            for s, f in zip(patch.sides, patch.forward):
                users[s].append((patch.id, f))
        corners = {**self._corners, **{c.id: c for c in read.corners}}
        for side in read.sides:
            if side.curve is None:
                side._path = side.source.curve(self.surface, *(corners[c] for c in side.corners))
                side.curve, side.length = side._path.points, side._path.length
        # Everything fits: put it in.
        for corner in read.corners:
            self._corners[corner.id] = corner
            self._corner_sides[corner.id] = set()
        for side in read.sides:
            self._sides[side.id] = side
            self._side_patches[side.id] = []
            for c in side.corners:
                self._corner_sides[c].add(side.id)
        for patch in read.patches:
            self._patches[patch.id] = patch
            for s in patch.sides:
                self._side_patches[s].append(patch.id)
            self._stale.add(patch.id)
        # In id order, as if never removed: an undone removal welds the mesh it welded before.
        for table in (self._corners, self._sides, self._patches):
            ordered = sorted(table.items())
            table.clear()
            table.update(ordered)
        for s in {s for p in read.patches for s in p.sides}:
            self._side_patches[s].sort()
        self._install_quads(read.quads)
        self._emit(corners_added={c.id for c in read.corners}, sides_added={s.id for s in read.sides},
                   patches_added={p.id for p in read.patches})

    def _install_quads(self, stored: dict) -> None:
        """Give restored patches their recorded quads where those fit their layout and lie on the surface
        in their triangles.

        Recorded quads are derived data: where they do not fit (counts
        edited, another surface, a patch spanning a hole whose quads leave
        the surface by design), the patch stays out of date and is meshed
        again from its sides.
        """
        from .curves import barycentric
        from .records import ON_SURFACE_TOLERANCE

        fitting = []
        for patch_id, (interior, triangles, problem) in stored.items():
            patch = self._patches[patch_id]
            counts = [self._sides[s].count for s in patch.sides]
            try:
                topology = None if sum(counts) % 2 else self._topology(counts, patch.fill)
            except InvalidSides:
                topology = None
            if topology is None or len(interior) != len(topology.interior) or len(triangles) != topology.n_vertices:
                continue
            points = np.empty((topology.n_vertices, 3))
            for ids, s, f in zip(topology.side_vertices, patch.sides, patch.forward):
                side_points = self._side_samples(self._sides[s])[0]
                points[ids] = side_points if f else side_points[::-1]
            points[topology.interior] = interior
            fitting.append((patch_id, topology, points, triangles, problem))
        if not fitting:
            return
        # Every vertex on the surface, and in (the closure of) the triangle recorded for it.
        points = np.concatenate([f[2] for f in fitting])
        triangles = np.concatenate([f[3] for f in fitting])
        on = self.surface.closest_points(points).distances <= ON_SURFACE_TOLERANCE * self.surface.diagonal
        with np.errstate(invalid="ignore"):
            on &= (barycentric(points, self.surface.points[self.surface.triangles[triangles]]) >= -1e-6).all(axis=1)
        ends = np.cumsum([len(f[2]) for f in fitting])
        for (patch_id, topology, points, triangles, problem), end in zip(fitting, ends):
            if not on[end - len(points):end].all():
                continue
            points.setflags(write=False)
            self._meshes[patch_id] = PatchMesh(patch_id, _embedded(topology, points, triangles, self.surface))
            if problem is not None:
                self._problems[patch_id] = problem
            self._stale.discard(patch_id)

    # ----------------------------------------------------------------- parity
    def odd_patches(self) -> list[int]:
        """Patches whose counts add up to an odd total (they cannot be filled)."""
        return odd_patches({p: q.sides for p, q in self._patches.items()},
                           {s: side.count for s, side in self._sides.items()})

    def parity_fix(self) -> dict:
        """The fewest count changes (each by one) that make every patch even.

        Returns
        -------
        dict
            Side id to its new count; empty if every patch is even.  Each side
            moves by one in the direction that brings its edges closer to the
            target edge length (always up from 1).
        """
        changed = minimal_parity_fix({p: q.sides for p, q in self._patches.items()},
                                     {s: side.count for s, side in self._sides.items()})
        fix = {}
        for s in changed:
            side = self._sides[s]
            options = [c for c in (side.count - 1, side.count + 1) if c >= 1]
            fix[s] = min(options, key=lambda c: abs(side.length / c - self.target_edge_length))
        return fix

    def apply_parity_fix(self) -> dict:
        """Apply :meth:`parity_fix` and return it."""
        fix = self.parity_fix()
        self.set_counts(fix)
        return fix

    # ------------------------------------------------------------------ meshes
    def _topology(self, counts: list[int], fill: FillChoice) -> PatchTopology:
        import quadcore

        key = (tuple(counts), fill)
        topology = self._topologies.get(key)
        if topology is None:
            topology = PatchTopology(quadcore.quadrangulate(list(counts), selection=self.selection, fill=fill))
            self._topologies[key] = topology
            if len(self._topologies) > TOPOLOGY_CACHE_SIZE:
                self._topologies.popitem(last=False)
        else:
            self._topologies.move_to_end(key)
        return topology

    def _regenerate(self, patch_id: int) -> None:
        patch = self._patches[patch_id]
        self._stale.discard(patch_id)
        self._meshes.pop(patch_id, None)
        self._problems.pop(patch_id, None)
        self.regenerated.append(patch_id)
        counts = [self._sides[s].count for s in patch.sides]
        if sum(counts) % 2:
            self._problems[patch_id] = (f"the side counts {counts} add up to an odd total "
                                        f"({sum(counts)}); no quad mesh fills the patch")
            return
        try:
            topology = self._topology(counts, patch.fill)
        except InvalidSides as error:
            self._problems[patch_id] = str(error)
            return
        points, triangles = [], []
        for s, f in zip(patch.sides, patch.forward):
            side_points, side_triangles = self._side_samples(self._sides[s])
            points.append(side_points if f else side_points[::-1])
            triangles.append(side_triangles if f else side_triangles[::-1])
        region = self._region(patch)
        if isinstance(region, PatchRegion):
            embedded = embed_in_region(topology, points, triangles, region, self.surface,
                                       rounds=self.smoothing_rounds)
        else:
            # No region to map through: the sides cross or enclose no disk.
            # The quads are still made (the artist sees where), by projection.
            embedded = embed_patch(topology, points, self.surface, side_triangles=triangles,
                                   rounds=self.smoothing_rounds)
        mesh = self._meshes[patch_id] = PatchMesh(patch_id, embedded)
        reasons = []
        if isinstance(region, RegionError):
            reasons.append(str(region))
        elif region.holes:
            reasons.append(hole_reason(region.holes))
        if mesh.n_folded:
            # Still drawn and exported (the artist sees where), but never silently.
            reasons.append(fold_reason(mesh))
        if reasons:
            self._problems[patch_id] = "; ".join(reasons)

    def _region(self, patch: Patch):
        """The patch's :class:`PatchRegion` (or the :class:`RegionError` saying why there is none).

        Kept while the patch's side curves stay the same objects: a count
        step reuses it, a moved corner (new curves) makes it again.
        """
        paths = tuple(self._side_path(self._sides[s]) for s in patch.sides)
        cached = self._regions.get(patch.id)
        if cached is not None and cached[1] == patch.forward and all(a is b for a, b in zip(cached[0], paths)):
            return cached[2]
        oriented = [p if f else p.reversed() for p, f in zip(paths, patch.forward)]
        try:
            region = patch_region(self.surface, oriented, reference_polygon(len(paths)))
        except RegionError as error:
            region = error
        self._regions[patch.id] = (paths, patch.forward, region)
        return region

    def update(self) -> list[int]:
        """Regenerate every out-of-date patch now.

        Returns
        -------
        list of int
            The patches regenerated.
        """
        stale = sorted(self._stale)
        for p in stale:
            self._regenerate(p)
        return stale

    def patch_mesh(self, patch_id: int) -> PatchMesh | None:
        """The quads of a patch, regenerated first if out of date.

        Returns ``None`` if the patch cannot be filled; :meth:`problem` says why.
        """
        self.patch(patch_id)
        if patch_id in self._stale:
            self._regenerate(patch_id)
        return self._meshes.get(patch_id)

    def problem(self, patch_id: int) -> str | None:
        """Why a patch cannot be filled or its quads are not usable, or ``None`` if all is well.

        A patch that cannot be filled has no mesh (:meth:`patch_mesh` is
        ``None``); one whose quads fold over or flip against the surface
        has a mesh with :attr:`PatchMesh.folded_faces`.
        """
        self.patch_mesh(patch_id)
        return self._problems.get(patch_id)

    def problems(self) -> dict:
        """Patch id to its :meth:`problem`, for every patch that has one."""
        self.update()
        return dict(self._problems)

    def welded_mesh(self) -> QuadMesh:
        """All filled patches as one quad mesh, welded along sides and at corners.

        Vertices are shared by construction (the corners, then each side's
        inner points, then each patch's interior), not by a distance tolerance.
        """
        self.update()
        points = []
        corner_index = {}
        for c, corner in self._corners.items():
            corner_index[c] = len(corner_index)
            points.append(corner.position[None])
        next_index = len(corner_index)
        side_offset = {}
        for s, side in self._sides.items():
            if any(p in self._meshes for p in self._side_patches[s]):
                side_points = self._side_samples(side)[0]
                side_offset[s] = next_index
                points.append(side_points[1:-1])
                next_index += side.count - 1
        faces, face_patches, folded = [], [], []
        n_faces = 0
        for p in sorted(self._meshes):
            mesh, patch = self._meshes[p], self._patches[p]
            topology = mesh.embedded.topology
            local_to_global = np.empty(topology.n_vertices, dtype=np.int64)
            for ids, s, f in zip(topology.side_vertices, patch.sides, patch.forward):
                side = self._sides[s]
                inner = side_offset[s] + np.arange(side.count - 1)
                inner = inner if f else inner[::-1]
                local_to_global[ids[1:-1]] = inner
                start, end = side.corners if f else side.corners[::-1]
                local_to_global[ids[0]] = corner_index[start]
                local_to_global[ids[-1]] = corner_index[end]
            local_to_global[topology.interior] = next_index + np.arange(len(topology.interior))
            points.append(mesh.points[topology.interior])
            next_index += len(topology.interior)
            faces.append(local_to_global[mesh.faces])
            face_patches.append(np.full(mesh.n_faces, p, dtype=np.int64))
            folded.append(n_faces + mesh.folded_faces)
            n_faces += mesh.n_faces
        points = np.vstack(points) if points else np.empty((0, 3))
        faces = np.vstack(faces) if faces else np.empty((0, 4), dtype=np.int64)
        face_patches = np.concatenate(face_patches) if face_patches else np.empty(0, dtype=np.int64)
        # Corners and sides of no filled patch are left out of the mesh.
        used = np.zeros(len(points), dtype=bool)
        used[faces.ravel()] = True
        remap = np.cumsum(used) - 1
        folded = np.concatenate(folded) if folded else np.empty(0, dtype=np.int64)
        return QuadMesh(points[used], remap[faces], face_patches, folded)

    def predicted_face_count(self) -> int:
        """Total quads of all fillable patches (the welded mesh's face count)."""
        self.update()
        return sum(m.n_faces for m in self._meshes.values())
