"""The compiled builder against a plain per-block fill, for every plan.

:class:`quadcore.fill.FillPlan` numbers vertices run by run, writes faces as
affine ids plus a scatter of border ids, and lays out rows by a ragged blend.
This test rebuilds the same patch the obvious way, one bilinear grid per
coarse block, and checks that both give the same quads at the same places,
for every pattern and every combination of padding strips, with lopsided
counts, mirrored or not.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from quadcore import reference_polygon
from quadcore.patterns import PATTERNS


def _plans():
    for name, pattern in PATTERNS.items():
        order = pattern.strip_order
        for k in range(len(order) + 1):
            for present in itertools.combinations(order, k):
                yield name, tuple(side for side in order if side in present)


def _quads_per_block(plan, counts, pos):
    """Every quad of a per-block bilinear fill, as a set of its rounded corner points."""
    chord = {tuple(e): c for e, c in zip(plan.edges.tolist(), plan.edge_chords.tolist())}
    quads = set()
    for a, b, c, d in plan.blocks:
        nu, nv = counts[chord[tuple(sorted((a, b)))]], counts[chord[tuple(sorted((b, c)))]]
        s = np.arange(nu + 1)[:, None, None] / nu
        t = np.arange(nv + 1)[None, :, None] / nv
        grid = (1 - s) * (1 - t) * pos[a] + s * (1 - t) * pos[b] + s * t * pos[c] + (1 - s) * t * pos[d]
        for i in range(nu):
            for j in range(nv):
                corners = (grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1])
                quads.add(frozenset(tuple(np.round(p, 9)) for p in corners))
    return quads


@pytest.mark.parametrize("name, present", list(_plans()))
@pytest.mark.parametrize("reverse", [False, True])
def test_plan_builds_what_a_per_block_fill_builds(name, present, reverse):
    pattern = PATTERNS[name]
    plan = pattern._compile(present)
    counts = [2 + (5 * k) % 7 for k in range(plan.n_chords)]  # lopsided: 2, 7, 5, 3, 8, ...
    polygon = reference_polygon(pattern.n_sides)
    mesh = plan.realize(counts, polygon, start=int(plan.corners[0]), reverse=reverse)

    assert mesh.faces.shape == (plan.n_faces(counts), 4)
    assert np.unique(mesh.faces).size == mesh.uv.shape[0], "every vertex is used by some face"
    built = {frozenset(tuple(np.round(mesh.uv[v], 9)) for v in face) for face in mesh.faces}
    expected = _quads_per_block(plan, counts, plan.coarse_positions(counts, polygon))
    assert built == expected
    # Coarse vertices keep their ids (irregular vertices are named by them).
    assert np.allclose(mesh.uv[: plan.n_coarse], plan.coarse_positions(counts, polygon))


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
