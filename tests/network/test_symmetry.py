"""Mirror symmetry (issue 15): every edit made on both halves, and a welded mesh that is exactly symmetric.

Run on exactly symmetric surfaces: the shipped demo pebble (symmetric about
y = 0) and a scan (the Stanford bunny cut at a plane and mirrored,
``tests/data/symmetric_bunny.ply``: its holes and scan noise kept).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial import cKDTree

import quadcore
from quadcore.builders import grid_network
from quadcore.network import NetworkError, PatchNetwork
from quadcore.network.symmetry import SymmetryPlane, find_symmetry, layout_symmetry, mirror_fill
from quadcore.surface import Surface

from conftest import MESHES, check_welded

ASSETS = MESHES.parents[1] / "assets"
SCAN_X = -0.0267  # tests/data/make_meshes.py SYMMETRY_X, as the file's float32 holds it


@pytest.fixture(scope="module")
def scan():
    return Surface.load(MESHES / "symmetric_bunny.ply")


@pytest.fixture(scope="module")
def pebble():
    return Surface.load(ASSETS / "demo_surface.ply")


def scan_plane(surface) -> tuple[str, float]:
    return find_symmetry(surface)


def scan_grid(surface, columns=2, rows=3, count=6):
    """A grid on the right half of the scan's face, its left column on the plane, with symmetry on."""
    network = PatchNetwork(surface)
    network.set_symmetry(*scan_plane(surface))
    offset = network.symmetry[1]
    grid_network(surface, center=[offset + 0.01 * columns, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0],
                 width=0.02 * columns, height=0.06, columns=columns, rows=rows, count=count, network=network)
    return network


def seam_point(surface, y, z):
    """The scan's vertex on its plane of symmetry nearest (y, z)."""
    seam = surface.points[surface.points[:, 0] == find_symmetry(surface)[1]]
    return seam[np.argmin(np.linalg.norm(seam[:, 1:] - [y, z], axis=1))]


def plane_of(network) -> SymmetryPlane:
    axis, offset = network.symmetry
    return SymmetryPlane("xyz".index(axis), offset)


def assert_symmetric(network, surface):
    """The welded mesh is conforming and exactly symmetric, on the surface, facing out; return it."""
    return assert_mirror_image(network, check_welded(network), surface)


def assert_mirror_image(network, mesh, surface):
    """A welded mesh is exactly symmetric, on the surface, facing out (conforming or not); return it."""
    plane = plane_of(network)
    size = surface.diagonal
    distance, image = cKDTree(mesh.points).query(plane.reflect(mesh.points))
    assert distance.max() <= 1e-9 * size, "a vertex's mirror image is not a vertex"
    # Faces map onto faces (turned round).
    faces = {tuple(sorted(f)) for f in mesh.faces.tolist()}
    assert {tuple(sorted(f)) for f in image[mesh.faces].tolist()} == faces
    # On the plane exactly, and the plane crossed by no face except one that is its own mirror.
    height = plane.distance(mesh.points)
    on_plane = image == np.arange(mesh.n_vertices)
    assert (height[on_plane] == 0.0).all()
    corner_heights = height[mesh.faces]
    across = (corner_heights > 0).any(axis=1) & (corner_heights < 0).any(axis=1)
    for f in np.flatnonzero(across):
        assert sorted(image[mesh.faces[f]]) == sorted(mesh.faces[f]), "a face crosses the plane"
    # On the surface, and facing the way it does.
    closest = surface.closest_points(mesh.points)
    assert closest.distances.max() <= 1e-6 * size
    p = mesh.points[mesh.faces]
    normals = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    centres = surface.closest_points(p.mean(axis=1))
    facing = np.einsum("ij,ij->i", normals, surface.face_normals[centres.triangles])
    assert (facing > 0).mean() > 0.97
    return mesh


def patch_points(network, patch):
    return np.array(network.patch_mesh(patch).points)


# ---------------------------------------------------------------- detection
def test_find_symmetry_offers_the_plane_of_symmetric_surfaces_and_none_for_others(scan, pebble, surfaces):
    axis, offset = find_symmetry(scan)
    assert axis == "x" and offset == pytest.approx(SCAN_X, abs=1e-7)
    assert find_symmetry(pebble) == ("y", 0.0)
    # The scanned bunny and Fandisk are not symmetric; Spot's vertices are (about x = 0), its triangles not.
    for name in ("bunny", "fandisk", "spot"):
        assert find_symmetry(surfaces[name]) is None
        assert PatchNetwork(surfaces[name]).suggested_symmetry() is None
    network = PatchNetwork(scan)
    assert network.suggested_symmetry() == (axis, offset)
    assert network.symmetry is None  # offered, not turned on


def test_symmetry_on_an_asymmetric_surface_or_bad_axis_is_refused_and_changes_nothing(surfaces, pebble):
    network = PatchNetwork(surfaces["spot"])
    with pytest.raises(NetworkError, match="not symmetric about x = 0.*symmetrize the surface"):
        network.set_symmetry("x")
    assert network.symmetry is None
    network = PatchNetwork(pebble)
    for axis in ("w", 1, ""):
        with pytest.raises(NetworkError, match="'x', 'y' or 'z'"):
            network.set_symmetry(axis)
    with pytest.raises(NetworkError, match="finite number"):
        network.set_symmetry("y", float("nan"))
    network.set_symmetry("Y")
    assert network.symmetry == ("y", 0.0)
    network.set_symmetry(None)
    assert network.symmetry is None


def test_a_mirror_patch_s_fill_lays_the_mirror_image_of_its_source_s(pebble):
    # Every alternative of the mirror's counts, translated by mirror_fill, fills the source's counts with
    # the same pattern, each side's boundary valences those of its mirror side, reversed.
    from quadcore.network.embed import EmbeddingPrecompute

    def side_valences(quad):
        valence = np.bincount(np.asarray(quad.faces).ravel(), minlength=len(quad.uv))
        return [tuple(valence[ids]) for ids in EmbeddingPrecompute(quad).side_vertices]

    checked = 0
    for counts in ([4, 6, 4, 2], [10, 2, 2, 2], [6, 3, 5], [8, 2, 4], [3, 2, 1, 1, 1], [9, 3, 2, 5, 7, 4], [12, 8]):
        n = len(counts)
        mirrored = [counts[0]] + counts[:0:-1]
        for alternative in quadcore.alternatives(mirrored):
            source = quadcore.quadrangulate(counts, fill=mirror_fill(alternative.choice, n))
            image = alternative.build()
            assert source.pattern == image.pattern
            assert all(side_valences(image)[i] == side_valences(source)[(-i) % n][::-1] for i in range(n))
            checked += 1
    assert checked > 30
    # And the mirror patch in a network names its own sides: its pattern side 0 is the mirror of the source's.
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    points, _ = pebble.project(np.array([[-0.6, -1, -0.3], [0.6, -1, -0.3], [0.6, -1, 0.4], [-0.6, -1, 0.4]]))
    corners = [network.add_corner(p) for p in points]
    patch = network.add_patch([network.add_side(a, b, c) for a, b, c in
                               zip(corners, corners[1:] + corners[:1], (10, 2, 2, 2))])
    mirror = network.patch_mirror(patch)
    quad, image = network.patch_mesh(patch).quad, network.patch_mesh(mirror).quad
    assert list(image.sides) == network.patch_counts(mirror)
    for j in range(4):
        assert network.patch(mirror).sides[image.caller_side(j)] == \
            network.side_mirror(network.patch(patch).sides[quad.caller_side(j)])
    assert mirror_fill(quadcore.FillChoice(quad.pattern, quad.rotation, quad.mirrored), 4) == \
        quadcore.FillChoice(image.pattern, image.rotation, image.mirrored)


# ---------------------------------------------------------------- corners
def test_a_corner_gets_its_mirror_and_one_near_the_plane_lies_on_it(scan):
    network = PatchNetwork(scan)
    network.set_symmetry(*scan_plane(scan))
    plane = plane_of(network)
    right, _ = scan.project(np.array([[SCAN_X + 0.02, 0.09, 0.05]]))
    corner = network.add_corner(right[0])
    mirror = network.corner_mirror(corner)
    assert mirror != corner and network.corner_mirror(mirror) == corner
    assert np.array_equal(network.corner(mirror).position, plane.reflect(network.corner(corner).position))
    # Placed on the other half: the id returned is the corner clicked, its mirror made too.
    left, _ = scan.project(np.array([[SCAN_X - 0.015, 0.1, 0.05]]))
    clicked = network.add_corner(left[0])
    assert plane.distance(network.corner(clicked).position) < 0
    assert np.linalg.norm(network.corner(clicked).position - left[0]) < 1e-9
    assert len(network.corners) == 4
    # Near the plane (0.4% of the size): on it exactly, its own mirror, on the surface.
    height = scan.points[:, 0] - plane.offset
    near = scan.points[np.flatnonzero((height > 0.0005) & (height < 0.001) & (scan.points[:, 2] > 0.03))[0]]
    middle = network.add_corner(near)
    position = network.corner(middle).position
    assert network.corner_mirror(middle) == middle and position[0] == plane.offset
    assert scan.closest_points(position).distances[0] < 1e-9 * scan.diagonal


def test_dragging_corners_moves_both_and_one_on_the_plane_stays_on_it(scan):
    network = scan_grid(scan)
    plane = plane_of(network)
    on_plane = [c for c in network.corners if network.corner_mirror(c) == c]
    assert len(on_plane) == 4  # the grid's left column
    corner = on_plane[1]
    start = network.corner(corner).position.copy()
    network.move_corner(corner, start + [0.002, 0.0008, 0.0])  # dragged off the plane: slides along it
    moved = network.corner(corner).position
    assert moved[0] == plane.offset and moved[1] == pytest.approx(start[1] + 0.0008, abs=3e-4)
    assert scan.closest_points(moved).distances[0] < 1e-9 * scan.diagonal
    derived = next(c for c in network.corners if plane.distance(network.corner(c).position) < 0)
    source = network.corner_mirror(derived)
    target, _ = scan.project(network.corner(derived).position[None] + [-0.001, 0.0005, 0.0])
    network.move_corner(derived, target[0])
    assert np.array_equal(network.corner(derived).position, plane.reflect(network.corner(source).position))
    assert np.linalg.norm(network.corner(derived).position - target[0]) < 1e-9
    assert_symmetric(network, scan)
    # Off the plane, a corner cannot reach it (it would meet its mirror).
    before = network.to_dict()
    with pytest.raises(NetworkError, match="stays on its side of the symmetry plane"):
        network.move_corner(derived, network.corner(source).position)
    assert network.to_dict() == before


# ---------------------------------------------------------------- sides and patches
def test_sides_patches_counts_and_fills_are_made_on_both_halves(pebble):
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    points, _ = pebble.project(np.array([[-0.6, -1, -0.3], [0.6, -1, -0.3], [0.6, -1, 0.4], [-0.6, -1, 0.4]]))
    corners = [network.add_corner(p) for p in points]
    sides = [network.add_side(a, b) for a, b in zip(corners, corners[1:] + corners[:1])]
    patch = network.add_patch(sides)
    assert len(network.corners) == 8 and len(network.sides) == 8 and len(network.patches) == 2
    mirror = network.patch_mirror(patch)
    assert {network.side_mirror(s) for s in sides} == set(network.patch(mirror).sides)
    network.set_count(sides[0], 12)
    assert network.side(network.side_mirror(sides[0])).count == 12
    # Editing the mirror edits the source.
    network.set_count(network.side_mirror(sides[1]), 5)
    assert network.side(sides[1]).count == 5
    with pytest.raises(NetworkError, match="mirror images"):
        network.set_counts({sides[2]: 7, network.side_mirror(sides[2]): 9})
    network.set_counts({sides[2]: 8, sides[3]: 5})
    assert [network.side(network.side_mirror(s)).count for s in sides] == [12, 5, 8, 5]
    alternative = list(quadcore.alternatives(network.patch_counts(patch)))[1]
    network.set_fill(patch, alternative.choice)
    assert network.patch(mirror).fill == mirror_fill(alternative.choice, 4)
    assert network.patch_mesh(patch).pattern == alternative.pattern
    mesh = assert_symmetric(network, pebble)
    # The mirror patch's vertices are the exact reflection of its source's.
    assert np.array_equal(patch_points(network, mirror), plane_of(network).reflect(patch_points(network, patch)))
    assert mesh.n_faces == 2 * network.patch_mesh(patch).n_faces
    network.remove_patch(mirror)
    assert not network.patches
    network.remove_side(sides[0])
    assert len(network.sides) == 6
    network.remove_corner(corners[2])
    assert len(network.corners) == 6 and len(network.sides) == 2


def test_a_side_crossing_the_plane_gets_a_corner_on_it_and_a_straddling_patch_is_its_own_mirror(scan):
    network = PatchNetwork(scan)
    network.set_symmetry(*scan_plane(scan))
    plane = plane_of(network)
    top, right = scan.project(np.array([[SCAN_X, 0.11, 0.04], [SCAN_X + 0.02, 0.09, 0.05]]))[0]
    apex = network.add_corner(top)
    corner = network.add_corner(right)
    first = network.add_side(apex, corner, 6)
    across = network.add_side(corner, network.corner_mirror(corner), 8)  # crosses the plane
    bottom = network.side(across).corners[1]
    assert network.corner_mirror(bottom) == bottom and network.corner(bottom).position[0] == plane.offset
    assert network.side(network.side_mirror(across)).corners == (network.corner_mirror(corner), bottom)
    assert network.side(across).count == 4
    # The loop as clicked (apex, corner, its mirror): the split side stands for both its pieces.
    patch = network.add_patch([first, across, network.side_mirror(first)])
    assert network.patch_mirror(patch) == patch and network.patch(patch).n_sides == 4
    assert sorted(network.patch_counts(patch)) == [4, 4, 6, 6]
    assert_symmetric(network, scan)


def test_a_patch_straddling_the_plane_gets_a_symmetric_fill_and_exactly_symmetric_quads(scan):
    network = PatchNetwork(scan)
    network.set_symmetry(*scan_plane(scan))
    plane = plane_of(network)
    right = scan.project(np.array([[SCAN_X + 0.015, 0.1, 0.045]]))[0][0]
    top, bottom = seam_point(scan, 0.12, 0.03), seam_point(scan, 0.085, 0.05)
    apex, corner, foot = (network.add_corner(p) for p in (top, right, bottom))
    upper, lower = network.add_side(apex, corner, 6), network.add_side(corner, foot, 4)
    patch = network.add_patch([upper, lower, network.side_mirror(lower), network.side_mirror(upper)])
    assert network.patch_mirror(patch) == patch
    assert network.problem(patch) is None
    mesh = assert_symmetric(network, scan)
    # Counts whose default fill is lopsided: the fill chosen is a symmetric one.
    network.set_count(upper, 6)
    network.set_count(lower, 9)
    counts = network.patch_counts(patch)
    corner_map = network._mirror._corner_map(network.patch(patch))
    assert layout_symmetry(quadcore.quadrangulate(counts, selection="quality"), corner_map) is None
    assert layout_symmetry(network.patch_mesh(patch).quad, corner_map) is not None
    assert network.problem(patch) is None
    # The lopsided fill forced: reported, not silently exported as if symmetric.
    lopsided = quadcore.quadrangulate(counts, selection="quality")
    network.set_fill(patch, quadcore.FillChoice(lopsided.pattern, lopsided.rotation, lopsided.mirrored,
                                                dict(lopsided.controls)))
    assert "straddles the symmetry plane but no fill its fill choice allows is symmetric" in network.problem(patch)
    network.set_fill(patch, quadcore.FillChoice())
    assert network.problem(patch) is None
    mesh = assert_symmetric(network, scan)
    # A quad straddling the plane is symmetric about its diagonal: the plane runs through quads, so
    # one half of the mesh has no seam of edges on it, and exporting one is refused, saying so.
    on_plane = np.flatnonzero(plane.distance(mesh.points) == 0)
    assert len(on_plane) > 2  # the two corners, and the diagonal's vertices between them
    with pytest.raises(NetworkError, match=f"patch {patch} straddles the symmetry plane with quads across it"):
        network.welded_mesh(half="positive")


def test_a_patch_across_the_plane_that_is_not_symmetric_is_refused(pebble):
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    # Round the pebble's end: corners on the front and the back.
    front, back, top = pebble.project(np.array([[1.3, -0.4, 0.0], [1.3, 0.5, 0.2], [1.2, 0.0, 0.5]]))[0]
    a, b, c = (network.add_corner(p) for p in (front, back, top))
    assert network.corner_mirror(c) == c
    sides = [network.add_side(a, c), network.add_side(c, b)]
    before = network.to_dict()
    with pytest.raises(NetworkError, match="not its own mirror image"):
        network.add_patch(sides + [network.add_side(b, a)])
    assert set(network.patches) == set()
    del before


# ---------------------------------------------------------------- parity
def test_parity_fix_is_the_minimal_symmetric_fix(scan):
    network = scan_grid(scan, columns=2, rows=2, count=4)
    plane_sides = [s for s in network.sides if network.side_mirror(s) == s]
    assert plane_sides
    # One side on the plane odd: the fix changes it alone (weight 1), not two mirror sides.
    network.set_count(plane_sides[0], 5)
    assert len(network.odd_patches()) == 2
    fix = network.parity_fix()
    assert list(fix) == [plane_sides[0]]
    # A pair made odd: the fix is one pair, each side and its mirror alike.
    off_plane = next(s for s in network.sides if network.side_mirror(s) not in (s, None)
                     and len(network.side_patches(s)) == 2)
    network.apply_parity_fix()
    network.set_count(off_plane, 5)
    fix = network.parity_fix()
    assert len(fix) == 2 and set(fix) == {off_plane, network.side_mirror(off_plane)}
    assert fix[off_plane] == fix[network.side_mirror(off_plane)]
    network.apply_parity_fix()
    assert network.odd_patches() == []
    assert_symmetric(network, scan)


# ---------------------------------------------------------------- whole meshes, undo, sessions
def test_the_demo_session_mirrored_exports_exactly_symmetric(pebble, tmp_path):
    network = quadcore.load_session(ASSETS / "demo_session.json")
    n_patches = len(network.patches)
    network.set_symmetry(*network.suggested_symmetry())  # y = 0: the front's network mirrored onto the back
    assert len(network.patches) == 2 * n_patches
    mesh = assert_symmetric(network, network.surface)
    assert mesh.n_faces == 2 * sum(network.patch_mesh(p).n_faces for p in network.patches
                                   if network.patch_mesh(p) and plane_of(network).distance(
                                       network.corner(network.patch_corners(p)[0]).position) < 0)
    half = network.welded_mesh(half="negative")
    assert half.n_faces * 2 == mesh.n_faces
    path = tmp_path / "half.obj"
    half.save(path)
    assert path.read_text().count("\nf ") == half.n_faces


def test_a_scan_grid_exports_symmetric_and_its_half_has_the_seam_on_the_plane(scan):
    network = scan_grid(scan, columns=2, rows=3)
    mesh = assert_symmetric(network, scan)
    plane = plane_of(network)
    half = network.welded_mesh(half="positive")
    assert half.n_faces * 2 == mesh.n_faces
    seam = np.flatnonzero(np.abs(plane.distance(half.points)) < 1e-9 * scan.diagonal)
    assert len(seam) == 3 * 6 + 1 and (plane.distance(half.points[seam]) == 0.0).all()
    # Mirrored by a modifier: the half and its reflection welded on the seam give the whole mesh back.
    both = np.vstack([half.points, plane.reflect(half.points)])
    assert len(np.unique(np.round(both, 12), axis=0)) == mesh.n_vertices
    with pytest.raises(NetworkError, match="'positive' or 'negative'"):
        network.welded_mesh(half="left")
    network.set_symmetry(None)
    with pytest.raises(NetworkError, match="only with symmetry on"):
        network.welded_mesh(half="positive")


def test_delete_and_undo_by_records_is_bit_exact_and_keeps_the_pairs(scan):
    network = scan_grid(scan)
    mesh = network.welded_mesh()
    derived = next(c for c in network.corners if plane_of(network).distance(network.corner(c).position) < 0)
    sides = network.corner_sides(derived)
    patches = sorted({p for s in sides for p in network.side_patches(s)})
    records = network.records(corners=[derived], sides=sides, patches=patches)
    # The mirrors come with the records.
    assert {c["id"] for c in records["corners"]} == {derived, network.corner_mirror(derived)}
    pairs = {c: network.corner_mirror(c) for c in network.corners}
    network.remove_corner(derived)
    assert derived not in network.corners and pairs[derived] not in network.corners
    network.restore(json.loads(json.dumps(records)))
    assert {c: network.corner_mirror(c) for c in network.corners} == pairs
    again = network.welded_mesh()
    assert np.array_equal(again.points, mesh.points) and np.array_equal(again.faces, mesh.faces)
    # Edits after the restore are still mirrored.
    network.set_count(sides[0], 9)
    assert network.side(network.side_mirror(sides[0])).count == 9


def test_sessions_keep_the_symmetry_and_older_sessions_still_open(scan, tmp_path):
    network = scan_grid(scan)
    network.set_count(next(iter(network.sides)), 8)
    network.apply_parity_fix()
    mesh = network.welded_mesh()
    path = tmp_path / "mirrored.json"
    quadcore.save_session(network, path)
    loaded = quadcore.load_session(path)
    assert loaded.symmetry == network.symmetry
    assert {c: loaded.corner_mirror(c) for c in loaded.corners} == {c: network.corner_mirror(c)
                                                                    for c in network.corners}
    assert {p: loaded.patch_mirror(p) for p in loaded.patches} == {p: network.patch_mirror(p)
                                                                   for p in network.patches}
    again = loaded.welded_mesh()
    assert np.array_equal(again.points, mesh.points) and np.array_equal(again.faces, mesh.faces)
    side = next(iter(loaded.sides))
    loaded.set_count(side, 3)
    assert loaded.side(loaded.side_mirror(side)).count == 3
    # A session written before symmetry existed has none.
    assert quadcore.load_session(ASSETS / "demo_session.json").symmetry is None
    data = network.to_dict()
    data["symmetry"] = {"axis": "q"}
    with pytest.raises(NetworkError, match="'x', 'y' or 'z'"):
        PatchNetwork.from_dict(data, scan)


def test_turning_symmetry_off_and_on_again_pairs_without_making_anything(scan):
    network = scan_grid(scan)
    before = network.to_dict()
    axis, offset = network.symmetry
    network.set_symmetry(None)
    network.set_count(next(iter(network.sides)), 6)  # unmirrored now, but the same count
    network.set_symmetry(axis, offset)
    assert network.to_dict() == before
    # A half built with symmetry off is mirrored when it is turned on.
    half = PatchNetwork(scan)
    grid_network(scan, center=[offset + 0.02, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.04,
                 height=0.06, columns=2, rows=3, count=6, network=half)
    assert len(half.patches) == 6
    half.set_symmetry(axis, offset)
    assert len(half.patches) == 12
    assert_symmetric(half, scan)


def test_strip_steps_and_density_changes_are_mirrored(scan):
    network = scan_grid(scan, columns=2, rows=3)
    derived = next(s for s in network.sides if network.side_mirror(s) not in (s, None)
                   and plane_of(network).distance(network.side(s).curve).max() < 0
                   and len(network.strip(s)) > 1)
    strip = network.strip(derived)
    network.step_strip(derived, 2)
    for s in strip:
        assert network.side(network.side_mirror(s)).count == network.side(s).count
    mirrored = [network.side_mirror(s) for s in strip]
    assert all(network.side(s).count == 8 for s in mirrored)
    network = scan_grid(scan, columns=2, rows=3, count=None)  # default counts, recounted with the density
    before = {s: network.side(s).count for s in network.sides}
    network.set_target_edge_length(network.target_edge_length / 2)
    assert all(network.side(s).count > before[s] for s in network.sides)
    for s in network.sides:
        assert network.side(network.side_mirror(s)).count == network.side(s).count
    assert network.odd_patches() == []
    assert_symmetric(network, scan)


def test_a_stroke_on_either_half_is_made_on_both_and_oversketching_a_side_redraws_its_mirror(scan):
    network = scan_grid(scan, columns=2, rows=3)
    plane = plane_of(network)
    n_patches = len(network.patches)
    # Across a patch of the left (mirror) half, from the middle of one side to the middle of the opposite
    # one: it splits the patch in two.
    patch = next(p for p in network.patches if network.patch_mirror(p) != p
                 and max(plane.distance(network.corner(c).position) for c in network.patch_corners(p)) < -0.005)
    upright = [s for s in network.patch(patch).sides
               if abs(np.subtract(*(network.corner(c).position[1] for c in network.side(s).corners))) > 0.01]
    ends = [network.side(s).curve[len(network.side(s).curve) // 2] for s in upright]
    stroke, _ = scan.project(np.linspace(ends[0], ends[1], 30))
    change = network.add_stroke(stroke)
    assert change.sides_added and change.corners_added
    for c in network.corners:
        assert network.corner_mirror(c) is not None
    for s in network.sides:
        assert network.side_mirror(s) is not None
    for p in network.patches:
        assert network.patch_mirror(p) is not None
    assert len(network.patches) == n_patches + 2
    assert_symmetric(network, scan)
    # Oversketch a mirror side: its source follows.
    side = next(s for s in network.sides if network.side_mirror(s) not in (s, None)
                and plane.distance(network.side(s).curve).max() < 0)
    curve = network.side(side).curve
    bent = curve[len(curve) // 2] + [0.0, 0.002, 0.0]
    network.set_side_curve(side, scan.project(bent[None])[0])
    source = network.side_mirror(side)
    assert network.side(source).source.kind == "drawn"
    assert np.array_equal(network.side(side).curve, plane.reflect(network.side(source).curve))
    assert_symmetric(network, scan)


def front_loop(surface, middle=0.1, points=80):
    """A closed stroke on the pebble's front (x > 0) across its plane of symmetry y = 0, off centre."""
    t = np.linspace(0.0, 2.0 * np.pi, points)
    return surface.project(np.stack([np.full_like(t, 1.6), 0.4 * np.cos(t) + middle, 0.3 * np.sin(t)], 1))[0]


@pytest.mark.parametrize("middle", [0.1, -0.1])
def test_a_loop_across_the_plane_is_cut_there_and_becomes_a_patch_that_is_its_own_mirror(pebble, middle):
    network = PatchNetwork(pebble)
    network.set_symmetry(*network.suggested_symmetry())
    plan = network.plan_stroke(front_loop(pebble, middle))
    before = network.to_dict()
    undo = network.records(**plan.touched)
    change = network.add_stroke(plan)
    # Two corners exactly on the plane, on the surface's section by it, where the loop crosses it.
    assert len(network.corners) == 2
    for c in network.corners:
        assert network.corner_mirror(c) == c
        assert network.corner(c).position[1] == 0.0
        assert pebble.closest_points(network.corner(c).position[None]).distances[0] <= 1e-9 * pebble.diagonal
    # The part on the half with more of the loop, and its mirror: one patch across the plane.
    a, b = sorted(network.sides)
    assert network.side_mirror(a) == b
    assert np.array_equal(plane_of(network).reflect(network.side(a).curve), network.side(b).curve)
    kept = network.side(a) if (network.side(a).curve[:, 1] * middle >= 0).all() else network.side(b)
    assert (np.abs(kept.curve[:, 1] - middle) <= 0.4 + 1e-3).all()  # the drawn half, not a guess
    assert change.patches_added == {0} and network.patch_mirror(0) == 0
    assert network.patch_mesh(0) is not None
    assert_symmetric(network, pebble)
    # Undone by its records, to the bit.
    with network.batch():
        for p in change.patches_added:
            network.remove_patch(p)
        for s in change.sides_added:
            if s in network.sides:
                network.remove_side(s)
        for c in change.corners_added:
            if c in network.corners:
                network.remove_corner(c)
    network.restore(quadcore.network.removed_records(undo, change))
    after = network.to_dict()
    del before["next_ids"], after["next_ids"]
    assert after == before


def test_a_stroke_from_one_half_to_the_other_ends_on_the_plane_mirrored(pebble):
    network = PatchNetwork(pebble)
    network.set_symmetry(*network.suggested_symmetry())
    # Most of it on the +y half: that part is kept, the bit past the plane is left to the mirror.
    stroke, _ = pebble.project(np.stack([np.full(40, 1.6), np.linspace(0.5, -0.2, 40), np.zeros(40)], 1))
    network.add_stroke(stroke)
    heights = sorted(float(network.corner(c).position[1]) for c in network.corners)
    assert len(heights) == 3 and heights[1] == 0.0 and heights[0] == -heights[2] and heights[2] > 0.3
    assert len(network.sides) == 2 and all(network.side_mirror(s) not in (s, None) for s in network.sides)


def test_turning_symmetry_on_refused_part_way_leaves_the_network_as_it_was(scan):
    network = PatchNetwork(scan)
    top, bottom = seam_point(scan, 0.12, 0.03), seam_point(scan, 0.085, 0.05)
    a, b = network.add_corner(top + [0.0005, 0, 0]), network.add_corner(bottom + [0.0005, 0, 0])
    other = network.add_corner(scan.project(np.array([[SCAN_X + 0.02, 0.1, 0.05]]))[0][0])
    network.add_side(a, other)
    # Drawn from one corner near the plane to the other, far off it: it cannot run along the plane.
    network.add_side(a, b, curve=scan.project(np.array([[SCAN_X + 0.015, 0.1, 0.05]]))[0])
    before = network.to_dict()
    with pytest.raises(NetworkError, match="leaves the plane"):
        network.set_symmetry(*scan_plane(scan))
    assert network.symmetry is None
    after = network.to_dict()
    del before["next_ids"], after["next_ids"]  # ids given out are never given again
    assert after == before


def seam_stroke(surface, y):
    """Surface points seen from +z along x, across the scan's seam (its plane of symmetry) at height y."""
    offset = find_symmetry(surface)[1]
    hits = [surface.ray_pick(np.array([offset + dx, y, 1.0]), np.array([0.0, 0.0, -1.0]))
            for dx in np.linspace(-0.03, 0.03, 30)]
    return np.array([h.points[0] for h in hits if h.hit[0]])


@pytest.mark.parametrize("y", [0.06, 0.07, 0.08, 0.12])
def test_a_stroke_across_the_scans_seam_is_walked_on_the_surface(scan, y):
    # The walk took a point of the far side of the seam's crease for one inside a sliver triangle it
    # projects into (4 mm off its plane) and stopped there: two points on no common triangle (CurveError).
    network = PatchNetwork(scan)
    plan = network.plan_stroke(seam_stroke(scan, y))
    walk = plan.walk
    assert scan.closest_points(walk.points).distances.max() <= 1e-9 * scan.diagonal
    # Every segment of the walk lies in the triangle it names.
    corners = scan.points[scan.triangles[walk.segment_faces]]
    for ends in (walk.points[:-1], walk.points[1:]):
        normals = scan.face_normals[walk.segment_faces]
        assert np.abs(np.einsum("ij,ij->i", ends - corners[:, 0], normals)).max() <= 1e-9 * scan.diagonal
    change = network.add_stroke(plan)
    assert len(change.sides_added) == 1
    # With symmetry on it is cut on the seam and mirrored.
    network = PatchNetwork(scan)
    network.set_symmetry(*find_symmetry(scan))
    network.add_stroke(seam_stroke(scan, y))
    assert any(float(plane_of(network).distance(network.corner(c).position)) == 0.0 for c in network.corners)
    assert len(network.sides) == 2 and network.side_mirror(min(network.sides)) == max(network.sides)


def test_a_loop_across_a_side_along_the_plane_becomes_a_mirror_pair_of_patches(pebble):
    network = PatchNetwork(pebble)
    network.set_symmetry(*network.suggested_symmetry())
    along, _ = pebble.project(np.stack([np.full(40, 1.6), np.zeros(40), np.linspace(-0.5, 0.5, 40)], 1))
    network.add_stroke(along)
    (side,) = network.sides
    assert network.side_mirror(side) == side
    # Split where the loop crosses it: a drawn side put on the plane lay off the mesh edges it was walked
    # across, and splitting it failed (CurveError).
    network.add_stroke(front_loop(pebble))
    assert len(network.patches) == 2
    a, b = sorted(network.patches)
    assert network.patch_mirror(a) == b and not network.problems()
    assert_symmetric(network, pebble)


def test_a_stroke_s_plan_names_the_mirrors_it_will_split_for_the_undo(pebble):
    """With symmetry on a stroke is made on both halves: what it removes on the other half must be in
    ``plan.touched`` too, or an editor recording ``records(**plan.touched)`` cannot undo it."""
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    top = pebble.points[:, 2].max() + 1.0

    def line(a, b):
        return pebble.project(np.linspace(a, b, 40))[0]

    network.add_stroke(line([-0.6, 0.4, top], [0.6, 0.4, top]))
    plan = network.plan_stroke(line([0.0, 0.15, top], [0.0, 0.7, top]))
    before = network.records(**plan.touched)
    change = network.add_stroke(plan)
    assert change.sides_removed and len(change.sides_removed) == 2  # the side crossed and its mirror
    assert change.sides_removed <= set(plan.touched["sides"])
    assert change.patches_removed <= set(plan.touched["patches"])
    assert change.corners_removed <= set(plan.touched["corners"])
    assert {r["id"] for r in before["sides"]} == change.sides_removed


def test_erasing_a_stroke_and_joining_its_corners_makes_both_halves_whole_again(scan):
    """With symmetry on, join_sides joins the mirror corner's sides too (it was refused), so erasing a
    stroke gives back on both halves the sides and the patch it split."""
    network = scan_grid(scan, columns=2, rows=3)
    plane = plane_of(network)
    before = {"patches": len(network.patches), "sides": len(network.sides), "corners": len(network.corners)}
    patch = next(p for p in network.patches if network.patch_mirror(p) != p
                 and max(plane.distance(network.corner(c).position) for c in network.patch_corners(p)) < -0.005)
    upright = [s for s in network.patch(patch).sides
               if abs(np.subtract(*(network.corner(c).position[1] for c in network.side(s).corners))) > 0.01]
    ends = [network.side(s).curve[len(network.side(s).curve) // 2] for s in upright]
    change = network.add_stroke(scan.project(np.linspace(ends[0], ends[1], 30))[0])
    made = sorted(change.corners_added)
    assert len(made) == 4  # two on each half
    stroke_sides = [s for s in network.sides if set(network.side(s).corners) <= set(made)]
    assert len(stroke_sides) == 2  # the stroke and its mirror
    network.remove_side(stroke_sides[0])  # removes its mirror too
    assert not set(stroke_sides) & set(network.sides)
    # Joined at each of the two corners the stroke left on the sides it split, either half: the mirror follows.
    network.join_sides(made[-1])
    rest = [c for c in made if c in network.corners]
    assert len(rest) == 2 and network.corner_mirror(rest[0]) == rest[1]
    network.join_sides(rest[0])
    assert not set(made) & set(network.corners)
    assert {"patches": len(network.patches), "sides": len(network.sides),
            "corners": len(network.corners)} == before
    for kind, ids in (("corner", network.corners), ("side", network.sides), ("patch", network.patches)):
        for key in ids:
            assert getattr(network, f"{kind}_mirror")(key) is not None
    assert_symmetric(network, scan)


def test_a_corner_on_the_plane_is_not_joined_away(pebble):
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    top = pebble.points[:, 2].max() + 1.0
    network.add_stroke(pebble.project(np.linspace([0.4, -0.5, top], [0.4, 0.5, top], 40))[0])
    (on_plane,) = [c for c in network.corners if network.corner_mirror(c) == c]
    assert len(network.corner_sides(on_plane)) == 2
    before = network.to_dict()
    with pytest.raises(NetworkError, match="on the symmetry plane"):
        network.join_sides(on_plane)
    assert network.to_dict() == before


# ------------------------------------------------- pairs found again by a restore
def bumpy_surface(n: int = 60) -> Surface:
    """A closed bumpy surface exactly symmetric about x = 0: a latitude-longitude half (x >= 0, its seam on
    the plane exactly) reflected and welded on the seam."""
    lat = np.linspace(-np.pi / 2, np.pi / 2, n + 1)[:, None]
    lon = np.linspace(-np.pi / 2, np.pi / 2, n + 1)[None, :]
    directions = np.stack(np.broadcast_arrays(np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon),
                                              np.sin(lat) + 0.0 * lon), -1)
    directions[:, [0, -1], 0] = 0.0
    x, y, z = np.moveaxis(directions, -1, 0)
    radius = 1 + 0.15 * np.sin(3 * y + 1) * np.cos(2 * z) + 0.1 * z ** 3 + 0.1 * x ** 2 + 0.01 * np.sin(17 * y + 5 * z)
    half = (directions * radius[..., None]).reshape(-1, 3)
    ids = np.arange(len(half)).reshape(n + 1, n + 1)
    ids[0, :], ids[-1, :] = ids[0, 0], ids[-1, 0]  # the poles
    a, b, c, d = ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]
    triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    triangles = triangles[(triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])
                          & (triangles[:, 0] != triangles[:, 2])]
    seam = half[:, 0] == 0.0
    mirror = np.where(seam, np.arange(len(half)), np.arange(len(half)) + len(half))
    points = np.vstack([half, half * [-1.0, 1.0, 1.0]])
    triangles = np.vstack([triangles, mirror[triangles][:, ::-1]])
    used = np.unique(triangles)
    remap = np.full(len(points), -1)
    remap[used] = np.arange(len(used))
    return Surface(points[used], remap[triangles])


@pytest.fixture(scope="module")
def bumpy():
    return bumpy_surface()


def front_line(surface, a, b, n=150) -> np.ndarray:
    """Surface points seen from -y along the line from ``a`` to ``b`` ((x, z) as fractions of the half size)."""
    centre, half = (surface.points.min(0) + surface.points.max(0)) / 2, np.ptp(surface.points, axis=0) / 2
    t = np.linspace(0.0, 1.0, n)[:, None]
    xz = ((1 - t) * np.asarray(a) + t * np.asarray(b)) * half[[0, 2]] + centre[[0, 2]]
    origins = np.stack([xz[:, 0], np.full(n, centre[1] - 10 * surface.diagonal), xz[:, 1]], 1)
    hits = surface.ray_pick(origins, np.tile([0.0, 1.0, 0.0], (n, 1)))
    return hits.points[hits.hit]


def bumpy_grid(surface) -> PatchNetwork:
    """Symmetry about x = 0 and a grid across the plane: three rows drawn across it, two columns on one half."""
    network = PatchNetwork(surface)
    network.set_symmetry("x", 0.0)
    for v in (-0.45, -0.1, 0.25):
        network.add_stroke(front_line(surface, (-0.75, v), (0.75, v)))
    for u in (-0.55, -0.2):
        network.add_stroke(front_line(surface, (u, -0.65), (u, 0.45)))
    return network


def zigzag(surface, amplitude=0.15, start=-0.62, step=0.02, legs=6) -> np.ndarray:
    """A stroke zigzagging across the plane x = 0, ``legs`` times, seen from -y."""
    turns = [((-1) ** k * amplitude, start + step * k) for k in range(legs + 1)]
    return np.vstack([front_line(surface, turns[k], turns[k + 1], 40) for k in range(legs)])


def state(network) -> dict:
    """The network as a session holds it, every patch meshed, less the id counters (never reused)."""
    network.welded_mesh()
    data = network.to_dict()
    del data["next_ids"]
    return data


def assert_paired(network) -> None:
    """Every element has its mirror, and of a pair of sides only the source records its curve."""
    for kind, ids in (("corner", network.corners), ("side", network.sides), ("patch", network.patches)):
        for key in ids:
            assert getattr(network, f"{kind}_mirror")(key) is not None, f"{kind} {key} lost its mirror"
    curves = {r["id"]: "curve" in r for r in network.to_dict()["sides"]}
    for s in network.sides:
        if network.side_mirror(s) != s:
            assert curves[s] != curves[network.side_mirror(s)], f"sides {s}, {network.side_mirror(s)}"


def stroke_undone_and_redone(network, points):
    """A stroke, undone and redone by its records as an editor does (records(**plan.touched) before it);
    asserts both bit-exact and every pair kept; returns the change."""
    before = state(network)
    plan = network.plan_stroke(points)
    recorded = network.records(**plan.touched)
    change = network.add_stroke(plan)
    after = state(network)
    assert_paired(network)
    added = network.records(sorted(change.corners_added), sorted(change.sides_added), sorted(change.patches_added))
    removed = quadcore.network.removed_records(recorded, change)
    with network.batch():  # removing one of a pair removes both
        for kind, remove in (("patches", network.remove_patch), ("sides", network.remove_side),
                             ("corners", network.remove_corner)):
            for key in sorted(getattr(change, f"{kind}_added")):
                if key in getattr(network, kind):
                    remove(key)
        network.restore(json.loads(json.dumps(removed)))
    assert state(network) == before
    assert_paired(network)
    with network.batch():
        for kind, remove in (("patches", network.remove_patch), ("sides", network.remove_side),
                             ("corners", network.remove_corner)):
            for record in removed[kind]:
                if record["id"] in getattr(network, kind):
                    remove(record["id"])
        network.restore(json.loads(json.dumps(added)))
    assert state(network) == after
    assert_paired(network)
    return change


def test_undo_and_redo_of_a_zigzag_across_the_plane_keep_every_pair_and_later_edits_symmetric(bumpy):
    """A fresh tester's failure: a part of the zigzag ending on the plane split the mirror side beside it
    (the nearer of the two), its piece on the mirror half was made the source and its mirror derived; the
    redo pairs by geometry (the derived one on the mirror half), so the pair was lost, the mirror's curve
    traced again, and the next density change or stroke was asymmetric or raised KeyError."""
    network = bumpy_grid(bumpy)
    assert_symmetric(network, bumpy)
    change = stroke_undone_and_redone(network, zigzag(bumpy))
    assert len(change.corners_added) > 6
    # The zigzag leaves loops unfilled that touch at corners, so the mesh has holes meeting at vertices: its
    # symmetry is checked, not its conformity.
    network.set_target_edge_length(network.target_edge_length * 0.6)
    assert_mirror_image(network, network.welded_mesh(), bumpy)
    stroke_undone_and_redone(network, front_line(bumpy, (0.4, -0.7), (0.4, 0.5)))
    assert_mirror_image(network, network.welded_mesh(), bumpy)


def front_of_pebble(pebble, a, b, n=40) -> np.ndarray:
    """Points of the pebble's front (x > 0) seen from +x along the line from (y, z) = ``a`` to ``b``."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    yz = (1 - t) * np.asarray(a) + t * np.asarray(b)
    hits = pebble.ray_pick(np.c_[np.full(n, 5.0), yz], np.tile([-1.0, 0.0, 0.0], (n, 1)))
    return hits.points[hits.hit]


def test_a_stroke_ending_past_the_plane_beside_a_mirror_side_splits_it_as_a_mirror(pebble):
    """The same, drawn on purpose: the stroke ends a little past the plane y = 0, nearer the mirror side of a
    pair than its source, so it splits the mirror side; the pieces on the mirror half are mirrors."""
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    network.add_stroke(front_of_pebble(pebble, (0.3, -0.6), (0.0, 0.0)))  # a side to the plane, and its mirror
    change = stroke_undone_and_redone(network, front_of_pebble(pebble, (0.03, -0.8), (-0.005, -0.09)))
    plane = plane_of(network)
    assert len(change.sides_removed) == 2  # the mirror side split, and its source with it
    for s in network.sides:
        mirror = network.side_mirror(s)
        if mirror != s:
            assert np.array_equal(plane.reflect(network.side(s).curve), network.side(mirror).curve)
    for c in network.corners:
        assert np.array_equal(plane.reflect(network.corner(c).position),
                              network.corner(network.corner_mirror(c)).position)


def test_a_zigzag_splitting_a_side_along_the_plane_patches_both_halves_from_the_source_half(pebble):
    """A part of the zigzag split the side along the plane beside a patch and its mirror: the stroke's own
    patching made the mirror patch again on the pieces, without the stroke's mirror, so the mirror of the
    source patch was a third patch on a piece ("already borders two patches"), refused part made."""
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    network.add_stroke(front_of_pebble(pebble, (0.3, -0.6), (0.0, 0.0)))
    network.add_stroke(front_of_pebble(pebble, (0.03, -0.8), (-0.005, -0.09)))
    turns = [((-1) ** k * 0.35, -0.55 + 0.04 * k) for k in range(9)]  # (y, z)
    change = stroke_undone_and_redone(network, np.vstack([front_of_pebble(pebble, a, b, 6)
                                                          for a, b in zip(turns, turns[1:])]))
    assert len(change.patches_added) >= 16
    assert_symmetric(network, pebble)


def test_a_stroke_near_the_plane_ending_on_a_corner_of_the_other_half_is_refused_and_changes_nothing(pebble):
    """Within the snap distance of the plane a stroke is made on the half it was drawn on; one that ends on
    a corner of the other half would make a side across the plane, crossing its own mirror."""
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    source = network.add_corner(front_of_pebble(pebble, (0.045, 0.0), (0.045, 0.0), 1)[0])
    derived = network.corner_mirror(source)
    target = network.corner(derived).position
    assert target[1] == -0.045
    before = state(network)
    end = (target[1] + 0.01, target[2] - 0.02)  # within the snap distance of the plane, and of the corner
    with pytest.raises(NetworkError, match="opposite sides of the symmetry plane"):
        network.add_stroke(front_of_pebble(pebble, (0.3, -0.5), end))
    assert state(network) == before
    assert_paired(network)


def test_a_fault_part_way_through_a_mirrored_stroke_leaves_the_network_as_it_was(bumpy, monkeypatch):
    """A stroke across the plane is made part by part: a part failing after others were made (the tester's
    KeyError of a lost pair) is a NetworkError, and what the stroke had made and removed is put back."""
    from quadcore.network.symmetry import Mirror

    network = bumpy_grid(bumpy)
    before = state(network)
    made = Mirror._add_mirror_side
    calls = []

    def failing_third_time(self, source):
        calls.append(source)
        if len(calls) == 3:
            raise KeyError(source)
        return made(self, source)

    monkeypatch.setattr(Mirror, "_add_mirror_side", failing_third_time)
    with pytest.raises(NetworkError, match="KeyError.*nothing was changed"):
        network.add_stroke(zigzag(bumpy))
    assert state(network) == before
    assert_paired(network)
    monkeypatch.setattr(Mirror, "_add_mirror_side", made)
    stroke_undone_and_redone(network, zigzag(bumpy))


def test_a_session_with_a_mirror_side_a_few_bits_off_its_source_s_reflection_opens_paired(pebble):
    """Sessions saved while a pair could be lost (a redo traced the mirror side's curve again) hold both
    sides' curves, a few bits apart: they are paired again, the mirror made the exact reflection."""
    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    network.add_stroke(front_of_pebble(pebble, (0.3, -0.4), (0.5, 0.3)))
    (source,) = [s for s in network.sides if "curve" in network.records(sides=[s], mirrors=False)["sides"][0]]
    mirror = network.side_mirror(source)
    data = network.to_dict()
    records = {r["id"]: r for r in data["sides"]}
    curve = plane_of(network).reflect(np.array(records[source]["curve"]))
    curve[1:-1] += 1e-13 * pebble.diagonal
    records[mirror]["curve"] = curve.tolist()
    opened = PatchNetwork.from_dict(json.loads(json.dumps(data)), pebble)
    assert opened.side_mirror(source) == mirror
    assert np.array_equal(opened.side(mirror).curve, plane_of(opened).reflect(opened.side(source).curve))
    assert_paired(opened)


def test_a_patch_whose_mirror_fails_is_not_made_and_its_sides_keep_their_counts(pebble, monkeypatch):
    from quadcore.network.symmetry import Mirror

    network = PatchNetwork(pebble)
    network.set_symmetry("y")
    corners = [network.add_corner(front_of_pebble(pebble, yz, yz, 1)[0])
               for yz in ((0.2, -0.2), (0.5, -0.2), (0.5, 0.2), (0.2, 0.2))]
    sides = [network.add_side(a, b) for a, b in zip(corners, corners[1:] + corners[:1])]
    network.set_count(sides[0], 5)  # odd: made even when the patch is
    before = state(network)

    def failing(self, source):
        raise KeyError(source)

    monkeypatch.setattr(Mirror, "_add_mirror_patch", failing)
    with pytest.raises(NetworkError, match="KeyError.*nothing was changed"):
        network.add_patch(sides, make_even=True)
    assert state(network) == before
    monkeypatch.undo()
    patch = network.add_patch(sides, make_even=True)
    assert network.patch_mirror(patch) is not None
    assert_symmetric(network, pebble)
