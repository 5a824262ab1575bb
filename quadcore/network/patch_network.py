"""The patch network: corners, sides and patches on a surface, and their quads.

The model, with no window:

* a **corner** is a point on the surface;
* a **side** joins two corners with a curve on the surface, made by its curve
  source (:mod:`quadcore.side_curves`: the geodesic between them), and
  carries one edge count, shared by the patches on both sides of it;
* a **patch** is a closed loop of sides (:data:`quadcore.shapes.NETWORK_SIDES`
  of them), stored counter-clockwise around the surface normal, with its
  :class:`~quadcore.FillChoice`; a side borders at most two patches, which
  run along it in opposite directions.

:class:`PatchNetwork` is the one object users call.  Behind it, the graph
(:mod:`quadcore.graph`: elements, incidence, ids, validation, change events),
the mesher (:mod:`quadcore.mesher`: side curves and samples, regions,
embedding, problems, which patches are out of date) and welding
(:mod:`quadcore.weld`).  Every mutation tells the subscribed listeners what
changed with one :class:`NetworkChange`; patches whose quads are out of date
are listed in ``patches_changed`` and are regenerated lazily, the next time
their mesh is asked for (:meth:`PatchNetwork.patch_mesh`,
:meth:`PatchNetwork.update`, :meth:`PatchNetwork.welded_mesh`).  Only those
patches are regenerated; the rest is reused.  :meth:`PatchNetwork.to_dict`
and :meth:`PatchNetwork.records` give the network, or some of its elements,
as JSON-ready records (:mod:`quadcore.records`); :meth:`PatchNetwork.from_dict`
and :meth:`PatchNetwork.restore` bring them back under their ids.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Callable, Iterable, Sequence

import numpy as np

from ..errors import InvalidSides
from ..patch.quad_patch import FillChoice
from ..patch.selection import SELECTIONS
from . import records as _records
from .curves import CurveError
from .embed import DEFAULT_SMOOTHING_ROUNDS
from .graph import (MAX_SIDE_COUNT, SIDES_ALLOWED, Corner, NetworkChange, NetworkError, NetworkGraph, Patch, Side,
                    check_count, loop_directions, shown)
from .mesher import PatchMesh, PatchMesher
from .parity import minimal_parity_fix, odd_patches
from .savepoint import all_or_nothing
from .side_curves import CURVE_SOURCES, TRACED, DrawnCurve, TracedCurve
from .default_counts import even_count, strip_defaults
from .loops import face_loops
from .strips import STRIP_SIDES, quad_strip, stepped_counts
from .strokes import MAX_LOOP_SIDES, StrokePlan, apply_stroke, join_at_corner, plan_stroke, turn_at_corner
from .surface import MAX_COORDINATE, Surface
from .symmetry import SYMMETRY_TOLERANCE, Mirror, SymmetryPlane, checked_axis, checked_offset, find_symmetry
from .weld import QuadMesh, weld

__all__ = ["PatchNetwork", "NetworkError", "NetworkChange", "Corner", "Side", "Patch", "TracedCurve",
           "DrawnCurve", "CURVE_SOURCES", "PatchMesh", "QuadMesh", "MAX_SMOOTHING_ROUNDS", "MAX_CORNER_DISTANCE",
           "MAX_SIDE_COUNT"]

#: A corner point this close to the surface (relative to the larger of the
#: surface's diagonal and the point's largest coordinate) is kept as given
#: rather than replaced by its closest point; see ``PatchNetwork._on_surface``.
ON_SURFACE_TOLERANCE = 1e-12

#: How far from the surface a point given for a corner may be, relative to
#: the surface's bounding-box diagonal: nearer points are moved to their
#: closest surface point, farther ones refused (a point 2% of the model's
#: size away is most likely in other units or meant for another model).
MAX_CORNER_DISTANCE = 0.02

#: Most smoothing rounds a network takes (the default is 2). Each round smooths
#: and projects every vertex onto the surface, the costliest step of an update,
#: so an unchecked count from a session file could freeze the editor.
MAX_SMOOTHING_ROUNDS = 100


def _checked_target(surface, target_edge_length) -> float:
    """A target edge length as a float, or NetworkError saying what it must be on this surface."""
    try:
        length = float(target_edge_length)  # first: np.isfinite refuses a Python int beyond int64
    except (TypeError, ValueError, OverflowError):
        length = math.nan
    if isinstance(target_edge_length, (bool, str)) or not (math.isfinite(length) and length > 0):
        raise NetworkError(f"the target edge length must be a positive number, got {shown(target_edge_length)}")
    shortest = surface.diagonal / MAX_SIDE_COUNT
    if length < shortest:
        raise NetworkError(
            f"the target edge length {length:g} would give sides of more than {MAX_SIDE_COUNT:,} edges "
            f"(quadcore.network.MAX_SIDE_COUNT) on this surface: use at least {shortest:.3g}, "
            f"its diagonal over {MAX_SIDE_COUNT:,}")
    return length


def _checked_fill(fill) -> FillChoice:
    """A patch's fill choice; a dict is read as keywords of quadrangulate (deprecated)."""
    if fill is None or isinstance(fill, FillChoice):
        return fill or FillChoice()
    if not isinstance(fill, Mapping):
        raise NetworkError(f"a patch's fill is a quadcore.FillChoice (or, deprecated, a dict of control names "
                           f"to whole numbers), got {shown(fill)}")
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
                               f"got {shown(surface)}")
        self.surface = surface
        if target_edge_length is None:
            target_edge_length = surface.diagonal / 40.0
        length = _checked_target(surface, target_edge_length)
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
        #: Whether a stroke that closes a loop of 2 to 6 sides makes it a patch (:meth:`add_stroke`);
        #: an editor preference, not stored in sessions.
        self.auto_patches = True
        #: Elements, incidence, ids and listeners.
        self.graph = NetworkGraph()
        #: Curves' samples, regions and quads, and which patches are out of date.
        self.mesher = PatchMesher(self.graph, surface, self.smoothing_rounds, selection)
        #: The symmetry plane and mirror pairs (quadcore.network.symmetry), or None.
        self._mirror = None

    @property
    def regenerated(self) -> list[int]:
        """Patches regenerated since the list was last cleared (for tests and benchmarks)."""
        return self.mesher.regenerated

    # ------------------------------------------------------------ read access
    @property
    def corners(self) -> dict:
        """Corner id to :class:`Corner` (a copy of the mapping; do not mutate the values)."""
        return dict(self.graph.corners)

    @property
    def sides(self) -> dict:
        """Side id to :class:`Side`."""
        return dict(self.graph.sides)

    @property
    def patches(self) -> dict:
        """Patch id to :class:`Patch`."""
        return dict(self.graph.patches)

    def corner(self, corner_id: int) -> Corner:
        return self.graph.lookup("corner", corner_id)

    def side(self, side_id: int) -> Side:
        return self.graph.lookup("side", side_id)

    def patch(self, patch_id: int) -> Patch:
        return self.graph.lookup("patch", patch_id)

    def side_patches(self, side_id: int) -> tuple:
        """The one or two patches bordering a side (empty if none)."""
        self.side(side_id)
        return tuple(self.graph.side_patches.get(side_id, ()))

    def corner_sides(self, corner_id: int) -> tuple:
        """Sides ending at a corner."""
        self.corner(corner_id)
        return tuple(sorted(self.graph.corner_sides.get(corner_id, ())))

    def patch_counts(self, patch_id: int) -> list[int]:
        """Edge counts of a patch's sides, in its loop order."""
        return [self.graph.sides[s].count for s in self.patch(patch_id).sides]

    def patch_corners(self, patch_id: int) -> list[int]:
        """Corner ids of a patch, corner i starting side i."""
        return self.graph.patch_corners(self.patch(patch_id))

    # --------------------------------------------------------------- symmetry
    @property
    def symmetry(self) -> tuple[str, float] | None:
        """The symmetry plane as ``(axis, offset)`` (the plane ``axis = offset``), or None when it is off."""
        return None if self._mirror is None else (self._mirror.plane.name, self._mirror.plane.offset)

    def set_symmetry(self, axis: str | None, offset: float = 0.0, *, mirror: bool = True) -> None:
        """Turn mirror symmetry on about the plane ``axis = offset`` ("x", "y" or "z"), or off with ``None``.

        From then on every edit is made on both halves (see
        :mod:`quadcore.network.symmetry`), and the mirror half is the exact
        reflection of the other.  Turning it on pairs the elements already
        there with their mirror images and makes the missing ones (the half
        that has elements is mirrored; corners near the plane are moved onto
        it), as one change; turning it off keeps every element, unpaired.
        With ``mirror=False`` it only pairs what is there (nothing is made
        or moved; the rest stays unpaired until its mirrors are restored):
        the redo of turning it on, whose mirrors come back by
        :meth:`restore`.

        Raises
        ------
        NetworkError
            If the axis or offset is not one, the surface is not symmetric
            about the plane to within
            :data:`quadcore.network.symmetry.SYMMETRY_TOLERANCE` of its size,
            or elements lie on both halves without mirror images (or a side
            crosses the plane); the network is unchanged.
        """
        if axis is None:
            self._mirror = self.mesher.mirror = None
            return
        plane = SymmetryPlane(checked_axis(axis), checked_offset(offset))
        if self.symmetry == (plane.name, plane.offset):
            return
        self._attach(Mirror(self, plane), mirror)

    def _attach(self, mirror: Mirror, make: bool) -> None:
        previous = self._mirror
        ids = {kind: set(table) for kind, table in (("corner", self.graph.corners), ("side", self.graph.sides),
                                                    ("patch", self.graph.patches))}
        positions = {c: (corner.position, corner.triangle) for c, corner in self.graph.corners.items()}
        self._mirror = self.mesher.mirror = mirror
        try:
            if make:
                mirror.attach()
            else:
                mirror.pair(self.graph.corners, self.graph.sides, self.graph.patches)
        except NetworkError:
            # Refused part way (a mirror that does not fit): what was made goes, what was moved comes back.
            self._mirror = self.mesher.mirror = None
            with self.batch():
                for p in set(self.graph.patches) - ids["patch"]:
                    self._remove_patch(p)
                for s in set(self.graph.sides) - ids["side"]:
                    self._remove_side(s)
                for c in set(self.graph.corners) - ids["corner"]:
                    self._remove_corner(c)
                for c, (position, triangle) in positions.items():
                    if not np.array_equal(self.graph.corners[c].position, position):
                        self._move_corner_to(c, position, triangle)
            self._mirror = self.mesher.mirror = previous
            raise

    def suggested_symmetry(self, tolerance: float = SYMMETRY_TOLERANCE) -> tuple[str, float] | None:
        """The plane the surface is symmetric about, ``(axis, offset)``, or None (see :func:`find_symmetry`).

        Only a suggestion: pass it to :meth:`set_symmetry` to turn symmetry on.
        """
        return find_symmetry(self.surface, tolerance)

    def corner_mirror(self, corner_id: int) -> int | None:
        """The corner's mirror image (itself on the plane); None with symmetry off or for an unpaired corner."""
        self.corner(corner_id)
        return None if self._mirror is None else self._mirror.mirror_of("corner", corner_id)

    def side_mirror(self, side_id: int) -> int | None:
        """The side's mirror image (itself along the plane); None with symmetry off."""
        self.side(side_id)
        return None if self._mirror is None else self._mirror.mirror_of("side", side_id)

    def patch_mirror(self, patch_id: int) -> int | None:
        """The patch's mirror image (itself for one straddling the plane); None with symmetry off."""
        self.patch(patch_id)
        return None if self._mirror is None else self._mirror.mirror_of("patch", patch_id)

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
        return self.graph.subscribe(listener)

    def batch(self):
        """Group edits so listeners hear one merged :class:`NetworkChange` at the end (a context manager)."""
        return self.graph.batch()

    def collecting(self):
        """A :meth:`batch` that hands back its merged change: ``with network.collecting() as got: ...``, then
        ``got[0]`` is the :class:`NetworkChange` of every edit in it."""
        return self.graph.collecting()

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
        if self._mirror is not None:
            return self._mirror.add_corner(point)
        return self._add_corner_at(*self._on_surface(point))

    def _add_corner_at(self, position: np.ndarray, triangle: int) -> int:
        corner_id = self.graph.new_id("corner")
        self.graph.insert(corners=[Corner(corner_id, position, triangle)])
        self.graph.emit(corners_added={corner_id})
        return corner_id

    def _insert_corner(self, point: np.ndarray, triangle: int) -> int:
        """Add a corner at a point known to lie in a surface triangle (a stroke's crossing), as it is."""
        return self._add_corner_at(np.array(point, dtype=np.float64), int(triangle))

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
            raise NetworkError(f"a corner needs a finite 3D point, got {shown(given)}") from None
        if point.shape != (3,) or not np.isfinite(point).all():
            raise NetworkError(f"a corner needs a finite 3D point, got {shown(given)}")
        if np.abs(point).max() > MAX_COORDINATE:
            raise NetworkError(f"a corner's coordinates must be within {MAX_COORDINATE:g} "
                               f"(quadcore.surface.MAX_COORDINATE), got {shown(given)}")
        answer = self.surface.closest_points(point)
        distance = float(answer.distances[0])
        limit = MAX_CORNER_DISTANCE * self.surface.diagonal
        if distance > limit:
            raise NetworkError(
                f"the point {shown(point.tolist())} is {distance:.3g} from the surface, farther than the "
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

        Its sides' curves are made again by their sources (counts kept) and
        their patches regenerated.
        """
        self.corner(corner_id)
        if self._mirror is not None:
            return self._mirror.move_corner(corner_id, point)
        self._move_corner_to(corner_id, *self._on_surface(point))

    def _move_corner_to(self, corner_id: int, position: np.ndarray, triangle: int) -> None:
        sides = sorted(self.graph.corner_sides[corner_id])
        moved = Corner(corner_id, position, triangle)
        paths = self._curves_after_move({corner_id: moved}, sides)
        corner = self.graph.corners[corner_id]
        corner.position, corner.triangle = position, triangle
        for s, path in paths.items():
            self.mesher.set_curve(self.graph.sides[s], path)
        touched = self.mesher.invalidate_sides(sides)
        self.graph.emit(corners_moved={corner_id}, sides_changed=sides, patches_changed=touched)

    def _curves_after_move(self, moved: dict, side_ids) -> dict:
        """The curves the sources of these sides make once some corners are at ``moved`` (nothing changed yet)."""
        paths = {}
        for s in side_ids:
            side = self.graph.sides[s]
            paths[s] = self.mesher.curve(side, *(moved.get(c) or self.graph.corners[c] for c in side.corners))
        return paths

    def remove_corner(self, corner_id: int) -> None:
        """Remove a corner with its sides and every patch using them."""
        self.corner(corner_id)
        if self._mirror is not None:
            return self._mirror.remove_corner(corner_id)
        self._remove_corner(corner_id)

    def _remove_corner(self, corner_id: int) -> None:
        with self.batch():
            for s in sorted(self.graph.corner_sides[corner_id]):
                self._remove_side(s)
            self.graph.delete_corner(corner_id)
            self.graph.emit(corners_removed={corner_id})

    # ------------------------------------------------------------------ sides
    def default_count(self, length: float) -> int:
        """The even edge count giving edges closest to the target edge length (2 to :data:`MAX_SIDE_COUNT`).

        A side on its own gets it; sides along a quad strip share one
        (:mod:`quadcore.network.default_counts`).
        """
        try:
            length = float(length)
        except (TypeError, ValueError, OverflowError):
            length = math.nan
        if not (math.isfinite(length) and length >= 0):
            raise NetworkError(f"a side length is a finite number of at least 0, got {shown(length)}")
        return even_count(length, self.target_edge_length)

    def add_side(self, start: int, end: int, count: int | None = None, *, curve=None) -> int:
        """Join two corners with a side.

        Parameters
        ----------
        start, end : int
            Corner ids; the side's curve runs from ``start`` to ``end``.
        count : int, optional
            Edge count, set by the user; by default :meth:`default_count` of
            the curve's length (even, and recounted when the side's strip
            grows or the target edge length changes).
        curve : array_like of shape (k, 3), optional
            A drawn side (:class:`DrawnCurve`): points on the surface the
            curve passes through, in order from ``start`` to ``end``
            (nearer the surface than :data:`MAX_CORNER_DISTANCE` times its
            diagonal; they are moved onto it).  By default the side is the
            geodesic between the corners.  Two sides may join the same
            corners when one of them is drawn: the loop of the two is a
            two-sided patch.

        Returns
        -------
        int
            The new side's id.
        """
        a, b = self.corner(start), self.corner(end)
        if self._mirror is not None:
            return self._mirror.add_side(start, end, count, curve)
        return self._add_side(a, b, count, TRACED if curve is None else self.drawn_curve(curve))

    def _add_side(self, a: Corner, b: Corner, count, source, path=None) -> int:
        """Add a side; its curve made by its source unless ``path`` is given."""
        self.graph.check_join(a.id, b.id, source)
        if count is not None:
            count = check_count(count)
        side = Side(-1, (a.id, b.id), 0, None, source=source)
        self.mesher.set_curve(side, self.mesher.curve(side, a, b) if path is None else path)
        side.id, side.count = self.graph.new_id("side"), count or self.default_count(side.length)
        side.count_is_default = count is None
        self.graph.insert(sides=[side])
        self.graph.emit(sides_added={side.id})
        return side.id

    def drawn_curve(self, points) -> DrawnCurve:
        """The curve source of a side drawn through ``points`` (see :meth:`add_side`), checked on the surface."""
        limit = MAX_CORNER_DISTANCE * self.surface.diagonal
        try:
            return DrawnCurve.through(self.surface, points, limit, keep_within=ON_SURFACE_TOLERANCE * self.surface.diagonal)
        except CurveError as error:
            raise NetworkError(str(error)) from None

    def set_side_curve(self, side_id: int, points) -> NetworkChange:
        """Re-draw (oversketch) a side between its corners through ``points``; both its patches regenerate.

        The side becomes a drawn side (:class:`DrawnCurve`): its curve walks
        on the surface from its start corner through the points (moved onto
        the surface; farther than :data:`MAX_CORNER_DISTANCE` times its
        diagonal is refused), in order from start to end, to its end corner,
        and deforms with its corners when they move.  Its count is kept.  To
        undo, keep ``records(sides=[side_id])`` from before and give them to
        :meth:`restore_sides`.

        Returns
        -------
        NetworkChange
            The side and its patches.
        """
        side = self.side(side_id)
        if self._mirror is not None:
            return self._mirror.set_side_curve(side_id, points)
        source = self.drawn_curve(points)
        start, end = (self.graph.corners[c] for c in side.corners)
        path = self.mesher.curve(Side(-1, side.corners, side.count, None, source=source), start, end)
        with self.graph.collecting() as got:
            side.source = source
            self.mesher.set_curve(side, path)
            self.graph.emit(sides_changed={side_id}, patches_changed=self.mesher.invalidate_sides([side_id]))
        return got[0]

    def restore_sides(self, records: dict) -> NetworkChange:
        """Put recorded sides that still exist back as recorded: curve, source and count (the undo of
        :meth:`set_side_curve`); their patches regenerate.

        Parameters
        ----------
        records : dict
            From :meth:`records` (only its ``sides`` are read): each side
            must exist and join the same corners.

        Raises
        ------
        NetworkError
            If a record is malformed or names a side that is gone or joins
            other corners; nothing is changed.
        """
        if not isinstance(records, Mapping):
            raise NetworkError(f"records are a dictionary from PatchNetwork.records, got {shown(records)}")
        read = _records.read_records({"corners": [], "sides": records.get("sides", []), "patches": []},
                                     self.surface, self.graph.corners)
        for side in read.sides:
            here = self.graph.sides.get(side.id)
            if here is None or here.corners != side.corners:
                raise NetworkError(f"side {side.id} is not in the network as recorded (joining corners "
                                   f"{list(side.corners)}): only a side that is still there can be put back")
        ids = [side.id for side in read.sides]
        with self.graph.collecting() as got:
            for side in read.sides:
                here = self.graph.sides[side.id]
                here.count, here.count_is_default, here.source = side.count, side.count_is_default, side.source
                if side.curve is None:
                    start, end = (self.graph.corners[c] for c in side.corners)
                    self.mesher.set_curve(here, self.mesher.curve(here, start, end))
                else:
                    here.curve, here.length, here._samples, here._path = side.curve, side.length, None, side._path
            if self._mirror is not None:  # mirror sides are recorded without curves: reflected again
                self._mirror.reflect_sides(ids)
            self.graph.emit(sides_changed=ids, patches_changed=self.mesher.invalidate_sides(ids))
        return got[0]

    def set_count(self, side_id: int, count: int) -> None:
        """Set a side's edge count (a user-set count from then on); regenerates the one or two patches on it."""
        side = self.side(side_id)
        count = check_count(count)
        if self._mirror is not None:
            return self._mirror.set_count(side_id, count)
        self._set_count(side, count)

    def _set_count(self, side: Side, count: int) -> None:
        side_id = side.id
        if count == side.count:
            return
        side.count, side._samples, side.count_is_default = count, None, False
        self.graph.emit(sides_changed={side_id}, patches_changed=self.mesher.invalidate_sides([side_id]))

    def set_counts(self, counts: dict) -> None:
        """Set several counts at once (one change event)."""
        if not isinstance(counts, Mapping):
            raise NetworkError(f"counts are a dict of side ids to edge counts, got {shown(counts)}")
        for side_id, count in counts.items():
            self.side(side_id)
            check_count(count)
        if self._mirror is not None:
            counts = self._mirror.with_mirrors(counts)
        with self.batch():
            for side_id, count in counts.items():
                self._set_count(self.graph.sides[side_id], count)

    # ----------------------------------------------------------------- strips
    def strip(self, side_id: int) -> list[int]:
        """The sides of the quad strip through a side (:mod:`quadcore.network.strips`).

        Walks across 4-sided patches from a side to the opposite one, both
        ways, until a patch of another shape, the border, or the start again
        (a closed strip).  The sides come in order along the strip; a closed
        strip starts at ``side_id``.
        """
        self.side(side_id)
        return quad_strip(self.graph, side_id)

    def step_strip(self, side_id: int, delta: int) -> NetworkChange:
        """Change every count of the strip through a side by ``delta``, as one change.

        Every 4-sided patch along the strip has two of its sides changed by
        the same amount and keeps its parity; a patch of another shape at an
        end of the strip has one.  Refused (NetworkError, nothing changed) if
        a count would drop below 1 or pass :data:`MAX_SIDE_COUNT`.

        Returns
        -------
        NetworkChange
            What changed (empty for ``delta`` 0).
        """
        self.side(side_id)
        counts = stepped_counts(self.graph, quad_strip(self.graph, side_id), delta)
        with self.graph.collecting() as got:
            for s, count in counts.items():
                self.set_count(s, count)
        return got[0]

    # ---------------------------------------------------------------- strokes
    def plan_stroke(self, points, *, snap: float | None = None) -> StrokePlan:
        """What :meth:`add_stroke` will do with ``points``, without doing it (:mod:`quadcore.network.strokes`).

        ``plan.touched`` names every element the stroke may remove, for
        ``records(**plan.touched)`` before it runs (an undo).  The plan is
        for this network as it is: after any other edit, plan again.  With
        symmetry on, a stroke across the plane is planned cut at it
        (:class:`~quadcore.network.symmetry.CrossingStroke`), and ``touched``
        names the mirrors too: the stroke is made on both halves.
        """
        try:
            if self._mirror is None:
                return plan_stroke(self, points, snap=snap, auto_patches=self.auto_patches)
            plan = self._mirror.plan_stroke(points, snap, self.auto_patches)
        except CurveError as error:
            raise NetworkError(f"the stroke cannot be followed on the surface there ({error}); draw it again "
                               "in shorter strokes, or around that place") from None
        kinds = {"corners": "corner", "sides": "side", "patches": "patch"}
        for part in getattr(plan, "plans", [plan]):
            part.touched = {key: self._mirror.expand(kinds[key], ids) for key, ids in part.touched.items()}
        return plan

    def add_stroke(self, points, *, snap: float | None = None) -> NetworkChange:
        """Draw a stroke on the surface: its pieces become sides, its crossings corners, the loops it closes patches.

        Parameters
        ----------
        points : array_like of shape (k, 3), or StrokePlan
            Points on or near the surface (each nearer than
            :data:`MAX_CORNER_DISTANCE` times its diagonal) in drawing order,
            or a plan from :meth:`plan_stroke`.
        snap : float, optional
            How near an end must come to a corner to join it, or to a side
            to split it; a crossing within half of it of a corner of the
            crossed side takes that corner.  By default half the target edge length (quadcore.network.strokes.SNAP_EDGES).

        Returns
        -------
        NetworkChange
            Everything the stroke changed: corners and sides added, crossed
            sides removed (replaced by their pieces), patches removed and
            added.  Crossings make corners that lie on the stroke and on the
            crossed side; a crossed side's pieces keep its curve and split
            its count so that its patches keep their parity.  Every new
            simple loop of 2 to 6 sides with no side inside becomes a patch
            unless :attr:`auto_patches` is off; larger loops are listed by
            :meth:`unfilled_loops`.

        Raises
        ------
        NetworkError
            For points off the surface, fewer than two distinct points, a
            plan made before another edit, or a stroke that cannot be made
            (a piece of it that cannot be followed on the surface); nothing
            is changed, and no listener is told anything.
        """
        with all_or_nothing(self, "the stroke cannot be made there",
                            "draw it again in shorter strokes, or around that place"):
            if self._mirror is not None:
                return self._mirror.add_stroke(points, snap)
            plan = points if isinstance(points, StrokePlan) else self.plan_stroke(points, snap=snap)
            return apply_stroke(self, plan)

    def join_sides(self, corner_id: int) -> NetworkChange:
        """Remove a corner where exactly two sides meet, joining them into one side through it (the undo of a
        stroke's split, after the crossing stroke is erased).

        The joined side is a drawn side (:class:`DrawnCurve`) whose curve is
        the two curves end to end, drawn through their drawn points (a traced
        side's middle point) and where the corner was, so it deforms with its
        corners as they did; its count is the sum of theirs (a default count
        if both were).  Each patch on the two sides comes back with the
        joined side in their place in its loop (a new id, the default fill:
        it has one side fewer).  If there were none (the stroke that split
        the side is erased), the faces beside the joined side become patches
        as a stroke's would (:attr:`auto_patches`).  With symmetry on, the
        mirror corner's two sides are joined too; a corner on the plane stays.

        Returns
        -------
        NetworkChange
            The corner and the two sides removed, the joined side added, the
            patches on them removed and added again.

        Raises
        ------
        NetworkError
            If the corner does not join exactly two sides, both go to the
            same other corner, or (symmetry on) it lies on the plane; nothing
            is changed.
        """
        self.corner(corner_id)
        if self._mirror is not None:
            return self._mirror.join_sides(corner_id)
        return join_at_corner(self, corner_id)

    def turn_at_corner(self, corner_id: int, sides=None) -> float:
        """How far the two sides at a corner (or two of its ``sides``) turn there, in degrees (0: one runs
        straight on into the other).

        Below :data:`quadcore.network.strokes.STRAIGHT_THROUGH_DEGREES` the
        corner splits a curve rather than bending it: the editor's erase joins
        such a corner's sides (:meth:`join_sides`), not those of a patch's
        real corner.  NetworkError if the corner does not join exactly two
        (or ``sides`` are not two of its sides).
        """
        return turn_at_corner(self, corner_id, sides)

    def unfilled_loops(self) -> list[list[int]]:
        """Closed loops of 7 or more sides with no side inside (faces of the drawing no patch can fill).

        Each is a list of side ids in order counter-clockwise about the
        surface normal; a patch has at most 6 sides, so the artist splits
        such a loop with another stroke.
        """
        darts = [(s, f) for s in self.graph.sides for f in (True, False)]
        patched = {frozenset(p.sides) for p in self.graph.patches.values()}
        loops = []
        for walk in face_loops(self.graph, self.surface, darts, max(len(self.graph.sides), 1)):
            sides = [s for s, _ in walk]
            if len(sides) <= MAX_LOOP_SIDES or frozenset(sides) in patched:
                continue
            if self.mesher.facing([self.graph.sides[s] for s in sides], [f for _, f in walk]) > 0:
                loops.append(sides)
        return loops

    # ---------------------------------------------------------------- density
    def set_target_edge_length(self, length: float) -> NetworkChange:
        """Change the global density: the target edge length, and every default count with it, as one change.

        Sides whose count the user set keep it; the others are counted again
        (:mod:`quadcore.network.default_counts`: even, matched along quad
        strips).  Refused (NetworkError, nothing changed) for a length that
        is not positive or would give more than :data:`MAX_SIDE_COUNT` edges
        across the surface.  To undo, keep :meth:`density_record` from before
        and give it to :meth:`restore_density`.

        Returns
        -------
        NetworkChange
            The sides recounted and their patches.
        """
        length = _checked_target(self.surface, length)
        self.target_edge_length = length
        return self._set_default_counts(strip_defaults(self.graph, list(self.graph.sides), length))

    def density_record(self) -> dict:
        """The target edge length and every side's count with whether it is a default, JSON-ready.

        What :meth:`restore_density` puts back (the undo of
        :meth:`set_target_edge_length`).
        """
        return {"target_edge_length": self.target_edge_length,
                "counts": [[s, side.count, side.count_is_default] for s, side in self.graph.sides.items()]}

    def restore_density(self, record: dict) -> NetworkChange:
        """Put back a :meth:`density_record`: the target edge length and the counts of the sides still there.

        Raises
        ------
        NetworkError
            If the record is malformed; nothing is changed.
        """
        if not isinstance(record, Mapping) or not isinstance(record.get("counts"), list):
            raise NetworkError(f"a density record comes from PatchNetwork.density_record, got {shown(record)}")
        length = _checked_target(self.surface, record.get("target_edge_length"))
        entries = {}
        for entry in record["counts"]:
            if not (isinstance(entry, (list, tuple)) and len(entry) == 3 and isinstance(entry[2], bool)):
                raise NetworkError(f"a density record's counts are [side, count, is_default], got {shown(entry)}")
            side_id, count, is_default = entry
            if side_id in self.graph.sides:
                entries[side_id] = (check_count(count), is_default)
        self.target_edge_length = length
        with self.graph.collecting() as got:
            changed = [s for s, (count, _) in entries.items() if self.graph.sides[s].count != count]
            for s, (count, is_default) in entries.items():
                side = self.graph.sides[s]
                side.count_is_default = is_default
                if side.count != count:
                    side.count, side._samples = count, None
            self.graph.emit(sides_changed=changed, patches_changed=self.mesher.invalidate_sides(changed))
        return got[0]

    def _set_default_counts(self, counts: dict) -> NetworkChange:
        """Give default sides the counts the default rule gave them (they stay defaults), as one change."""
        if self._mirror is not None:
            counts = self._mirror.mirrored_defaults(counts)
        with self.graph.collecting() as got:
            for s, count in counts.items():
                side = self.graph.sides[s]
                side.count, side._samples = count, None
            self.graph.emit(sides_changed=counts, patches_changed=self.mesher.invalidate_sides(counts))
        return got[0]

    def remove_side(self, side_id: int) -> None:
        """Remove a side and the patches using it."""
        self.side(side_id)
        if self._mirror is not None:
            return self._mirror.remove_side(side_id)
        self._remove_side(side_id)

    def _remove_side(self, side_id: int) -> None:
        with self.batch():
            for p in list(self.graph.side_patches[side_id]):
                self._remove_patch(p)
            self.graph.delete_side(side_id)
            self.graph.emit(sides_removed={side_id})

    def side_points(self, side_id: int) -> np.ndarray:
        """The ``count + 1`` quad vertices along a side, from its start corner."""
        return self.mesher.side_samples(self.side(side_id))[0]

    # ---------------------------------------------------------------- patches
    def add_patch(self, side_ids: Sequence[int], fill: FillChoice | None = None, *,
                  make_even: bool = True) -> int:
        """Add a patch bounded by a loop of sides (:data:`quadcore.shapes.NETWORK_SIDES` of them).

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

        Notes
        -----
        A 4-sided patch joins quad strips (:meth:`strip`): the default counts
        of its sides that border no other patch are matched to their strips
        first (:mod:`quadcore.network.default_counts`), so its opposite sides
        get the same count unless the user set them; no other side changes.

        Returns
        -------
        int
            The new patch's id.

        Raises
        ------
        NetworkError
            If ``side_ids`` is not a list of existing side ids forming a loop
            of a shape a network fills that fits beside the patches already
            there, or ``fill`` is not a fill choice; the network is unchanged.
        """
        return self._add_patch(side_ids, fill, make_even=make_even)

    def _add_patch(self, side_ids, fill, *, make_even: bool, recountable: set | None = None,
                   facing: tuple | None = None) -> int:
        """:meth:`add_patch`; ``recountable``: the sides whose default counts may be matched and evened (by
        default the patch's sides that border no other patch); ``facing``: ``(forward, sign)``, the
        :meth:`PatchMesher.facing` of the sides walked with those directions, if the caller has it already."""
        if isinstance(side_ids, (str, bytes)) or not isinstance(side_ids, (Sequence, np.ndarray)):
            raise NetworkError(f"a patch is made of a list of {SIDES_ALLOWED} side ids, got {shown(side_ids)}")
        sides = [self.side(s) for s in side_ids]
        if self._mirror is not None:
            return self._mirror.add_patch([s.id for s in sides], _checked_fill(fill), make_even, recountable)
        return self._insert_patch(sides, _checked_fill(fill), make_even, recountable, facing)

    def _insert_patch(self, sides: list, fill: FillChoice, make_even: bool, recountable: set | None,
                      facing: tuple | None = None) -> int:
        side_ids = [s.id for s in sides]
        self.graph.check_loop_size(side_ids)
        forward = loop_directions(sides)
        self.graph.check_corners(sides, forward)
        # A stroke that found the loop has its facing (the same sides, the same way round): not summed again.
        known = facing is not None and list(facing[0]) == forward
        if (facing[1] if known else self.mesher.facing(sides, forward)) < 0:
            # Keep side 0 first, walk the loop the other way.
            order = [0] + list(range(len(sides) - 1, 0, -1))
            side_ids = [side_ids[i] for i in order]
            sides = [sides[i] for i in order]
            forward = [not forward[i] for i in order]
        self.graph.check_neighbours(zip(side_ids, forward), self.graph.users)
        patch_id = self.graph.new_id("patch")
        self.graph.insert(patches=[Patch(patch_id, tuple(side_ids), tuple(forward), fill)])
        # Its own free sides matched along the strips it joins, then an odd total made even on a free side.
        own = [s for s in side_ids if self.graph.side_patches[s] == [patch_id]
               and (recountable is None or s in recountable)]
        changed_counts = strip_defaults(self.graph, own, self.target_edge_length) if \
            len(side_ids) == STRIP_SIDES else {}
        for side_id, count in changed_counts.items():
            self.graph.sides[side_id].count, self.graph.sides[side_id]._samples = count, None
        if make_even and sum(s.count for s in sides) % 2:
            free = [s for s in sides if self.graph.side_patches[s.id] == [patch_id]
                    and (recountable is None or s.id in recountable)]
            if free:
                side, count = min(((s, c) for s in free for c in (s.count - 1, s.count + 1) if c >= 1),
                                  key=lambda sc: abs(sc[0].length / sc[1] - self.target_edge_length))
                changed_counts[side.id] = count
                # Made odd to even out a user's odd count: no longer what the default rule gives.
                side.count, side._samples, side.count_is_default = count, None, False
        touched = self.mesher.invalidate_sides(changed_counts) | {patch_id}
        self.mesher.stale.add(patch_id)
        self.graph.emit(patches_added={patch_id}, sides_changed=set(changed_counts),
                        patches_changed=touched - {patch_id})
        return patch_id

    def set_fill(self, patch_id: int, fill: FillChoice) -> None:
        """Replace how a patch is filled; regenerates only that patch.

        A choice that does not fit the patch's counts (a pattern that
        cannot fill them, a control out of range) leaves it without quads,
        with the reason as its :meth:`problem`.
        """
        patch = self.patch(patch_id)
        if not isinstance(fill, FillChoice):
            raise NetworkError(f"a patch's fill is a quadcore.FillChoice, got {shown(fill)}")
        if self._mirror is not None:
            return self._mirror.set_fill(patch_id, fill)
        self._set_fill(patch, fill)

    def _set_fill(self, patch: Patch, fill: FillChoice) -> None:
        patch_id = patch.id
        patch.fill = fill
        self.mesher.stale.add(patch_id)
        self.graph.emit(patches_changed={patch_id})

    def set_controls(self, patch_id: int, controls: dict) -> None:
        """Deprecated: :meth:`set_fill` with ``FillChoice.from_keywords(controls)``."""
        self.patch(patch_id)
        self.set_fill(patch_id, _checked_fill(controls))

    def remove_patch(self, patch_id: int) -> None:
        """Remove a patch (its sides and corners stay)."""
        self.patch(patch_id)
        if self._mirror is not None:
            return self._mirror.remove_patch(patch_id)
        self._remove_patch(patch_id)

    def _remove_patch(self, patch_id: int) -> None:
        self.graph.delete_patch(patch_id)
        self.mesher.forget(patch_id)
        self.graph.emit(patches_removed={patch_id})

    # ---------------------------------------------------------------- records
    def to_dict(self) -> dict:
        """The whole network as JSON-ready data: settings, next ids and every element's record.

        What a session file holds besides its envelope; :meth:`from_dict`
        reads it back (see :mod:`quadcore.records` for the format).
        """
        data = {"target_edge_length": self.target_edge_length, "smoothing_rounds": self.smoothing_rounds,
                "selection": self.selection, "next_ids": dict(self.graph.next_id),
                **self.records(self.graph.corners, self.graph.sides, self.graph.patches)}
        if self._mirror is not None:
            data["symmetry"] = self._mirror.plane.record()
        return data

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
        settings, next_ids = _records.read_settings(data)
        network = cls(surface, **settings)
        read = _records.read_records(data, surface, {})
        for kind, items in (("corner", read.corners), ("side", read.sides), ("patch", read.patches)):
            if items and next_ids[kind] <= max(item.id for item in items):
                raise NetworkError(f"'next_ids': {kind} {next_ids[kind]} would reuse an existing id")
        network.graph.next_id = next_ids
        if data.get("symmetry") is not None:
            # Set before the elements come back, so they are paired as they come (nothing is made).
            network._mirror = network.mesher.mirror = Mirror(network, SymmetryPlane.from_record(data["symmetry"]))
        network._restore(read, whole_network=True)
        return network

    def records(self, corners: Iterable[int] = (), sides: Iterable[int] = (), patches: Iterable[int] = (), *,
                mirrors: bool = True) -> dict:
        """The records of some corners, sides and patches, for :meth:`restore` (JSON-ready).

        Only the elements listed: a corner's sides and a side's patches are
        not added (list what you remove).  An up-to-date patch's record
        carries its quads, so restoring it embeds nothing.  With symmetry
        on, each element's mirror is listed with it (removing either removes
        both) unless ``mirrors`` is false; a mirror side's curve and a mirror
        patch's quads are left out (made again by reflection).
        """
        if self._mirror is not None and mirrors:
            corners, sides, patches = (self._mirror.expand(kind, ids) for kind, ids in
                                       (("corner", corners), ("side", sides), ("patch", patches)))
        records = {"corners": [_records.corner_record(self.corner(c)) for c in corners],
                   "sides": [_records.side_record(self.side(s)) for s in sides],
                   "patches": [_records.patch_record(self.patch(p), self.mesher.up_to_date_mesh(p),
                                                     self.mesher.problems.get(p),
                                                     self.mesher.recorded_overlaps(p))
                               for p in patches]}
        return records if self._mirror is None else self._mirror.trim_records(records)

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
        self._restore(_records.read_records(records, self.surface, self.graph.corners))

    def _restore(self, read: _records.Records, whole_network: bool = False) -> None:
        self.graph.check_insert(read.corners, read.sides, read.patches)
        if self._mirror is not None:
            self._mirror.prepare_restore(read)
        corners = {**self.graph.corners, **{c.id: c for c in read.corners}}
        for side in read.sides:
            if side.curve is None:  # a version-1 session: made again by its source
                self.mesher.set_curve(side, self.mesher.curve(side, *(corners[c] for c in side.corners)))
        self.graph.insert(read.corners, read.sides, read.patches)
        if self._mirror is not None:
            self._mirror.pair([c.id for c in read.corners], [s.id for s in read.sides], [p.id for p in read.patches])
        self.mesher.stale.update(p.id for p in read.patches)
        # Recorded overlaps hold only among the elements recorded with them: a whole network's.
        self.mesher.install(read.quads, _records.ON_SURFACE_TOLERANCE * self.surface.diagonal,
                            trust_overlaps=whole_network)
        self.graph.emit(corners_added={c.id for c in read.corners}, sides_added={s.id for s in read.sides},
                        patches_added={p.id for p in read.patches})

    # ----------------------------------------------------------------- parity
    def odd_patches(self) -> list[int]:
        """Patches whose counts add up to an odd total (they cannot be filled)."""
        return odd_patches({p: q.sides for p, q in self.graph.patches.items()},
                           {s: side.count for s, side in self.graph.sides.items()})

    def parity_fix(self) -> dict:
        """The fewest count changes (each by one) that make every patch even.

        Returns
        -------
        dict
            Side id to its new count; empty if every patch is even.  Each side
            moves by one in the direction that brings its edges closer to the
            target edge length (always up from 1).
        """
        if self._mirror is not None:
            changed = self._mirror.parity_fix()
        else:
            changed = minimal_parity_fix({p: q.sides for p, q in self.graph.patches.items()},
                                         {s: side.count for s, side in self.graph.sides.items()})
        fix = {}
        for s in changed:
            side = self.graph.sides[s]
            options = [c for c in (side.count - 1, side.count + 1) if c >= 1]
            fix[s] = min(options, key=lambda c: abs(side.length / c - self.target_edge_length))
        return fix

    def apply_parity_fix(self) -> dict:
        """Apply :meth:`parity_fix` and return it."""
        fix = self.parity_fix()
        self.set_counts(fix)
        return fix

    # ------------------------------------------------------------------ meshes
    def update(self) -> list[int]:
        """Regenerate every out-of-date patch now.

        Returns
        -------
        list of int
            The patches regenerated.
        """
        return self.mesher.update()

    def patch_mesh(self, patch_id: int) -> PatchMesh | None:
        """The quads of a patch, regenerated first if out of date.

        Returns ``None`` if the patch cannot be filled; :meth:`problem` says why.
        """
        self.patch(patch_id)
        return self.mesher.mesh(patch_id)

    def problem(self, patch_id: int) -> str | None:
        """Why a patch cannot be filled or its quads are not usable, or ``None`` if all is well.

        A patch that cannot be filled has no mesh (:meth:`patch_mesh` is
        ``None``); one whose quads fold over or flip against the surface
        has a mesh with :attr:`PatchMesh.folded_faces`; one that lies over
        other patches on the surface says which (:mod:`quadcore.network.overlap`).
        """
        self.patch(patch_id)
        self.update()  # an overlap is between patches: every patch out of date may make or end one
        return self.mesher.problem(patch_id)

    def problems(self) -> dict:
        """Patch id to its :meth:`problem`, for every patch that has one."""
        self.update()
        return self.mesher.all_problems()

    def welded_mesh(self, half: str | None = None) -> QuadMesh:
        """All filled patches as one quad mesh, welded along sides and at corners (see :mod:`quadcore.weld`).

        Parameters
        ----------
        half : {None, "positive", "negative"}
            With symmetry on, only the patches on that side of the plane
            (where the axis coordinate is above, or below, the offset): one
            half for a mirror modifier, its seam's vertices exactly on the
            plane.  A patch that straddles the plane is cut along it.

        Raises
        ------
        NetworkError
            For ``half`` with symmetry off, or a straddling patch whose quads
            cross the plane (no seam of edges on it).
        """
        self.update()
        if half is None:
            return weld(self.graph, self.mesher)
        if self._mirror is None:
            raise NetworkError("one half of the mesh is written only with symmetry on (PatchNetwork.set_symmetry)")
        return self._mirror.half_mesh(half)

    def predicted_face_count(self) -> int:
        """Total quads of all fillable patches (the welded mesh's face count)."""
        self.update()
        return sum(m.n_faces for m in self.mesher.meshes.values())
