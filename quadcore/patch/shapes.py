"""The patch shapes quadcore fills, keyed by their number of sides.

Everything that depends on how many sides a patch has lives here, once: the
reference polygon a patch is laid out in, the names and colours of its sides,
the rotations and mirrors that take the caller's sides to a pattern's frame,
the family of patterns that fill it, and what the editor shows for each
pattern control. Adding a shape is adding one :class:`Shape` to
:data:`SHAPES` (and its patterns to :mod:`quadcore.patterns`).

>>> from quadcore.shapes import SHAPES
>>> SHAPES[4].side_names, SHAPES[4].family[0]
(('B', 'R', 'T', 'L'), 'rect-0')
"""

from __future__ import annotations

import functools
import operator
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

__all__ = ["ControlLabel", "Shape", "SHAPES", "MIN_SIDES", "MAX_SIDES", "NETWORK_SIDES", "regular_polygon"]


@dataclass(frozen=True)
class ControlLabel:
    """What an editor shows for a pattern control.

    Attributes
    ----------
    label : str
        Short name, e.g. ``"pX along"``; where ``pads_side`` is set, the
        editor adds the caller's side it means.
    pads_side : int or None
        The pattern side along which the control's padding strips run, or
        whose padding it moves inside; ``None`` for a control that names no
        side (an edge flow or a padding between vertices).
    tip : str
        One sentence on what the control does.
    """

    label: str
    pads_side: int | None
    tip: str


def regular_polygon(n_sides: int) -> np.ndarray:
    """Corners of the regular polygon with unit sides, corner 0 at the origin and side 0 along +x.

    The unit square and the unit equilateral triangle are the paper's reference shapes.
    """
    turn = 2.0 * np.pi / n_sides
    steps = np.exp(1j * turn * np.arange(n_sides - 1))
    points = np.concatenate(([0.0], np.cumsum(steps)))
    corners = np.column_stack((points.real, points.imag))
    corners[np.abs(corners) < 1e-15] = 0.0
    return corners


def _symmetries(n: int) -> list[tuple[int, bool]]:
    return [(r, False) for r in range(n)] + [(r, True) for r in range(n)]


def _caller_side(n: int, rotation: int, mirrored: bool, pattern_side: int) -> int:
    return (rotation - pattern_side) % n if mirrored else (pattern_side + rotation) % n


def _corner_map(n: int, rotation: int, mirrored: bool) -> list[int]:
    if mirrored:
        return [(rotation - k + 1) % n for k in range(n)]
    return [(k + rotation) % n for k in range(n)]


@dataclass(frozen=True, eq=False)
class Shape:
    """One patch shape: an N-sided patch and everything quadcore needs to know about N.

    Attributes
    ----------
    n_sides : int
    name : str
    side_names : tuple of str
        Names of the pattern-frame sides (B, R, T, L for rectangles), used
        for the caller's sides by position too.
    side_colours : tuple of str
        One drawing colour per side.
    side_arc : float
        Angle in radians at which each side of the reference shape leaves the
        straight line between its corners, bulging outwards: 0 for straight
        sides; a two-sided patch is a lens of two circular arcs.
    flat_side_arc : float
        The arc a side is bent into where a fill leaves a flat vertex on it
        (a side vertex of valence 2, whose quad would have a straight angle
        on a straight side); 0 keeps such sides straight (the paper's shapes
        keep the paper's layout).
    family : tuple of str
        The shape's patterns, fewest irregular vertices first: the order of
        the SGP 2014 follow-up's selection for shapes without a rule in the
        seed paper.
    paper_order : callable or None
        For the shapes of the seed paper, whether pattern-frame sides are in
        its "without loss of generality" order (Section 2.2).
    control_labels : mapping of str to ControlLabel
        What an editor shows for each control of the shape's patterns.
    interpolant : str or None
        The transfinite interpolant the projection embedding starts the
        patch's interior from (``"coons"``, ``"nielson"``, or
        ``"mean-value"`` coordinates on the layout's boundary, which suit
        any shape; see :mod:`quadcore.embed`); ``None``: a network cannot
        place the shape on a surface (:data:`NETWORK_SIDES`).
    """

    n_sides: int
    name: str
    side_names: tuple[str, ...]
    side_colours: tuple[str, ...]
    family: tuple[str, ...]
    control_labels: Mapping[str, ControlLabel]
    side_arc: float = 0.0
    flat_side_arc: float = 0.0
    paper_order: Callable[[Sequence[int]], bool] | None = field(default=None, repr=False)
    interpolant: str | None = "mean-value"

    @functools.cached_property
    def corners(self) -> np.ndarray:
        """The reference polygon's corners, ``(n_sides, 2)``, counter-clockwise (read-only).

        The unit square and the equilateral unit triangle of the paper, a
        regular polygon with unit sides for five and six sides, and the two
        tips of the lens, one unit apart, for two.
        """
        exact = {  # the paper's shapes, to the last bit as they always were
            2: [[0.0, 0.0], [1.0, 0.0]],
            3: [[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3.0) / 2.0]],
            4: [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        }
        corners = np.array(exact[self.n_sides]) if self.n_sides in exact else regular_polygon(self.n_sides)
        corners.flags.writeable = False
        return corners

    @functools.cached_property
    def symmetries(self) -> tuple[tuple[int, bool], ...]:
        """Every (rotation, mirrored) orientation: the rotations first, then the mirrors."""
        return tuple(_symmetries(self.n_sides))

    def caller_side(self, rotation: int, mirrored: bool, pattern_side: int) -> int:
        """The caller's side that is side ``pattern_side`` of the pattern frame."""
        return _caller_side(self.n_sides, rotation, mirrored, pattern_side)

    @functools.cached_property
    def orientations(self) -> tuple[tuple[int, bool, Callable], ...]:
        """``(rotation, mirrored, to_pattern_frame)`` per orientation, in the order of :attr:`symmetries`.

        ``to_pattern_frame(sides)`` gives the sides in the pattern frame:
        pattern side ``j`` is the caller's side :meth:`caller_side` ``(j)``.
        """
        n = self.n_sides
        result = []
        for r, m in self.symmetries:
            order = [_caller_side(n, r, m, j) for j in range(n)]
            # itemgetter of one index returns the item, not a tuple.
            pick = operator.itemgetter(*order) if n > 1 else (lambda s, k=order[0]: (s[k],))
            result.append((r, m, pick))
        return tuple(result)

    @functools.lru_cache(maxsize=None)
    def to_pattern_frame(self, rotation: int, mirrored: bool) -> Callable:
        return self.orientations[self.symmetries.index((rotation, bool(mirrored)))][2]

    @functools.lru_cache(maxsize=None)
    def corner_source(self, rotation: int, mirrored: bool) -> np.ndarray:
        """For one orientation, the pattern-frame corner that each caller corner is."""
        return np.argsort(_corner_map(self.n_sides, rotation, mirrored))

    @functools.lru_cache(maxsize=None)
    def caller_polygon(self, rotation: int, mirrored: bool) -> np.ndarray:
        """Where each pattern-frame corner goes in the caller's reference shape (read-only)."""
        polygon = self.corners[_corner_map(self.n_sides, rotation, mirrored)]
        polygon.flags.writeable = False
        return polygon

    @functools.lru_cache(maxsize=None)
    def caller_arcs(self, rotation: int, mirrored: bool, flat_sides: frozenset = frozenset()) -> np.ndarray | None:
        """Signed arc of each pattern-frame side in the caller's shape (``None``: straight sides).

        ``flat_sides`` are the pattern sides with a flat vertex, bent by
        :attr:`flat_side_arc`. Positive bulges to the right of a side run
        from its first corner to its last, as a counter-clockwise outline
        does outwards; a mirrored placement runs every side the other way
        round.
        """
        arcs = np.full(self.n_sides, self.side_arc)
        if self.flat_side_arc:
            arcs[list(flat_sides)] = np.maximum(arcs[list(flat_sides)], self.flat_side_arc)
        if not arcs.any():
            return None
        if mirrored:
            arcs = -arcs
        arcs.flags.writeable = False
        return arcs


def _rect_in_paper_order(s: Sequence[int]) -> bool:
    return s[0] - s[2] >= s[1] - s[3] >= 0


def _tri_in_paper_order(s: Sequence[int]) -> bool:
    return s[0] >= s[1] >= s[2]


#: How far a side with a flat vertex is bent (20 degrees): that vertex's quad then has an angle of at
#: most 160 degrees, and the polygon's corners open by at most as much on each bent side.
FLAT_SIDE_ARC = np.pi / 9

_EDGE_LOOP_TIP = "An edge loop through the pattern's core: one edge more on each side it ends on"
_INNER_TIP = "Part of this side's padding put through the middle instead: moves the irregular vertices"


def _loop_labels(names: str) -> dict[str, ControlLabel]:
    return {name: ControlLabel(f"{name} edge loop", None, _EDGE_LOOP_TIP) for name in names.split()}


def _inner_labels(n: int) -> dict[str, ControlLabel]:
    return {f"q{i}": ControlLabel("inner padding of", i, _INNER_TIP) for i in range(n)}


SHAPES: dict[int, Shape] = {
    shape.n_sides: shape
    for shape in (
        Shape(
            2, "two-sided", ("l0", "l1"), ("#2ca02c", "#9467bd"), ("digon-0", "digon-1"),
            _loop_labels("x y"), side_arc=np.pi / 3,
        ),
        Shape(
            3, "triangle", ("B", "R", "L"), ("#2ca02c", "#9467bd", "#17becf"), ("tri-1", "tri-2", "tri-3"),
            {
                "alpha": ControlLabel("α edge flow", None, "Edge loops around the core: more α moves padding from R and L to B"),
                "pR_inner": ControlLabel("pR in the middle", None, "Part of the pR padding put through the middle instead of along R"),
                "pL_inner": ControlLabel("pL in the middle", None, "Part of the pL padding put through the middle instead of along L"),
            },
            paper_order=_tri_in_paper_order, interpolant="nielson",
        ),
        Shape(
            4, "rectangle", ("B", "R", "T", "L"), ("#2ca02c", "#9467bd", "#8c564b", "#17becf"),
            ("rect-0", "rect-1", "rect-2", "rect-3", "rect-4"),
            {
                "pX_left": ControlLabel("pX along", 3, "How many of the pX padding strips run along this side; the rest along the opposite one"),
                "pX_middle": ControlLabel("pX in the middle", None, "pX padding between the two valence-3 vertices: moves them apart"),
                "pY_bottom": ControlLabel("pY along", 0, "How many of the pY padding strips run along this side; the rest along the opposite one"),
            },
            paper_order=_rect_in_paper_order, interpolant="coons",
        ),
        Shape(
            5, "pentagon", ("l0", "l1", "l2", "l3", "l4"),
            ("#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"), ("pent-0", "pent-1", "pent-2", "pent-3"),
            {**_loop_labels("x y"), **_inner_labels(5)}, flat_side_arc=FLAT_SIDE_ARC,
        ),
        Shape(
            6, "hexagon", ("l0", "l1", "l2", "l3", "l4", "l5"),
            ("#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf"), ("hex-0", "hex-1", "hex-2", "hex-3"),
            {**_loop_labels("x y z w"), **_inner_labels(6)}, flat_side_arc=FLAT_SIDE_ARC,
        ),
    )
}

#: Fewest and most sides of a patch quadcore fills.
MIN_SIDES, MAX_SIDES = min(SHAPES), max(SHAPES)

#: The numbers of sides a patch of a network on a surface may have: the shapes with an interpolant.
NETWORK_SIDES = tuple(n for n, shape in SHAPES.items() if shape.interpolant)
