"""Where a side's curve comes from: its curve source.

A side of a patch network joins two corners with a curve on the surface.  The
curve is made, and made again whenever a corner moves, by the side's *curve
source*:

* :class:`TracedCurve`: the geodesic between the corners (the default);
* :class:`DrawnCurve`: a curve the artist drew (a stroke, an oversketch, or
  points given to ``add_side``), kept as the points on the surface it passes
  through; its curve walks on the surface from the start corner through
  those points to the end corner, and when a corner moves the drawn shape
  deforms with it (staying on its sheet of the surface) instead of being
  traced again.  Two sides may join the same two corners when their curves
  differ (a two-sided patch).

A source is a small immutable object with a ``kind`` (the ``source`` field of
a side's record, :mod:`quadcore.records`), :meth:`~TracedCurve.curve` (the
:class:`~quadcore.curves.SurfacePath` between two corners),
:meth:`~TracedCurve.record` (what it stores besides the curve) and
:meth:`~TracedCurve.from_record`.  A new kind of side is one more class in
:data:`CURVE_SOURCES`.  Sources raise :class:`~quadcore.curves.CurveError`;
the network reports it as a ``NetworkError``.
"""

from __future__ import annotations

import numpy as np

from .curves import CurveError, SurfacePath, trace_path
from .surface_walk import inside_faces, walk_path

__all__ = ["TracedCurve", "DrawnCurve", "TRACED", "CURVE_SOURCES", "MAX_DRAWN_POINTS"]

#: Most points a drawn curve may pass through (each costs one short geodesic when the curve is made).
MAX_DRAWN_POINTS = 4096


class TracedCurve:
    """A side's curve is the geodesic between its corners, traced again whenever one of them moves."""

    kind = "traced"

    def curve(self, surface, start, end) -> SurfacePath:
        """The geodesic from corner ``start`` to corner ``end`` (see :func:`quadcore.curves.trace_path`)."""
        return trace_path(surface, start.position, end.position, start_face=start.triangle, end_face=end.triangle)

    def record(self) -> dict:
        """Fields of a side record besides its curve: none for the default source."""
        return {}

    @classmethod
    def from_record(cls, record: dict, surface, where: str) -> "TracedCurve":
        return TRACED


#: The one traced-curve source every traced side shares (it holds nothing).
TRACED = TracedCurve()


class DrawnCurve:
    """A side's curve drawn on the surface: from its start corner through given points to its end corner.

    Parameters
    ----------
    points : ndarray of shape (k, 3)
        Points on the surface the curve passes through, in order from the
        start corner to the end corner (read-only).
    triangles : ndarray of shape (k,)
        The surface triangle holding each point.
    rest_ends : ndarray of shape (2, 3), optional
        Where the start and end corners were when the points were drawn (by
        default: wherever they are when the curve is first made).

    Notes
    -----
    The curve walks straight on the surface between consecutive points
    (:func:`quadcore.network.surface_walk.walk_path`; far-apart points are
    joined by their geodesic).  When a corner moves, the drawn shape deforms
    with it: each point moves by the corners' displacements blended by its
    place along the curve (all the start corner's at the start, all the end
    corner's at the end), then back onto the surface along its triangle's
    normal, onto the sheet it was on (the nearest surface facing the same
    way, not the closest point, which may be the other wall of a thin
    part).  The shape is worked out from the drawn points and the corners'
    displacement from where they were, not step by step, so moving a corner
    back gives back exactly the curve it had.

    Use :meth:`through` to make one from points given by a caller.
    """

    kind = "drawn"

    def __init__(self, points: np.ndarray, triangles: np.ndarray, rest_ends=None) -> None:
        points = np.array(points, dtype=np.float64).reshape(-1, 3)
        # A point on the one before it adds nothing.
        kept = np.r_[True, (points[1:] != points[:-1]).any(axis=1)]
        self.points = points[kept]
        self.triangles = np.array(triangles, dtype=np.int64)[kept]
        self.points.setflags(write=False)
        self.triangles.setflags(write=False)
        self.rest_ends = None if rest_ends is None else np.array(rest_ends, dtype=np.float64).reshape(2, 3)
        # Curves made, by the corners' positions: the first one kept for good (the drawn shape), and the last.
        self._known: dict = {}

    @classmethod
    def through(cls, surface, points, max_distance: float, keep_within: float = 0.0,
                rest_ends=None) -> "DrawnCurve":
        """The drawn curve through ``points``, each moved to its closest surface point.

        A point no farther than ``keep_within`` from the surface is kept as
        given (a recorded curve comes back bit for bit).

        Raises
        ------
        CurveError
            If ``points`` is not 1 to :data:`MAX_DRAWN_POINTS` finite 3D
            points, or one lies farther than ``max_distance`` from the surface.
        """
        try:
            array = np.array(points, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            array = None
        if array is None or array.ndim != 2 or array.shape[1:] != (3,) or not 1 <= len(array) <= MAX_DRAWN_POINTS \
                or not np.isfinite(array).all():
            raise CurveError(f"a drawn curve is a list of 1 to {MAX_DRAWN_POINTS} finite 3D points on the surface, "
                             f"from the start corner to the end corner; got {_shape_of(points)}")
        closest = surface.closest_points(array)
        far = np.flatnonzero(closest.distances > max_distance)
        if len(far):
            raise CurveError(f"point {int(far[0])} of the drawn curve is {closest.distances[far[0]]:.3g} from the "
                             f"surface, farther than {max_distance:.3g}: draw the curve on the surface "
                             "(Surface.project or Surface.ray_pick give such points)")
        kept = (closest.distances <= keep_within)[:, None]
        return cls(np.where(kept, array, closest.points), closest.triangles, rest_ends)

    def curve(self, surface, start, end) -> SurfacePath:
        """The curve from corner ``start`` through the drawn points, deformed with the corners, to corner ``end``."""
        key = (start.position.tobytes(), start.triangle, end.position.tobytes(), end.triangle)
        known = self._known.get(key)
        if known is not None:
            return known
        if self.rest_ends is None:
            self.rest_ends = np.stack([start.position, end.position])
        points, triangles = self.deformed(surface, start.position, end.position)
        chain = np.vstack([start.position, points, end.position])
        faces = np.r_[start.triangle, triangles, end.triangle]
        distinct = np.r_[True, (chain[1:] != chain[:-1]).any(axis=1)]
        path = walk_path(surface, chain[distinct], faces[distinct])
        if len(self._known) >= 2:
            self._known.pop(list(self._known)[-1])
        self._known[key] = path
        return path

    def known(self, start, end, path: SurfacePath) -> None:
        """Remember ``path`` as the curve between these corners (a recorded or split curve), so it is not made again."""
        if self.rest_ends is None:
            self.rest_ends = np.stack([start.position, end.position])
        self._known[(start.position.tobytes(), start.triangle, end.position.tobytes(), end.triangle)] = path

    def deformed(self, surface, start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The drawn points and their triangles with the corners moved from :attr:`rest_ends` to ``start``, ``end``."""
        moves = np.stack([start, end]) - self.rest_ends
        if not moves.any():
            return self.points, self.triangles
        chain = np.vstack([self.rest_ends[0], self.points, self.rest_ends[1]])
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(chain, axis=0), axis=1))]
        place = (arc / arc[-1] if arc[-1] > 0 else np.linspace(0.0, 1.0, len(chain)))[1:-1, None]
        shift = (1.0 - place) * moves[0] + place * moves[1]
        moved = self.points + shift
        reach = ON_SHEET_REACH * np.linalg.norm(shift, axis=1) + ON_SURFACE * surface.diagonal
        points, triangles, found = surface.project_along(moved, surface.face_normals[self.triangles], reach)
        if not found.all():
            closest = surface.closest_points(moved[~found])
            points[~found], triangles[~found] = closest.points, closest.triangles
        return inside_faces(surface, points, triangles), triangles

    def record(self) -> dict:
        """The source, the drawn points (the triangles are found again from them) and where the corners were."""
        return {"source": self.kind, "through": self.points.tolist(),
                **({} if self.rest_ends is None else {"rest_ends": self.rest_ends.tolist()})}

    @classmethod
    def from_record(cls, record: dict, surface, where: str) -> "DrawnCurve":
        if "through" not in record:
            raise CurveError(f"{where} is a drawn side but has no 'through' (the points it was drawn through)")
        tolerance = ON_SURFACE * surface.diagonal
        rest = record.get("rest_ends")
        if rest is not None:
            try:
                rest = np.array(rest, dtype=np.float64)
            except (TypeError, ValueError, OverflowError):
                rest = None
            if rest is None or rest.shape != (2, 3) or not np.isfinite(rest).all():
                raise CurveError(f"{where}: 'rest_ends' must be two points of three numbers (where the corners "
                                 "were when the side was drawn)")
        return cls.through(surface, record["through"], tolerance, keep_within=tolerance, rest_ends=rest)


#: How far, in units of a drawn point's displacement, it may move along its normal back onto its sheet.
ON_SHEET_REACH = 3.0


#: A recorded drawn point may lie this far from the surface, relative to its diagonal (rounding).
ON_SURFACE = 1e-6


def _shape_of(points) -> str:
    try:
        return f"an array of shape {np.shape(points)}"
    except (TypeError, ValueError):
        return type(points).__name__


#: Curve sources by the ``source`` of a side record (a record without one is traced).
CURVE_SOURCES = {TracedCurve.kind: TracedCurve, DrawnCurve.kind: DrawnCurve}
