"""Where a side's curve comes from: its curve source.

A side of a patch network joins two corners with a curve on the surface.  The
curve is made, and made again whenever a corner moves, by the side's *curve
source*:

* :class:`TracedCurve`: the geodesic between the corners (the default);

A source is a small immutable object with a ``kind`` (the ``source`` field of
a side's record, :mod:`quadcore.records`), :meth:`~TracedCurve.curve` (the
:class:`~quadcore.curves.SurfacePath` between two corners),
:meth:`~TracedCurve.record` (what it stores besides the curve) and
:meth:`~TracedCurve.from_record`.  A new kind of side is one more class in
:data:`CURVE_SOURCES`.  Sources raise :class:`~quadcore.curves.CurveError`;
the network reports it as a ``NetworkError``.
"""

from __future__ import annotations

from .curves import SurfacePath, trace_path

__all__ = ["TracedCurve", "TRACED", "CURVE_SOURCES"]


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

#: Curve sources by the ``source`` of a side record (a record without one is traced).
CURVE_SOURCES = {TracedCurve.kind: TracedCurve}
