"""Where a side's curve comes from: its curve source.

A side of a patch network joins two corners with a curve on the surface.  The
curve is made, and made again whenever a corner moves, by the side's *curve
source*:

* :class:`TracedCurve`: the geodesic between the corners (the default);
* :class:`DrawnCurve`: a curve the artist drew, kept as the points on the
  surface it passes through; its curve is the chain of geodesics from the
  start corner through those points to the end corner, so when a corner moves
  the curve follows it and keeps its shape elsewhere.  Two sides may join the
  same two corners when their curves differ (a two-sided patch).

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
    """A side's curve drawn on the surface: the geodesics from its start corner through given points to its end.

    Parameters
    ----------
    points : ndarray of shape (k, 3)
        Points on the surface the curve passes through, in order from the
        start corner to the end corner (read-only).
    triangles : ndarray of shape (k,)
        The surface triangle holding each point.

    Use :meth:`through` to make one from points given by a caller.
    """

    kind = "drawn"

    def __init__(self, points: np.ndarray, triangles: np.ndarray) -> None:
        points = np.array(points, dtype=np.float64).reshape(-1, 3)
        # A point on the one before it adds nothing.
        kept = np.r_[True, (points[1:] != points[:-1]).any(axis=1)]
        self.points = points[kept]
        self.triangles = np.array(triangles, dtype=np.int64)[kept]
        self.points.setflags(write=False)
        self.triangles.setflags(write=False)
        self._through = None
        self._ends = {}

    @classmethod
    def through(cls, surface, points, max_distance: float, keep_within: float = 0.0) -> "DrawnCurve":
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
        return cls(np.where(kept, array, closest.points), closest.triangles)

    def curve(self, surface, start, end) -> SurfacePath:
        """The geodesics from corner ``start`` through the drawn points to corner ``end``, as one path.

        The chain through the drawn points is traced once and kept: moving a
        corner traces only the piece from it to the nearest drawn point.
        """
        if self._through is None:
            self._through = [trace_path(surface, a, b, start_face=int(fa), end_face=int(fb)) for a, b, fa, fb in
                             zip(self.points, self.points[1:], self.triangles, self.triangles[1:])]
        pieces = list(self._through)
        if not np.array_equal(start.position, self.points[0]):
            pieces.insert(0, self._end_piece(surface, 0, start))
        if not np.array_equal(self.points[-1], end.position):
            pieces.append(self._end_piece(surface, -1, end))
        return SurfacePath(np.concatenate([pieces[0].points] + [p.points[1:] for p in pieces[1:]]),
                           np.concatenate([pieces[0].supports] + [p.supports[1:] for p in pieces[1:]]),
                           np.concatenate([p.segment_faces for p in pieces]))

    def _end_piece(self, surface, end: int, corner) -> SurfacePath:
        """The geodesic between a corner and the drawn point next to it (``end`` 0: the first, -1: the last),
        traced again only when that corner has moved."""
        key = (corner.position.tobytes(), corner.triangle)
        cached = self._ends.get(end)
        if cached is None or cached[0] != key:
            point, triangle = self.points[end], int(self.triangles[end])
            path = (trace_path(surface, corner.position, point, start_face=corner.triangle, end_face=triangle)
                    if end == 0 else
                    trace_path(surface, point, corner.position, start_face=triangle, end_face=corner.triangle))
            self._ends[end] = cached = (key, path)
        return cached[1]

    def record(self) -> dict:
        """The source and the drawn points (the triangles are found again from them)."""
        return {"source": self.kind, "through": self.points.tolist()}

    @classmethod
    def from_record(cls, record: dict, surface, where: str) -> "DrawnCurve":
        if "through" not in record:
            raise CurveError(f"{where} is a drawn side but has no 'through' (the points it was drawn through)")
        tolerance = ON_SURFACE * surface.diagonal
        return cls.through(surface, record["through"], tolerance, keep_within=tolerance)


#: A recorded drawn point may lie this far from the surface, relative to its diagonal (rounding).
ON_SURFACE = 1e-6


def _shape_of(points) -> str:
    try:
        return f"an array of shape {np.shape(points)}"
    except (TypeError, ValueError):
        return type(points).__name__


#: Curve sources by the ``source`` of a side record (a record without one is traced).
CURVE_SOURCES = {TracedCurve.kind: TracedCurve, DrawnCurve.kind: DrawnCurve}
