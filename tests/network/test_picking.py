"""Ray picks against a brute-force ray/triangle test, through mesh vertices, edges and faces."""

import numpy as np
import pytest
import pyvista as pv

from quadcore.builders import grid_network
from quadcore.surface import Surface, SurfaceError

from conftest import ASSETS

#: Barycentric slack of the brute-force test: a ray through an edge or a
#: vertex (to rounding) counts as hitting every triangle there.
TOLERANCE = 1e-10


def brute_force_hits(surface, origin, direction):
    """Ray parameter of the ray's hit with every triangle (inf where it misses), Moeller-Trumbore closed to TOLERANCE."""
    a, b, c = (surface.points[surface.triangles[:, k]] for k in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(direction, e2)
    det = (e1 * p).sum(axis=1)
    usable = np.abs(det) > 1e-300
    inverse = np.where(usable, 1.0 / np.where(usable, det, 1.0), 0.0)
    s = origin - a
    u = (s * p).sum(axis=1) * inverse
    q = np.cross(s, e1)
    v = (q @ direction) * inverse
    t = (e2 * q).sum(axis=1) * inverse
    hit = usable & (u >= -TOLERANCE) & (v >= -TOLERANCE) & (u + v <= 1 + TOLERANCE) & (t >= 0)
    return np.where(hit, t, np.inf)


def triangle_mesh(polydata) -> Surface:
    polydata = polydata.triangulate()
    return Surface(np.asarray(polydata.points, dtype=np.float64), np.asarray(polydata.faces).reshape(-1, 4)[:, 1:])


def unit_cube() -> Surface:
    return triangle_mesh(pv.Cube(center=(0.5, 0.5, 0.5)))


def crossing_rays(surface, kind, n, seed):
    """Rays that cross the surface at one of its vertices, at a point on an edge, or inside a face.

    Every triangle at the crossing faces the ray the same way (no grazing
    contact), so the ray really passes through the surface there, and the
    right first hit is the brute-force one. A third of the rays run along a
    coordinate axis, as an orthographic view's do.
    """
    rng = np.random.default_rng(seed)
    points, triangles, normals = surface.points, surface.triangles, surface.face_normals
    around = [[] for _ in range(surface.n_points)]
    for f, triangle in enumerate(triangles):
        for vertex in triangle:
            around[vertex].append(f)
    origins, directions = [], []
    while len(origins) < n:
        f = rng.integers(surface.n_triangles)
        if kind == "vertex":
            vertex = triangles[f, rng.integers(3)]
            target, faces = points[vertex], around[vertex]
        elif kind == "edge":
            k = rng.integers(3)
            start, end = triangles[f, k], triangles[f, (k + 1) % 3]
            weight = rng.random()
            target = weight * points[start] + (1 - weight) * points[end]
            faces = sorted(set(around[start]) & set(around[end]))
        else:
            target, faces = rng.dirichlet([1, 1, 1]) @ points[triangles[f]], [f]
        if rng.random() < 1 / 3:
            direction = np.eye(3)[rng.integers(3)] * rng.choice([-1.0, 1.0])
        else:
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
        facing = normals[faces] @ direction
        if (facing < -0.2).all() or (facing > 0.2).all():
            origins.append(target - 2 * surface.diagonal * direction)
            directions.append(direction)
    return np.array(origins), np.array(directions)


def assert_first_hits(surface, origins, directions):
    hits = surface.ray_pick(origins, directions)
    tolerance = 1e-9 * surface.diagonal
    for i, (origin, direction) in enumerate(zip(origins, directions)):
        expected = brute_force_hits(surface, origin, direction)
        first = expected.min()
        if np.isinf(first):
            assert not hits.hit[i] and hits.triangles[i] == -1 and np.isinf(hits.distances[i])
            continue
        assert hits.hit[i], f"ray {i} misses; brute force hits triangle {expected.argmin()} at {first}"
        assert abs(hits.distances[i] - first) <= tolerance, (
            f"ray {i} hits at {hits.distances[i]} (triangle {hits.triangles[i]}), the first hit is at {first} "
            f"(triangle {expected.argmin()})")
        # The reported triangle is one the ray meets there.
        assert abs(expected[hits.triangles[i]] - first) <= tolerance
        np.testing.assert_allclose(hits.points[i], origin + first * direction, rtol=0, atol=10 * tolerance)


@pytest.fixture(scope="module")
def meshes(surfaces):
    return {"cube": unit_cube(), "demo": Surface.load(ASSETS / "demo_surface.ply"), **surfaces}


@pytest.mark.parametrize("kind", ["vertex", "edge", "face"])
@pytest.mark.parametrize("name", ["cube", "bunny", "spot", "fandisk", "demo"])
def test_picks_agree_with_brute_force(meshes, name, kind):
    surface = meshes[name]
    origins, directions = crossing_rays(surface, kind, 40 if name == "cube" else 150, seed=len(name))
    assert_first_hits(surface, origins, directions)


def test_picks_through_chunked_scenes_agree_with_brute_force(surfaces, monkeypatch):
    from quadcore import surface as module

    monkeypatch.setattr(module, "SINGLE_STRUCTURE_MAX", 10000)
    monkeypatch.setattr(module, "CHUNK_TRIANGLES", 4096)
    bunny = Surface(surfaces["bunny"].points, surfaces["bunny"].triangles)
    bunny.build_queries()
    assert len(bunny._ray_queries._scenes) > 10
    for kind in ("vertex", "edge"):
        assert_first_hits(bunny, *crossing_rays(bunny, kind, 100, seed=5))


def test_a_ray_down_the_cube_top_face_diagonal_hits_the_top():
    cube = unit_cube()
    assert cube.n_triangles == 12
    hits = cube.ray_pick([[0.3, 0.3, 5.0], [0.5, 0.5, 5.0], [1.0, 1.0, 5.0], [0.0, 0.4, 5.0]], [0.0, 0.0, -1.0])
    assert hits.hit.all()
    np.testing.assert_array_equal(hits.points[:, 2], 1.0)
    np.testing.assert_array_equal(hits.distances, 4.0)


@pytest.mark.parametrize("name", ["uv sphere from the side", "subdivided cube from above"])
def test_grid_networks_on_vertex_lines_are_placed_on_the_near_side(name):
    # Every grid ray runs exactly along a line of mesh vertices and edges:
    # VTK's locator missed 10 of them on the sphere and gave far-side hits
    # on the cube (patches then faced away and overlapped).
    if name.startswith("uv sphere"):
        surface = triangle_mesh(pv.Sphere(theta_resolution=32, phi_resolution=32))
        placement = dict(center=[0, 0, 0], view=[-1, 0, 0], up=[0, 0, 1], width=0.4, height=0.4)
        near = lambda points: points[:, 0] > 0.3  # noqa: E731
    else:
        surface = triangle_mesh(pv.Cube(center=(0.5, 0.5, 0.5)).triangulate().subdivide(2, "linear"))
        placement = dict(center=[0.5, 0.5, 0.5], view=[0, 0, -1], up=[0, 1, 0], width=0.5, height=0.5)
        near = lambda points: points[:, 2] == 1.0  # noqa: E731
    network = grid_network(surface, columns=4, rows=4, count=2, **placement)
    corners = np.array([c.position for c in network.corners.values()])
    assert len(corners) == 25 and near(corners).all()
    assert network.problems() == {}


def test_rays_starting_inside_behind_or_on_the_surface(surfaces):
    spot = surfaces["spot"]
    centre = np.array([0.0, 0.0, 0.2])  # inside the closed cow
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(30, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    origins = np.repeat(centre[None], 30, axis=0)
    hits = spot.ray_pick(origins, directions)
    assert hits.hit.all()  # from inside a closed surface every ray meets its inside
    assert_first_hits(spot, origins, directions)
    # Starting just past the first hit, the ray goes on to the next one.
    first = spot.ray_pick([0, 5, 0.2], [0, -1, 0])
    beyond = spot.ray_pick(first.points + [0, -1e-6, 0], [0, -1, 0])
    assert beyond.hit[0] and beyond.points[0, 1] < first.points[0, 1] - 0.1
    # Behind the surface, pointing away from it: nothing.
    away = spot.ray_pick([0, 5, 0.2], [0, 1, 0])
    assert not away.hit[0] and away.triangles[0] == -1 and np.isnan(away.points[0]).all()


def test_degenerate_triangles_are_never_hit_and_their_neighbours_are():
    # A strip whose middle triangle has collinear corners (zero area), as
    # scans and boolean results carry.
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [1, 0.5, 0]], dtype=float)
    triangles = np.array([[0, 1, 6], [0, 6, 3], [3, 6, 4], [1, 4, 6], [1, 2, 5], [1, 5, 4], [1, 6, 4]])
    sheet = Surface(points, triangles)
    assert sheet.face_normals[6].tolist() == [0.0, 0.0, 0.0]
    rays = np.array([[1.0, 0.5, 1.0], [1.0, 0.25, 1.0], [1.0, 0.75, 1.0], [0.5, 0.5, 1.0]])
    hits = sheet.ray_pick(rays, [0.0, 0.0, -1.0])
    assert hits.hit.all() and (hits.triangles != 6).all()
    np.testing.assert_array_equal(hits.distances, 1.0)
    assert_first_hits(sheet, rays, np.array([[0.0, 0.0, -1.0]] * 4))


def test_picks_are_deterministic(surfaces):
    bunny = surfaces["bunny"]
    origins, directions = crossing_rays(bunny, "vertex", 200, seed=9)
    first = bunny.ray_pick(origins, directions)
    again = Surface(bunny.points, bunny.triangles).ray_pick(origins, directions)  # a scene built anew
    for answer in (bunny.ray_pick(origins, directions), again):
        for field in ("hit", "points", "triangles", "distances"):
            np.testing.assert_array_equal(getattr(answer, field), getattr(first, field))


@pytest.mark.parametrize("origins, directions, message", [
    ([np.nan, 0, 0], [0, 0, -1], "finite"),
    ([1e155, 0, 0], [0, 0, -1], "MAX_COORDINATE"),
    ([0, 0, 5], [0, 0, 0], "non-zero"),
    ([0, 0, 5], [np.inf, 0, 0], "finite"),
    ("abc", [0, 0, 1], "3D points"),
    ([[0, 0, 5], [0, 0, 6]], [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "one per origin"),
])
def test_bad_rays_are_refused(origins, directions, message):
    with pytest.raises(SurfaceError, match=message):
        unit_cube().ray_pick(origins, directions)


def test_huge_and_tiny_directions_are_normalised(surfaces):
    cube = unit_cube()
    for scale in (1e300, 1e-300):
        hits = cube.ray_pick([0.3, 0.3, 5.0], [0.0, 0.0, -scale])
        assert hits.hit[0] and hits.distances[0] == 4.0
