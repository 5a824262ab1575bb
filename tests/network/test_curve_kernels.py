"""The compiled loops of side tracing, each against an independent reference (scipy, plain numpy)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse
from scipy.sparse.csgraph import dijkstra

from quadcore.network import curves
from quadcore.network.connectivity import Connectivity


def sheet(n: int, jitter: float, seed: int = 0):
    """An n x n grid of points cut into triangles (boundary all round), jittered in z (0: equal edge lengths, ties)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    points = np.stack([x.ravel(), y.ravel(), jitter * rng.random(n * n)], axis=1)
    ids = np.arange(n * n).reshape(n, n)
    a, b, c, d = ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel(), ids[1:, :-1].ravel(), ids[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)])
    return points, triangles


def two_sheets(n: int = 9, jitter: float = 0.3):
    """Two sheets side by side sharing no vertex (disconnected), plus a degenerate face and a repeated point."""
    points, triangles = sheet(n, jitter)
    far = points + [3.0 * n, 0.0, 0.0]
    points = np.vstack([points, far, points[:1]])  # the last point repeats the first (a zero-length edge)
    extra = np.array([[0, 1, len(points) - 1]])
    return points, np.vstack([triangles, triangles + n * n, extra])


def scipy_distances(points, triangles, members, start, limit):
    """Edge-path distances by scipy's Dijkstra on the graph of the faces' edges between ``members``."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    inside = np.zeros(len(points), dtype=bool)
    inside[members] = True
    edges = np.unique(np.sort(edges[inside[edges].all(axis=1) & (edges[:, 0] != edges[:, 1])], axis=1), axis=0)
    lengths = np.maximum(np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1), SHORTEST)
    graph = scipy.sparse.csr_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(len(points),) * 2)
    return dijkstra(graph, directed=False, indices=start, limit=limit)


SHORTEST = 1e-9


def search(points, triangles, source, target, bound, source_limit, target_limit, capacity=None):
    topology = Connectivity(triangles, len(points))
    offsets, faces = topology.vertex_face_table
    with topology.scratch() as work:
        return curves._edge_search(points, offsets, faces, topology.triangles, work.vertex_marks,
                                   work.vertex_slots, work.stamp(), source, target, points[source], points[target],
                                   bound, SHORTEST, source_limit, target_limit,
                                   capacity if capacity is not None else len(points))


def ellipsoid(points, source, target, bound):
    a, b = points[source], points[target]
    inside = np.linalg.norm(points - a, axis=1) + np.linalg.norm(points - b, axis=1) <= bound
    inside[[source, target]] = True
    return np.flatnonzero(inside)


@pytest.mark.parametrize("jitter", [0.0, 0.4])
@pytest.mark.parametrize("bound", [np.inf, 11.5, 14.0])  # the chord is 10.6
def test_edge_search_distances_are_scipys(jitter, bound):
    points, triangles = sheet(12, jitter, seed=3)
    source, target = 13, 12 * 9 + 8
    limit, target_limit = 30.0, 6.5  # the target's search stops short of the source's reach
    vertices, from_source, from_target, path = search(points, triangles, source, target, bound, limit, target_limit)
    members = ellipsoid(points, source, target, bound)
    expected_source = scipy_distances(points, triangles, members, source, limit)
    expected_target = scipy_distances(points, triangles, members, target, target_limit)
    assert vertices[0] == source and vertices[1] == target and len(set(vertices.tolist())) == len(vertices)
    # Every vertex either search reached is listed, with scipy's distance to the last bit.
    reached = np.flatnonzero(np.isfinite(expected_source) | np.isfinite(expected_target))
    assert set(reached.tolist()) <= set(vertices.tolist())
    assert np.array_equal(from_source, expected_source[vertices])
    assert np.array_equal(from_target, expected_target[vertices])
    # The path: along edges, from the source to the target, as long as the distance.
    along = vertices[path]
    assert along[0] == source and along[-1] == target
    steps = np.sort(np.stack([along[:-1], along[1:]], axis=1), axis=1)
    edges = {tuple(sorted(e)) for t in triangles.tolist() for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert all(tuple(s) in edges for s in steps.tolist())
    assert np.isclose(np.maximum(np.linalg.norm(np.diff(points[along], axis=0), axis=1), SHORTEST).sum(),
                      from_source[path[-1]], rtol=1e-14)


def test_edge_search_limits_cut_distances():
    points, triangles = sheet(10, 0.2, seed=1)
    source, target = 0, 99
    vertices, from_source, from_target, path = search(points, triangles, source, target, np.inf, 4.0, 4.0)
    # The target is beyond the limit: no path, and no search from the target.
    assert len(path) == 0 and np.isinf(from_target).all()
    expected = scipy_distances(points, triangles, np.arange(len(points)), source, 4.0)
    assert np.array_equal(from_source, expected[vertices])
    assert (from_source[np.isfinite(from_source)] <= 4.0).all()


def test_edge_search_disconnected_parts_and_degenerate_faces():
    points, triangles = two_sheets()
    n = 81
    # Across the gap: nothing joins the two sheets.
    vertices, from_source, from_target, path = search(points, triangles, 5, n + 5, np.inf, np.inf, np.inf)
    assert len(path) == 0 and np.isinf(from_target).all()
    assert set(vertices[np.isfinite(from_source)].tolist()) == set(range(n)) | {len(points) - 1}
    # On one sheet, through the repeated point (a zero-length edge counts as SHORTEST long).
    last = len(points) - 1
    vertices, from_source, from_target, path = search(points, triangles, last, 40, np.inf, np.inf, np.inf)
    expected = scipy_distances(points, triangles, np.arange(len(points)), last, np.inf)
    assert np.array_equal(from_source, expected[vertices])
    assert from_source[list(vertices).index(0)] == SHORTEST


def test_edge_search_same_end_twice():
    points, triangles = sheet(6, 0.1)
    vertices, from_source, from_target, path = search(points, triangles, 7, 7, np.inf, 3.0, 3.0)
    assert vertices[0] == 7 and path.tolist() == [0] and from_source[0] == 0.0 == from_target[0]


def test_edge_search_says_when_it_needs_more_room():
    points, triangles = sheet(12, 0.3)
    vertices, *_ = search(points, triangles, 0, 143, np.inf, np.inf, np.inf, capacity=20)
    assert len(vertices) == 0
    vertices, *_ = search(points, triangles, 0, 143, np.inf, np.inf, np.inf, capacity=144)
    assert len(vertices) == 144
