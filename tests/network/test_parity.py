"""Parity: odd patches and the minimal fix, checked by hand and by exhaustive search."""

import itertools

import numpy as np
import pytest

from quadcore import parity
from quadcore.parity import ParityError, minimal_parity_fix, odd_patches


def _is_even_after(patch_sides, counts, changed):
    new = {s: c + (1 if s in changed else 0) for s, c in counts.items()}
    return not odd_patches(patch_sides, new)


def _fewest_by_exhaustion(patch_sides, counts):
    sides = sorted({s for loop in patch_sides.values() for s in loop})
    for size in range(len(sides) + 1):
        for subset in itertools.combinations(sides, size):
            if _is_even_after(patch_sides, counts, set(subset)):
                return size
    return None


def test_even_network_needs_nothing():
    assert minimal_parity_fix({0: [0, 1, 2, 3]}, {0: 2, 1: 2, 2: 2, 3: 2}) == []


def test_single_odd_patch_changes_one_border_side():
    # One quad patch, total 7: any one of its (border) sides fixes it.
    fix = minimal_parity_fix({0: [0, 1, 2, 3]}, {0: 2, 1: 2, 2: 2, 3: 1})
    assert len(fix) == 1


def test_two_odd_neighbours_change_their_shared_side_only():
    # Patches 0 and 1 share side 3 and are both odd: changing side 3 alone
    # fixes both (a border side each would cost two).
    patches = {0: [0, 1, 2, 3], 1: [3, 4, 5, 6]}
    counts = {0: 2, 1: 2, 2: 2, 3: 3, 4: 2, 5: 2, 6: 2}
    assert odd_patches(patches, counts) == [0, 1]
    assert minimal_parity_fix(patches, counts) == [3]


def test_odd_patches_far_apart_inside_a_strip_use_the_border():
    # A strip of five patches 0-1-2-3-4 (shared sides 10..13), every patch
    # with two border sides.  Patches 0 and 4 are odd: the path between them
    # inside costs 4 changes, going out through the border costs 2.
    patches = {}
    counts = {}
    for p in range(5):
        left, right = 10 + p - 1, 10 + p
        loop = [100 + p, 200 + p]
        if p > 0:
            loop.append(left)
        else:
            loop.append(300)
        if p < 4:
            loop.append(right)
        else:
            loop.append(301)
        patches[p] = loop
    for s in {s for loop in patches.values() for s in loop}:
        counts[s] = 2
    counts[100] = 3
    counts[104] = 3
    fix = minimal_parity_fix(patches, counts)
    assert len(fix) == 2
    assert all(s >= 100 for s in fix)  # border sides, none of the shared ones
    assert _is_even_after(patches, counts, set(fix))


def test_closed_network_pairs_odd_patches_through_the_inside():
    # Four triangles closing a tetrahedron (no border).  Patches 0 and 3 are
    # odd; they share one side, so one change suffices.
    patches = {0: [0, 1, 2], 1: [0, 3, 4], 2: [1, 4, 5], 3: [2, 3, 5]}
    counts = {0: 2, 1: 2, 2: 3, 3: 2, 4: 2, 5: 2}
    assert odd_patches(patches, counts) == [0, 3]
    assert minimal_parity_fix(patches, counts) == [2]


def _random_network(rng, rows, columns):
    """A grid of quad patches with random counts (side ids by position)."""
    patches, counts = {}, {}
    for j in range(rows):
        for i in range(columns):
            loop = [("h", j, i), ("v", j, i + 1), ("h", j + 1, i), ("v", j, i)]
            patches[j * columns + i] = [hash(s) % 10**9 for s in loop]
    for loop in patches.values():
        for s in loop:
            counts.setdefault(s, int(rng.integers(1, 6)))
    return patches, counts


@pytest.mark.parametrize("seed", range(12))
def test_fix_is_minimal_against_exhaustive_search(seed):
    rng = np.random.default_rng(seed)
    patches, counts = _random_network(rng, 2, 2 + seed % 2)
    fix = minimal_parity_fix(patches, counts)
    assert _is_even_after(patches, counts, set(fix))
    assert len(fix) == _fewest_by_exhaustion(patches, counts)


@pytest.mark.parametrize("seed", range(4))
def test_matching_and_integer_program_agree(seed, monkeypatch):
    rng = np.random.default_rng(100 + seed)
    patches, counts = _random_network(rng, 4, 4)
    by_matching = minimal_parity_fix(patches, counts)
    monkeypatch.setattr(parity, "MAX_MATCHING_DP", 0)
    by_program = minimal_parity_fix(patches, counts)
    assert _is_even_after(patches, counts, set(by_matching))
    assert _is_even_after(patches, counts, set(by_program))
    assert len(by_matching) == len(by_program)


def test_a_side_with_three_patches_is_refused():
    with pytest.raises(ParityError, match="at most two"):
        minimal_parity_fix({0: [0, 1, 2], 1: [0, 3, 4], 2: [0, 5, 6]}, dict.fromkeys(range(7), 1))
