"""Every even-total input in the issue's ranges gives a valid patch of the paper's pattern."""

import collections
import itertools

import numpy as np
import pytest

import quadcore
from patch_checks import assert_valid_patch, even_inputs, paper_pattern


# Rectangles with every side in 1..12 and triangles with every side in 1..20,
# split by the first side so that a failure names a small slice.
SWEEPS = [(4, 12, first) for first in range(1, 13)] + [(3, 20, first) for first in range(1, 21)]


@pytest.mark.parametrize("n, top, first", SWEEPS, ids=[f"{n}-sides-first-{f}" for n, _, f in SWEEPS])
def test_every_even_input_in_range(n, top, first):
    for rest in itertools.product(range(1, top + 1), repeat=n - 1):
        sides = (first, *rest)
        if sum(sides) % 2:
            continue
        patch = quadcore.quadrangulate(sides)
        assert patch.pattern == paper_pattern(sides), sides
        assert_valid_patch(patch, sides)


def test_pattern_frequencies_match_the_atlas_sweep():
    """The pattern atlas counted the paper's choice over the same ranges."""
    rect = collections.Counter(quadcore.quadrangulate(s).pattern for s in even_inputs(4, 12))
    assert rect == {"rect-0": 144, "rect-1": 2024, "rect-2": 7400, "rect-3": 160, "rect-4": 640}
    tri = collections.Counter(quadcore.quadrangulate(s).pattern for s in even_inputs(3, 20))
    assert tri == {"tri-1": 2425, "tri-2": 135, "tri-3": 1440}


@pytest.mark.parametrize(
    "sides, pattern, params, n_faces",
    [
        # Instances of the pattern atlas: side counts, the paper's parameters and face counts.
        ((5, 3, 5, 3), "rect-0", {"pX": 4, "pY": 2}, 15),
        ((2, 2, 1, 1), "rect-1", {"alpha": 0, "pX": 0, "pY": 0}, 3),
        ((4, 4, 3, 3), "rect-1", {"alpha": 0, "pX": 2, "pY": 2}, 13),
        ((5, 5, 1, 1), "rect-1", {"alpha": 3, "pX": 0, "pY": 0}, 9),
        ((3, 1, 1, 1), "rect-2", {"alpha": 0, "beta": 0, "pX": 0, "pY": 0}, 2),
        ((5, 3, 3, 3), "rect-2", {"alpha": 0, "beta": 0, "pX": 2, "pY": 2}, 12),
        ((8, 4, 1, 3), "rect-2", {"alpha": 3, "beta": 2, "pX": 0, "pY": 0}, 15),
        ((5, 1, 1, 1), "rect-3", {"alpha": 1, "pX": 0, "pY": 0}, 7),
        ((12, 3, 4, 3), "rect-3", {"alpha": 3, "pX": 3, "pY": 2}, 36),
        ((9, 2, 1, 2), "rect-3", {"alpha": 3, "pX": 0, "pY": 1}, 22),
        ((6, 2, 1, 1), "rect-4", {"alpha": 0, "beta": 1, "pX": 0, "pY": 0}, 10),
        ((13, 4, 4, 3), "rect-4", {"alpha": 0, "beta": 3, "pX": 3, "pY": 2}, 43),
        ((11, 5, 1, 1), "rect-4", {"alpha": 3, "beta": 2, "pX": 0, "pY": 0}, 26),
        ((2, 1, 1), "tri-1", {"pB": 0, "pR": 0, "pL": 0}, 1),
        ((5, 4, 3), "tri-1", {"pB": 1, "pR": 1, "pL": 2}, 11),
        ((7, 6, 5), "tri-1", {"pB": 2, "pR": 2, "pL": 3}, 26),
        ((4, 1, 1), "tri-2", {"alpha": 0, "pB": 0, "pR": 0, "pL": 0}, 3),
        ((5, 2, 1), "tri-3", {"alpha": 1, "pB": 0, "pR": 0, "pL": 0}, 7),
    ],
)
def test_atlas_instances(sides, pattern, params, n_faces):
    patch = quadcore.quadrangulate(sides)
    assert (patch.pattern, patch.params, patch.n_faces) == (pattern, params, n_faces)


@pytest.mark.parametrize(
    "sides, alpha, params, n_faces",
    [
        ((10, 4, 4), 1, {"alpha": 1, "pB": 1, "pR": 2, "pL": 2}, 27),
        ((10, 2, 2), 3, {"alpha": 3, "pB": 1, "pR": 0, "pL": 0}, 19),
        ((10, 5, 3), 2, {"alpha": 2, "pB": 1, "pR": 1, "pL": 2}, 29),
        ((9, 3, 2), 3, {"alpha": 3, "pB": 1, "pR": 0, "pL": 0}, 22),
    ],
)
def test_atlas_instances_with_chosen_alpha(sides, alpha, params, n_faces):
    patch = quadcore.quadrangulate(sides, alpha=alpha)
    assert (patch.params, patch.n_faces) == (params, n_faces)
    assert_valid_patch(patch, sides, default_controls=False)


def test_the_papers_example_in_every_rotation():
    """One side 10 and the others 2: where Nasri et al. fail (paper, Section 1)."""
    for n in (3, 4):
        base = [10] + [2] * (n - 1)
        results = set()
        for r in range(n):
            sides = base[r:] + base[:r]
            patch = quadcore.quadrangulate(sides)
            assert_valid_patch(patch, sides)
            assert patch.sides[r and n - r] == 10
            results.add((patch.pattern, patch.n_faces, tuple(sorted(v.valence for v in patch.irregular))))
        assert len(results) == 1, results
    assert quadcore.quadrangulate([10, 2, 2, 2]).pattern == "rect-3"
    assert quadcore.quadrangulate([10, 2, 2]).pattern == "tri-2"


def _shape(patch):
    """What a rotated or mirrored copy of a patch has in common with it."""
    lengths = np.sort(np.linalg.norm(patch.uv[patch.faces] - patch.uv[np.roll(patch.faces, -1, 1)], axis=-1).ravel())
    irregular = sorted((v.valence, v.location) for v in patch.irregular)
    return patch.pattern, patch.n_faces, tuple(irregular), tuple(np.round(lengths, 9))


@pytest.mark.parametrize("n, top", [(4, 7), (3, 11)])
def test_every_rotation_and_mirror_gives_a_congruent_patch(n, top):
    """A rotated or mirrored input gives the same patch, moved: same quads, same edge lengths."""
    for sides in itertools.product(range(1, top), repeat=n):
        if sum(sides) % 2:
            continue
        reference = _shape(quadcore.quadrangulate(sides))
        for r in range(n):
            rotated = sides[r:] + sides[:r]
            for moved in (rotated, rotated[::-1]):
                assert _shape(quadcore.quadrangulate(moved)) == reference, (sides, moved)
