"""Controls move irregular vertices as the paper's Fig. 3 says; alternatives list every way."""

import numpy as np
import pytest

import quadcore
from patch_checks import assert_valid_patch, even_inputs


def _interior(patch, valence=None):
    return np.array(
        [patch.uv[v.vertex] for v in patch.irregular if v.location == "interior" and valence in (None, v.valence)]
    )


def test_padding_split_between_opposite_sides_moves_irregular_vertices_in_parallel():
    sides = [9, 7, 5, 5]  # rect 2 with pX = 4, pY = 4
    left = quadcore.quadrangulate(sides, pX_left=3)
    right = quadcore.quadrangulate(sides, pX_left=1)
    shift = _interior(left) - _interior(right)
    assert left.pattern == right.pattern == "rect-2"
    assert (shift[:, 0] > 0.05).all(), "more strips along L push the core towards R"
    low = quadcore.quadrangulate(sides, pY_bottom=1)
    high = quadcore.quadrangulate(sides, pY_bottom=3)
    assert ((_interior(high) - _interior(low))[:, 1] > 0.05).all()


def test_padding_in_the_middle_moves_the_valence_3_pair_apart():
    sides = [20, 3, 6, 3]  # rect 3 with pX = 5
    apart = _interior(quadcore.quadrangulate(sides, pX_middle=3, pX_left=1), valence=3)
    close = _interior(quadcore.quadrangulate(sides, pX_middle=0, pX_left=2), valence=3)
    assert np.linalg.norm(apart[0] - apart[1]) > 2 * np.linalg.norm(close[0] - close[1])


@pytest.mark.parametrize("sides, pattern", [([14, 4, 4], "tri-2"), ([14, 5, 3], "tri-3")])
def test_alpha_trades_bottom_padding_for_side_padding(sides, pattern):
    patch = quadcore.quadrangulate(sides)
    lo, hi = patch.control_ranges["alpha"]
    low, high = quadcore.quadrangulate(sides, alpha=lo), quadcore.quadrangulate(sides, alpha=hi)
    assert low.pattern == high.pattern == pattern
    assert high.params["pB"] - low.params["pB"] == hi - lo
    assert high.params["pR"] < low.params["pR"]
    assert_valid_patch(low, sides, default_controls=False)
    assert_valid_patch(high, sides, default_controls=False)


def test_defaults_keep_irregular_vertices_inside_when_one_strip_must_choose():
    # rect 1 has its valence-3 corner at T/L: a single pY strip goes along T, a single pX strip along L.
    patch = quadcore.quadrangulate([3, 3, 2, 2])
    assert patch.controls == {"pX_left": 1, "pY_bottom": 0}
    assert all(v.location == "interior" for v in patch.irregular)


def test_controls_round_trip_through_the_patch():
    patch = quadcore.quadrangulate([21, 6, 7, 4])
    again = quadcore.quadrangulate(
        patch.sides, pattern=patch.pattern, rotation=patch.rotation, mirrored=patch.mirrored, **patch.controls
    )
    assert np.array_equal(again.faces, patch.faces) and np.allclose(again.uv, patch.uv)


def test_forcing_a_pattern_the_rule_would_not_pick():
    # The paper picks tri 3 for [10, 5, 3]; patchgen would use its tri 2, which also fits R != L.
    assert quadcore.quadrangulate([10, 5, 3]).pattern == "tri-3"
    forced = quadcore.quadrangulate([10, 5, 3], pattern="tri-2")
    assert forced.pattern == "tri-2"
    assert_valid_patch(forced, [10, 5, 3], default_controls=False)


def test_alternatives_start_with_the_papers_choice_and_list_other_patterns_and_orientations():
    found = list(quadcore.alternatives([10, 5, 3]))
    assert (found[0].pattern, found[0].rotation, found[0].mirrored) == ("tri-3", 0, False)
    assert {"tri-2", "tri-3"} <= {a.pattern for a in found}
    for alternative in found:
        patch = alternative.build()
        assert_valid_patch(patch, [10, 5, 3], default_controls=False)


def test_alternatives_of_symmetric_sides_are_listed_once():
    assert len(list(quadcore.alternatives([2, 2, 2, 2]))) == 1
    assert len(list(quadcore.alternatives([3, 3, 3, 3]))) == 1
    # [4, 2, 2]: tri 1 and its mirror image are the same patch.
    mirrored = [a for a in quadcore.alternatives([4, 2, 2]) if a.pattern == "tri-1"]
    assert len(mirrored) == 1


def test_all_controls_enumerates_every_control_choice():
    sides = [12, 3, 4, 3]  # rect 3: pX = 3 shared by left/middle/right, pY = 2 by bottom/top
    choices = [a for a in quadcore.alternatives(sides, all_controls=True) if (a.pattern, a.rotation, a.mirrored) == ("rect-3", 0, False)]
    # (pX_left, pX_middle) with left + middle <= 3: 10 ways; pY_bottom 0..2: 3 ways.
    assert len(choices) == 30
    assert len({tuple(sorted(a.controls.items())) for a in choices}) == 30


@pytest.mark.parametrize("sides", [[3, 9, 5, 5], [5, 5, 9, 3], [12, 5, 4, 3], [3, 5, 12], [4, 2, 10]])
def test_caller_side_names_the_callers_side_of_each_pattern_side(sides):
    patch = quadcore.quadrangulate(sides)
    for j, count in enumerate(patch.pattern_sides):
        assert sides[patch.caller_side(j)] == count
    # The pattern's B is its longest side: that is where its edge flows start.
    assert sides[patch.caller_side(0)] == max(sides)


@pytest.mark.parametrize("n, largest", [(3, 10), (4, 6)], ids=["triangles", "rectangles"])
def test_control_ranges_are_exactly_what_builds_with_the_other_controls_held(n, largest):
    # What the editor's spinboxes are bounded by: every value in a range builds, and for the free
    # alpha (whose own range is wider than what held inner paddings allow) the first value past
    # either end is refused.
    for sides in map(list, even_inputs(n, largest)):
        for alternative in quadcore.alternatives(sides):
            patch = alternative.build()
            forced = dict(pattern=patch.pattern, rotation=patch.rotation, mirrored=patch.mirrored)
            for name, (lo, hi) in patch.control_ranges.items():
                for value in {lo, hi, (lo + hi) // 2}:
                    quadcore.quadrangulate(sides, **forced, **{**patch.controls, name: value})
                if name != "alpha":
                    continue
                paper_lo, paper_hi = quadcore.patterns.PATTERNS[patch.pattern].alpha_range(patch.pattern_sides)
                for outside in {lo - 1, hi + 1} & set(range(paper_lo, paper_hi + 1)):
                    with pytest.raises(quadcore.InvalidSides, match="out of range"):
                        quadcore.quadrangulate(sides, **forced, **{**patch.controls, "alpha": outside})


def test_all_controls_makes_each_choice_only_when_asked():
    import tracemalloc

    # About 180,000 (pX_left, pX_middle) pairs for this rect-3: an eager list of them is tens of MB.
    choices = quadcore.alternatives([1200, 10, 600, 10], all_controls=True)
    tracemalloc.start()
    try:
        first, second = next(choices), next(choices)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert (first.pattern, first.controls) == ("rect-3", {"pX_left": 0, "pX_middle": 0, "pY_bottom": 0})
    assert second.controls == {"pX_left": 0, "pX_middle": 0, "pY_bottom": 1}
    assert peak < 5_000_000, f"{peak / 1e6:.0f} MB to list the first two choices"


def test_alternatives_leave_out_ways_above_the_face_limit_and_refuse_as_quadrangulate_does(monkeypatch):
    sides = [25, 10, 7]  # the paper's tri-3 has 150 quads, a tri-2 alternative 152, another tri-3 124
    sizes = sorted(a.build().n_faces for a in quadcore.alternatives(sides))
    limit = quadcore.quadrangulate(sides).n_faces
    assert sizes[0] < limit < sizes[-1], sizes
    monkeypatch.setattr(quadcore.patch.quad_patch, "MAX_FACES", limit)
    assert sorted(a.build().n_faces for a in quadcore.alternatives(sides)) == [n for n in sizes if n <= limit]
    monkeypatch.setattr(quadcore.patch.quad_patch, "MAX_FACES", limit - 1)  # the paper's choice is too large
    with pytest.raises(quadcore.InvalidSides, match="MAX_FACES"):
        next(quadcore.alternatives(sides))
    monkeypatch.undo()
    with pytest.raises(quadcore.InvalidSides, match="MAX_FACES"):
        next(quadcore.alternatives([10**30, 2, 2, 2]))


def _quads_as_positions(patch) -> frozenset:
    """The patch as a set of quads, each the set of its corners' positions (ids and order left out)."""
    key = np.round(patch.uv, 8) + 0.0
    return frozenset(frozenset(map(tuple, key[face])) for face in patch.faces)


@pytest.mark.parametrize(
    "sides, all_controls",
    [
        ([1, 2, 3, 1, 3], False),  # pent-0 rotation 2 mirrored (p2=1, p4=1) and rotation 1 (p2=2) built alike
        ([4, 3, 4, 2, 3, 2], False),  # hex-2 mirrored and unmirrored
        ([1, 3, 1, 5], True),  # rect-2 rotation 3, pX_left 1 and 0 mirrored
        ([12, 3, 4, 3], True),
        ([6, 1, 1, 1, 1], False),
    ],
)
def test_alternatives_never_list_the_same_patch_twice(sides, all_controls):
    listed = [alternative.build() for alternative in quadcore.alternatives(sides, all_controls=all_controls)]
    shapes = [_quads_as_positions(patch) for patch in listed]
    assert len(set(shapes)) == len(shapes)
    # and nothing is lost: every fill of every pattern and orientation is one of them
    if not all_controls:
        for r, m in quadcore.SHAPES[len(sides)].symmetries:
            for name in quadcore.SHAPES[len(sides)].family:
                try:
                    patch = quadcore.quadrangulate(sides, pattern=name, rotation=r, mirrored=m)
                except quadcore.InvalidSides:
                    continue
                assert _quads_as_positions(patch) in shapes, (name, r, m)


def test_five_sided_alternatives_are_distinct_patches_over_a_sweep():
    # Before: 75 of the 1,562 five-sided inputs up to 5 listed a patch twice.
    for sides in even_inputs(5, 4):
        shapes = [_quads_as_positions(a.build()) for a in quadcore.alternatives(sides)]
        assert len(set(shapes)) == len(shapes), sides
