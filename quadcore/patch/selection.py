"""Quality-first choice of a fill: among every way of filling the sides, the one that looks best.

The paper's rule (Section 2.2) picks one pattern per input by the side
counts alone, and sometimes leaves a side vertex of valence 2 (a quad with a
straight angle) or an irregular vertex on the boundary where another fill of
the same sides puts every irregular vertex inside. ``selection="quality"``
ranks every fill (pattern, rotation, mirror and controls) by

1. the number of flat side vertices (valence 2 on a side),
2. the number of irregular vertices on the boundary,
3. the best layout: first the fewest irregular vertices in all (each one
   bends the edge flow), then the largest smallest scaled Jacobian of the
   planar layout's quads,

and then, for a deterministic choice that only depends on the sides up to
rotation and mirror, the pattern's place in its family and the larger
pattern-frame sides. (Ranking the scaled Jacobian before the number of
irregular vertices would trade tri-1's single valence-3 vertex for tri-3's
three in about one triangle in forty, for a median gain of 0.14 in the
smallest scaled Jacobian.)

The key is found cheaply: each feasible pattern and orientation is solved
with its default controls, since those already leave the fewest boundary
irregular vertices of any control choice (the defaults of
:meth:`quadcore.patterns.Pattern.resolve`: α in the middle of its range
maximises the smallest padding, and the strip shares are chosen for the
boundary; for the two-, five- and six-sided patterns the strips asked for are
searched best first, see :mod:`quadcore.nsided`; the tests check both against
every control choice). Patterns are tried fewest irregular vertices first,
and a pattern with more is only solved for a better boundary. The key is
read off the compiled plan.

The layout is then scored for the fills tied on the key, from the coarse
layout (:meth:`quadcore.fill.FillPlan.layout_qualities`, one batch per
plan), never by building a fine mesh. For a patch of at most
:data:`EVERY_CONTROL_UP_TO` boundary edges that is every control choice of
those fills with the same key, so the choice is the best of every fill (the
tests check it against building them all). A larger patch has too many
control choices to enumerate within the time budget (a 10k-quad rectangle has
some 10^4 to 10^6 per orientation), and its tied fills are scored with their
default controls only: its smallest scaled Jacobian can be below that of
another control choice (see the README for how often).

The default selection uses the same ranking for the shapes the paper does not
cover, among the orientations of the first pattern that fits, each with its
default controls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

from ..errors import InvalidSides

__all__ = ["SELECTIONS", "Fill", "check_selection", "best_fill"]

#: The selection rules :func:`quadcore.quadrangulate` knows.
SELECTIONS = ("paper", "quality")


def check_selection(selection) -> str:
    """Return ``selection`` if it names a rule, else raise :class:`InvalidSides`."""
    if not isinstance(selection, str) or selection not in SELECTIONS:
        raise InvalidSides(f"selection must be 'paper' or 'quality', got {selection!r}")
    return selection


@dataclass(frozen=True)
class Fill:
    """One fill of a patch: pattern, orientation, complete controls and the paper's parameters."""

    pattern: object  # quadcore.patterns.Pattern
    sides: tuple[int, ...]  # in the pattern's frame
    rotation: int
    mirrored: bool
    controls: dict[str, int]
    params: dict[str, int] | None  # None until solved (see best_fill)


#: Patches with at most this many boundary edges have every control choice of their best fills
#: scored by the quality-first choice; larger ones the default controls of each (see the module).
EVERY_CONTROL_UP_TO = 24


def best_fill(
    candidates: Iterable[tuple[object, tuple[int, ...], int, bool]],
    given: Mapping[str, int],
    shape,
    max_faces: int | None,
    every_control: bool = False,
) -> Fill | None:
    """The best-ranked fill among ``candidates``, or ``None`` if none can take ``given``.

    Parameters
    ----------
    candidates : iterable of (Pattern, tuple of int, int, bool)
        Pattern, pattern-frame sides, rotation and mirror of each way to try;
        infeasible ones are skipped, and of two with the same pattern and
        pattern-frame sides (congruent patches) the first is kept.
    given : mapping
        Controls the caller fixed; only patterns that have them, with the
        values in range, are candidates.
    shape : quadcore.shapes.Shape
        The patch's shape, in whose reference outline layouts are scored.
    max_faces : int or None
        Fills with more quads are left out (``None``: none is).
    every_control : bool
        Also score every other control choice of the fills tied on the
        boundary key, when the patch has at most :data:`EVERY_CONTROL_UP_TO`
        boundary edges.
    """
    groups: dict[object, list] = {}  # each pattern's candidates, scored together
    seen = set()
    for order, (pattern, sides, rotation, mirrored) in enumerate(candidates):
        if (pattern.name, sides) not in seen:
            seen.add((pattern.name, sides))
            groups.setdefault(pattern, []).append((order, sides, rotation, mirrored))
    scored = []
    best = None  # (boundary key, irregular vertices) of the best fill so far
    # Fewest irregular vertices first: a pattern with more only wins with a better boundary.
    for pattern, members in sorted(groups.items(), key=lambda item: (item[0].n_irregular, item[0].family_index)):
        if given and not set(given) <= set(pattern.control_names):
            continue
        bound = None if best is None else best[0] if pattern.n_irregular > best[1] else (*best[0][:1], best[0][1] + 1)
        try:
            results = pattern.best_fills([sides for _, sides, _, _ in members], given, bound)
        except InvalidSides:  # a given control no fill of this pattern takes
            continue
        for (order, sides, rotation, mirrored), result in zip(members, results):
            if result is None:
                continue
            controls, params = result
            plan, counts = pattern.plan(sides, controls, params)
            if max_faces is not None and plan.n_faces(counts) > max_faces:
                continue
            fill = Fill(pattern, sides, rotation, mirrored, controls, params)
            key = (*plan.boundary_key, len(plan.irregular))
            # Ranked by key, layout score, family, larger frame sides, orientation, then the
            # default controls before any other choice of the same fill.
            scored.append([key, 0.0, pattern.family_index, tuple(-x for x in sides), order, (), fill, plan, counts])
            if best is None or (plan.boundary_key, len(plan.irregular)) < best:
                best = (plan.boundary_key, len(plan.irregular))
    if not scored:
        return None
    best_key = min(entry[0] for entry in scored)
    tied = [entry for entry in scored if entry[0] == best_key]
    if every_control and sum(tied[0][6].sides) <= EVERY_CONTROL_UP_TO:
        tied += _other_control_choices(tied, given, max_faces)
    if len(tied) > 1:
        by_plan: dict[int, list] = {}
        for entry in tied:
            by_plan.setdefault(id(entry[7]), []).append(entry)
        for entries in by_plan.values():
            plan = entries[0][7]
            arcs = shape.caller_arcs(0, False, plan.flat_sides)
            scores = plan.layout_qualities([entry[8] for entry in entries], shape.corners, arcs)
            for entry, score in zip(entries, scores.tolist()):
                # Rounded: the same layout in two orientations differs in the last bits.
                entry[1] = -round(score, 9)
    fill = min(tied, key=lambda entry: entry[:6])[6]
    if fill.params is None:
        fill = Fill(fill.pattern, fill.sides, fill.rotation, fill.mirrored, fill.controls,
                    fill.pattern.params_of(fill.sides, fill.controls))
    return fill


def _other_control_choices(tied: list, given: Mapping[str, int], max_faces: int | None) -> list:
    """Entries for every control choice of the tied fills other than their defaults, with the same key.

    Every boundary key a control choice can reach, its defaults reach (see the
    module), so only the tied fills' choices can tie. Their parameters are
    left for the winner to solve (``params=None``).
    """
    found = []
    for key, _, family_index, frame, order, _, fill, _, _ in tied:
        pattern = fill.pattern
        for controls in pattern.control_choices(fill.sides):
            if controls == fill.controls or any(controls[name] != value for name, value in given.items()):
                continue
            plan, counts = pattern.plan(fill.sides, controls)
            if (*plan.boundary_key, len(plan.irregular)) != key:
                continue
            if max_faces is not None and plan.n_faces(counts) > max_faces:
                continue
            other = Fill(pattern, fill.sides, fill.rotation, fill.mirrored, controls, None)
            found.append([key, 0.0, family_index, frame, order, tuple(sorted(controls.items())), other, plan, counts])
    return found
