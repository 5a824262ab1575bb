"""Surface loading and its spatial queries."""

import numpy as np
import pytest

from quadcore.surface import Surface, SurfaceError

from conftest import MESHES


def _brute_force_distance(surface, query):
    """Distance to the surface by densely sampling every triangle (an upper bound, close for small triangles)."""
    corners = surface.points[surface.triangles]
    weights = np.array([(a, b, 1 - a - b) for a in np.linspace(0, 1, 9) for b in np.linspace(0, 1, 9) if a + b <= 1])
    samples = np.einsum("wk,tkd->twd", weights, corners).reshape(-1, 3)
    return np.linalg.norm(samples - query, axis=1).min()


@pytest.mark.parametrize("backend", ["igl", "vtk"])
def test_closest_points_lie_on_their_triangle_and_are_nearest(surfaces, backend):
    spot = Surface(surfaces["spot"].points, surfaces["spot"].triangles, backend=backend)
    queries = np.random.default_rng(1).normal(scale=0.6, size=(20, 3))
    answer = spot.closest_points(queries)
    assert spot.backend == backend
    for query, point, triangle, distance in zip(queries, answer.points, answer.triangles, answer.distances):
        a, b, c = spot.points[spot.triangles[triangle]]
        normal = np.cross(b - a, c - a)
        assert abs((point - a) @ normal) / np.linalg.norm(normal) < 1e-9  # in the triangle's plane
        assert np.isclose(np.linalg.norm(point - query), distance)
        assert distance <= _brute_force_distance(spot, query) + 1e-12


def test_backends_agree(surfaces):
    bunny = surfaces["bunny"]
    vtk_bunny = Surface(bunny.points, bunny.triangles, backend="vtk")
    queries = bunny.points[::997] + 1e-3
    assert np.allclose(bunny.closest_points(queries).distances, vtk_bunny.closest_points(queries).distances, atol=1e-12)


def test_closest_points_through_chunked_trees_agree_with_one_tree(surfaces, monkeypatch):
    from quadcore import surface as module

    one = surfaces["bunny"]
    monkeypatch.setattr(module, "SINGLE_STRUCTURE_MAX", 10000)
    monkeypatch.setattr(module, "CHUNK_TRIANGLES", 4096)
    chunked = Surface(one.points, one.triangles, backend="igl")
    chunked.build_queries()
    assert len(chunked._queries._chunks) > 10
    rng = np.random.default_rng(3)
    near = one.points[rng.integers(0, one.n_points, 500)] + rng.normal(0, 0.002, (500, 3))
    far = one.bounds.mean(axis=0) + rng.normal(0, 0.2, (50, 3))
    # A point on the surface: its cell's chunk answers alone.
    inside = one.points[one.triangles[chunked._chunks.triangles[0][:1]]].mean(axis=1)
    # Runs of small batches, as curves and patches ask (each call first tries the last one's chunk).
    walks = [one.points[start] + np.cumsum(rng.normal(0, 0.001, (8, 3)), axis=0) * scale
             for start in rng.integers(0, one.n_points, 40) for scale in (0.1, 1.0, 10.0)]
    for queries in (near, far, inside, *walks):
        a, b = one.closest_points(queries), chunked.closest_points(queries)
        assert np.array_equal(a.distances, b.distances)
        same = a.triangles == b.triangles
        assert same.any()
        assert np.array_equal(a.points[same], b.points[same])
        # Elsewhere an equally near triangle, so the same point up to rounding.
        np.testing.assert_allclose(a.points[~same], b.points[~same], rtol=0, atol=1e-12)


def test_each_chunk_tree_holds_every_triangle_within_its_margin(surfaces, monkeypatch):
    from quadcore import surface as module

    monkeypatch.setattr(module, "SINGLE_STRUCTURE_MAX", 10000)
    one = surfaces["bunny"]
    chunks = module._SpatialChunks(one.points, one.triangles, 4096)
    assert sorted(np.concatenate(chunks.triangles).tolist()) == list(range(one.n_triangles))
    corners = one.points[one.triangles]
    weights = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1]]) / \
        np.array([[1], [1], [1], [2], [2], [2], [3]])
    samples = np.einsum("wk,tkd->twd", weights, corners)  # corners, edge midpoints, centroid
    for k in range(0, len(chunks), 7):
        gap = np.maximum(np.maximum(chunks._lows[k] - samples, samples - chunks._highs[k]), 0.0)
        within = np.flatnonzero((np.linalg.norm(gap, axis=2) <= chunks.margin).any(axis=1))
        assert np.isin(within, chunks.near[k]).all()


def test_ray_pick_returns_the_first_hit(surfaces):
    spot = surfaces["spot"]
    hits = spot.ray_pick([[0, 5, 0.2], [0, -5, 0.2], [5, 5, 5]], [[0, -1, 0], [0, 1, 0], [1, 0, 0]])
    assert hits.hit.tolist() == [True, True, False]
    assert hits.points[0, 1] > hits.points[1, 1]  # from above meets the top, from below the bottom
    assert np.allclose(spot.closest_points(hits.points[:2]).distances, 0, atol=1e-9)
    assert hits.triangles[2] == -1 and np.isinf(hits.distances[2])


@pytest.mark.parametrize("suffix", [".ply", ".stl", ".vtp", ".vtk"])
def test_loads_any_format_pyvista_reads(surfaces, tmp_path, suffix):
    path = tmp_path / f"spot{suffix}"
    surfaces["spot"].to_polydata().save(path)
    loaded = Surface.load(path)
    assert loaded.n_triangles == surfaces["spot"].n_triangles
    assert len(loaded.content_hash) == 64


def test_polygons_are_triangulated_and_seams_welded(tmp_path):
    path = tmp_path / "quads.obj"
    # Two quads whose shared edge is written twice, as texture seams are.
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\n"
                    "f 1 2 3 4\nf 5 6 7 8\n")
    surface = Surface.load(path)
    assert surface.n_triangles == 4 and surface.n_points == 6


def _weld_by_unique(points, triangles):
    """The weld Surface.load used before: np.unique on 24-byte void keys."""
    keys = np.ascontiguousarray(points + 0.0).view(np.dtype((np.void, 24))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    if len(first) == len(points):
        return points, triangles
    welded = inverse.ravel()[triangles]
    keep = (welded[:, 0] != welded[:, 1]) & (welded[:, 1] != welded[:, 2]) & (welded[:, 2] != welded[:, 0])
    return points[first], welded[keep]


def test_weld_gives_what_unique_on_void_keys_gave_on_a_mesh_with_seams():
    import pyvista as pv

    from quadcore.surface import _weld

    mesh = pv.read(MESHES / "spot.obj").triangulate()  # split along its texture seams
    points = np.asarray(mesh.points, dtype=np.float64)
    triangles = np.asarray(mesh.faces).reshape(-1, 4)[:, 1:]
    # Signed zeros weld together; a triangle collapsed by the weld is dropped.
    points[np.abs(points) < 1e-3] = 0.0
    points[::5][points[::5] == 0.0] = -0.0
    # A triangle whose first two corners are distinct copies of one point.
    points = np.vstack([points, points[triangles[0, 0]]])
    triangles = np.vstack([triangles, [triangles[0, 0], len(points) - 1, triangles[0, 1]]])
    expected = _weld_by_unique(points, triangles)
    got = _weld(points, triangles)
    assert len(got[0]) < len(points) and len(got[1]) < len(triangles)
    assert np.array_equal(got[0], expected[0]) and np.array_equal(got[1], expected[1])


def test_unreferenced_vertices_are_dropped(surfaces):
    assert surfaces["bunny"].n_points == len(np.unique(surfaces["bunny"].triangles))


@pytest.mark.parametrize("content, message", [
    ("", "no triangles|cannot read"),
    ("this is not a mesh\n", "no triangles|cannot read"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
    ("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", "non-finite"),
])
def test_bad_files_are_rejected_clearly(tmp_path, content, message):
    path = tmp_path / "bad.obj"
    path.write_text(content)
    with pytest.raises(SurfaceError, match=message):
        Surface.load(path)


def test_missing_file_is_rejected(tmp_path):
    with pytest.raises(SurfaceError, match="does not exist"):
        Surface.load(tmp_path / "nothing.obj")


@pytest.mark.parametrize("where", ["folder", "device"])
def test_a_folder_or_device_is_not_taken_for_a_missing_file(tmp_path, where):
    path = tmp_path if where == "folder" else "/dev/null"
    with pytest.raises(SurfaceError, match="is not a mesh file"):
        Surface.load(path)


def test_real_meshes_load(surfaces):
    assert surfaces["bunny"].n_triangles == 69451
    assert surfaces["fandisk"].n_triangles == 12946
    assert MESHES.is_dir()


def test_project_along_moves_points_along_their_lines_onto_facing_triangles(surfaces):
    fandisk = surfaces["fandisk"]
    x = fandisk.bounds[1, 0]
    # Below the crease between the top face (z = 0) and the side face (x = max), inside the solid.
    queries = np.array([[x - 0.2, 17.0, -0.1], [x - 0.2, 17.0, -0.1], [x - 0.2, 17.0, -0.1]])
    diagonal = np.array([1.0, 0.0, 1.0])
    directions = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], diagonal])
    points, triangles, found = fandisk.project_along(queries, directions, 1.0)
    assert found.all()
    assert np.allclose(points, [[x - 0.2, 17.0, 0.0], [x, 17.0, -0.1], [x - 0.1, 17.0, 0.0]], atol=1e-12)
    assert fandisk.closest_points(points).distances.max() < 1e-12
    assert np.allclose(np.cross(points - queries, directions), 0, atol=1e-12)  # on each query's line
    # A point whose closest point is the crease line itself: along the diagonal it still lands on a face.
    assert (fandisk.face_normals[triangles] @ diagonal > 0).all()
    # Out of reach, or no facing triangle along the line: nothing found, the query comes back.
    far, _, none = fandisk.project_along(queries[:1], [[0.0, 0.0, 1.0]], 0.05)
    assert not none.any() and np.array_equal(far, queries[:1])
    sideways, _, none = fandisk.project_along([[x - 0.2, 17.0, 0.0]], [[0.0, 1.0, 0.0]], 0.05)
    assert not none.any()


def test_edge_graph_near_two_vertices_holds_their_shortest_path(surfaces):
    from scipy.sparse.csgraph import dijkstra

    bunny = surfaces["bunny"]
    far = bunny.nearest_vertices(bunny.points[100] + [0.02, 0.0, 0.0])[0]
    a, b = bunny.nearest_triangle_vertices(bunny.points[[100, far]] + 1e-4)
    assert np.linalg.norm(bunny.points[a] - bunny.points[100]) < 0.005  # a corner of the triangle under the query
    whole = dijkstra(bunny.edge_graph, indices=a)[b]
    for reach, found in ((1.05 * whole, True), (0.95 * whole, False)):
        graph, vertices = bunny.edge_graph_near(a, b, reach)
        assert len(vertices) < bunny.n_points // 20  # a neighbourhood, not the surface
        i, j = np.searchsorted(vertices, [a, b])
        assert vertices[i] == a and vertices[j] == b
        local = dijkstra(graph, indices=i)[j]
        assert np.isclose(local, whole) if found else local > whole


def test_open_boundaries_are_counted_as_loops(surfaces):
    # The Stanford bunny scan has five holes in its base; Spot is closed.
    assert surfaces["bunny"].n_boundary_loops == 5
    assert surfaces["spot"].n_boundary_loops == 0 and len(surfaces["spot"].boundary_edges) == 0
    # A square sheet of two triangles has one rim of four edges.
    sheet = Surface(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), np.array([[0, 1, 2], [0, 2, 3]]))
    assert sheet.n_boundary_loops == 1
    assert sorted(map(tuple, sheet.boundary_edges)) == [(0, 1), (0, 3), (1, 2), (2, 3)]


QUERIES = {
    "closest_points": lambda s, q: s.closest_points(q),
    "project": lambda s, q: s.project(q),
    "nearest_vertices": lambda s, q: s.nearest_vertices(q),
    "nearest_triangle_vertices": lambda s, q: s.nearest_triangle_vertices(q),
    "project_along": lambda s, q: s.project_along(q, [[0.0, 0.0, 1.0]], 1.0),
}


@pytest.mark.parametrize("query", sorted(QUERIES))
@pytest.mark.parametrize("point, message", [
    ([1e155, 0.0, 0.0], "MAX_COORDINATE"),   # libigl squared 1e310 and answered with uninitialised memory
    ([-1e60, 0.0, 1.0], "MAX_COORDINATE"),
    ([np.nan, 0.0, 0.0], "finite"),
    ([0.0, np.inf, 0.0], "finite"),
    (["a", 0.0, 0.0], "3D points"),
    ([0.0, 0.0], r"shape \(n, 3\)"),
])
def test_queries_refuse_points_they_cannot_answer(surfaces, query, point, message):
    with pytest.raises(SurfaceError, match=message):
        QUERIES[query](surfaces["spot"], [point])


def test_far_but_sane_queries_get_points_on_the_surface(surfaces):
    spot = surfaces["spot"]
    # From far away the closest point is an extreme point of the surface.
    answer = spot.closest_points([[1e6, 0.0, 0.0], [0.0, -1e6, 0.0]])
    assert answer.points[0, 0] == spot.bounds[1, 0] and answer.points[1, 1] == spot.bounds[0, 1]
    # Farther, every surface point is as near as rounding tells: still one of them, never garbage.
    answer = spot.closest_points([[1e40, 0.0, 0.0], [0.0, -1e40, 0.0]])
    assert (spot.bounds[0] <= answer.points).all() and (answer.points <= spot.bounds[1]).all()
    np.testing.assert_allclose(answer.distances, 1e40, rtol=1e-15)
    assert np.allclose(spot.closest_points(answer.points).distances, 0.0, atol=1e-12)


@pytest.mark.parametrize("points, triangles, message", [
    ([[0, 0, 0], [1, 0, 0], [0, 1e60, 0]], [[0, 1, 2]], "MAX_COORDINATE"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0.0, 1.5, 2.0]], "whole vertex ids"),
    ([[0, 0, 0], [1, 0, 0], ["x", 1, 0]], [[0, 1, 2]], "must be numbers"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], "unknown query backend"),
])
def test_unusable_meshes_are_refused(points, triangles, message):
    with pytest.raises(SurfaceError, match=message):
        Surface(points, triangles, backend="embree" if message.startswith("unknown") else "auto")


def test_a_surface_file_is_named_by_a_path():
    with pytest.raises(SurfaceError, match="named by a path"):
        Surface.load(5)


@pytest.mark.parametrize("a, b, reach, message", [
    (-1, 3, 1.0, "vertex id"),
    (0, 10**9, 1.0, "vertex id"),
    (True, 3, 1.0, "vertex id"),
    (0.0, 3, 1.0, "vertex id"),
    (0, 3, float("nan"), "reach"),
    (0, 3, -1.0, "reach"),
])
def test_edge_graph_near_refuses_bad_arguments(surfaces, a, b, reach, message):
    with pytest.raises(SurfaceError, match=message):
        surfaces["spot"].edge_graph_near(a, b, reach)


def _brute_force_along(surface, query, direction, reach):
    """Nearest facing hit along the whole line (either way) within reach, by testing every triangle."""
    a, b, c = (surface.points[surface.triangles[:, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((a - query) * normal).sum(axis=1) / (normal @ direction)
    point = query + t[:, None] * direction
    inside = np.ones(len(a), dtype=bool)
    for p, q in ((a, b), (b, c), (c, a)):
        inside &= (np.cross(q - p, point - p) * normal).sum(axis=1) >= -1e-12 * (normal ** 2).sum(axis=1)
    facing = surface.face_normals @ direction > 0.1
    usable = inside & facing & np.isfinite(t) & (np.abs(t) <= reach)
    return np.abs(t[usable]).min() if usable.any() else np.inf


@pytest.mark.parametrize("name", ["spot", "fandisk", "bunny"])
def test_project_along_finds_the_nearest_facing_hit_either_way(surfaces, name):
    surface = surfaces[name]
    rng = np.random.default_rng(8)
    on = surface.points[rng.integers(0, surface.n_points, 60)]
    queries = on + rng.normal(scale=0.02 * surface.diagonal, size=on.shape)
    directions = rng.normal(size=on.shape)
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    reach = 0.05 * surface.diagonal
    points, triangles, found = surface.project_along(queries, directions, reach)
    for i in range(len(queries)):
        expected = _brute_force_along(surface, queries[i], directions[i], reach)
        if not np.isfinite(expected):
            assert not found[i] and triangles[i] == -1 and np.array_equal(points[i], queries[i])
            continue
        assert found[i]
        assert abs(np.linalg.norm(points[i] - queries[i]) - expected) < 1e-9 * surface.diagonal
        assert surface.face_normals[triangles[i]] @ directions[i] > 0.1
        assert surface.closest_points(points[i]).distances[0] < 1e-12 * surface.diagonal


def test_project_along_stays_on_the_near_wall_of_a_thin_shell():
    # Two parallel sheets 1% of the size apart: a point just above the top
    # sheet, looking down, lands on it and never on the one below.
    import pyvista as pv

    top = pv.Plane(i_resolution=30, j_resolution=30).triangulate()
    bottom = top.copy().translate((0, 0, -0.01))
    both = (top + bottom).clean()
    sheets = Surface(np.asarray(both.points, dtype=np.float64), np.asarray(both.faces).reshape(-1, 4)[:, 1:])
    rng = np.random.default_rng(2)
    queries = np.column_stack([rng.uniform(-0.4, 0.4, (50, 2)), np.full(50, 0.002)])
    points, _, found = sheets.project_along(queries, [[0.0, 0.0, 1.0]] * 50, 0.1)
    assert found.all() and np.allclose(points[:, 2], 0.0, atol=1e-15)


def test_project_along_with_zero_directions_or_reach_finds_nothing(surfaces):
    spot = surfaces["spot"]
    q = spot.points[:3] + 0.01
    points, triangles, found = spot.project_along(q, np.zeros((3, 3)), 1.0)
    assert not found.any() and (triangles == -1).all() and np.array_equal(points, q)
    _, _, found = spot.project_along(q, [[0.0, 0.0, 1.0]] * 3, 0.0)
    assert not found.any()


def test_edge_graph_near_is_the_edge_graph_restricted_to_the_ellipsoid(surfaces):
    bunny = surfaces["bunny"]
    rng = np.random.default_rng(6)
    for _ in range(30):
        a, b = (int(v) for v in rng.integers(0, bunny.n_points, 2))
        graph, vertices = bunny.edge_graph_near(a, b, rng.uniform(0.0, 0.05))
        expected = bunny.edge_graph[vertices][:, vertices]
        assert graph.shape == expected.shape and (graph != expected).nnz == 0
