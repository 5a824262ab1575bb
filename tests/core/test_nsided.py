"""Two-, five- and six-sided patches: the facts' patterns, every small input, selection and controls.

The facts are ``/work/shared/patterns/nsided.md``: each pattern's side
equations and the irregular vertices it has once padded. Feasibility is
checked here against a brute force over the facts' own equations, not against
quadcore's solver.
"""

from __future__ import annotations

import functools
import itertools
import re
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadcore
from patch_checks import INTERIOR_IRREGULAR, assert_valid_patch, even_inputs, min_scaled_jacobian
from quadcore.patterns import PATTERNS
from quadcore.shapes import SHAPES

#: The side equations of the facts, as they are written there.
FACTS = {
    "digon-0": ["3 + 2p1 + y", "1 + 2p0 + y"],
    "digon-1": ["2 + 2p1 + x + y", "2 + 2p0 + x + y"],
    "pent-0": ["2+p1+p4", "1+p0+p2", "1+p1+p3", "1+p2+p4", "1+p0+p3"],
    "pent-1": ["2+p1+p4+q4+x", "1+p0+p2+x", "1+p1+p3", "1+p2+p4+q4", "1+p0+p3"],
    "pent-2": ["4+p1+p4+q1+q4+2x", "1+p0+p2+q0", "1+p1+p3+q1", "1+p2+p4+q4", "1+p0+p3+q0"],
    "pent-3": ["5+p1+p4+q1+q4+2x+y", "2+p0+p2+y", "1+p1+p3+q1", "1+p2+p4+q4", "1+p0+p3"],
    "hex-0": ["1+p1+p5+x", "1+p0+p2", "1+p1+p3", "1+p2+p4+x", "1+p3+p5", "1+p0+p4"],
    "hex-1": ["2+p1+p5+x+y", "2+p0+p2+x+z", "1+p1+p3+w", "1+p2+p4+y", "1+p3+p5+z", "1+p0+p4+w"],
    "hex-2": ["3+p1+p5+2x+y", "1+p0+p2+q0", "1+p1+p3+q3", "1+p2+p4+y", "1+p3+p5+q3", "1+p0+p4+q0"],
    "hex-3": ["4+p1+p5+2x+y+z", "2+p0+p2+y", "1+p1+p3+q3", "1+p2+p4+z", "1+p3+p5+q3", "1+p0+p4"],
}
NEW = list(FACTS)


def equation(text: str) -> tuple[int, dict[str, int]]:
    """``"4+p1+2x"`` as (4, {"p1": 1, "x": 2})."""
    constant, terms = 0, Counter()
    for term in text.replace(" ", "").split("+"):
        number, name = re.fullmatch(r"(\d*)([a-z]\w*)?", term).groups()
        if name:
            terms[name] += int(number or 1)
        else:
            constant += int(number)
    return constant, dict(terms)


def facts_sides(name: str, values: dict[str, int]) -> tuple[int, ...]:
    return tuple(c + sum(k * values[v] for v, k in terms.items()) for c, terms in map(equation, FACTS[name]))


def facts_variables(name: str) -> set[str]:
    return {v for text in FACTS[name] for v in equation(text)[1]}


# ---------------------------------------------------------------------------- the facts
@pytest.mark.parametrize("name", NEW)
def test_each_pattern_fills_the_sides_the_facts_give_its_parameters(name):
    pattern = PATTERNS[name]
    assert set(pattern.param_names) == facts_variables(name)
    rng = np.random.default_rng(7)
    for _ in range(12):
        values = {v: int(rng.integers(0, 4)) for v in facts_variables(name)}
        sides = facts_sides(name, values)
        controls = {k: values[k] for k in pattern.control_names}
        patch = quadcore.quadrangulate(sides, pattern=name, rotation=0, mirrored=False, **controls)
        assert patch.params == values, (name, sides)
        assert_valid_patch(patch, sides, default_controls=False)


@pytest.mark.parametrize("name", NEW)
def test_once_every_side_is_padded_the_irregular_vertices_are_the_facts(name):
    values = {v: 1 for v in facts_variables(name)}
    sides = facts_sides(name, values)
    patch = quadcore.quadrangulate(sides, pattern=name, rotation=0, mirrored=False,
                                   **{k: 1 for k in PATTERNS[name].control_names})
    assert all(v.location == "interior" for v in patch.irregular)
    assert Counter(v.valence for v in patch.irregular) == INTERIOR_IRREGULAR[name]


def _frames(sides):
    """Pattern-frame sides of every rotation and mirror, as the facts number sides."""
    n = len(sides)
    return {tuple(sides[(r - j) % n] if m else sides[(j + r) % n] for j in range(n))
            for r, m in itertools.product(range(n), (False, True))}


@functools.lru_cache(maxsize=None)
def _facts_system(name: str, largest: int):
    """The facts' equations of one pattern as matrices, and every loop choice up to ``largest``."""
    n = len(FACTS[name])
    loops = sorted(v for v in facts_variables(name) if not v.startswith(("p", "q")))
    constant = np.array([equation(text)[0] for text in FACTS[name]])
    strip = np.array([[equation(text)[1].get(f"p{j}", 0) for j in range(n)] for text in FACTS[name]], float)
    ends = np.array([[equation(text)[1].get(v, 0) for v in loops] for text in FACTS[name]]).reshape(n, -1)
    choices = list(itertools.product(range(largest + 1), repeat=len(loops)))
    grid = np.array(choices, dtype=np.int64).reshape(len(choices), len(loops))
    return constant, np.linalg.inv(strip), constant + grid @ ends.T


def fills_by_brute_force(name: str, sides) -> bool:
    """Whether the facts' equations have a whole, non-negative solution for these pattern-frame sides.

    Every loop value up to the longest side is tried; the paddings then follow
    from the side equations (the inner paddings q_i add to the sides as p_i
    does, so they are left at 0 here).
    """
    _, inverse, fixed = _facts_system(name, max(sides))
    paddings = (np.asarray(sides) - fixed) @ inverse.T  # (loop choices, sides)
    whole = np.abs(paddings - np.rint(paddings)) < 1e-9
    return bool(np.any(np.all(whole & (np.rint(paddings) >= 0), axis=1)))


# ---------------------------------------------------------------------------- every small input
def _boundary_irregular(patch) -> int:
    return sum(v.location != "interior" for v in patch.irregular)


#: The reference's own sweep and what it leaves on the boundary (facts): inputs with an irregular
#: vertex on the boundary, of all even inputs with every side in 1..top.
REFERENCE = {2: (16, 29, 127), 5: (6, 3325, 3888), 6: (5, 7301, 7813)}
#: Ours on the same sweep (the default selection): the same patterns, so the same irregular
#: vertices in all, but as few on the boundary as those patterns allow.
OURS = {2: 29, 5: 3195, 6: 6899}


@pytest.mark.parametrize("n, top", [(2, 16), (5, 7), (6, 6)])
def test_every_even_input_in_range_gives_a_valid_patch_with_fewer_boundary_irregulars_than_the_reference(n, top):
    # Every side 1..16 (two sides), 1..7 (five), 1..6 (six): a valid disk with the exact side
    # counts, no flipped or degenerate quad, the pattern's irregular vertices (assert_valid_patch).
    reference_top, reference_on_boundary, reference_inputs = REFERENCE[n]
    on_boundary = swept = 0
    for sides in even_inputs(n, top):
        if sides == (1, 1):
            with pytest.raises(quadcore.InvalidSides, match=r"no quad mesh fills sides \[1, 1\]"):
                quadcore.quadrangulate(sides)
            continue
        patch = quadcore.quadrangulate(sides)
        assert_valid_patch(patch, sides)
        if max(sides) <= reference_top:
            swept += 1
            on_boundary += _boundary_irregular(patch) > 0
    # On the reference's own sweep: fewer inputs with an irregular vertex on the boundary.
    assert swept == reference_inputs
    assert on_boundary == OURS[n] <= reference_on_boundary
    assert sum(OURS.values()) < sum(r for _, r, _ in REFERENCE.values())


@pytest.mark.parametrize("n, top", [(2, 16), (5, 5), (6, 4)])
def test_the_default_pattern_is_the_first_the_facts_equations_allow(n, top):
    # The reference's order (fewest irregular vertices first, first that fits wins), so the
    # default has as many irregular vertices as the reference's, never more.
    for sides in even_inputs(n, top):
        if sides == (1, 1):
            assert not any(fills_by_brute_force(name, f) for name in SHAPES[2].family for f in _frames(sides))
            continue
        first = next(name for name in SHAPES[n].family if any(fills_by_brute_force(name, f) for f in _frames(sides)))
        assert quadcore.quadrangulate(sides).pattern == first, sides


def _key(patch):
    flat = sum(v.location == "side" and v.valence == 2 for v in patch.irregular)
    return flat, _boundary_irregular(patch), len(patch.irregular)


def _best_key(sides, names):
    """The lowest (flat, boundary, irregular) over every orientation and control choice of these patterns."""
    best = None
    for frame in _frames(sides):
        for name in names:
            pattern = PATTERNS[name]
            for controls in pattern.control_choices(frame):
                irregular = pattern.plan(frame, controls)[0].irregular
                key = (sum(1 for _, valence, where in irregular if where == "side" and valence == 2),
                       sum(1 for *_, where in irregular if where != "interior"), len(irregular))
                best = key if best is None else min(best, key)
    return best


@pytest.mark.parametrize("n, top", [(2, 16), (5, 4), (6, 3)])
def test_defaults_and_quality_leave_the_fewest_boundary_irregulars_any_fill_allows(n, top):
    for sides in even_inputs(n, top):
        if sides == (1, 1):
            continue
        default = quadcore.quadrangulate(sides)
        assert _key(default) == _best_key(sides, [default.pattern]), sides
        quality = quadcore.quadrangulate(sides, selection="quality")
        assert _key(quality) == _best_key(sides, SHAPES[n].family), sides
        assert_valid_patch(quality, sides, default_controls=False)


def _shape(patch):
    q = patch.uv[patch.faces]
    lengths = np.sort(np.linalg.norm(q - np.roll(q, -1, axis=1), axis=-1).ravel())
    return patch.pattern, patch.n_faces, tuple(sorted((v.valence, v.location) for v in patch.irregular)), \
        tuple(np.round(lengths, 9))


@pytest.mark.parametrize("n, top", [(2, 12), (5, 4), (6, 3)])
@pytest.mark.parametrize("selection", ["paper", "quality"])
def test_every_rotation_and_mirror_gives_a_congruent_patch(n, top, selection):
    for sides in even_inputs(n, top):
        if sides == (1, 1):
            continue
        reference = _shape(quadcore.quadrangulate(sides, selection=selection))
        for r in range(n):
            rotated = sides[r:] + sides[:r]
            for moved in (rotated, rotated[::-1]):
                patch = quadcore.quadrangulate(moved, selection=selection)
                assert _shape(patch) == reference, (sides, moved)
                assert patch.sides == tuple(moved)


@st.composite
def lopsided_sides(draw, max_count=400):
    n = draw(st.sampled_from([2, 5, 6]))
    count = st.one_of(st.integers(1, 3), st.integers(1, max_count))
    sides = draw(st.lists(count, min_size=n, max_size=n))
    if sum(sides) % 2:
        i = draw(st.integers(0, n - 1))
        sides[i] += 1
    if sides == [1, 1]:
        sides = [3, 1]
    return sides


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(lopsided_sides(), st.sampled_from(["paper", "quality"]))
def test_large_and_lopsided_inputs_give_valid_patches(sides, selection):
    patch = quadcore.quadrangulate(sides, selection=selection)
    assert_valid_patch(patch, sides, default_controls=False)


# ---------------------------------------------------------------------------- the outline
def test_reference_shapes_are_regular_polygons_and_a_lens():
    for n in (5, 6):
        corners = quadcore.reference_polygon(n)
        sides = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
        assert np.allclose(sides, 1.0) and np.allclose(corners[:2], [[0, 0], [1, 0]])
        assert np.allclose(np.linalg.norm(corners - corners.mean(axis=0), axis=1), 1 / (2 * np.sin(np.pi / n)))
    assert np.allclose(quadcore.reference_polygon(2), [[0, 0], [1, 0]])
    # The lens: side 0 below the line between the tips, side 1 above, each on or within its arc.
    patch = quadcore.quadrangulate([40, 40])
    radius = 1 / np.sqrt(3)  # chord 1 at 60 degrees: 2 R sin 60 = 1
    for side, centre in ((0, [0.5, np.sqrt(3) / 6]), (1, [0.5, -np.sqrt(3) / 6])):
        run = patch.uv[patch.side_vertices(side)]
        assert (run[1:-1, 1] < 0).all() if side == 0 else (run[1:-1, 1] > 0).all()
        assert (np.linalg.norm(run - centre, axis=1) <= radius + 1e-9).all()
    assert min_scaled_jacobian(patch) > 0.3


def test_a_flat_vertex_bends_its_side_instead_of_a_straight_angle():
    # [3, 2, 1, 1, 1] has only pent-1 with its vertex V0 of valence 2 on side 0: on a straight side
    # its quad would have an angle of 180 degrees.
    patch = quadcore.quadrangulate([3, 2, 1, 1, 1])
    flat = [v for v in patch.irregular if v.location == "side" and v.valence == 2]
    assert patch.pattern == "pent-1" and len(flat) == 1
    assert min_scaled_jacobian(patch) > 0.2
    # The other sides stay on the regular pentagon.
    corners = quadcore.reference_polygon(5)
    side = next(i for i in range(5) if flat[0].vertex in patch.side_vertices(i))
    for i in set(range(5)) - {side}:
        a, b = corners[i], corners[(i + 1) % 5]
        run = patch.uv[patch.side_vertices(i)]
        assert np.abs((b - a)[0] * (run - a)[:, 1] - (b - a)[1] * (run - a)[:, 0]).max() < 1e-12


# ---------------------------------------------------------------------------- controls
@pytest.mark.parametrize("sides", [[12, 8], [9, 9], [10, 8, 6, 7, 9], [3, 9, 2, 2, 2], [14, 2, 2, 3, 1],
                                   [9, 3, 2, 5, 7, 4], [7, 6, 1, 2, 1, 1], [13, 2, 2, 1, 2, 2], [12, 9, 1, 2, 1, 1]])
def test_every_value_a_control_range_promises_builds(sides):
    for alternative in quadcore.alternatives(sides):
        patch = alternative.build()
        forced = dict(pattern=patch.pattern, rotation=patch.rotation, mirrored=patch.mirrored)
        steps = patch.control_steps
        for name, (lo, hi) in patch.control_ranges.items():
            for value in range(lo, hi + 1, steps[name]):
                varied = quadcore.quadrangulate(sides, **forced, **{**patch.controls, name: value})
                assert varied.controls[name] == value
                assert_valid_patch(varied, sides, default_controls=False)
            for outside in (lo - 1, hi + 1) if lo > 0 else (hi + 1,):
                with pytest.raises(quadcore.InvalidSides, match="out of range"):
                    quadcore.quadrangulate(sides, **forced, **{**patch.controls, name: outside})


def test_a_loop_held_at_a_value_its_parity_refuses_names_the_step():
    patch = quadcore.quadrangulate([12, 8])
    assert patch.pattern == "digon-0" and patch.control_steps == {"y": 2}
    lo, hi = patch.control_ranges["y"]
    with pytest.raises(quadcore.InvalidSides, match=f"{lo}..{hi} in steps of 2"):
        quadcore.quadrangulate([12, 8], pattern="digon-0", rotation=0, y=lo + 1)
    # Unforced, the same: the control steers the pattern the sides get, it does not pick another.
    with pytest.raises(quadcore.InvalidSides, match=f"{lo}..{hi} in steps of 2"):
        quadcore.quadrangulate([12, 8], y=lo + 1)


@pytest.mark.parametrize(
    "sides, controls, default, takers",
    [
        # digon-1 (43 quads) has a loop y that takes 2; digon-0's y only odd values here
        ([12, 8], {"y": 2}, "digon-0", "digon-1 takes y=2: pass pattern='digon-1'"),
        # pent-1 would put 3 irregular vertices where pent-0 has 1
        ([10, 8, 6, 7, 9], {"q4": 1}, "pent-0", "pent-1, pent-2 and pent-3 take q4=1: pass pattern='pent-1'"),
        ([9, 3, 2, 5, 7, 4], {"y": 1}, "hex-0", "hex-1 and hex-2 take y=1: pass pattern='hex-1'"),
        # the paper's shapes were refused already; now the message names who takes the control
        ([30, 20, 10], {"alpha": 1}, "tri-1", "tri-2 and tri-3 take alpha=1: pass pattern='tri-2'"),
    ],
)
def test_a_control_the_default_pattern_refuses_is_refused_not_a_silent_pattern_switch(sides, controls, default,
                                                                                        takers):
    with pytest.raises(quadcore.InvalidSides) as error:
        quadcore.quadrangulate(sides, **controls)
    message = str(error.value)
    assert message.startswith(default) and f"({default} is the pattern these sides get; {takers})" in message
    # What the message says to do builds, with the control held.
    name = takers.rsplit("'", 2)[1]
    patch = quadcore.quadrangulate(sides, pattern=name, **controls)
    assert patch.pattern == name and all(patch.controls[k] == v for k, v in controls.items())
    # A control the default pattern takes still only steers it.
    plain = quadcore.quadrangulate(sides)
    for key, value in plain.controls.items():
        assert quadcore.quadrangulate(sides, **{key: value}).pattern == plain.pattern


def test_controls_round_trip_and_move_irregular_vertices():
    patch = quadcore.quadrangulate([14, 2, 2, 3, 1])
    again = quadcore.quadrangulate(patch.sides, pattern=patch.pattern, rotation=patch.rotation,
                                   mirrored=patch.mirrored, **patch.controls)
    assert np.array_equal(again.faces, patch.faces) and np.allclose(again.uv, patch.uv)
    # Moving padding between a strip and its inner share keeps the counts and moves the vertices
    # (short of emptying the strip, which would put some of them on the side).
    hexagon = quadcore.quadrangulate([20, 6, 8, 8, 8, 6], pattern="hex-2")
    q = next(name for name in hexagon.controls if name.startswith("q"))
    lo, hi = hexagon.control_ranges[q]
    ends = [quadcore.quadrangulate(hexagon.sides, pattern="hex-2", rotation=hexagon.rotation,
                                   mirrored=hexagon.mirrored, **{**hexagon.controls, q: v}) for v in (lo, hi - 1)]
    for end in ends:
        assert_valid_patch(end, hexagon.sides, default_controls=False)  # the same side counts
    inner = [np.array(sorted(tuple(end.uv[v.vertex]) for v in end.irregular if v.location == "interior"))
             for end in ends]
    assert inner[0].shape == inner[1].shape and not np.allclose(inner[0], inner[1])


def test_alternatives_of_new_shapes_start_with_the_default_and_all_build():
    for sides in ([12, 8], [6, 1, 1, 1, 1], [9, 3, 2, 5, 7, 4]):
        found = list(quadcore.alternatives(sides))
        default = quadcore.quadrangulate(sides)
        assert (found[0].pattern, found[0].rotation, found[0].mirrored) == (default.pattern, default.rotation,
                                                                             default.mirrored)
        for alternative in found:
            assert_valid_patch(alternative.build(), sides, default_controls=False)


@pytest.mark.parametrize(
    "sides, controls, words",
    [
        ([12, 8], {"z": 1}, ["digon-0 has no control 'z'", "its controls are: y"]),
        ([12, 8], {"y": -1}, ["y=-1 is out of range"]),
        ([12, 8], {"pattern": "digon-0", "rotation": 0, "y": 11}, ["y=11 is out of range", "1..7 in steps of 2"]),
        ([12, 8], {"y": 1.0}, ["whole number"]),
        ([6, 1, 1, 1, 1], {"x": 5}, ["x=5 is out of range"]),
    ],
)
def test_bad_controls_of_new_shapes(sides, controls, words):
    with pytest.raises(quadcore.InvalidSides) as error:
        quadcore.quadrangulate(sides, **controls)
    for word in words:
        assert word in str(error.value)


@pytest.mark.parametrize("sides", [[10**7, 10**7], [10**6] * 5, [10**6] * 6])
@pytest.mark.parametrize("selection", ["paper", "quality"])
def test_a_patch_above_the_face_limit_is_refused_as_such(sides, selection):
    with pytest.raises(quadcore.InvalidSides, match=r"more than the limit .*MAX_FACES"):
        quadcore.quadrangulate(sides, selection=selection)
