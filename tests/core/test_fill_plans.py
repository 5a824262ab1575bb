"""The compiled builder against a plain per-block fill, for every plan.

:class:`quadcore.fill.FillPlan` numbers vertices run by run, writes faces as
affine ids plus a scatter of border ids, and lays out each run row between its
two border ends.
This test rebuilds the same patch the obvious way, one bilinear grid per
coarse block, and checks that both give the same quads at the same places,
for every pattern and every combination of padding strips, with lopsided
counts, mirrored or not.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import quadcore
from patch_checks import assert_valid_patch
from quadcore import reference_polygon
from quadcore.patterns import PATTERNS
from quadcore.shapes import SHAPES


def _outline(pattern, plan):
    """The reference polygon and side arcs a patch of this plan is laid out in (pattern frame)."""
    shape = SHAPES[pattern.n_sides]
    return shape.corners, shape.caller_arcs(0, False, plan.flat_sides)


def _plans():
    for name, pattern in PATTERNS.items():
        order = pattern.strip_order
        # Every combination of strips up to four sides; beyond, none, one, all but one and all
        # (64 combinations of a hexagon's strips would add seconds, not cases the builder treats apart).
        sizes = range(len(order) + 1) if len(order) <= 4 else (0, 1, len(order) - 1, len(order))
        for k in sizes:
            for present in itertools.combinations(order, k):
                yield name, tuple(side for side in order if side in present)


def _quads_per_block(plan, counts, pos) -> np.ndarray:
    """``(F, 4, 2)`` corner points of every quad of a per-block bilinear fill."""
    chord = {tuple(e): c for e, c in zip(plan.edges.tolist(), plan.edge_chords.tolist())}
    quads = []
    for a, b, c, d in plan.blocks:
        nu, nv = counts[chord[tuple(sorted((a, b)))]], counts[chord[tuple(sorted((b, c)))]]
        s = np.arange(nu + 1)[:, None, None] / nu
        t = np.arange(nv + 1)[None, :, None] / nv
        grid = (1 - s) * (1 - t) * pos[a] + s * (1 - t) * pos[b] + s * t * pos[c] + (1 - s) * t * pos[d]
        for i in range(nu):
            for j in range(nv):
                quads.append((grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]))
    return np.array(quads).reshape(-1, 4, 2)


def assert_same_quads(built: np.ndarray, expected: np.ndarray, tol: float = 1e-9) -> None:
    """The same quads at the same places, up to rounding: matched by centroid, then corner by corner."""
    assert built.shape == expected.shape
    distance, match = cKDTree(expected.mean(axis=1)).query(built.mean(axis=1))
    assert distance.max() < tol, "some built quad is not where the per-block fill has one"
    assert np.unique(match).size == match.size, "two built quads land on the same expected quad"
    gaps = np.linalg.norm(built[:, :, None, :] - expected[match][:, None, :, :], axis=-1)
    assert gaps.min(axis=2).max() < tol, "a matched quad has a corner elsewhere"


@pytest.mark.parametrize("name, present", list(_plans()))
@pytest.mark.parametrize("reverse", [False, True])
def test_plan_builds_what_a_per_block_fill_builds(name, present, reverse):
    pattern = PATTERNS[name]
    plan = pattern._compile(present)
    counts = [2 + (5 * k) % 7 for k in range(plan.n_chords)]  # lopsided: 2, 7, 5, 3, 8, ...
    polygon, arcs = _outline(pattern, plan)
    mesh = plan.realize(counts, polygon, start=int(plan.corners[0]), reverse=reverse, arcs=arcs)

    assert mesh.faces.shape == (plan.n_faces(counts), 4)
    assert np.unique(mesh.faces).size == mesh.uv.shape[0], "every vertex is used by some face"
    coarse = plan.coarse_positions(counts, polygon, arcs=arcs)
    assert_same_quads(mesh.uv[mesh.faces], _quads_per_block(plan, counts, coarse))
    # Coarse vertices keep their ids (irregular vertices are named by them).
    assert np.allclose(mesh.uv[: plan.n_coarse], coarse)


@pytest.mark.parametrize("name", ["rect-0", "rect-4"])
def test_patches_larger_than_the_stored_row_index_build_what_a_per_block_fill_builds(name):
    # Faces get their row index from a stored copy of bounded size; beyond it, in slices.
    from quadcore.fill import _RowIndex

    pattern = PATTERNS[name]
    plan = pattern._compile(pattern.strip_order)
    counts = [40 + 37 * k for k in range(plan.n_chords)]
    while plan.n_faces(counts) <= _RowIndex._LIMIT:
        counts = [2 * c for c in counts]
    polygon = reference_polygon(pattern.n_sides)
    mesh = plan.realize(counts, polygon, start=int(plan.corners[0]))
    assert mesh.faces.shape == (plan.n_faces(counts), 4)
    assert np.unique(mesh.faces).size == mesh.uv.shape[0]
    assert_same_quads(mesh.uv[mesh.faces], _quads_per_block(plan, counts, plan.coarse_positions(counts, polygon)))


@pytest.mark.parametrize(
    "sides",
    [[140000, 1, 140001, 2], [140000, 1, 140002, 1], [140000, 1, 4, 3], [140000, 3, 3], [140000, 2, 140004]],
    ids=["rect-1", "rect-2", "rect-4", "tri-2", "tri-3"],
)
def test_thin_patches_with_more_face_rows_than_the_stored_row_index_are_valid(sides):
    # Each face row's index is taken from the same bounded stored copy as the faces'; a patch
    # one long side thick has more face rows than it holds (these failed with a broadcast error).
    from quadcore.fill import _RowIndex

    patch = quadcore.quadrangulate(sides)
    plan, counts = PATTERNS[patch.pattern].plan(patch.pattern_sides, patch.controls)
    assert plan._evaluate(counts)[plan._run_rows].sum() > 2 * _RowIndex._LIMIT
    assert_valid_patch(patch, sides)


def test_runs_wider_than_one_product_build_what_a_per_block_fill_builds():
    # Run interiors are one matrix product each, up to a width; wider runs go in bands.
    from quadcore.fill import _WIDEST_PRODUCT

    plan = PATTERNS["rect-0"]._compile(())
    polygon = reference_polygon(4)
    widths = []
    for counts in ([5000, 3], [3, 5000]):
        mesh = plan.realize(counts, polygon, start=int(plan.corners[0]))
        assert_same_quads(mesh.uv[mesh.faces], _quads_per_block(plan, counts, plan.coarse_positions(counts, polygon)))
        assert np.unique(mesh.faces).size == mesh.uv.shape[0]
        widths.append(int(plan._evaluate(counts)[plan._run_table].reshape(-1, 5)[:, 2].max()))
    assert max(widths) > _WIDEST_PRODUCT, "neither patch has a run wide enough to be done in bands"


@pytest.mark.parametrize("name", ["rect-4", "tri-3"])
def test_huge_counts_take_the_exact_integer_path_with_the_same_results(name):
    pattern = PATTERNS[name]
    plan = pattern._compile(pattern.strip_order)
    counts = [3 + k for k in range(plan.n_chords)]
    fast = plan._evaluate(counts)
    limit, plan._float_exact_up_to = plan._float_exact_up_to, 0  # force the int64 product
    try:
        exact = plan._evaluate(counts)
    finally:
        plan._float_exact_up_to = limit
    assert exact.dtype == np.int64 and np.array_equal(fast, exact)
    # Counts near MAX_FACES are beyond float64's exact range for some plan, and then exact in int64.
    assert min(PATTERNS["rect-4"]._compile(PATTERNS["rect-4"].strip_order)._float_exact_up_to, limit) < 10_000_000


_ALL_PLANS = list(_plans())


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_any_counts_build_what_a_per_block_fill_builds(data):
    name, present = data.draw(st.sampled_from(_ALL_PLANS), label="plan")
    pattern = PATTERNS[name]
    plan = pattern._compile(present)
    counts = data.draw(st.lists(st.integers(1, 9), min_size=plan.n_chords, max_size=plan.n_chords), label="counts")
    reverse = data.draw(st.booleans(), label="reverse")
    polygon, arcs = _outline(pattern, plan)
    mesh = plan.realize(counts, polygon, start=int(plan.corners[0]), reverse=reverse, arcs=arcs)
    assert mesh.faces.shape[0] == plan.n_faces(counts)
    coarse = plan.coarse_positions(counts, polygon, arcs=arcs)
    assert_same_quads(mesh.uv[mesh.faces], _quads_per_block(plan, counts, coarse))
    assert np.unique(mesh.faces).size == mesh.uv.shape[0]
    assert np.unique(mesh.boundary).size == mesh.boundary.size == sum(
        counts[c] for c in _boundary_chords(plan)
    )


def _boundary_chords(plan):
    """Chord of every coarse boundary edge: the boundary has that many fine edges in all."""
    chord = {tuple(e): c for e, c in zip(plan.edges.tolist(), plan.edge_chords.tolist())}
    on_boundary = set()
    for a, b, c, d in plan.blocks:
        for e in ((a, b), (b, c), (c, d), (d, a)):
            key = tuple(sorted(e))
            on_boundary ^= {key}  # an inner edge is seen twice, a boundary edge once
    return [chord[e] for e in on_boundary]
