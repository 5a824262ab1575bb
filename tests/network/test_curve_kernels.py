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


def piece_of(points, triangles, chosen, end_faces, ends, supports):
    topology = Connectivity(triangles, len(points))
    offsets, faces = topology.vertex_face_table
    padded = np.full((2, 3), -1, dtype=np.int64)
    for row, s in zip(padded, supports):
        row[:len(s)] = s
    with topology.scratch() as work:
        return curves._piece_mesh(points, offsets, faces, topology.triangles, work.vertex_marks, work.vertex_slots,
                                  work.stamp(), np.asarray(chosen, dtype=np.int64), np.asarray(end_faces),
                                  np.sort(triangles[end_faces].ravel()), ends, padded)


def area(points, faces):
    corners = points[faces]
    return 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1).sum()


def test_piece_mesh_faces_vertices_and_inserted_ends():
    points, triangles = sheet(8, 0.3, seed=2)
    rng = np.random.default_rng(4)
    chosen = rng.permutation(np.arange(10, 50))[:30]
    # One end inside a face outside the chosen vertices, one inside an edge between chosen ones.
    start_face = 0
    pair = [(int(chosen[i]), int(chosen[j])) for i in range(30) for j in range(30)
            if i != j and len([f for f in range(len(triangles)) if {chosen[i], chosen[j]} <= set(triangles[f])]) == 2]
    a, b = pair[0]
    end_face = next(f for f in range(len(triangles)) if {a, b} <= set(triangles[f]))
    start = points[triangles[start_face]].mean(axis=0)
    end = 0.25 * points[a] + 0.75 * points[b]
    vertices, faces, local_points, local_faces, end_ids = piece_of(
        points, triangles, chosen, [start_face, end_face], np.stack([start, end]),
        [sorted(triangles[start_face].tolist()), sorted([a, b])])
    # Vertices: the chosen ones, then the start face's corners that were not chosen, increasing.
    extra = sorted(set(triangles[start_face].tolist()) - set(chosen.tolist()))
    assert vertices.tolist() == chosen.tolist() + extra
    # Faces: all with three corners among the vertices, by their first corner's place, then by id.
    place = {v: k for k, v in enumerate(vertices.tolist())}
    within = [f for f in range(len(triangles)) if all(v in place for v in triangles[f])]
    assert faces.tolist() == sorted(within, key=lambda f: (place[triangles[f][0]], f))
    # The ends were inserted: the start splits its face in three, the end its edge's two faces in two each.
    assert len(local_faces) == len(faces) + 2 + 2
    assert end_ids.tolist() == [len(vertices), len(vertices) + 1]
    assert np.array_equal(local_points[:len(vertices)], points[vertices])
    assert np.array_equal(local_points[end_ids], np.stack([start, end]))
    assert np.isclose(area(local_points, local_faces), area(points, triangles[faces]), rtol=1e-12)
    # Faces not split keep their order and corners.
    untouched = [f for f in faces.tolist() if f not in (start_face,) and not {a, b} <= set(triangles[f])]
    mapped = np.array([[place[v] for v in triangles[f]] for f in untouched])
    assert np.array_equal(local_faces[:len(untouched)], mapped)
    # Each new face has the end's vertex and keeps the orientation of the face it came from.
    for k in range(len(untouched), len(local_faces)):
        assert set(local_faces[k].tolist()) & set(end_ids.tolist())
    normals = np.cross(local_points[local_faces[:, 1]] - local_points[local_faces[:, 0]],
                       local_points[local_faces[:, 2]] - local_points[local_faces[:, 0]])
    assert (normals[:, 2] > 0).all() == (np.cross(points[triangles[0, 1]] - points[triangles[0, 0]],
                                                  points[triangles[0, 2]] - points[triangles[0, 0]])[2] > 0)


def test_piece_mesh_end_at_a_vertex_is_not_inserted():
    points, triangles = sheet(5, 0.0)
    chosen = np.arange(25)
    vertices, faces, local_points, local_faces, end_ids = piece_of(
        points, triangles, chosen, [0, 5], points[[triangles[0, 1], triangles[5, 2]]],
        [[int(triangles[0, 1])], [int(triangles[5, 2])]])
    assert end_ids.tolist() == [triangles[0, 1], triangles[5, 2]]
    assert len(local_points) == 25 and np.array_equal(local_faces, triangles[faces])


def supports_by_definition(points, faces, surface_points, triangles):
    """The supports of SurfacePath, from their definition, one point at a time."""
    out = []
    for point, face in zip(points, faces):
        corners = triangles[face]
        c = surface_points[corners]
        # Barycentric coordinates by least squares in the triangle's plane.
        m = np.stack([c[1] - c[0], c[2] - c[0]], axis=1)
        if np.linalg.matrix_rank(m, tol=1e-14) < 2:
            keep = [int(corners[np.argmin(np.linalg.norm(c - point, axis=1))])]
        else:
            v, w = np.linalg.lstsq(m, point - c[0], rcond=None)[0]
            bary = np.array([1 - v - w, v, w])
            keep = [int(x) for x, b in zip(corners, bary) if b > curves.SNAP] or [int(corners[np.argmax(bary)])]
        out.append(sorted(keep) + [-1] * (3 - len(keep)))
    return np.array(out)


def test_supports_match_their_definition():
    points, triangles = sheet(6, 0.5, seed=7)
    triangles = np.vstack([triangles, [[3, 3, 4]]])  # a degenerate face
    rng = np.random.default_rng(8)
    faces = rng.integers(0, len(triangles) - 1, 60)
    weights = rng.dirichlet([1, 1, 1], 60)
    weights[:10, 0] = 0.0  # on an edge
    weights[:10] /= weights[:10].sum(axis=1, keepdims=True)
    weights[10:15] = [0.0, 1.0, 0.0]  # at a corner
    queries = np.einsum("nk,nkd->nd", weights, points[triangles[faces]])
    faces = np.concatenate([faces, [len(triangles) - 1]])
    queries = np.vstack([queries, 0.4 * points[3] + 0.6 * points[4]])

    class Mesh:
        pass

    mesh = Mesh()
    mesh.points, mesh.triangles = points, triangles
    assert np.array_equal(curves._supports(mesh, queries, faces),
                          supports_by_definition(queries, faces, points, triangles))


def test_lowest_faces_having_is_the_brute_force_answer():
    points, triangles = sheet(6, 0.2)
    triangles = np.vstack([triangles, triangles[:3]])  # repeated faces: the lower id wins
    topology = Connectivity(triangles, len(points))
    rng = np.random.default_rng(9)
    rows = [triangles[f][rng.permutation(3)][: rng.integers(1, 4)].tolist() for f in rng.integers(0, 50, 40)]
    rows += [[0, 35], [7], [0, 1, 6, 7], []]  # no face; one vertex; four vertices; none
    sets = np.full((len(rows), 6), -1, dtype=np.int64)
    for r, row in enumerate(rows):
        doubled = (row + row)[:6]
        sets[r, :len(doubled)] = doubled  # repeats allowed
    expected = [next((f for f in range(len(triangles)) if set(row) and set(row) <= set(triangles[f])), -1)
                if len(set(row)) <= 3 else -1 for row in rows]
    assert curves._lowest_faces_with(topology, sets).tolist() == expected


def test_first_holding_and_leaves_piece_by_brute_force():
    points, triangles = sheet(6, 0.0)
    topology = Connectivity(triangles, len(points))

    class Mesh:
        pass

    mesh = Mesh()
    mesh.points, mesh.triangles, mesh.mean_edge_length = points, triangles, 1.0
    tree = __import__("scipy.spatial", fromlist=["cKDTree"]).cKDTree(points)
    mesh._ensure_vertex_tree = lambda: tree
    rng = np.random.default_rng(3)
    faces = rng.integers(0, len(triangles), 30)
    queries = np.einsum("nk,nkd->nd", rng.dirichlet([1, 1, 1], 30), points[triangles[faces]])
    queries = np.vstack([queries, [[2.5, 2.5, 1.0]]])  # off the sheet: no face holds it
    found = curves._faces_holding(mesh, topology, queries)
    assert found[-1] == -1
    for point, face in zip(queries[:-1], found[:-1]):
        # The first face around the nearest vertex (in increasing order) that has the point inside.
        nearest = int(np.argmin(np.linalg.norm(points - point, axis=1)))
        holding = [f for f in range(len(triangles)) if nearest in triangles[f]
                   and (curves.barycentric(point[None], points[triangles[f]][None])[0] >= -1e-7).all()]
        assert face == holding[0]
    offsets, fan = topology.vertex_face_table
    piece = np.arange(0, 30)
    supports = np.array([[7, -1, -1], [8, 14, -1]])
    with topology.scratch() as work:
        inner = curves._leaves_piece(supports, offsets, fan, work.face_marks, work.stamp(), piece)
    around = {f for v in (7, 8, 14) for f in range(len(triangles)) if v in triangles[f]}
    assert inner == (not around <= set(piece.tolist()))
    with topology.scratch() as work:
        assert not curves._leaves_piece(supports, offsets, fan, work.face_marks, work.stamp(),
                                        np.array(sorted(around)))


def test_barycentric_is_numpys_formula_to_the_bit():
    rng = np.random.default_rng(11)
    corners = rng.normal(size=(200, 3, 3))
    points = rng.normal(size=(200, 3))
    corners[:20, 1] = corners[:20, 0]  # a zero-length edge
    corners[20:40, 2] = 0.5 * (corners[20:40, 0] + corners[20:40, 1])  # collinear corners
    corners[40:45] = 0.0  # a triangle that is one point
    points[45:50] = corners[45:50, 0]  # at a corner
    # The formula as numpy computes it (NaN and inf where a triangle is degenerate).
    e1, e2, d = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0], points - corners[:, 0]
    d00, d01, d11 = (e1 * e1).sum(axis=1), (e1 * e2).sum(axis=1), (e2 * e2).sum(axis=1)
    d20, d21 = (d * e1).sum(axis=1), (d * e2).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        v = (d11 * d20 - d01 * d21) / (d00 * d11 - d01 * d01)
        w = (d00 * d21 - d01 * d20) / (d00 * d11 - d01 * d01)
        expected = np.stack([1.0 - v - w, v, w], axis=1)
    found = curves.barycentric(points, corners)
    assert np.array_equal(found, expected, equal_nan=True)
    assert not np.isfinite(found[:45]).all() and np.isfinite(found[50:]).all()
    # Not contiguous, and an empty batch.
    assert np.array_equal(curves.barycentric(points[::2], corners[::2]), expected[::2], equal_nan=True)
    assert curves.barycentric(points[:0], corners[:0]).shape == (0, 3)


def test_fan_candidates_are_the_fans_rows():
    from quadcore.network.connectivity import gather_rows

    points, triangles = sheet(7, 0.3, seed=5)
    topology = Connectivity(triangles, len(points))
    offsets, fan = topology.vertex_face_table
    nearest = np.array([0, 24, 24, 48, 10])
    queries = np.random.default_rng(6).random((5, 3))
    candidates, owner, owner_points, corners = curves._fan_candidates(nearest, offsets, fan, topology.triangles,
                                                                      points, queries)
    expected, expected_owner = gather_rows(offsets, fan, nearest)
    assert np.array_equal(candidates, expected) and np.array_equal(owner, expected_owner)
    assert np.array_equal(owner_points, queries[expected_owner])
    assert np.array_equal(corners, points[triangles[expected]])


def test_barycentric_refuses_points_and_triangles_that_do_not_pair_up():
    # The compiled loop reads row i of both arrays: a shorter one would be read past its end.
    from quadcore.network.curves import barycentric

    with pytest.raises(ValueError, match="one triangle per point"):
        barycentric(np.zeros((3, 3)), np.zeros((1, 3, 3)))
    with pytest.raises(ValueError, match="one triangle per point"):
        barycentric(np.zeros((1, 3)), np.zeros((3, 3, 3)))
