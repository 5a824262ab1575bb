"""``selection="quality"``: no flat side vertex and the fewest boundary irregular vertices whenever a fill allows it.

The brute force here tries every fill of the sides (every pattern, rotation,
mirror and control choice) on its coarse layout, where the irregular vertices
of the fine patch are (checked elsewhere: ``assert_valid_patch`` compares the
reported irregular vertices with the mesh's own valences).
"""

import itertools

import numpy as np
import pytest

import quadcore
from patch_checks import assert_valid_patch, even_inputs
from quadcore.patterns import PATTERNS
from quadcore.topology import signed_corner_areas


def boundary_key(irregular) -> tuple[int, int]:
    """(flat side vertices, irregular vertices on the boundary) of ``(vertex, valence, location)`` triples."""
    flat = sum(1 for _, valence, location in irregular if location == "side" and valence == 2)
    return flat, sum(1 for _, _, location in irregular if location != "interior")


def patch_key(patch) -> tuple[int, int]:
    return boundary_key([(v.vertex, v.valence, v.location) for v in patch.irregular])


def best_key_of_every_fill(sides) -> tuple[int, int]:
    """The lowest key over every pattern, orientation and control choice."""
    n = len(sides)
    best = None
    for r, mirrored in itertools.product(range(n), (False, True)):
        s = tuple(sides[(r - j) % n] if mirrored else sides[(j + r) % n] for j in range(n))
        for pattern in PATTERNS.values():
            if pattern.n_sides != n or not pattern.feasible(s):
                continue
            for controls in pattern.control_choices(s):
                key = boundary_key(pattern.plan(s, controls)[0].irregular)
                best = key if best is None else min(best, key)
    return best


def min_scaled_jacobian(patch) -> float:
    q = patch.uv[patch.faces]
    ahead = np.roll(q, -1, axis=1) - q
    behind = np.roll(q, 1, axis=1) - q
    lengths = np.linalg.norm(ahead, axis=-1) * np.linalg.norm(behind, axis=-1)
    return float((signed_corner_areas(patch.faces, patch.uv) / lengths).min())


# Every even input up to 8 edges a side (rectangles) and 12 (triangles), as the issue counted.
SWEEP = even_inputs(4, 8) + even_inputs(3, 12)


def test_quality_choice_is_as_good_as_the_best_fill_and_valid():
    paper_worse = flat_avoidable = 0
    for sides in SWEEP:
        best = best_key_of_every_fill(sides)
        patch = quadcore.quadrangulate(sides, selection="quality")
        assert patch_key(patch) == best, (sides, patch.pattern, patch.controls, patch.irregular)
        assert_valid_patch(patch, sides, default_controls=False)
        paper = patch_key(quadcore.quadrangulate(sides))
        paper_worse += paper > best
        flat_avoidable += paper[0] > 0 and best[0] == 0
    # What the paper's rule gives up on these inputs, and the quality choice wins back.
    assert (paper_worse, flat_avoidable) == (511, 431)


def test_the_issues_triangle_gets_every_irregular_vertex_inside():
    paper = quadcore.quadrangulate([30, 20, 10])
    quality = quadcore.quadrangulate([30, 20, 10], selection="quality")
    assert paper.pattern == "tri-1" and patch_key(paper) == (1, 1)
    assert min_scaled_jacobian(paper) < 1e-9, "a flat side vertex: a quad with a straight angle"
    assert quality.pattern in ("tri-2", "tri-3")
    assert all(v.location == "interior" for v in quality.irregular)
    assert min_scaled_jacobian(quality) > 0.6
    assert_valid_patch(quality, [30, 20, 10], default_controls=False)


def test_when_nothing_is_avoidable_the_quality_choice_is_the_papers_pattern():
    # One quad with a vertex in the middle of B is the only fill of [2, 1, 1].
    assert quadcore.quadrangulate([2, 1, 1], selection="quality").pattern == "tri-1"
    assert quadcore.quadrangulate([100, 100, 100, 100], selection="quality").pattern == "rect-0"


@pytest.mark.parametrize("n, largest", [(4, 7), (3, 10)], ids=["rectangles", "triangles"])
def test_no_listed_alternative_as_good_on_the_boundary_has_fewer_irregular_vertices_or_a_better_layout(n, largest):
    # The fill with the same boundary key is ranked by irregular vertices, then by the layout's
    # smallest scaled Jacobian; measured here on the built patches.
    for sides in even_inputs(n, largest):
        chosen = quadcore.quadrangulate(sides, selection="quality")
        rank = (len(chosen.irregular), -min_scaled_jacobian(chosen))
        for alternative in quadcore.alternatives(sides):
            other = alternative.build()
            if patch_key(other) == patch_key(chosen):
                assert rank <= (len(other.irregular), -min_scaled_jacobian(other) + 1e-9), (sides, alternative)


def test_the_coarse_layout_score_is_the_fine_layouts_smallest_scaled_jacobian():
    for sides in [[30, 20, 10], [10, 2, 2, 2], [13, 4, 4, 3], [9, 7, 5, 5], [10, 5, 3], [4, 1, 1], [21, 6, 7, 4]]:
        for alternative in quadcore.alternatives(sides, all_controls=True):
            patch = alternative.build()
            pattern = PATTERNS[patch.pattern]
            plan, counts = pattern.plan(patch.pattern_sides, patch.controls)
            score = plan.layout_quality(counts, quadcore.reference_polygon(len(sides)))
            assert score == pytest.approx(min_scaled_jacobian(patch), abs=1e-9), (sides, alternative)


@pytest.mark.parametrize("n, largest", [(4, 6), (3, 9)], ids=["rectangles", "triangles"])
def test_every_rotation_and_mirror_gets_a_congruent_quality_choice(n, largest):
    for sides in even_inputs(n, largest):
        reference = quadcore.quadrangulate(sides, selection="quality")
        shape = (reference.pattern, reference.n_faces, round(min_scaled_jacobian(reference), 9))
        for r in range(n):
            rotated = sides[r:] + sides[:r]
            for moved in (rotated, rotated[::-1]):
                patch = quadcore.quadrangulate(moved, selection="quality")
                assert (patch.pattern, patch.n_faces, round(min_scaled_jacobian(patch), 9)) == shape, (sides, moved)


def test_given_controls_narrow_the_quality_choice_to_fills_that_take_them():
    patch = quadcore.quadrangulate([12, 3, 4, 3], selection="quality", pX_middle=2)
    assert patch.controls["pX_middle"] == 2 and patch.pattern in ("rect-3", "rect-4")
    forced = quadcore.quadrangulate([30, 20, 10], selection="quality", pattern="tri-1")
    assert forced.pattern == "tri-1"
    with pytest.raises(quadcore.InvalidSides, match="no control 'beta'"):
        quadcore.quadrangulate([12, 3, 4, 3], selection="quality", beta=1)
    with pytest.raises(quadcore.InvalidSides, match="out of range"):
        quadcore.quadrangulate([12, 3, 4, 3], selection="quality", pX_middle=40)


def test_alternatives_still_start_with_the_papers_choice():
    first = next(quadcore.alternatives([30, 20, 10]))
    assert first.pattern == "tri-1"
    quality = quadcore.quadrangulate([30, 20, 10], selection="quality")
    assert (quality.pattern, quality.rotation, quality.mirrored) in {
        (a.pattern, a.rotation, a.mirrored) for a in quadcore.alternatives([30, 20, 10])
    }


@pytest.mark.parametrize("selection", ["best", "", None, 1, "Quality"])
def test_an_unknown_selection_is_refused(selection):
    with pytest.raises(quadcore.InvalidSides, match="selection must be 'paper' or 'quality'"):
        quadcore.quadrangulate([10, 2, 2, 2], selection=selection)


def test_large_inputs_keep_their_quality_choice_within_the_face_limit(monkeypatch):
    # The quality choice never builds a patch above the limit the paper's choice is refused at.
    monkeypatch.setattr(quadcore.patch.quad_patch, "MAX_FACES", 100)
    with pytest.raises(quadcore.InvalidSides, match="MAX_FACES"):
        quadcore.quadrangulate([100, 100, 100, 100], selection="quality")


def quality_rank(patch) -> tuple:
    """What selection="quality" minimises, measured on the built patch."""
    return patch_key(patch), len(patch.irregular), -round(min_scaled_jacobian(patch), 9)


@pytest.mark.parametrize("n, largest", [(2, 12), (3, 8), (4, 6), (5, 4), (6, 4)],
                         ids=["two", "three", "four", "five", "six"])
def test_small_patches_get_the_best_of_every_control_choice(n, largest):
    # Every input here has at most EVERY_CONTROL_UP_TO boundary edges; the brute force builds every
    # pattern, orientation and control choice. (Only the defaults were scored before: the review
    # found 165 of 500 triangles, 284 of 648 rectangles, 19 of 71 two-sided and 25 of 512
    # pentagons worse than some other control choice, by up to 0.175.)
    assert n * largest <= quadcore.selection.EVERY_CONTROL_UP_TO
    for sides in even_inputs(n, largest):
        if sides == (1, 1):
            continue
        chosen = quadcore.quadrangulate(sides, selection="quality")
        best = min(quality_rank(a.build()) for a in quadcore.alternatives(sides, all_controls=True))
        assert quality_rank(chosen) == best, (sides, chosen.pattern, chosen.rotation, chosen.controls)


def test_the_reviews_examples_get_their_better_control_choice():
    # [5, 7]: digon-0 with y=2 (0.850) beats digon-1 x=0, y=1 (0.795) at the same irregular counts.
    two = quadcore.quadrangulate([5, 7], selection="quality")
    assert (two.pattern, two.controls) == ("digon-0", {"y": 2})
    assert min_scaled_jacobian(two) == pytest.approx(0.850, abs=1e-3)
    # [1, 2, 1, 4]: rect-3 with the padding in the middle (0.447) instead of along L (0.343).
    four = quadcore.quadrangulate([1, 2, 1, 4], selection="quality")
    assert four.pattern == "rect-3" and four.controls["pX_middle"] == 1
    assert min_scaled_jacobian(four) == pytest.approx(0.447, abs=1e-3)
    # A given control still holds: the best choice among those that have it.
    held = quadcore.quadrangulate([5, 7], selection="quality", pattern="digon-0", y=0)
    assert held.controls == {"y": 0}
