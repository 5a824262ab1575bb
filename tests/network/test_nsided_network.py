"""Two-, five- and six-sided patches on real surfaces: valid welded quads on the surface, drawn sides, sessions, parity."""

import json
import shutil

import numpy as np
import pytest

from quadcore import DrawnCurve, PatchNetwork
from quadcore.network import NetworkError
from quadcore.session import load_session, save_session
from quadcore.surface import Surface

from conftest import GRIDS, MESHES, check_on_surface_and_facing, check_welded


def on_surface(surface, name, points2d):
    """Surface points under plane points (across, up) of a mesh's grid placement, by ray picks."""
    grid = GRIDS[name]
    view, up = np.asarray(grid["view"], float), np.asarray(grid["up"], float)
    across = np.cross(view, up)
    plane = np.asarray(grid["center"], float) + np.asarray(points2d)[:, :1] * across + np.asarray(points2d)[:, 1:] * up
    hits = surface.ray_pick(plane - view * surface.diagonal * 2.0, np.broadcast_to(view, plane.shape))
    assert len(hits.points) == len(plane)
    return hits.points


def fine(surface):
    """A network with quads small enough that each patch has a few hundred of them."""
    return PatchNetwork(surface, target_edge_length=surface.diagonal / 150)


def ring(n, centre, radius, start=0.0):
    angles = start + 2 * np.pi * np.arange(n) / n
    return np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles)])


def add_loop(network, points):
    corners = [network.add_corner(p) for p in points]
    sides = [network.add_side(a, b) for a, b in zip(corners, corners[1:] + corners[:1])]
    return corners, sides


@pytest.fixture
def spot(surfaces):
    return surfaces["spot"]


@pytest.mark.parametrize("name, n, centre, radius", [
    ("spot", 5, (0.0, 0.25), 0.12), ("spot", 6, (0.0, 0.25), 0.14),
    ("bunny", 5, (0.0, 0.0), 0.02), ("bunny", 6, (0.0, 0.0), 0.022),
])
def test_pentagons_and_hexagons_fill_on_the_surface(surfaces, name, n, centre, radius):
    network = fine(surfaces[name])
    _, sides = add_loop(network, on_surface(network.surface, name, ring(n, centre, radius, start=0.3)))
    patch = network.add_patch(sides)
    assert network.problem(patch) is None
    assert network.patch_mesh(patch).pattern.startswith("pent-" if n == 5 else "hex-")
    assert [len(network.side_points(s)) - 1 for s in network.patch(patch).sides] == network.patch_counts(patch)
    check_on_surface_and_facing(network, patch)
    check_welded(network)


def lens(network, bulge=0.08):
    """Two corners joined by their geodesic and by a side drawn through points bulging to one side of it."""
    a, b = on_surface(network.surface, "spot", [(-0.1, 0.1), (0.1, 0.1)])
    drawn = on_surface(network.surface, "spot", [(-0.06, 0.1 + bulge * 0.8), (0.0, 0.1 + bulge), (0.06, 0.1 + bulge * 0.8)])
    start, end = network.add_corner(a), network.add_corner(b)
    traced = network.add_side(start, end)
    bent = network.add_side(start, end, curve=drawn)
    return start, end, traced, bent, drawn


def test_a_traced_and_a_drawn_side_between_two_corners_make_a_two_sided_patch(spot):
    network = fine(spot)
    start, end, traced, bent, drawn = lens(network)
    assert isinstance(network.side(bent).source, DrawnCurve)
    # The drawn side passes through the drawn points, and ends at its corners.
    curve = network.side(bent).curve
    assert all(np.linalg.norm(curve - p, axis=1).min() < 1e-12 for p in drawn)
    assert np.array_equal(curve[0], network.corner(start).position)
    assert np.array_equal(curve[-1], network.corner(end).position)
    patch = network.add_patch([traced, bent])
    assert network.patch(patch).n_sides == 2
    assert network.patch_mesh(patch).pattern.startswith("digon-")
    check_on_surface_and_facing(network, patch)
    check_welded(network)


def test_two_traced_sides_between_the_same_corners_are_refused(spot):
    network = fine(spot)
    start, end, traced, _, _ = lens(network)
    with pytest.raises(NetworkError, match=f"already joined by side {traced}"):
        network.add_side(end, start)


@pytest.mark.parametrize("curve, message", [
    ([[0.0, 0.0, 5.0]], "from the surface, farther than"),
    ([[0.0, np.nan, 0.0]], "finite 3D points"),
    ("abc", "finite 3D points"),
    (np.zeros((0, 3)), "1 to 4096"),
])
def test_a_drawn_curve_off_the_surface_is_refused_and_nothing_changes(spot, curve, message):
    network = fine(spot)
    a, b = (network.add_corner(p) for p in on_surface(spot, "spot", [(-0.1, 0.1), (0.1, 0.1)]))
    with pytest.raises(NetworkError, match=message):
        network.add_side(a, b, curve=curve)
    assert network.sides == {}


def test_moving_a_corner_of_a_drawn_side_deforms_its_drawn_shape_with_it(spot):
    network = fine(spot)
    start, end, traced, bent, drawn = lens(network)
    patch = network.add_patch([traced, bent])
    network.update()
    before = network.side(bent).curve.copy()
    old = network.corner(start).position.copy()
    moved = on_surface(spot, "spot", [(-0.12, 0.09)])[0]
    network.move_corner(start, moved)
    curve = network.side(bent).curve
    assert np.array_equal(curve[0], network.corner(start).position)
    assert spot.closest_points(curve).distances.max() < 1e-9
    # Every drawn point moved by its share of the corner's move (most near that corner, least near the other),
    # and the curve passes through the moved points.
    shift = network.corner(start).position - old
    source = network.side(bent).source
    points, _ = source.deformed(spot, network.corner(start).position, network.corner(end).position)
    moves = np.linalg.norm(points - source.points, axis=1)
    assert moves[0] > moves[-1] > 0 and moves[0] < np.linalg.norm(shift)
    assert all(np.linalg.norm(curve - p, axis=1).min() < 1e-12 for p in points)
    check_on_surface_and_facing(network, patch)
    # Moving the corner back gives back exactly the curve it had.
    network.move_corner(start, old)
    assert np.array_equal(network.side(bent).curve, before)


def mixed_network(surface):
    """A hexagon and a pentagon sharing a side, and a two-sided patch apart from them."""
    network = fine(surface)
    hexagon = on_surface(surface, "spot", ring(6, (0.0, 0.3), 0.12))
    corners, sides = add_loop(network, hexagon)
    outer = [network.add_corner(p) for p in on_surface(surface, "spot", [(0.2, 0.16), (0.3, 0.24), (0.26, 0.36)])]
    # The pentagon: hexagon corners 5 and 0 (their side), then the three outer corners.
    loop = [corners[5], *outer, corners[0]]
    pentagon_sides = [network.add_side(a, b) for a, b in zip(loop, loop[1:])] + [sides[5]]
    patches = [network.add_patch(sides), network.add_patch(pentagon_sides)]
    _, _, traced, bent, _ = lens(network)
    patches.append(network.add_patch([traced, bent]))
    return network, patches


def test_a_mixed_network_welds_into_one_valid_mesh_with_every_shape(spot):
    network, patches = mixed_network(spot)
    assert sorted(network.patch(p).n_sides for p in patches) == [2, 5, 6]
    assert network.problems() == {}
    for p in patches:
        check_on_surface_and_facing(network, p)
    mesh = check_welded(network)
    assert set(np.unique(mesh.face_patches)) == set(patches)


def test_parity_fix_on_a_mixed_network(spot):
    network, patches = mixed_network(spot)
    shared = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    network.set_count(shared, network.side(shared).count + 1)  # the hexagon and the pentagon both odd
    bent = next(s for s in network.sides if isinstance(network.side(s).source, DrawnCurve))
    network.set_count(bent, network.side(bent).count + 1)  # and the two-sided patch
    assert sorted(network.odd_patches()) == sorted(patches)
    fix = network.apply_parity_fix()
    assert len(fix) == 2  # the shared side once for both of its patches, one side of the lens
    assert network.odd_patches() == [] and network.problems() == {}
    check_welded(network)


def test_sessions_of_every_shape_round_trip_bit_for_bit(spot, tmp_path):
    surface_file = tmp_path / "spot.obj"
    shutil.copy(MESHES / "spot.obj", surface_file)
    network, _ = mixed_network(Surface.load(surface_file))
    network.update()
    path = tmp_path / "mixed.json"
    save_session(network, path)
    record = next(r for r in json.loads(path.read_text())["sides"] if r.get("source") == "drawn")
    assert len(record["through"]) == 3
    loaded = load_session(path)
    assert loaded.update() == []  # quads and curves were stored
    before, after = network.welded_mesh(), loaded.welded_mesh()
    assert before.points.tobytes() == after.points.tobytes() and before.faces.tobytes() == after.faces.tobytes()
    save_session(loaded, tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text() == path.read_text().replace("mixed.json", "again.json")
    # A drawn side deforms the same way after loading.
    bent = record["id"]
    corner = loaded.side(bent).corners[0]
    target = on_surface(loaded.surface, "spot", [(-0.12, 0.09)])[0]
    for net in (network, loaded):
        net.move_corner(corner, target)
    assert np.array_equal(network.side(bent).curve, loaded.side(bent).curve)


def test_a_pentagon_whose_sides_cross_is_still_filled_and_says_why(spot):
    # A pentagram: no region to map through, so the quads are projected (from the mean-value interpolant).
    network = fine(spot)
    _, sides = add_loop(network, on_surface(spot, "spot", ring(5, (0.0, 0.25), 0.12, start=0.3))[[0, 2, 4, 1, 3]])
    patch = network.add_patch(sides)
    mesh = network.patch_mesh(patch)
    assert mesh is not None and mesh.pattern.startswith("pent-")
    assert "sides cross" in network.problem(patch)
    assert spot.closest_points(mesh.points).distances.max() < 1e-6 * spot.diagonal



def sharpest_crease(surface):
    """Midpoint, direction and the two face normals of the surface's sharpest edge."""
    triangles = surface.triangles
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    faces = np.tile(np.arange(len(triangles)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, faces = edges[order], faces[order]
    shared = np.flatnonzero((edges[1:] == edges[:-1]).all(axis=1))
    cosines = (surface.face_normals[faces[shared]] * surface.face_normals[faces[shared + 1]]).sum(axis=1)
    k = shared[np.argmin(cosines)]
    a, b = surface.points[edges[k]]
    return (a + b) / 2, (b - a) / np.linalg.norm(b - a), surface.face_normals[[faces[k], faces[k + 1]]]


@pytest.mark.parametrize("n", [2, 5, 6])
def test_every_shape_fills_over_a_sharp_crease(surfaces, n):
    fandisk = surfaces["fandisk"]
    middle, along, normals = sharpest_crease(fandisk)
    assert normals[0] @ normals[1] < 0.1  # a right angle or sharper
    bisector = normals.sum(axis=0) / np.linalg.norm(normals.sum(axis=0))
    across = np.cross(bisector, along)
    network = fine(fandisk)
    if n == 2:
        # The geodesic along the crease and a side drawn over both of its faces.
        ends, _ = fandisk.project(np.array([middle - 0.35 * along, middle + 0.35 * along]))
        through, _ = fandisk.project(np.array([middle + 0.3 * across, middle + 0.3 * across + 0.1 * along]))
        a, b = network.add_corner(ends[0]), network.add_corner(ends[1])
        patch = network.add_patch([network.add_side(a, b), network.add_side(a, b, curve=through)])
    else:
        angles = 0.3 + 2 * np.pi * np.arange(n) / n
        ring_points = middle + 0.35 * (np.cos(angles)[:, None] * along + np.sin(angles)[:, None] * across)
        _, sides = add_loop(network, fandisk.project(ring_points)[0])
        patch = network.add_patch(sides)
    check_on_surface_and_facing(network, patch)
    assert network.problem(patch) is None
    check_welded(network)


def test_moving_a_corner_of_a_drawn_side_traces_no_geodesic_for_it(spot, monkeypatch):
    from quadcore.network import surface_walk

    network = fine(spot)
    start, end, traced, bent, drawn = lens(network)
    traced_pieces = []
    trace = surface_walk.trace_path
    monkeypatch.setattr(surface_walk, "trace_path", lambda *a, **k: traced_pieces.append(a) or trace(*a, **k))
    network.move_corner(start, on_surface(spot, "spot", [(-0.12, 0.09)])[0])
    # The drawn points are a few edges apart: the side walks between them, deformed.
    assert traced_pieces == []
    assert spot.closest_points(network.side(bent).curve).distances.max() < 1e-9
