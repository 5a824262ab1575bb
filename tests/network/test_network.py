"""The patch network on real surfaces: geometry, welding, incremental updates, events."""

import numpy as np
import pytest

from quadcore.network import NetworkError, PatchNetwork

from conftest import check_welded, make_grid

ON_SURFACE = 1e-9  # relative to the surface's bounding box diagonal


@pytest.fixture(scope="module")
def networks(surfaces):
    built = {}
    for name in ("bunny", "spot", "fandisk"):
        for triangles in (False, True):
            network = make_grid(surfaces[name], name, columns=3, rows=2, count=6, triangles=triangles)
            network.update()
            built[name, triangles] = network
    return built


@pytest.mark.parametrize("name", ["bunny", "spot", "fandisk"])
@pytest.mark.parametrize("triangles", [False, True])
def test_every_vertex_is_on_the_surface_and_the_mesh_is_welded(networks, name, triangles):
    network = networks[name, triangles]
    assert network.problems() == {}
    mesh = check_welded(network)
    distances = network.surface.closest_points(mesh.points).distances
    assert distances.max() < ON_SURFACE * network.surface.diagonal
    assert mesh.n_faces == sum(network.patch_mesh(p).quad.n_faces for p in network.patches)


@pytest.mark.parametrize("name", ["bunny", "spot", "fandisk"])
def test_quads_face_along_the_surface_normal_without_folds(networks, name):
    network = networks[name, False]
    for p in network.patches:
        mesh = network.patch_mesh(p)
        assert mesh.min_scaled_jacobian > 0, f"patch {p} folds"
        assert 0 < mesh.mean_scaled_jacobian <= 1


def test_triangle_patches_on_a_smooth_surface_do_not_fold(networks):
    network = networks["bunny", True]
    assert all(network.patch_mesh(p).min_scaled_jacobian > 0 for p in network.patches)
    assert {network.patch_mesh(p).pattern[:3] for p in network.patches} == {"tri"}


def test_triangle_patches_across_fandisk_creases_do_not_fold(networks):
    # Some of these patches straddle the 90-degree creases, where closest
    # points pile up on the crease line and used to fold quads over it.
    network = networks["fandisk", True]
    assert all(network.patch_mesh(p).min_scaled_jacobian > 0 for p in network.patches)


def _straddling_network(surface, inset, drop, count, skew, triangles):
    """Patches across Fandisk's straight crease between its top face (z = 0) and its side face (x = max)."""
    x = surface.bounds[1, 0]
    network = PatchNetwork(surface)
    y0, y1 = 16.6, 17.2
    c = [network.add_corner([x - inset, y0, 0.0]), network.add_corner([x, y0 + skew, -drop]),
         network.add_corner([x, y1 + skew, -drop]), network.add_corner([x - inset, y1, 0.0])]
    sides = [network.add_side(c[i], c[(i + 1) % 4], count) for i in range(4)]
    if triangles:
        diagonal = network.add_side(c[0], c[2], count)
        network.add_patch([sides[0], sides[1], diagonal])
        network.add_patch([diagonal, sides[2], sides[3]])
    else:
        network.add_patch(sides)
    return network


@pytest.mark.parametrize("triangles", [False, True])
@pytest.mark.parametrize("inset, drop", [(0.4, 0.3), (0.3, 0.4), (0.6, 0.2), (0.2, 0.45)])
def test_patches_straddling_one_crease_between_flat_faces_do_not_fold(surfaces, inset, drop, triangles):
    surface = surfaces["fandisk"]
    top, side = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    for count in (4, 10, 16):
        network = _straddling_network(surface, inset, drop, count, 0.2, triangles)
        corners = [network.corner(c) for c in network.corners]
        # Two corners on each flat face: the patches fold the crease between them.
        assert sorted(int(np.argmax([surface.face_normals[c.triangle] @ top, surface.face_normals[c.triangle] @ side]))
                      for c in corners) == [0, 0, 1, 1]
        mesh = check_welded(network)
        assert surface.closest_points(mesh.points).distances.max() < ON_SURFACE * surface.diagonal
        for p in network.patches:
            quads = network.patch_mesh(p)
            normals = surface.face_normals[quads.embedded.triangles]
            assert (normals @ top > 0.99).any() and (normals @ side > 0.99).any()  # on both faces
            assert quads.min_scaled_jacobian > 0, f"{count} edges a side: patch {p} folds over the crease"


def test_side_points_are_shared_exactly(networks):
    network = networks["bunny", False]
    for s in network.sides:
        users = network.side_patches(s)
        expected = network.side_points(s)
        for p in users:
            patch, mesh = network.patch(p), network.patch_mesh(p)
            i = patch.sides.index(s)
            ids = mesh.embedded.topology.side_vertices[i]
            got = mesh.points[ids] if patch.forward[i] else mesh.points[ids][::-1]
            assert np.array_equal(got, expected)


def test_shared_side_count_change_regenerates_both_neighbours_and_nothing_else(surfaces):
    network = make_grid(surfaces["bunny"], "bunny", columns=3, rows=2, count=6)
    network.update()
    before = {p: network.patch_mesh(p) for p in network.patches}
    shared = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    neighbours = set(network.side_patches(shared))
    opposite = {p: network.patch(p).sides[(network.patch(p).sides.index(shared) + 2) % 4] for p in neighbours}
    changes = []
    network.subscribe(changes.append)
    network.regenerated.clear()
    with network.batch():
        network.set_count(shared, 8)
        for s in opposite.values():  # keep both patches even
            network.set_count(s, network.side(s).count + 2)
    assert len(changes) == 1
    touched = changes[0].patches_changed
    assert neighbours <= touched
    assert sorted(network.update()) == sorted(touched)
    assert set(network.regenerated) == set(touched)
    for p in network.patches:
        if p in touched:
            assert network.patch_mesh(p) is not before[p]
        else:
            assert network.patch_mesh(p) is before[p]
    for p in neighbours:
        assert 8 in network.patch_counts(p)
    check_welded(network)


def test_odd_patch_is_reported_and_the_fix_makes_every_patch_even(surfaces):
    network = make_grid(surfaces["spot"], "spot", columns=2, rows=2, count=4)
    shared = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    network.set_count(shared, 5)
    assert network.odd_patches() == sorted(network.side_patches(shared))
    assert set(network.problems()) == set(network.side_patches(shared))
    fix = network.parity_fix()
    assert list(fix) == [shared]  # one change: the side that broke them
    network.apply_parity_fix()
    assert network.odd_patches() == [] and network.problems() == {}
    check_welded(network)


def test_new_patch_gets_an_even_total_from_its_free_sides(surfaces):
    surface = surfaces["spot"]
    network = PatchNetwork(surface)
    points = surface.ray_pick([[x, 5, z] for x, z in [(-0.2, 0.0), (0.2, 0.0), (0.2, 0.4), (-0.2, 0.4)]],
                              [0, -1, 0]).points
    corners = [network.add_corner(p) for p in points]
    sides = [network.add_side(corners[i], corners[(i + 1) % 4], count=c) for i, c in enumerate([3, 2, 2, 2])]
    patch = network.add_patch(sides)
    assert sum(network.patch_counts(patch)) % 2 == 0
    assert network.patch_mesh(patch) is not None


def test_default_count_follows_length_and_target(surfaces):
    surface = surfaces["spot"]
    network = PatchNetwork(surface, target_edge_length=0.05)
    a = network.add_corner(surface.ray_pick([0.013, 5, 0.0], [0, -1, 0]).points[0])
    b = network.add_corner(surface.ray_pick([0.013, 5, 0.4], [0, -1, 0]).points[0])
    side = network.side(network.add_side(a, b))
    # Even (a patch of default sides needs no parity fix), edges closest to the target.
    assert side.count == 2 * max(1, round(side.length / 0.1))
    assert side.count_is_default
    assert side.length >= np.linalg.norm(network.corner(a).position - network.corner(b).position)


def _loop_turn(network, patch_id):
    """Vector area of a patch's corner loop along the mean surface normal at its corners (positive: counter-clockwise)."""
    corners = np.array([network.corner(c).position for c in network.patch_corners(patch_id)])
    triangles = [network.corner(c).triangle for c in network.patch_corners(patch_id)]
    relative = corners - corners.mean(axis=0)
    area = 0.5 * np.cross(relative, np.roll(relative, -1, axis=0)).sum(axis=0)
    return float(area @ network.surface.face_normals[triangles].sum(axis=0))


def _cyclic(sequence):
    return {tuple(sequence[k:] + sequence[:k]) for k in range(len(sequence))}


@pytest.mark.parametrize("given", ["counter-clockwise", "clockwise"])
def test_patches_are_counter_clockwise_about_the_normal_whatever_order_given(surfaces, given):
    grid = make_grid(surfaces["bunny"], "bunny", columns=1, rows=1, count=4)
    (patch,) = grid.patches.values()
    assert _loop_turn(grid, patch.id) > 0  # the grid's own patch, as a reference
    network = PatchNetwork(grid.surface)
    copies = {c: network.add_corner(grid.corner(c).position) for c in grid.corners}
    sides = {s: network.add_side(*(copies[c] for c in grid.side(s).corners), count=4) for s in grid.sides}
    order = list(patch.sides) if given == "counter-clockwise" else list(patch.sides[::-1])
    made = network.add_patch([sides[s] for s in order])
    corners = network.patch_corners(made)
    # Counter-clockwise about the surface normal, checked on the surface, not against the network's own test...
    assert _loop_turn(network, made) > 0
    # ...the same cycle of corners as the grid's patch, never its reverse...
    reference = [copies[c] for c in grid.patch_corners(patch.id)]
    assert tuple(corners) in _cyclic(reference)
    # ...side 0 kept first, and quads that face out of the surface.
    assert network.patch(made).sides[0] == sides[order[0]]
    assert network.patch_mesh(made).min_scaled_jacobian > 0
    assert network.problems() == {}


def test_deleting_a_corner_removes_its_sides_and_patches(surfaces):
    network = make_grid(surfaces["bunny"], "bunny", columns=2, rows=2, count=4)
    centre = next(c for c in network.corners if len(network.corner_sides(c)) == 4)
    changes = []
    network.subscribe(changes.append)
    network.remove_corner(centre)
    assert len(changes) == 1
    assert changes[0].corners_removed == {centre}
    assert len(changes[0].sides_removed) == 4 and len(changes[0].patches_removed) == 4
    assert network.patches == {}
    assert centre not in network.corners and len(network.sides) == 8
    assert network.welded_mesh().n_faces == 0


def test_moving_a_corner_regenerates_only_its_patches(surfaces):
    network = make_grid(surfaces["bunny"], "bunny", columns=3, rows=1, count=4)
    network.update()
    corner = next(iter(network.corners))  # the grid's first corner: one patch
    changes = []
    network.subscribe(changes.append)
    network.move_corner(corner, network.corner(corner).position + [0.002, 0.002, 0.0])
    assert changes[0].corners_moved == {corner}
    assert changes[0].patches_changed == {0}
    assert network.update() == [0]
    check_welded(network)


def test_moving_a_corner_back_restores_it_and_its_quads_bit_for_bit(surfaces):
    surface = surfaces["bunny"]
    network = make_grid(surface, "bunny", columns=2, rows=2, count=4)
    # The centre corner, where re-projecting its position would move it by a
    # rounding step: the case undo used to get wrong.
    centre = next(c for c in network.corners if len(network.corner_sides(c)) == 4)
    origin = network.corner(centre).position.copy()
    for step in range(1, 20):
        network.move_corner(centre, origin + step * np.array([0.0003, -0.0002, 0.0]))
        start = network.corner(centre).position.copy()
        if not np.array_equal(surface.closest_points(start).points[0], start):
            break
    else:
        pytest.fail("no corner position that re-projecting moves")
    before = {p: (network.patch_mesh(p).points.copy(), network.patch_mesh(p).faces.copy())
              for p in network.patches}
    curves = {s: network.side(s).curve.copy() for s in network.sides}
    off = start + [0.003, 0.002, 0.004]  # off the surface: projected onto it
    network.move_corner(centre, off)
    moved = network.corner(centre).position
    assert np.linalg.norm(moved - off) > 1e-4
    assert surface.closest_points(moved).distances[0] < ON_SURFACE * surface.diagonal
    network.move_corner(centre, start)
    assert np.array_equal(network.corner(centre).position, start)
    for s, curve in curves.items():
        assert np.array_equal(network.side(s).curve, curve)
    for p, (points, faces) in before.items():
        mesh = network.patch_mesh(p)
        assert np.array_equal(mesh.points, points) and np.array_equal(mesh.faces, faces)


def test_a_corner_placed_on_the_surface_is_kept_as_given(surfaces):
    surface = surfaces["spot"]
    network = PatchNetwork(surface)
    hit = surface.ray_pick([0.0, -5.0, 0.3], [0.0, 1.0, 0.0])
    corner = network.add_corner(hit.points[0])
    assert np.array_equal(network.corner(corner).position, hit.points[0])
    assert network.corner(corner).triangle == surface.closest_points(hit.points[0]).triangles[0]


def test_pattern_controls_regenerate_one_patch(surfaces):
    network = make_grid(surfaces["bunny"], "bunny", columns=2, rows=1, count=4)
    network.update()
    network.set_controls(0, {"bogus_control": 3})
    assert network.update() == [0]
    assert network.patch_mesh(0) is None and "bogus" in network.problem(0)
    network.set_controls(0, {})
    assert network.patch_mesh(0) is not None


@pytest.mark.parametrize("edit, message", [
    (lambda n, s: n.add_patch(s[:1]), "2 to 6 sides"),
    (lambda n, s: n.add_patch([s[0], s[2], s[1], s[3]]), "closed loop"),
    (lambda n, s: n.add_patch(s), "opposite sides"),
    (lambda n, s: n.set_count(s[0], 0), "at least 1"),
    (lambda n, s: n.add_side(0, 0), "two different corners"),
    (lambda n, s: n.add_side(*n.side(s[0]).corners), "already joined"),
    (lambda n, s: n.remove_side(999), "no side"),
    (lambda n, s: n.add_corner("abc"), "finite 3D point"),
    (lambda n, s: n.add_corner([1e400, 0, 0]), "finite 3D point"),
])
def test_invalid_edits_are_refused_and_change_nothing(surfaces, edit, message):
    network = make_grid(surfaces["bunny"], "bunny", columns=1, rows=1, count=4)
    sides = list(network.patch(0).sides)
    before = (network.corners.keys(), network.sides.keys(), network.patches.keys(),
              {s: network.side(s).count for s in network.sides})
    with pytest.raises(NetworkError, match=message):
        edit(network, sides)
    after = (network.corners.keys(), network.sides.keys(), network.patches.keys(),
             {s: network.side(s).count for s in network.sides})
    assert before == after


def test_export_writes_readable_obj_and_ply(networks, tmp_path):
    import pyvista as pv

    mesh = networks["spot", False].welded_mesh()
    for suffix in (".obj", ".ply"):
        path = tmp_path / f"quads{suffix}"
        mesh.save(path)
        read = pv.read(path)
        assert read.n_points == mesh.n_vertices and read.n_cells == mesh.n_faces
        assert np.allclose(read.points, mesh.points, atol=1e-6)
    ascii_path = tmp_path / "ascii.ply"
    mesh.save(ascii_path, binary=False)
    assert pv.read(ascii_path).n_cells == mesh.n_faces


@pytest.mark.parametrize("settings, message", [
    ({"target_edge_length": "1"}, "positive number, got '1'"),
    ({"target_edge_length": True}, "positive number"),
    ({"target_edge_length": -1.0}, "positive number"),
    ({"target_edge_length": 10**400}, "positive number"),  # beyond float: np.isfinite raised TypeError
    ({"smoothing_rounds": -3}, "whole number in 0..100, got -3"),
    ({"smoothing_rounds": 101}, "0..100"),
    ({"smoothing_rounds": 2.5}, "whole number"),
])
def test_bad_network_settings_are_refused(surfaces, settings, message):
    with pytest.raises(NetworkError, match=message):
        PatchNetwork(surfaces["bunny"], **settings)


def test_a_corner_dragged_past_its_neighbour_reports_the_folded_quads(demo_network_factory):
    # Corner 1 of the demo session dragged past corner 2 turns patch 1's
    # quads over; the mesh is kept (the editor shows where), never silently.
    network = demo_network_factory()
    assert network.problems() == {}
    start = network.corner(1).position.copy()
    point, _ = network.surface.project(np.array([[-0.2, -1.0, -0.2]]))
    network.move_corner(1, point[0])
    problems = network.problems()
    folded = {p for p in network.patches if network.patch_mesh(p).n_folded}
    assert folded and set(problems) == folded
    for p in folded:
        mesh = network.patch_mesh(p)
        assert mesh.min_scaled_jacobian <= 0
        assert "fold" in problems[p] and f"{mesh.n_folded} of {mesh.n_faces} quads" in problems[p]
    welded = network.welded_mesh()
    assert welded.n_folded == sum(network.patch_mesh(p).n_folded for p in folded)
    assert set(welded.face_patches[welded.folded_faces]) == folded
    # Moving it back clears the report.
    network.move_corner(1, start)
    assert network.problems() == {} and network.welded_mesh().n_folded == 0


def test_folds_the_boundary_decides_are_told_from_the_embeddings(surfaces):
    # A 2/1/1 triangle is one quad of boundary points only, the middle of its
    # 2-edge side a 180 degree corner: whatever it scores, the boundary
    # decided it. The quads of an even grid, with interior vertices, are not.
    from quadcore.embed import pinned_quads, quad_normals

    def pinned(network, p):
        mesh = network.patch_mesh(p)
        topology = mesh.embedded.topology
        return pinned_quads(topology, mesh.points, quad_normals(topology, mesh.embedded.triangles, network.surface))

    grid = make_grid(surfaces["bunny"], "bunny", columns=1, rows=1, count=2)
    network = PatchNetwork(grid.surface)
    corners = [network.add_corner(grid.corner(c).position) for c in grid.patch_corners(0)[:3]]
    sides = [network.add_side(corners[0], corners[1], 2), network.add_side(corners[1], corners[2], 1),
             network.add_side(corners[2], corners[0], 1)]
    lone = network.add_patch(sides)
    assert network.patch_mesh(lone).n_faces == 1
    assert pinned(network, lone).all()
    even = make_grid(surfaces["bunny"], "bunny", columns=2, rows=2, count=6)
    for p in even.patches:
        assert not pinned(even, p).any()


def test_a_strip_of_quads_pressed_against_a_side_comes_undone(surfaces):
    # A 2/15/1 triangle on Spot's flank (a cell of a 3 x 2 grid network):
    # the region's map squeezes a row of interior vertices against the
    # 2-edge side, and no single vertex can move out of the fold on its own
    # (4 quads folded, down to -0.18, before the joint untangling).
    surface = surfaces["spot"]
    network = PatchNetwork(surface)
    corners = [network.add_corner(point) for point in ([-0.07033333333333332, 0.8237498835186479, -0.25],
                                                      [-0.237, 0.23897195205551736, 0.2],
                                                      [-0.07033333333333332, 0.32067667381380716, 0.2])]
    counts = [2, 15, 1]
    patch = network.add_patch([network.add_side(corners[i], corners[(i + 1) % 3], counts[i]) for i in range(3)])
    mesh = network.patch_mesh(patch)
    assert mesh.n_faces == 22 and mesh.embedded.topology.patch.pattern == "tri-3"
    assert mesh.n_folded == 0 and mesh.min_scaled_jacobian > 0
    assert network.problems() == {} and network.welded_mesh().n_folded == 0
    # Still on the surface, inside the patch's own region.
    region = network.mesher.region(network.patch(patch))
    interior = mesh.embedded.topology.interior
    assert np.isin(mesh.embedded.triangles[interior], region.parents).all()
    closest = surface.closest_points(mesh.points)
    assert closest.distances.max() <= ON_SURFACE * surface.diagonal
