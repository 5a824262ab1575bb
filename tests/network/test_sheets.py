"""Sides and quads stay on the sheet of surface they were drawn on, and a patch over a hole says so.

The meshes come from tests/data/make_meshes.py: each puts two sheets of
surface closer together than a patch is wide, where a projection onto the
closest point anywhere lands on the wrong one.  Which sheet a vertex is on is
read off the analytic shape (a radius, a height), not from the network.
"""

import numpy as np
import pytest

from quadcore.network import PatchNetwork
from quadcore.surface import Surface

from conftest import MESHES, check_welded

import make_meshes  # noqa: E402  (tests/data is on the path, see conftest)


@pytest.fixture(scope="module")
def cylinder():
    return Surface.load(MESHES / "thin_cylinder.ply")


def _loop_network(surface, points, counts, smoothing_rounds=2):
    """One patch through the given corner points (counter-clockwise about the normal)."""
    network = PatchNetwork(surface, smoothing_rounds=smoothing_rounds)
    corners = [network.add_corner(p) for p in surface.project(np.asarray(points, dtype=float))[0]]
    sides = [network.add_side(corners[i], corners[(i + 1) % len(corners)], c) for i, c in enumerate(counts)]
    network.add_patch(sides)
    return network


def _band(surface, angles, low, high, count, rounds=2, closed=True):
    """4-sided patches side by side on the outer wall of the cylinder, between two heights (all round if closed)."""
    network = PatchNetwork(surface, smoothing_rounds=rounds)
    r = make_meshes.CYLINDER_RADIUS
    bottom = [network.add_corner(surface.project([[r * np.cos(a), r * np.sin(a), low]])[0][0]) for a in angles]
    top = [network.add_corner(surface.project([[r * np.cos(a), r * np.sin(a), high]])[0][0]) for a in angles]
    n = len(angles)
    columns = n if closed else n - 1
    lower = [network.add_side(bottom[i], bottom[(i + 1) % n], count) for i in range(columns)]
    upper = [network.add_side(top[i], top[(i + 1) % n], count) for i in range(columns)]
    rising = [network.add_side(bottom[i], top[i], count) for i in range(n)]
    for i in range(columns):
        network.add_patch([lower[i], rising[(i + 1) % n], upper[i], rising[i]])
    return network


def _outward_faces(points, faces, normals_at):
    """Dot product of every quad's normal (from its corners) with a reference normal at its centre."""
    corners = points[faces]
    normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    return np.einsum("ij,ij->i", normal, normals_at(corners.mean(axis=1)))


def _radial(points):
    out = points.copy()
    out[:, 2] = 0.0
    return out / np.linalg.norm(out, axis=1, keepdims=True)


@pytest.mark.parametrize("span_degrees", [60, 90, 179])
def test_a_side_across_the_thin_cylinder_stays_on_the_outer_wall(cylinder, span_degrees):
    network = PatchNetwork(cylinder)
    a = network.add_corner(cylinder.project([[1.0, 0.0, 1.0]])[0][0])
    angle = np.radians(span_degrees)
    b = network.add_corner(cylinder.project([[np.cos(angle), np.sin(angle), 1.2]])[0][0])
    side = network.side(network.add_side(a, b, 12))
    inner = make_meshes.CYLINDER_RADIUS - make_meshes.CYLINDER_WALL
    for points in (side.curve, network.side_points(side.id)):
        radius = np.linalg.norm(points[:, :2], axis=1)
        assert radius.min() > inner + 0.5 * make_meshes.CYLINDER_WALL, "a side point is on the inner wall"
    # A geodesic on the cylinder is a helix: its length is known.
    helix = np.hypot(angle * make_meshes.CYLINDER_RADIUS, 0.2)
    assert side.length == pytest.approx(helix, rel=0.01)


@pytest.mark.parametrize("rounds", [2, 20])
def test_a_band_on_the_thin_cylinder_keeps_every_vertex_on_the_outer_wall(cylinder, rounds):
    # Four patches of 90 degrees each: sides far longer than the 2% wall.
    network = _band(cylinder, np.radians([0, 90, 180, 270]), 0.5, 1.5, 10, rounds)
    assert network.problems() == {}
    mesh = check_welded(network)
    radius = np.linalg.norm(mesh.points[:, :2], axis=1)
    inner = make_meshes.CYLINDER_RADIUS - make_meshes.CYLINDER_WALL
    assert radius.min() > inner + 0.5 * make_meshes.CYLINDER_WALL, \
        f"{int((radius < inner + 0.01).sum())} of {len(radius)} vertices on the inner wall"
    assert (_outward_faces(mesh.points, mesh.faces, _radial) > 0).all()
    for p in network.patches:
        assert network.patch_mesh(p).min_scaled_jacobian > 0.3


def test_a_half_turn_patch_on_the_thin_cylinder_stays_outside(cylinder):
    network = _band(cylinder, np.radians([0.0, 179.0]), 0.6, 1.4, 16, closed=False)
    mesh = check_welded(network)
    radius = np.linalg.norm(mesh.points[:, :2], axis=1)
    assert radius.min() > make_meshes.CYLINDER_RADIUS - 0.5 * make_meshes.CYLINDER_WALL
    assert (_outward_faces(mesh.points, mesh.faces, _radial) > 0).all()
    assert network.problems() == {}


@pytest.fixture(scope="module")
def folded():
    return Surface.load(MESHES / "folded_sheet.ply")


@pytest.mark.parametrize("layer", ["lower", "upper"])
def test_a_patch_on_one_layer_of_a_folded_sheet_stays_on_it(folded, layer):
    gap = make_meshes.FOLD_GAP
    z = 0.0 if layer == "lower" else gap
    square = [[1.0, 0.5], [1.9, 0.5], [1.9, 1.5], [1.0, 1.5]]
    if layer == "upper":
        square = square[::-1]  # counter-clockwise about the upper layer's normal (-z)
    network = _loop_network(folded, [[x, y, z] for x, y in square], [8, 8, 8, 8])
    assert network.problems() == {}
    mesh = check_welded(network)
    assert np.abs(mesh.points[:, 2] - z).max() < 1e-9, "a vertex left its layer"
    facing = np.array([0.0, 0.0, 1.0 if layer == "lower" else -1.0])
    assert (_outward_faces(mesh.points, mesh.faces, lambda c: np.broadcast_to(facing, c.shape)) > 0).all()


def test_a_patch_wrapped_round_the_fold_keeps_each_quad_on_its_layer(folded):
    # Two corners on each layer, the patch running round the bend between them:
    # a point between the layers is 1% of the sheet from either.
    gap, x = make_meshes.FOLD_GAP, 1.6
    network = _loop_network(folded, [[x, 0.6, 0.0], [x, 1.4, 0.0], [x, 1.4, gap], [x, 0.6, gap]], [8, 6, 8, 6])
    assert network.problems() == {}
    mesh = check_welded(network)
    points = mesh.points
    assert (points[:, 0] > x - 1e-9).all(), "a vertex left the patch's part of the sheet"

    def sheet_normal(c):
        # The surface normal of the folded sheet (facing the gap) nearest to each point.
        normal = np.zeros_like(c)
        flat = c[:, 0] <= make_meshes.FOLD_LENGTH
        normal[flat, 2] = np.where(c[flat, 2] < 0.5 * gap, 1.0, -1.0)
        bend = ~flat
        normal[bend, 0] = -(c[bend, 0] - make_meshes.FOLD_LENGTH)
        normal[bend, 2] = -(c[bend, 2] - 0.5 * gap)
        return normal

    assert (_outward_faces(points, mesh.faces, sheet_normal) > 0).all()
    for p in network.patches:
        assert network.patch_mesh(p).min_scaled_jacobian > 0


@pytest.fixture(scope="module")
def fingers():
    return Surface.load(MESHES / "two_fingers.ply")


def test_a_patch_on_the_side_of_a_finger_facing_the_other_stays_on_its_finger(fingers):
    r = make_meshes.FINGER_RADIUS
    centre = -(r + 0.5 * make_meshes.FINGER_GAP)  # the left finger's axis: x = centre, z = 0
    # Corners on the left finger's side facing the right finger (angle 0 about its axis).
    points = [[centre + r * np.cos(a), y, r * np.sin(a)] for a, y in
              [(-1.0, -0.8), (-1.0, 0.8), (1.0, 0.8), (1.0, -0.8)]]
    network = _loop_network(fingers, points, [10, 12, 10, 12], smoothing_rounds=10)
    assert network.problems() == {}
    mesh = check_welded(network)
    distance_to_axis = np.hypot(mesh.points[:, 0] - centre, mesh.points[:, 2])
    assert np.abs(distance_to_axis - r).max() < 0.01 and (mesh.points[:, 0] < 0).all(), \
        "a vertex is on the other finger"

    def outward(c):
        out = c - [centre, 0.0, 0.0]
        out[:, 1] = 0.0
        return out

    assert (_outward_faces(mesh.points, mesh.faces, outward) > 0).all()


def test_patches_across_a_crease_stay_on_its_two_faces(surfaces):
    # Fandisk's straight crease between its top face (z = 0) and its side (x = max).
    surface = surfaces["fandisk"]
    x = surface.bounds[1, 0]
    network = _loop_network(surface, [[x - 0.4, 16.6, 0.0], [x, 16.8, -0.3], [x, 17.4, -0.3], [x - 0.4, 17.2, 0.0]],
                            [10, 10, 10, 10])
    assert network.problems() == {}
    mesh = check_welded(network)
    answer = surface.closest_points(mesh.points)
    assert answer.distances.max() < 1e-9 * surface.diagonal
    normals = surface.face_normals[answer.triangles]
    on_top = normals @ [0.0, 0.0, 1.0] > 0.99
    on_side = normals @ [1.0, 0.0, 0.0] > 0.99
    assert (on_top | on_side).all() and on_top.any() and on_side.any()
    quad_normals = np.cross(mesh.points[mesh.faces[:, 2]] - mesh.points[mesh.faces[:, 0]],
                            mesh.points[mesh.faces[:, 3]] - mesh.points[mesh.faces[:, 1]])
    assert (np.einsum("ij,j->i", quad_normals, [1.0, 0.0, 1.0]) > 0).all()


@pytest.fixture(scope="module")
def holed():
    return Surface.load(MESHES / "holed_sheet.ply")


def _on_sheet(surface, xy):
    points = np.array([[x, y, make_meshes.HOLE_WAVE * np.sin(x) * np.cos(y)] for x, y in xy])
    return surface.project(points)[0]


def test_a_patch_over_a_hole_is_listed_with_the_reason_and_keeps_its_mesh(holed):
    assert holed.n_boundary_loops == 2
    network = _loop_network(holed, _on_sheet(holed, [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]),
                            [8, 8, 8, 8])
    problems = network.problems()
    assert list(problems) == [0]
    assert "hole" in problems[0] and "open boundary" in problems[0]
    mesh = network.patch_mesh(0)
    assert mesh is not None and mesh.n_faces == 64 and mesh.n_folded == 0
    # The quads still span the patch, across the hole.
    radius = np.hypot(mesh.points[:, 0], mesh.points[:, 1])
    assert radius.min() < make_meshes.HOLE_RADIUS


def test_a_patch_beside_the_hole_is_not_flagged(holed):
    network = _loop_network(holed, _on_sheet(holed, [[0.3, 0.3], [0.9, 0.3], [0.9, 0.9], [0.3, 0.9]]),
                            [6, 6, 6, 6])
    assert network.problems() == {}
    assert network.patch_mesh(0).min_scaled_jacobian > 0.3


def _boundary_loops(surface):
    """Vertex positions of each open boundary of a surface."""
    import scipy.sparse
    import scipy.sparse.csgraph

    edges = surface.boundary_edges
    vertices, local = np.unique(edges, return_inverse=True)
    local = local.reshape(-1, 2)
    graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (local[:, 0], local[:, 1])),
                                    shape=(len(vertices), len(vertices)))
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    return [surface.points[vertices[labels == k]] for k in range(labels.max() + 1)]


def test_a_patch_over_one_of_the_bunny_base_holes_is_flagged(surfaces):
    bunny = surfaces["bunny"]
    # The hole of the base farthest along +x, with room around it; a square patch around it, seen from below.
    rim = max(_boundary_loops(bunny), key=lambda points: points[:, 0].mean())
    centre = 0.5 * (rim.min(axis=0) + rim.max(axis=0))
    half = 0.9 * np.ptp(rim, axis=0).max()
    origins = [[centre[0] + dx, bunny.bounds[0, 1] - 0.05, centre[2] + dz]
               for dx, dz in [(-half, half), (half, half), (half, -half), (-half, -half)]]
    hits = bunny.ray_pick(origins, [0.0, 1.0, 0.0])
    assert hits.hit.all()
    network = PatchNetwork(bunny)
    ids = [network.add_corner(p) for p in hits.points]
    patch = network.add_patch([network.add_side(ids[i], ids[(i + 1) % 4], 6) for i in range(4)])
    problem = network.problem(patch)
    assert problem is not None and "covers an open boundary (a hole)" in problem
    mesh = network.patch_mesh(patch)
    assert mesh is not None and mesh.n_folded == 0
