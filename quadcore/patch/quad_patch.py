"""Quadrangulating one patch of 2 to 6 sides: the public entry point.

The caller gives the edge count of each side in its own order. The paper
works in a normalised order ("without loss of generality ``B - T >= R - L >=
0``"); here that normalisation is an explicit rotation and mirror of the
sides, the patch is built in the pattern's frame, and the result is mapped
back so that the caller's side ``i`` gets exactly ``sides[i]`` edges. What
depends on the number of sides is in :mod:`quadcore.shapes`.
"""

from __future__ import annotations

import collections.abc
import functools
import itertools
import types
from dataclasses import dataclass, field
from typing import Iterator, Mapping, Sequence

import numpy as np

from ..errors import InvalidSides
from .patterns import PATTERNS, Pattern, select_pattern, shown_number
from .selection import Fill, best_fill, check_selection
from .shapes import MAX_SIDES, MIN_SIDES, SHAPES

__all__ = [
    "MAX_FACES",
    "IrregularVertex",
    "QuadPatch",
    "Alternative",
    "FillChoice",
    "quadrangulate",
    "alternatives",
    "check_sides",
]

#: Largest patch, in quads, that :func:`quadrangulate` builds. A square-ish
#: patch this size takes about 0.5 GB (faces and uv); one only a few quads
#: thick peaks at 0.9 GB (rect-0) to 1.6 GB (digon-0) while it is built,
#: because its borders are as long as its faces are many (README). Anything
#: larger is almost certainly a typo.
MAX_FACES = 10_000_000


@dataclass(frozen=True)
class IrregularVertex:
    """A vertex whose valence differs from the regular one for its place.

    Regular valences are 4 inside, 3 on a side and 2 at a corner.
    """

    vertex: int
    valence: int
    location: str  # "interior", "side" or "corner"


@dataclass(frozen=True, eq=False)
class QuadPatch:
    """A pure-quad patch with its planar layout and its pattern.

    Attributes
    ----------
    sides : tuple of int
        Edge count of each side, in the caller's order.
    faces : numpy.ndarray
        ``(F, 4)`` vertex ids of each quad, counter-clockwise in ``uv``.
    uv : numpy.ndarray
        ``(V, 2)`` planar layout in the reference polygon (see
        :func:`quadcore.reference_polygon`); corner ``i`` sits on reference
        corner ``i`` and no face is flipped. A two-sided patch's sides bulge
        into a lens, and a five- or six-sided patch's side with a flat vertex
        bulges out of the polygon (see :mod:`quadcore.shapes`).
    boundary : numpy.ndarray
        Boundary vertex loop, counter-clockwise, starting at ``corners[0]``.
    corners : numpy.ndarray
        ``(N,)`` vertex ids; side ``i`` runs along ``boundary`` from
        ``corners[i]`` to ``corners[(i + 1) % N]``.
    pattern : str
        ``"rect-0"`` (regular grid), ``"rect-1"`` .. ``"rect-4"``,
        ``"tri-1"`` .. ``"tri-3"``, numbered as in the paper; ``"digon-0"``,
        ``"digon-1"``, ``"pent-0"`` .. ``"pent-3"``, ``"hex-0"`` .. ``"hex-3"``
        as in its SGP 2014 follow-up.
    params : dict
        The paper's parameters (``alpha``, ``beta``, ``pX``, ``pY`` for
        rectangles, ``alpha``, ``pB``, ``pR``, ``pL`` for triangles; the
        paddings ``p0`` .., loops ``x`` .. and inner paddings ``q_i`` of the
        follow-up for the other shapes) in the pattern's frame, whose side B
        (side 0) is the caller's side ``rotation`` (or, if ``mirrored``, the
        side ``rotation`` read backwards).
    controls : dict
        The resolved pattern controls; passing them back to
        :func:`quadrangulate` (with ``pattern``, ``rotation`` and
        ``mirrored``) rebuilds the same patch.
    rotation, mirrored : int, bool
        How the caller's sides map to the pattern frame.
    irregular : tuple of IrregularVertex
        Every irregular vertex and its valence.
    """

    sides: tuple[int, ...]
    faces: np.ndarray
    uv: np.ndarray
    boundary: np.ndarray
    corners: np.ndarray
    pattern: str
    params: dict[str, int]
    controls: dict[str, int]
    rotation: int
    mirrored: bool
    irregular: tuple[IrregularVertex, ...]
    pattern_sides: tuple[int, ...] = field(repr=False)

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    @property
    def n_vertices(self) -> int:
        return int(self.uv.shape[0])

    @property
    def n_sides(self) -> int:
        return len(self.sides)

    def side_vertices(self, side: int) -> np.ndarray:
        """Vertex ids along one side, from ``corners[side]`` to the next corner."""
        start = int(np.flatnonzero(self.boundary == self.corners[side])[0])
        return np.concatenate((self.boundary, self.boundary))[start : start + self.sides[side] + 1]

    def caller_side(self, pattern_side: int) -> int:
        """Which of the caller's sides is the pattern's side ``pattern_side``.

        The pattern's sides are numbered B = 0, R = 1, T = 2, L = 3 (B, R, L
        for triangles); ``params`` and ``controls`` speak of these.
        """
        return SHAPES[len(self.sides)].caller_side(self.rotation, self.mirrored, pattern_side)

    @property
    def control_ranges(self) -> dict[str, tuple[int, int]]:
        """Valid range of each control, the others held at their current values."""
        return PATTERNS[self.pattern].control_ranges(self.pattern_sides, self.controls)

    @property
    def control_steps(self) -> dict[str, int]:
        """Step of each control in its range: 1, or 2 for an edge loop whose other end is held
        (the values that build are ``lo, lo + step, .., hi``)."""
        return PATTERNS[self.pattern].control_steps(self.pattern_sides, self.controls)


@dataclass(frozen=True)
class Alternative:
    """One way of filling the same sides: a pattern, an orientation and controls."""

    sides: tuple[int, ...]
    pattern: str
    rotation: int
    mirrored: bool
    controls: dict[str, int]

    def build(self) -> QuadPatch:
        """Quadrangulate the sides this way."""
        return quadrangulate(
            self.sides, pattern=self.pattern, rotation=self.rotation, mirrored=self.mirrored, **self.controls
        )

    @property
    def choice(self) -> "FillChoice":
        """This way of filling as a :class:`FillChoice` (for any sides it fits)."""
        return FillChoice.from_alternative(self)


#: Keywords of :func:`quadrangulate` that are not pattern controls.
_NOT_CONTROLS = ("sides", "pattern", "rotation", "mirrored", "selection", "fill")


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:60] + "..."


@dataclass(frozen=True)
class FillChoice:
    """How a patch is filled: its pattern, orientation and pattern controls, each optional.

    A frozen, hashable value. ``None`` (or a control left out) lets the
    selection rule of :func:`quadrangulate` decide; ``quadrangulate(sides,
    fill=choice)`` is the same as passing the fields as keywords.

    Attributes
    ----------
    pattern : str or None
        A pattern name (see :func:`alternatives`).
    rotation : int or None
        Which of the caller's sides is the pattern's side 0.
    mirrored : bool or None
        Whether the pattern is placed mirrored.
    controls : mapping of str to int
        Pattern controls (read-only), e.g. ``{"pX_left": 1}``.

    Raises
    ------
    InvalidSides
        For a field of the wrong type, a control name that is not text or
        is a keyword of :func:`quadrangulate`, or a control that is not a
        whole number. Whether the choice fits given sides is only known when
        it is built.
    """

    pattern: str | None = None
    rotation: int | None = None
    mirrored: bool | None = None
    controls: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.pattern is not None and not isinstance(self.pattern, str):
            raise InvalidSides(f"a pattern is named by text (e.g. 'rect-3'), got {_shown(self.pattern)}")
        if self.rotation is not None:
            if isinstance(self.rotation, (bool, np.bool_)) or not isinstance(self.rotation, (int, np.integer)):
                raise InvalidSides(f"a rotation is a whole number (the side that is the pattern's side 0), "
                                   f"got {_shown(self.rotation)}")
            object.__setattr__(self, "rotation", int(self.rotation))
        if self.mirrored is not None:
            if not isinstance(self.mirrored, (bool, np.bool_)):
                raise InvalidSides(f"mirrored is true or false, got {_shown(self.mirrored)}")
            object.__setattr__(self, "mirrored", bool(self.mirrored))
        if not isinstance(self.controls, Mapping):
            raise InvalidSides(f"pattern controls are a dict of control names to whole numbers "
                               f"(e.g. {{'pX_left': 1}}), got {_shown(self.controls)}")
        checked = {}
        for name, value in self.controls.items():
            if not isinstance(name, str):
                raise InvalidSides(f"pattern control names are text (e.g. 'pX_left'), got {_shown(name)}")
            if name in _NOT_CONTROLS:
                where = "FillChoice's own field" if name in ("pattern", "rotation", "mirrored") else "an argument"
                raise InvalidSides(f"{name!r} is not a pattern control (those are e.g. 'pX_left', 'alpha'): "
                                   f"it is {where} of its own")
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise InvalidSides(f"pattern control {name!r} is a whole number, got {_shown(value)}")
            checked[name] = int(value)
        object.__setattr__(self, "controls", types.MappingProxyType(checked))

    def __hash__(self) -> int:
        return hash((self.pattern, self.rotation, self.mirrored, frozenset(self.controls.items())))

    def __reduce__(self):
        # The read-only mapping itself cannot be pickled or deep-copied.
        return (FillChoice, (self.pattern, self.rotation, self.mirrored, dict(self.controls)))

    @classmethod
    def from_keywords(cls, keywords: Mapping) -> "FillChoice":
        """The choice that ``quadrangulate(sides, **keywords)`` makes: ``pattern``, ``rotation`` and
        ``mirrored`` as its fields, every other key a control."""
        if not isinstance(keywords, Mapping):
            raise InvalidSides(f"pattern controls are a dict of control names to whole numbers "
                               f"(e.g. {{'pX_left': 1}}), got {_shown(keywords)}")
        controls = {k: v for k, v in keywords.items() if k not in ("pattern", "rotation", "mirrored")}
        return cls(keywords.get("pattern"), keywords.get("rotation"), keywords.get("mirrored"), controls)

    @classmethod
    def from_alternative(cls, alternative: Alternative) -> "FillChoice":
        """The choice of one of :func:`alternatives`: its pattern, orientation and controls."""
        return cls(alternative.pattern, alternative.rotation, alternative.mirrored, alternative.controls)

    def as_keywords(self) -> dict:
        """The choice as keywords of :func:`quadrangulate` (fields left to the rule are left out)."""
        fields = {"pattern": self.pattern, "rotation": self.rotation, "mirrored": self.mirrored}
        return {**{k: v for k, v in fields.items() if v is not None}, **self.controls}

    def build(self, sides: Sequence[int], *, selection: str = "paper") -> QuadPatch:
        """``quadrangulate(sides, fill=self, selection=selection)``."""
        return quadrangulate(sides, fill=self, selection=selection)


def check_sides(sides) -> tuple[int, ...]:
    """Validate edge counts and return them as a tuple of ints.

    Raises
    ------
    InvalidSides
        With a message saying what is wrong and how to fix it.
    """
    # An ordered sequence only: a set has no order, a dict's len() counts its keys, a 0-d array has
    # no len(). (A list or tuple, the common case, skips the abstract-class checks, which are slow.)
    if type(sides) not in (list, tuple) and (
        isinstance(sides, (str, bytes, collections.abc.Set, collections.abc.Mapping))
        or not hasattr(sides, "__len__")
        or (isinstance(sides, np.ndarray) and sides.ndim != 1)
    ):
        got = f"an array of shape {sides.shape}" if isinstance(sides, np.ndarray) else repr(sides)
        raise InvalidSides(f"sides must be a list of {MIN_SIDES} to {MAX_SIDES} edge counts, got {got}")
    if len(sides) not in SHAPES:
        raise InvalidSides(
            f"a patch has {MIN_SIDES} to {MAX_SIDES} sides, got {len(sides)}; "
            + ("split it into patches of at most six sides" if len(sides) > MAX_SIDES
               else "a one-sided loop cannot be filled with quads: add a corner on it to make two sides")
        )
    counts = []
    for i, value in enumerate(sides):
        # type() first: a plain int is the common case, and bool is an int subclass to refuse.
        if type(value) is not int and (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer))):
            raise InvalidSides(
                f"side {i} is {value!r} ({type(value).__name__}); edge counts must be whole numbers such as 2"
            )
        if value < 1:
            raise InvalidSides(f"side {i} has {shown_number(value)} edges; every side needs at least 1 edge")
        counts.append(int(value))
    total = sum(counts)
    if total % 2:
        raise InvalidSides(
            f"the sides {_shown_sides(counts)} add up to {shown_number(total)} edges, an odd number; the boundary of a quad "
            "mesh always has an even number of edges (Proposition 1), so add or remove one edge on one side"
        )
    # Every boundary edge is an edge of its own quad and a quad has four edges, so no fill has fewer
    # than a quarter as many quads as boundary edges. Refusing those here keeps every later count
    # far inside the exact integer range of the solvers (and the message true for huge counts).
    fewest_faces = -(-total // 4)
    if fewest_faces > MAX_FACES:
        raise InvalidSides(
            f"the sides {_shown_sides(counts)} add up to {_thousands(total)} edges, and a quad patch has at least a quarter "
            f"as many quads as boundary edges ({_thousands(fewest_faces)}), more than the limit of {MAX_FACES:,} "
            "(quadcore.MAX_FACES); use fewer edges per side"
        )
    return tuple(counts)


def _shown_sides(counts: list[int]) -> str:
    """The sides for a message, a count too long to read cut to its magnitude."""
    return "[" + ", ".join(map(shown_number, counts)) + "]"


def _thousands(value: int) -> str:
    return f"{value:,}" if value < 10**15 else shown_number(value)


def _pattern_sides(sides: tuple[int, ...], rotation: int, mirrored: bool) -> tuple[int, ...]:
    """Sides in the pattern frame: pattern side ``j`` is the caller's side ``caller_side(j)``."""
    return SHAPES[len(sides)].to_pattern_frame(rotation, mirrored)(sides)


def _family(n: int) -> list[Pattern]:
    return [PATTERNS[name] for name in SHAPES[n].family]


def _allowed(n: int, rotation, mirrored):
    """The orientations ``(rotation, mirrored, to_pattern_frame)`` the caller has not ruled out."""
    return [
        (r, m, to_pattern_frame)
        for r, m, to_pattern_frame in SHAPES[n].orientations
        if (rotation is None or r == rotation) and (mirrored is None or m == mirrored)
    ]


def _check_forced(n: int, pattern, rotation, mirrored) -> None:
    """Refuse a forced pattern, rotation or mirror that is not one for ``n`` sides."""
    if pattern is not None and (
        not isinstance(pattern, str) or pattern not in PATTERNS or PATTERNS[pattern].n_sides != n
    ):
        names = ", ".join(p.name for p in _family(n))
        raise InvalidSides(f"unknown pattern {pattern!r} for {n} sides; choose one of {names}")
    if rotation is not None:
        if isinstance(rotation, bool) or not isinstance(rotation, (int, np.integer)) or not 0 <= rotation < n:
            raise InvalidSides(f"rotation must be a whole number in 0..{n - 1}, got {rotation!r}")
    if mirrored is not None and not isinstance(mirrored, (bool, np.bool_)):
        raise InvalidSides(f"mirrored must be True or False, got {mirrored!r}")


def _choose(sides, pattern, rotation, mirrored) -> tuple[str, int, bool]:
    """Pick pattern and orientation: the paper's rule unless the caller forces them.

    For the shapes the seed paper does not cover (two, five and six sides),
    its follow-up's order stands in for the rule: the first pattern of the
    family that fills the sides, in its best orientation (see :func:`_first_pattern_fill`).
    """
    n = len(sides)
    _check_forced(n, pattern, rotation, mirrored)
    shape = SHAPES[n]
    if shape.paper_order is None:
        # Above the face limit too: refusing that is for the size check, with its own message.
        fill = _first_pattern_fill(sides, pattern, rotation, mirrored, {}, any_size=True)
        if fill is not None:
            return fill.pattern.name, fill.rotation, fill.mirrored
        _refuse_unfillable(sides, pattern, rotation, mirrored)

    # Orientations in the paper's order come first: there the paper's rule applies.
    # Among them, the one with the largest pattern-frame sides: several
    # orientations can be in the paper's order (B - T = R - L, say), and
    # choosing by the sides alone, not by the caller's order, makes every
    # rotation and mirror of the same input give the same (moved) patch.
    in_order, others = [], []
    for r, m, to_pattern_frame in _allowed(n, rotation, mirrored):
        s = to_pattern_frame(sides)
        (in_order if shape.paper_order(s) else others).append((s, r, m))
    if len(in_order) > 1:
        in_order.sort(key=lambda candidate: candidate[0], reverse=True)
    if pattern is None and in_order:
        s, r, m = in_order[0]
        return select_pattern(s), r, m
    for s, r, m in in_order + others:
        if pattern is None:
            feasible = [p.name for p in _family(n) if p.feasible(s)]
            if feasible:
                return feasible[0], r, m
        elif PATTERNS[pattern].feasible(s):
            return pattern, r, m
    _refuse_unfillable(sides, pattern, rotation, mirrored)


def _refuse_unfillable(sides, pattern, rotation, mirrored) -> None:
    """Raise for sides that no (allowed) pattern fills, saying what would."""
    forced = ", ".join(
        f"{key}={value}" for key, value in (("rotation", rotation), ("mirrored", mirrored)) if value is not None
    )
    what = f"{pattern} cannot fill" if pattern else "no pattern can fill"
    if pattern is None and not forced:
        # Nothing fills these sides at all (only [1, 1] among two-sided inputs): name close ones that fill.
        n = len(sides)
        nearby = []
        for i, j in itertools.combinations_with_replacement(range(n), 2):
            grown = list(sides)
            grown[i] += 1
            grown[j] += 1
            if grown not in nearby and any(p.feasible(f(grown)) for p in _family(n) for _, _, f in _allowed(n, None, None)):
                nearby.append(grown)
        raise InvalidSides(
            f"no quad mesh fills sides {list(sides)}; add edges, for example "
            + " or ".join(map(str, nearby[:3]))
        )
    try:
        ways = ", ".join(f"{a.pattern} (rotation={a.rotation}, mirrored={a.mirrored})" for a in alternatives(sides))
    except InvalidSides:  # every way is above the face limit: that is for the caller's next try to say
        ways = "none within quadcore.MAX_FACES"
    raise InvalidSides(f"{what} sides {list(sides)}{' with ' + forced if forced else ''}; ways that can: {ways}")


def _first_pattern_fill(sides, pattern, rotation, mirrored, controls, any_size: bool = False) -> Fill | None:
    """The best fill (see :mod:`quadcore.selection`) of the first pattern in the family that has one.

    The family is ordered by fewest irregular vertices, as the SGP 2014
    follow-up's selection is, so this fill has as few irregular vertices as
    that selection's, and among the orientations and controls of that
    pattern the fewest on the boundary. Fills above :data:`MAX_FACES` are
    left out unless ``any_size``.
    """
    n = len(sides)
    orientations = _allowed(n, rotation, mirrored)
    shape = SHAPES[n]
    limit = None if any_size else MAX_FACES
    for p in _family(n):
        if pattern is not None and p.name != pattern:
            continue
        candidates = [(p, to_pattern_frame(sides), r, m) for r, m, to_pattern_frame in orientations]
        fill = best_fill(candidates, controls, shape, limit)
        if fill is not None:
            return fill
    return None


def _choose_quality(sides, pattern, rotation, mirrored, controls) -> Fill:
    """Pick the quality-first fill (see :mod:`quadcore.selection`) among those the caller allows.

    When no fill can take the given controls, the default choice is resolved
    with them instead, for its error to say what is wrong.
    """
    n = len(sides)
    _check_forced(n, pattern, rotation, mirrored)
    candidates = (
        (p, to_pattern_frame(sides), r, m)
        for r, m, to_pattern_frame in _allowed(n, rotation, mirrored)
        for p in _family(n)
        if pattern is None or p.name == pattern
    )
    fill = best_fill(candidates, controls, SHAPES[n], MAX_FACES, every_control=True)
    return _default_fill(sides, pattern, rotation, mirrored, controls) if fill is None else fill


def _default_fill(sides, pattern, rotation, mirrored, controls) -> Fill:
    """The default selection's fill: the paper's rule, or the follow-up's order for other shapes.

    Controls steer the pattern these sides get without them, never choose
    another one: one that this pattern refuses is refused, naming the
    patterns that take it, as for the paper's shapes.
    """
    # Checked here too: the follow-up's order below compares a rotation or mirror it is given
    # with its own, and would take 1.0 or True for 1.
    _check_forced(len(sides), pattern, rotation, mirrored)
    if SHAPES[len(sides)].paper_order is None:
        chosen = pattern
        if controls and pattern is None:
            plain = _first_pattern_fill(sides, None, rotation, mirrored, {})
            chosen = plain.pattern.name if plain is not None else None
        fill = _first_pattern_fill(sides, chosen, rotation, mirrored, controls)
        if fill is not None:
            return fill
    # The paper's choice (or, with controls no fill takes, the choice without them, whose
    # resolve then names the control that is out of range; above the face limit, _check_size says so).
    name, r, m = _choose(sides, pattern, rotation, mirrored)
    s = _pattern_sides(sides, r, m)
    try:
        resolved, params = PATTERNS[name].resolve(s, controls)
    except InvalidSides as error:
        if pattern is not None:
            raise
        raise InvalidSides(f"{error}{_patterns_taking(sides, name, rotation, mirrored, controls)}") from None
    return Fill(PATTERNS[name], s, r, m, resolved, params)


def _patterns_taking(sides, default: str, rotation, mirrored, controls) -> str:
    """For a message: the other patterns that fill these sides with these controls, and how to ask for one."""
    takers = [
        p.name for p in _family(len(sides))
        if p.name != default and _first_pattern_fill(sides, p.name, rotation, mirrored, controls) is not None
    ]
    if not takers:
        return ""
    given = ", ".join(f"{key}={shown_number(value)}" for key, value in controls.items())
    names = takers[0] if len(takers) == 1 else f"{', '.join(takers[:-1])} and {takers[-1]}"
    return (f" ({default} is the pattern these sides get; {names} "
            f"{'takes' if len(takers) == 1 else 'take'} {given}: pass pattern={takers[0]!r})")


@functools.lru_cache(maxsize=None)
def _irregular_vertices(plan) -> tuple[IrregularVertex, ...]:
    return tuple(IrregularVertex(v, valence, where) for v, valence, where in plan.irregular)


def quadrangulate(
    sides: Sequence[int],
    *,
    pattern: str | None = None,
    rotation: int | None = None,
    mirrored: bool | None = None,
    selection: str = "paper",
    fill: FillChoice | None = None,
    **controls: int,
) -> QuadPatch:
    """Fill a patch of 2 to 6 sides with quads, given the edge count of each side.

    Parameters
    ----------
    sides : sequence of int
        Edge counts counter-clockwise: ``[B, R, T, L]``, ``[B, R, L]``, or
        two, five or six sides. Each at least 1, total even.
    pattern : str, optional
        Force a pattern (see :func:`alternatives`); by default the
        ``selection`` rule chooses.
    rotation, mirrored : int, bool, optional
        Force how the caller's sides map to the pattern's B, R, (T,) L (its
        sides 0 to N-1 for the other shapes).
    selection : {"paper", "quality"}
        How the pattern, orientation and default controls are chosen, among
        those not forced: ``"paper"`` by the paper's rule (Sections 2.2 and
        2.3, exactly; for two, five and six sides the SGP 2014 follow-up's
        order: the first pattern of the family that fits, in its best
        orientation); ``"quality"`` among every fill, the one with no flat
        side vertex (valence 2 on a side) if any fill has none, then the
        fewest irregular vertices on the boundary, then the planar layout
        with the largest smallest scaled Jacobian, over every control
        choice for a patch of at most 24 boundary edges and the default
        controls above (see :mod:`quadcore.selection`).
    fill : FillChoice, optional
        The pattern, orientation and controls as one value, instead of the
        keywords (not both).
    **controls : int
        Pattern controls (all optional; defaults keep irregular vertices off
        the boundary whenever the counts allow it):

        - ``pX_left``, ``pY_bottom`` (rect 1-4): how many of the ``pX``
          (``pY``) padding strips run along the pattern's L (B) side; the rest
          run along R (T). This moves the irregular vertices in parallel.
        - ``pX_middle`` (rect 3, 4): padding put between the two valence-3
          vertices instead, moving them apart.
        - ``alpha`` (tri 2, 3): the free edge-flow count, within the range
          of the paper.
        - ``pR_inner``, ``pL_inner`` (tri 2; tri 3 has ``pL_inner``): padding
          put through the middle of the pattern instead of along R (L).
        - ``x``, ``y``, ``z``, ``w`` (2-, 5- and 6-sided patterns): the
          pattern's edge loops; ``q0``..``q5``: part of padding ``p_i`` put
          through the middle.

    Returns
    -------
    QuadPatch

    Raises
    ------
    InvalidSides
        For an odd total, a count below 1, a non-integer, fewer than 2 or
        more than 6 sides, ``[1, 1]``, a patch above :data:`MAX_FACES` quads, an unknown
        or out-of-range control, a forced pattern that cannot fill the
        sides, an unknown selection, or a ``fill`` that is not a
        :class:`FillChoice` or comes with those keywords too. The message says how to fix it.

    Examples
    --------
    >>> patch = quadrangulate([10, 2, 2, 2])
    >>> patch.pattern, patch.n_faces
    ('rect-3', 16)
    >>> quadrangulate([30, 20, 10]).pattern, quadrangulate([30, 20, 10], selection="quality").pattern
    ('tri-1', 'tri-3')
    >>> quadrangulate([12, 8]).pattern, quadrangulate([10, 8, 6, 7, 9]).pattern
    ('digon-0', 'pent-0')
    """
    sides = check_sides(sides)
    shape = SHAPES[len(sides)]
    if fill is not None:
        if not isinstance(fill, FillChoice):
            raise InvalidSides(f"fill is a quadcore.FillChoice, got {_shown(fill)}")
        if pattern is not None or rotation is not None or mirrored is not None or controls:
            raise InvalidSides("give the pattern, rotation, mirror and controls either as fill= or as "
                               "keywords, not both")
        pattern, rotation, mirrored, controls = fill.pattern, fill.rotation, fill.mirrored, dict(fill.controls)
    if check_selection(selection) == "quality":
        fill = _choose_quality(sides, pattern, rotation, mirrored, controls)
    else:
        fill = _default_fill(sides, pattern, rotation, mirrored, controls)
    chosen, s, rotation, mirrored = fill.pattern, fill.sides, fill.rotation, fill.mirrored
    name, resolved, params = chosen.name, fill.controls, fill.params
    plan, counts = chosen.plan(s, resolved, params)
    _check_size(sides, plan, counts)
    corners = plan.corners[shape.corner_source(rotation, mirrored)]
    fine = plan.realize(counts, shape.caller_polygon(rotation, mirrored), start=int(corners[0]), reverse=mirrored,
                        arcs=shape.caller_arcs(rotation, mirrored, plan.flat_sides))
    return QuadPatch(
        sides=sides,
        faces=fine.faces,
        uv=fine.uv,
        boundary=fine.boundary,
        corners=corners,
        pattern=name,
        params=params,
        controls=resolved,
        rotation=rotation,
        mirrored=bool(mirrored),
        irregular=_irregular_vertices(plan),
        pattern_sides=s,
    )


def _check_size(sides: tuple[int, ...], plan, counts: list[int]) -> None:
    """Refuse a patch above :data:`MAX_FACES` quads, before anything is built for it."""
    n_faces = plan.n_faces(counts)
    if n_faces > MAX_FACES:
        raise InvalidSides(
            f"sides {list(sides)} would make {n_faces:,} quads, more than the limit of {MAX_FACES:,} "
            "(quadcore.MAX_FACES); use fewer edges per side"
        )


def _signature(plan, counts: list[int], rotation: int, mirrored: bool) -> frozenset:
    """What an arrangement looks like in the caller's frame, to spot congruent twins."""
    shape = SHAPES[plan.n_sides]
    pos = plan.coarse_positions(counts, shape.caller_polygon(rotation, mirrored),
                                arcs=shape.caller_arcs(rotation, mirrored, plan.flat_sides))
    blocks = []
    for block, (u, v) in zip(plan.blocks, plan.block_chords):
        corners = tuple(sorted(tuple(np.round(pos[w], 9)) for w in block))
        blocks.append((corners, counts[u] * counts[v]))
    return frozenset(blocks)


def _fingerprint(patch: QuadPatch) -> tuple[int, int, int]:
    """The patch's quads as positions, the same whichever ids, face order and first corners built them.

    Each vertex position on a 2^-26 grid is hashed, each quad is the sum of
    its corners' hashes (whatever corner it starts at), and the patch the
    number of quads and two sums of the quads' hashes: different patches
    collide with a chance of about 2^-128.
    """
    # The layout lies within a few units of the origin: a position on the grid fits 31 bits a coordinate.
    grid = (np.rint(patch.uv * float(1 << 26)).astype(np.int64) + (1 << 30)).astype(np.uint64)
    vertex = _mix((grid[:, 0] << np.uint64(32)) | grid[:, 1])
    quad = _mix(vertex[patch.faces].sum(axis=1, dtype=np.uint64))
    again = _mix(quad ^ np.uint64(0x5851F42D4C957F2D))
    return patch.n_faces, int(quad.sum(dtype=np.uint64)), int(again.sum(dtype=np.uint64))


def _mix(x: np.ndarray) -> np.ndarray:
    """SplitMix64's finaliser: a 64-bit hash of each value (arithmetic modulo 2^64)."""
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def alternatives(sides: Sequence[int], *, all_controls: bool = False) -> Iterator[Alternative]:
    """Every way of filling the same sides, for an editor to step through.

    Parameters
    ----------
    sides : sequence of int
        As for :func:`quadrangulate`.
    all_controls : bool
        If false (default), one alternative per feasible pattern and
        orientation (rotation and mirror), with default controls; the
        controls of each can then be stepped through with
        :attr:`QuadPatch.control_ranges`. If true, also every control choice
        (this can be many: it is an iterator).

    Yields
    ------
    Alternative
        The paper's choice first. Ways that build the same patch (symmetric
        sides, or paddings laid out differently that end up as the same quads)
        are listed once, and ways that would make more than
        :data:`MAX_FACES` quads are left out.

    Raises
    ------
    InvalidSides
        As :func:`quadrangulate` does for these sides (the paper's choice
        above the face limit included).
    """
    sides = check_sides(sides)
    if not isinstance(all_controls, (bool, np.bool_)):
        raise InvalidSides(f"all_controls must be True or False, got {all_controls!r}")
    n = len(sides)
    seen: set[frozenset] = set()  # coarse layouts listed: the same one always builds the same patch
    built: set[tuple] = set()  # patches listed: different coarse layouts can build the same one
    order = [_choose(sides, None, None, None)]  # the paper's choice, without building it
    order += [
        (p.name, r, m)
        for r, m in SHAPES[n].symmetries
        for p in _family(n)
        if (p.name, r, m) != order[0] and p.feasible(_pattern_sides(sides, r, m))
    ]
    # Refused as quadrangulate would refuse them (the paper's choice, default controls, too large).
    name, r, m = order[0]
    s = _pattern_sides(sides, r, m)
    _check_size(sides, *PATTERNS[name].plan(s, PATTERNS[name].resolve_controls(s, {})))
    for name, r, m in order:
        pattern = PATTERNS[name]
        s = _pattern_sides(sides, r, m)
        choices = pattern.control_choices(s) if all_controls else [pattern.resolve_controls(s, {})]
        for controls in choices:
            plan, counts = pattern.plan(s, controls)
            if plan.n_faces(counts) > MAX_FACES:
                continue
            signature = _signature(plan, counts, r, m)
            if signature in seen:
                continue
            seen.add(signature)
            alternative = Alternative(sides, name, r, m, controls)
            fingerprint = _fingerprint(alternative.build())
            if fingerprint in built:
                continue
            built.add(fingerprint)
            yield alternative
