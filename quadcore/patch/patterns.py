"""The seven patterns of Takayama et al. and the regular grid, as coarse layouts.

(The patterns for two, five and six sides are in :mod:`quadcore.nsided`;
:data:`PATTERNS` holds them all.)

Each pattern is the paper's "minimal instance" written as a few blocks, with
the count of every chord (see :mod:`quadcore.layout`) a linear function of the
parameters. Vertex names below: ``c0..c3`` are the corners (``c0`` between L
and B), ``b*`` lie on B, ``r*`` on R, ``v*`` and ``m`` are inner vertices.
Sides are counter-clockwise: B, R, T, L for rectangles and B, R, L for
triangles, in the frame of the pattern (the paper's "without loss of
generality" orientation: ``B - T >= R - L >= 0``, resp. ``B >= R >= L``).

Chord counts per pattern (before outer padding), with ``q*`` the inner
paddings that the paper lets the user move into the middle (Fig. 3, bottom):

========  ===================================================================
pattern   chords (where they start and end) and counts
========  ===================================================================
rect-0    B-T: ``1 + pX``; L-R: ``1 + pY`` (one block)
rect-1    B-R around the valence-3 vertex: ``1 + α``; B-T: 1; L-R: 1
rect-2    B-R: ``1 + α``; B-L across the diagonal: ``1 + β``; B-T: 1
rect-3    U-shaped B-B: ``1 + α``; B-T between the pair: ``1 + q``; L-R: 1
rect-4    U-shaped B-B: ``1 + β``; B-T: ``1 + q``; B-R above the right
          valence-3 vertex: ``1 + α``; L-R: 1
tri-1     B-R: 1; B-L: 1
tri-2     U-shaped B-B: ``1 + α``; B-R: ``1 + q2``; B-L: ``1 + q1``
tri-3     U-shaped B-B: ``1 + α``; B-R (upper R): ``1 + q2``; L-R (lower R): 1
========  ===================================================================

Outer padding strips are then laid along the sides, L first and B last (so B
strips are outermost and run the full width), each adding its count to the
two neighbouring sides. Summing chords and strips gives exactly the paper's
equations (1)-(28); :func:`Pattern.params` inverts them.

Pictures of every pattern as built here are in ``docs/patterns/`` (made by
``docs/make_pattern_pictures.py``), next to the equations they satisfy.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..errors import InvalidSides
from .fill import FillPlan
from .layout import CoarseLayout, chord_members

__all__ = ["Pattern", "PATTERNS", "select_pattern", "PATTERN_NAMES", "shown_number"]


@dataclass(frozen=True)
class _Part:
    """One share of a padding total: a strip along a side or an inner chord."""

    control: str | None  # None: the share that takes what the others leave
    side: int | None  # strip along this side ...
    inner: str | None = None  # ... or this inner chord of the core


@dataclass(frozen=True)
class _Axis:
    """A padding total of the paper (``pX``, ``pB``, ...) and how it is shared."""

    total: str
    parts: tuple[_Part, ...]

    @functools.cached_property
    def controls(self) -> tuple[str, ...]:
        """The named shares (all parts but the one that takes the rest)."""
        return tuple(p.control for p in self.parts if p.control)

    @functools.cached_property
    def named(self) -> tuple[tuple[int, str], ...]:
        """Index and control of each named share."""
        return tuple((i, p.control) for i, p in enumerate(self.parts) if p.control)


def _strip(side: int, control: str | None = None) -> _Part:
    return _Part(control=control, side=side)


def _inner(name: str, control: str) -> _Part:
    return _Part(control=control, side=None, inner=name)


class Pattern:
    """A topological pattern: feasibility, parameters, controls and layout.

    Subclasses give the paper's equations (``solve``) and the core layout
    (``core``); everything else (controls, defaults, padding) is shared.
    """

    name: str
    n_sides: int
    axes: tuple[_Axis, ...]
    #: sides in the order their padding strips are laid (innermost first)
    strip_order: tuple[int, ...]

    # -- the paper's equations -------------------------------------------
    def solve(self, sides: Sequence[int], alpha: int | None = None) -> dict[str, int] | None:
        """Parameters in paper notation, or ``None`` when some would be negative."""
        raise NotImplementedError

    #: the core's blocks and chords (set by each pattern)
    topology: "_PatternTables"

    def chord_counts(self, params: Mapping[str, int], inner: Mapping[str, int]) -> tuple[int, ...]:
        """Count of each core chord (in ``topology``'s order) before outer padding."""
        raise NotImplementedError

    def core(self, params: Mapping[str, int], inner: Mapping[str, int]) -> CoarseLayout:
        """The pattern's core layout before outer padding."""
        return self.topology.layout(self.n_sides, self.chord_counts(params, inner))

    def alpha_range(self, sides: Sequence[int]) -> tuple[int, int] | None:
        """Range of the free α (tri 2 and 3 only); ``None`` if α is not free."""
        return None

    # -- shared machinery --------------------------------------------------
    @property
    def control_names(self) -> tuple[str, ...]:
        names = ["alpha"] if self.has_free_alpha else []
        names += [name for axis in self.axes for name in axis.controls]
        return tuple(names)

    #: whether α is the user's to choose (tri 2 and 3)
    has_free_alpha: bool = False

    @functools.cached_property
    def n_irregular(self) -> int:
        """Irregular vertices of every fill of the pattern (padding moves them, never adds any)."""
        return len(self.topology.layout(self.n_sides, [1] * len(self.topology.chords)).irregular())

    @functools.cached_property
    def family_index(self) -> int:
        """Place among the patterns with as many sides (their order of fewest irregular vertices first)."""
        return [p.name for p in PATTERNS.values() if p.n_sides == self.n_sides].index(self.name)

    def feasible(self, sides: Sequence[int]) -> bool:
        """Whether some choice of controls realises these sides."""
        if self.has_free_alpha:
            return self.alpha_range(sides) is not None
        return self.solve(sides) is not None

    @functools.cached_property
    def _needs(self) -> list[frozenset[int]]:
        """Sides whose strips move each boundary irregular vertex of the core inside.

        A vertex inside side ``i`` goes inside with a strip along ``i``; a
        corner between sides ``i - 1`` and ``i`` needs strips along both.
        """
        zero = dict.fromkeys(_PARAMETERS, 0)
        core = self.core(zero, {})
        side_of = {}
        for side in range(self.n_sides):
            for v in core.side_vertices(side)[1:-1]:
                side_of[v] = side
        needs = []
        for v, _, location in core.irregular():
            if location == "corner":
                k = core.corners.index(v)
                needs.append(frozenset({(k - 1) % self.n_sides, k}))
            elif location == "side":
                needs.append(frozenset({side_of[v]}))
        return needs

    def best_fills(self, frames: Sequence[Sequence[int]], given: Mapping[str, int], worse_than=None) -> list:
        """Complete controls and parameters for each of several pattern-frame sides, ``None`` where
        the pattern cannot fill them with ``given`` held (see :func:`quadcore.selection.best_fill`;
        ``worse_than`` is for patterns that can tell a fill's boundary before solving for it)."""
        found = []
        for sides in frames:
            try:
                found.append(self.resolve(sides, given) if self.feasible(sides) else None)
            except InvalidSides:  # a given control out of range in this orientation
                found.append(None)
        return found

    def params_of(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, int]:
        """The paper's parameters that complete controls give for these (pattern-frame) sides."""
        return self.solve(sides, controls.get("alpha"))

    def resolve_controls(self, sides: Sequence[int], given: Mapping[str, int]) -> dict[str, int]:
        """Complete and check the controls for these (pattern-frame) sides (see :meth:`resolve`)."""
        return self.resolve(sides, given)[0]

    def resolve(self, sides: Sequence[int], given: Mapping[str, int]) -> tuple[dict[str, int], dict[str, int]]:
        """Complete and check the controls for these (pattern-frame) sides, and solve the paper's equations.

        Controls the caller gives are kept and checked against their range;
        the others get defaults that keep irregular vertices off the boundary
        whenever the counts allow it, and otherwise split padding evenly.

        Returns
        -------
        controls, params : dict, dict
            The complete controls, and the paper's parameters they give.

        Raises
        ------
        InvalidSides
            For an unknown control, a non-integer, or a value out of range
            (the message names the valid range).
        """
        if given:
            unknown = sorted(set(given) - set(self.control_names))
            if unknown:
                allowed = ", ".join(self.control_names) or "none"
                raise InvalidSides(
                    f"{self.name} has no control {', '.join(map(repr, unknown))}; its controls are: {allowed}"
                )
            for key, value in given.items():
                _check_integer(f"control {key!r}", value)
        resolved: dict[str, int] = {}
        if self.has_free_alpha:
            lo, hi = self.alpha_range(sides)
            alpha = given.get("alpha", (lo + hi) // 2)
            _check_range(self.name, "alpha", alpha, lo, hi)
            resolved["alpha"] = int(alpha)
        params = self.solve(sides, resolved.get("alpha"))
        assert params is not None, "alpha within its range always gives a solution"

        if not given and all(params[axis.total] >= len(axis.parts) for axis in self.axes):
            # What the search below gives when every share can be non-zero, without the search.
            best = [_first_balanced(params[axis.total], len(axis.parts)) for axis in self.axes]
        else:
            best = self._best_shares(params, given)
        for axis, share in zip(self.axes, best):
            for i, name in axis.named:
                resolved[name] = share[i]
        return resolved, params

    def _best_shares(self, params: Mapping[str, int], given: Mapping[str, int]) -> tuple[list[int], ...]:
        """Every axis's shares: the caller's kept (and checked), the others the best default.

        Each way of sharing the rest is scored by the boundary irregular
        vertices it leaves without a strip; the first with the lowest score wins.
        """
        choices_per_axis = []
        for axis in self.axes:
            total = params[axis.total]
            fixed = {i: int(given[p.control]) for i, p in enumerate(axis.parts) if p.control in given} if given else {}
            used = sum(fixed.values())
            for i, value in fixed.items():
                _check_range(self.name, axis.parts[i].control, value, 0, total - (used - value))
            free = [i for i in range(len(axis.parts)) if i not in fixed]
            if total - used >= len(free):
                # No free share is zero whichever parts get the extra edges: all score alike.
                options = [_first_balanced(total - used, len(free))]
            else:
                options = _balanced(total - used, len(free))
            choices = []
            for amounts in options:
                share = [0] * len(axis.parts)
                for i, value in fixed.items():
                    share[i] = value
                for i, value in zip(free, amounts):
                    share[i] = value
                choices.append(share)
            choices_per_axis.append(choices)

        best, best_score = None, None
        for combo in itertools.product(*choices_per_axis):
            strips = [0] * self.n_sides
            for axis, share in zip(self.axes, combo):
                for part, value in zip(axis.parts, share):
                    if part.side is not None:
                        strips[part.side] += value
            bare = {side for side, value in enumerate(strips) if value == 0}
            score = sum(1 for need in self._needs if need & bare)
            if best_score is None or score < best_score:
                best, best_score = combo, score
        return best

    def _shares(self, params: Mapping[str, int], controls: Mapping[str, int]):
        """Amounts per axis part: strip sizes per side and inner chord counts."""
        strips = [0] * self.n_sides
        inner: dict[str, int] = {}
        for axis in self.axes:
            rest = params[axis.total] - sum([controls[name] for name in axis.controls])
            for part in axis.parts:
                amount = controls[part.control] if part.control else rest
                if part.side is not None:
                    strips[part.side] += amount
                else:
                    inner[part.inner] = amount
        return strips, inner

    def control_steps(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, int]:
        """Step of each control within its range (1 here: every value in range builds)."""
        return dict.fromkeys(self.control_ranges(sides, controls), 1)

    def control_ranges(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, tuple[int, int]]:
        """Valid range of each control, the other controls held as they are."""
        ranges: dict[str, tuple[int, int]] = {}
        if self.has_free_alpha:
            ranges["alpha"] = self._alpha_range_holding(sides, controls)
        params = self.solve(sides, controls.get("alpha"))
        for axis in self.axes:
            for name in axis.controls:
                others = sum(controls[k] for k in axis.controls if k != name)
                ranges[name] = (0, params[axis.total] - others)
        return ranges

    def _alpha_range_holding(self, sides: Sequence[int], controls: Mapping[str, int]) -> tuple[int, int]:
        """The α values that keep every other control, held, within its range.

        Each axis total is affine in α (a padding grows or shrinks by one per
        step), so the α for which it still holds the controls named on it is
        an interval, found from the totals at the two ends of α's own range.
        """
        lo, hi = self.alpha_range(sides)
        if lo == hi:
            return lo, hi
        at_lo, at_hi = self.solve(sides, lo), self.solve(sides, hi)
        first, last = lo, hi
        for axis in self.axes:
            held = sum([controls[name] for name in axis.controls])
            slope, uneven = divmod(at_hi[axis.total] - at_lo[axis.total], hi - lo)
            assert not uneven, "axis totals are affine in alpha"
            spare = at_lo[axis.total] - held  # total minus held at alpha = lo
            if slope < 0:
                last = min(last, lo + spare // -slope)
            elif slope > 0 and spare < 0:
                first = max(first, lo + -(spare // slope))
        return first, last

    def control_choices(self, sides: Sequence[int]):
        """Every valid, complete set of controls for these (pattern-frame) sides.

        A generator that makes each choice only when asked for it: long sides
        have millions of choices.
        """
        span = self.alpha_range(sides) if self.has_free_alpha else None
        for alpha in range(span[0], span[1] + 1) if span else [None]:
            params = self.solve(sides, alpha)
            yield from self._axis_choices(params, 0, {} if alpha is None else {"alpha": alpha})

    def _axis_choices(self, params: Mapping[str, int], first_axis: int, chosen: dict[str, int]):
        """Controls of axes ``first_axis`` on, added to ``chosen``, lexicographically."""
        if first_axis == len(self.axes):
            yield dict(chosen)
            return
        axis = self.axes[first_axis]
        for amounts in _shares_within(params[axis.total], len(axis.controls)):
            yield from self._axis_choices(params, first_axis + 1, {**chosen, **dict(zip(axis.controls, amounts))})

    def plan(self, sides: Sequence[int], controls: Mapping[str, int],
             params: Mapping[str, int] | None = None) -> tuple[FillPlan, list[int]]:
        """The full layout (core plus padding strips), ready to build.

        Returns the compiled plan and the count of each of its chords. The
        plan depends only on which padding strips are present, so it is
        compiled once per pattern and strip set; the counts are the core's
        chords followed by one per present strip, innermost first.
        ``params`` are the paper's parameters for these sides and controls,
        when :meth:`resolve` has already solved for them.
        """
        if params is None:
            params = self.solve(sides, controls.get("alpha"))
        strips, inner = self._shares(params, controls)
        present = tuple(side for side in self.strip_order if strips[side] > 0)
        plan = self._plans.get(present)
        if plan is None:
            plan = self._plans[present] = self._compile(present)
        return plan, [*self.chord_counts(params, inner), *(strips[side] for side in present)]

    @functools.cached_property
    def _plans(self) -> dict[tuple[int, ...], FillPlan]:
        return {}

    def _compile(self, present: tuple[int, ...]) -> FillPlan:
        layout = self.topology.layout(self.n_sides, [1] * len(self.topology.chords))
        rungs = []
        for side in present:
            # The strip's first rung joins the side's first vertex to the strip's first new vertex.
            rungs.append((layout.side_vertices(side)[0], layout.n_vertices))
            layout = layout.with_strip(side, 1)
        core_edges = [members[0] for members in self.topology.chords]
        sizes = self._typical_core_counts() + [_TYPICAL_STRIP_COUNT] * len(rungs)
        return FillPlan(layout, chord_members(layout.faces, core_edges + rungs), sizes)

    def _typical_core_counts(self) -> list[int]:
        """Core chord counts the builder's runs are chosen for: long, but where the pattern fixes them."""
        some = self.chord_counts(dict.fromkeys(_PARAMETERS, 0), {})
        other = self.chord_counts(dict.fromkeys(_PARAMETERS, 1), dict.fromkeys(_INNER_CHORDS, 1))
        return [a if a == b else _TYPICAL_CORE_COUNT for a, b in zip(some, other)]


#: Chord counts the builder's runs are chosen for (they change speed, never the patch).
_TYPICAL_CORE_COUNT = 100
_TYPICAL_STRIP_COUNT = 10
_PARAMETERS = ("alpha", "beta", "pX", "pY", "pB", "pR", "pL")
_INNER_CHORDS = ("q", "q1", "q2")


def _shares_within(total: int, parts: int):
    """Every tuple of ``parts`` amounts >= 0 adding up to at most ``total``, lexicographically."""
    if parts == 0:
        yield ()
        return
    for first in range(total + 1):
        for rest in _shares_within(total - first, parts - 1):
            yield (first, *rest)


def _first_balanced(total: int, parts: int) -> list[int]:
    """The first of :func:`_balanced`'s ways: the extra edges go to the first parts."""
    base, extra = divmod(total, parts) if parts else (0, 0)
    return [base + (i < extra) for i in range(parts)]


def _balanced(total: int, parts: int):
    """Ways of sharing ``total`` among ``parts`` with shares differing by at most one."""
    if parts == 0:
        yield ()
        return
    base, extra = divmod(total, parts)
    for chosen in itertools.combinations(range(parts), extra):
        yield tuple(base + (i in chosen) for i in range(parts))


def shown_number(value: int) -> str:
    """A whole number for a message: as it is, or its magnitude when it is too long to read
    (Python refuses to print one of over 4,300 digits)."""
    if -(10**15) < value < 10**15:
        return str(value)
    size = abs(value)
    digits = int((size.bit_length() - 1) * 0.30102999566398) + 1  # at most one short
    digits += size >= 10**digits
    return f"a {'negative ' if value < 0 else ''}{digits}-digit number"


def _check_integer(what: str, value) -> None:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InvalidSides(f"{what} must be a whole number, got {value!r} ({type(value).__name__})")


def _check_range(pattern: str, name: str, value: int, lo: int, hi: int) -> None:
    if not lo <= value <= hi:
        raise InvalidSides(
            f"{pattern}: {name}={shown_number(value)} is out of range; valid values for these sides are {lo}..{hi}"
        )


# ---------------------------------------------------------------------------
# Rectangles. Sides (pattern frame): 0 = B, 1 = R, 2 = T, 3 = L.
_RECT_X = _Axis("pX", (_strip(3, "pX_left"), _strip(1)))
_RECT_X_SPLIT = _Axis("pX", (_strip(3, "pX_left"), _inner("q", "pX_middle"), _strip(1)))
_RECT_Y = _Axis("pY", (_strip(0, "pY_bottom"), _strip(2)))
_RECT_ORDER = (3, 2, 1, 0)


class _PatternTables:
    """A core's blocks, boundary, corners and one edge of each chord, by vertex name."""

    def __init__(self, names: str, faces: Sequence[str], boundary: str, corners: str, chord_edges) -> None:
        ids = {name: i for i, name in enumerate(names.split())}
        self.faces = [tuple(ids[v] for v in face.split()) for face in faces]
        self.boundary = [ids[v] for v in boundary.split()]
        self.corners = [ids[v] for v in corners.split()]
        self.chords = chord_members(self.faces, [(ids[a], ids[b]) for a, b in chord_edges])

    def layout(self, n_sides: int, counts: Sequence[int]) -> CoarseLayout:
        per_edge = {e: count for edges, count in zip(self.chords, counts) for e in edges}
        return CoarseLayout(n_sides, self.faces, self.boundary, self.corners, per_edge)


def _nonnegative(params: dict[str, int]) -> dict[str, int] | None:
    return params if all(v >= 0 for v in params.values()) else None


def _half(value: int) -> int | None:
    """``value / 2`` when it is a whole number, else ``None`` (odd total)."""
    return value // 2 if value % 2 == 0 else None


class RegularGrid(Pattern):
    name = "rect-0"
    n_sides = 4
    axes = ()
    strip_order = ()

    def solve(self, sides, alpha=None):
        b, r, t, l = sides
        if b != t or r != l:
            return None
        return {"pX": b - 1, "pY": r - 1}

    topology = _PatternTables(
        "c0 c1 c2 c3", ["c0 c1 c2 c3"], "c0 c1 c2 c3", "c0 c1 c2 c3",
        chord_edges=(("c0", "c1"), ("c1", "c2")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["pX"], 1 + params["pY"])


class RectPattern1(Pattern):
    name = "rect-1"
    n_sides = 4
    axes = (_RECT_X, _RECT_Y)
    strip_order = _RECT_ORDER

    def solve(self, sides, alpha=None):
        b, r, t, l = sides
        if b - t != r - l:
            return None
        return _nonnegative({"alpha": r - l - 1, "pX": t - 1, "pY": l - 1})

    topology = _PatternTables(
        "c0 b1 c1 r1 c2 c3 v",
        ["c0 b1 v c3", "b1 c1 r1 v", "v r1 c2 c3"],
        "c0 b1 c1 r1 c2 c3", "c0 c1 c2 c3",
        chord_edges=(("c0", "b1"), ("b1", "c1"), ("c3", "c0")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["alpha"], 1, 1)


class RectPattern2(Pattern):
    name = "rect-2"
    n_sides = 4
    axes = (_RECT_X, _RECT_Y)
    strip_order = _RECT_ORDER

    def solve(self, sides, alpha=None):
        b, r, t, l = sides
        a, be = _half(b - t + r - l - 2), _half(b - t - r + l - 2)
        if a is None or be is None:
            return None
        return _nonnegative({"alpha": a, "beta": be, "pX": t - 1, "pY": r - 1 - a})

    topology = _PatternTables(
        "c0 b1 b2 c1 c2 c3",
        ["c0 b1 c2 c3", "b1 b2 c1 c2"],
        "c0 b1 b2 c1 c2 c3", "c0 c1 c2 c3",
        chord_edges=(("c0", "b1"), ("b1", "b2"), ("b2", "c1")),
    )

    def chord_counts(self, params, inner):
        return (1, 1 + params["alpha"], 1 + params["beta"])


class RectPattern3(Pattern):
    name = "rect-3"
    n_sides = 4
    axes = (_RECT_X_SPLIT, _RECT_Y)
    strip_order = _RECT_ORDER

    def solve(self, sides, alpha=None):
        b, r, t, l = sides
        a = _half(b - t - 2)
        if r != l or a is None:
            return None
        return _nonnegative({"alpha": a, "pX": t - 1, "pY": r - 1})

    topology = _PatternTables(
        "c0 b1 b2 c1 c2 c3 v1 v2",
        ["c0 b1 v1 c3", "b1 b2 v2 v1", "b2 c1 c2 v2", "v1 v2 c2 c3"],
        "c0 b1 b2 c1 c2 c3", "c0 c1 c2 c3",
        chord_edges=(("c0", "b1"), ("b1", "b2"), ("c3", "c0")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["alpha"], 1 + inner.get("q", 0), 1)


class RectPattern4(Pattern):
    name = "rect-4"
    n_sides = 4
    axes = (_RECT_X_SPLIT, _RECT_Y)
    strip_order = _RECT_ORDER

    def solve(self, sides, alpha=None):
        b, r, t, l = sides
        a = r - l - 1
        be = _half(b - t - 3 - a)
        if be is None:
            return None
        return _nonnegative({"alpha": a, "beta": be, "pX": t - 1, "pY": l - 1})

    topology = _PatternTables(
        "c0 b1 b2 b3 c1 r1 c2 c3 v1 v2 m",
        ["c0 b1 v1 c3", "c3 v1 m c2", "c2 m v2 r1", "r1 v2 b3 c1", "b1 b2 m v1", "b2 b3 v2 m"],
        "c0 b1 b2 b3 c1 r1 c2 c3", "c0 c1 c2 c3",
        chord_edges=(("c0", "b1"), ("b1", "b2"), ("b2", "b3"), ("c3", "c0")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["beta"], 1 + inner.get("q", 0), 1 + params["alpha"], 1)


# ---------------------------------------------------------------------------
# Triangles. Sides (pattern frame): 0 = B, 1 = R, 2 = L; corner c2 is the apex.
_TRI_ORDER = (2, 1, 0)


class TriPattern1(Pattern):
    name = "tri-1"
    n_sides = 3
    axes = (_Axis("pB", (_strip(0),)), _Axis("pR", (_strip(1),)), _Axis("pL", (_strip(2),)))
    strip_order = _TRI_ORDER

    def solve(self, sides, alpha=None):
        b, r, l = sides
        pb, pr, pl = _half(r + l - b), _half(b + l - r - 2), _half(b + r - l - 2)
        if pb is None:
            return None
        return _nonnegative({"pB": pb, "pR": pr, "pL": pl})

    topology = _PatternTables(
        "c0 b1 c1 c2", ["c0 b1 c1 c2"], "c0 b1 c1 c2", "c0 c1 c2",
        chord_edges=(("c0", "b1"), ("b1", "c1")),
    )

    def chord_counts(self, params, inner):
        return (1, 1)


class _TriWithFreeAlpha(Pattern):
    """Tri patterns 2 and 3: α is chosen by the user within a range."""

    n_sides = 3
    strip_order = _TRI_ORDER

    has_free_alpha = True

    def _pads(self, sides, alpha):
        raise NotImplementedError

    def solve(self, sides, alpha=None):
        if alpha is None:
            span = self.alpha_range(sides)
            if span is None:
                return None
            alpha = (span[0] + span[1]) // 2
        pads = self._pads(sides, alpha)
        if pads is None:
            return None
        return _nonnegative({"alpha": alpha, **pads})

    def alpha_range(self, sides):
        b, r, l = sides
        if (b + r + l) % 2:
            return None
        lower, upper = self._alpha_bounds(sides)
        lo = max(lower, 0)
        return (lo, upper) if lo <= upper else None


class TriPattern2(_TriWithFreeAlpha):
    name = "tri-2"
    axes = (
        _Axis("pB", (_strip(0),)),
        _Axis("pR", (_inner("q1", "pR_inner"), _strip(1))),
        _Axis("pL", (_inner("q2", "pL_inner"), _strip(2))),
    )

    def _alpha_bounds(self, sides):
        b, r, l = sides
        # pB >= 0 gives the lower bound, pR >= 0 and pL >= 0 the upper one.
        return -((r + l - b + 2) // 2), (b - 4 - abs(r - l)) // 2

    def _pads(self, sides, alpha):
        b, r, l = sides
        pb, pr, pl = _half(r + l - b + 2 + 2 * alpha), _half(b + l - r - 4 - 2 * alpha), _half(b + r - l - 4 - 2 * alpha)
        if pb is None:
            return None
        return {"pB": pb, "pR": pr, "pL": pl}

    topology = _PatternTables(
        "c0 b1 b2 b3 c1 c2 v",
        ["c0 b1 v c2", "b1 b2 b3 v", "b3 c1 c2 v"],
        "c0 b1 b2 b3 c1 c2", "c0 c1 c2",
        chord_edges=(("c0", "b1"), ("b1", "b2"), ("b2", "b3")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["alpha"], 1 + inner.get("q2", 0), 1 + inner.get("q1", 0))


class TriPattern3(_TriWithFreeAlpha):
    name = "tri-3"
    axes = (
        _Axis("pB", (_strip(0),)),
        _Axis("pR", (_strip(1),)),
        _Axis("pL", (_inner("q2", "pL_inner"), _strip(2))),
    )

    def _alpha_bounds(self, sides):
        b, r, l = sides
        # pB >= 0 gives the lower bound; pR >= 0 and pL >= 0 the upper ones.
        return -((r + l - b) // 2), min(b + l - r - 2, b + r - l - 4) // 2

    def _pads(self, sides, alpha):
        b, r, l = sides
        pb, pr, pl = _half(r + l - b + 2 * alpha), _half(b + l - r - 2 - 2 * alpha), _half(b + r - l - 4 - 2 * alpha)
        if pb is None:
            return None
        return {"pB": pb, "pR": pr, "pL": pl}

    topology = _PatternTables(
        "c0 b1 b2 c1 r1 c2 v1 v2",
        ["c0 b1 v1 c2", "b1 b2 v2 v1", "c2 v1 v2 r1", "r1 v2 b2 c1"],
        "c0 b1 b2 c1 r1 c2", "c0 c1 c2",
        chord_edges=(("c0", "b1"), ("b1", "b2"), ("c2", "c0")),
    )

    def chord_counts(self, params, inner):
        return (1 + params["alpha"], 1 + inner.get("q2", 0), 1)


# The two-, five- and six-sided patterns are data for the same machinery (imported here, at the
# end, because they build on the classes above).
from .nsided import NSIDED_PATTERNS  # noqa: E402

PATTERNS: dict[str, Pattern] = {
    p.name: p
    for p in (
        RegularGrid(), RectPattern1(), RectPattern2(), RectPattern3(), RectPattern4(),
        TriPattern1(), TriPattern2(), TriPattern3(), *NSIDED_PATTERNS,
    )
}
PATTERN_NAMES = tuple(PATTERNS)


def select_pattern(sides: Sequence[int]) -> str:
    """The paper's choice (Section 2.2) for sides already in pattern order.

    ``sides`` must satisfy ``B - T >= R - L >= 0`` (rectangles) or
    ``B >= R >= L`` (triangles).
    """
    if len(sides) == 4:
        b, r, t, l = sides
        dx, dy = b - t, r - l
        if dx == dy:
            return "rect-0" if dx == 0 else "rect-1"
        if b <= r + t + l:
            return "rect-2"
        return "rect-3" if dy == 0 else "rect-4"
    b, r, l = sides
    if b <= r + l:
        return "tri-1"
    return "tri-2" if r == l else "tri-3"
