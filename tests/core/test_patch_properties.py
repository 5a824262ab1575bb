"""Property tests: large and lopsided inputs, random controls, symmetry of the choice."""

from collections import Counter

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import quadcore
from patch_checks import assert_valid_patch, paper_pattern

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def even_sides(draw, max_count=300):
    n = draw(st.sampled_from([3, 4]))
    # Mix of small and large counts gives lopsided patches such as [297, 1, 2, 1].
    count = st.one_of(st.integers(1, 4), st.integers(1, max_count))
    sides = draw(st.lists(count, min_size=n, max_size=n))
    if sum(sides) % 2:
        i = draw(st.integers(0, n - 1))
        sides[i] += 1 if sides[i] < max_count else -1
    return sides


@SETTINGS
@given(even_sides())
def test_large_and_lopsided_inputs_give_valid_patches(sides):
    patch = quadcore.quadrangulate(sides)
    assert patch.pattern == paper_pattern(sides)
    assert_valid_patch(patch, sides)


@SETTINGS
@given(even_sides(max_count=120), st.data())
def test_random_valid_controls_give_valid_patches(sides, data):
    patch = quadcore.quadrangulate(sides)
    controls = {}
    # Draw controls one at a time: each range depends on the ones drawn before.
    for name in patch.controls:
        current = quadcore.quadrangulate(sides, **controls)
        lo, hi = current.control_ranges[name]
        controls[name] = data.draw(st.integers(lo, hi), label=name)
    varied = quadcore.quadrangulate(sides, **controls)
    assert varied.pattern == patch.pattern
    assert {k: varied.controls[k] for k in controls} == controls
    assert_valid_patch(varied, sides, default_controls=False)
    # Controls move irregular vertices; they never change how many there are.
    assert Counter(v.valence for v in varied.irregular if v.location == "interior") <= Counter(
        {3: 2, 5: 2}
    )
    assert len(varied.irregular) == len(patch.irregular)


@SETTINGS
@given(even_sides(max_count=60), st.integers(0, 3), st.booleans())
@example([1, 2, 2, 3], 0, True)  # B - T = R - L in two orientations: once chose differently
def test_every_rotation_and_mirror_gives_the_same_pattern(sides, shift, mirror):
    n = len(sides)
    moved = sides[shift % n :] + sides[: shift % n]
    if mirror:
        moved = moved[::-1]
    a, b = quadcore.quadrangulate(sides), quadcore.quadrangulate(moved)
    assert a.pattern == b.pattern
    assert a.n_faces == b.n_faces
    assert sorted((v.valence, v.location) for v in a.irregular) == sorted((v.valence, v.location) for v in b.irregular)
    assert_valid_patch(b, moved)


@SETTINGS
@given(even_sides(max_count=40))
def test_every_alternative_is_a_valid_patch_of_its_pattern(sides):
    seen = list(quadcore.alternatives(sides))
    assert seen[0].pattern == quadcore.quadrangulate(sides).pattern
    for alternative in seen:
        patch = alternative.build()
        assert patch.pattern == alternative.pattern
        assert (patch.rotation, patch.mirrored) == (alternative.rotation, alternative.mirrored)
        assert_valid_patch(patch, sides, default_controls=False)
