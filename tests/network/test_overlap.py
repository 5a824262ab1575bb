"""Patches that lie over one another are reported, never exported silently; patches that only meet are not.

Every overlap the network reports is checked against the surface by a
brute-force test of our own here: a point inside a piece of one patch's
region (its centroid) lying strictly inside a piece of another's, in the
same surface triangle.
"""

import json

import numpy as np
import pytest

from quadcore.network import PatchNetwork
from quadcore.network.region import PatchRegion
from quadcore.builders import grid_network
from quadcore.session import load_session, save_session
from quadcore.surface import Surface

from conftest import MESHES, make_grid

import make_meshes  # noqa: E402  (tests/data is on the path, see conftest)


def _inside_pieces(region: PatchRegion, points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Whether each point (on surface triangle ``triangles[i]``) lies strictly inside a surface piece of ``region``."""
    n = region.n_surface_faces
    pieces, parents = region.faces[:n], region.parents[:n]
    order = np.argsort(parents)
    first = np.searchsorted(parents[order], triangles, "left")
    last = np.searchsorted(parents[order], triangles, "right")
    inside = np.zeros(len(points), dtype=bool)
    for i in np.flatnonzero(last > first):
        for face in order[first[i]:last[i]]:
            a, b, c = region.points[pieces[face]]
            normal = np.cross(b - a, c - a)
            squared = normal @ normal
            if squared == 0:
                continue
            p = points[i]
            weights = [np.cross(c - b, p - b) @ normal, np.cross(a - c, p - c) @ normal, np.cross(b - a, p - a) @ normal]
            if min(weights) > 1e-7 * squared:
                inside[i] = True
                break
    return inside


def _brute_force_pairs(network) -> set:
    """Pairs of patches with regions where a piece of one has its centroid strictly inside a piece of the other."""
    regions = {p: network.mesher.regions[p][2] for p in network.patches if p in network.mesher.regions}
    regions = {p: r for p, r in regions.items() if isinstance(r, PatchRegion) and network.patch_mesh(p) is not None}
    pairs = set()
    for a, first in regions.items():
        n = first.n_surface_faces
        centroids = first.points[first.faces[:n]].mean(axis=1)
        for b, second in regions.items():
            if a != b and _inside_pieces(second, centroids, first.parents[:n]).any():
                pairs.add((min(a, b), max(a, b)))
    return pairs


def _reported_pairs(network, with_regions_only: bool = False) -> set:
    network.problems()
    pairs = {(min(a, b), max(a, b)) for a in network.patches for b in network.mesher.overlaps.overlapping(a)}
    if with_regions_only:
        mapped = {p for p in network.patches if isinstance(network.mesher.regions.get(p, (0, 0, None))[2], PatchRegion)}
        pairs = {(a, b) for a, b in pairs if a in mapped and b in mapped}
    return pairs


def _moved_across(surfaces, target=(0.0, 0.075, 0.06)):
    """The bunny's 3 x 3 grid with its corner 5 (of patches 0, 1, 3 and 4) moved across patch 4 to its far side."""
    network = make_grid(surfaces["bunny"], "bunny", 3, 3, 6)
    network.update()
    network.regenerated.clear()
    point, _ = network.surface.project(np.array([target]))
    network.move_corner(5, point[0])
    return network


def test_a_corner_moved_across_a_neighbour_reports_the_patches_that_overlap(surfaces):
    network = _moved_across(surfaces)
    problems = network.problems()
    # Patch 5 has no corner that moved, and is not made again; patch 0 now lies over it.
    assert 5 not in network.regenerated and set(network.regenerated) == {0, 1, 3, 4}
    assert network.mesher.overlaps.overlapping(5) == [0, 1, 3]
    assert "the patch overlaps patches 0, 1 and 3 on the surface" in problems[5]
    assert "move the corner" in problems[5] and "fold" not in problems[5]
    # Every pair with regions agrees with the brute-force test; patch 4's sides cross (no region).
    assert _reported_pairs(network, with_regions_only=True) == _brute_force_pairs(network) == {(0, 5), (1, 5), (3, 5)}
    assert "sides cross" in problems[4] and network.mesher.overlaps.overlapping(4) == [0, 3]
    overlapping = {p for p in network.patches if network.mesher.overlaps.overlapping(p)}
    assert overlapping == {0, 1, 3, 4, 5} and overlapping <= set(problems)
    # The welded mesh says how many of its faces lie over other patches, and whose they are.
    welded = network.welded_mesh()
    assert welded.n_overlapping > 0
    assert set(welded.face_patches[welded.overlapping_faces]) == overlapping
    # Moving the corner back clears it all.
    network.move_corner(5, make_grid(surfaces["bunny"], "bunny", 3, 3, 6).corner(5).position)
    assert network.problems() == {} and network.welded_mesh().n_overlapping == 0


def test_a_folded_patch_with_a_neighbour_over_it_says_both(surfaces):
    network = _moved_across(surfaces)
    problems = network.problems()
    # Patch 1 folds, and patch 5 lies over it: its reason says both, and patch 5's says which patches.
    assert network.patch_mesh(1).n_folded and isinstance(network.mesher.regions[1][2], PatchRegion)
    assert "fold" in problems[1] and "overlaps patch 5 on the surface" in problems[1]
    assert "overlaps patches 0, 1 and 3" in problems[5]


def _torus(major=1.0, minor=0.4, around=160, across=64, noise=0.01, seed=1) -> Surface:
    """A closed torus about z, its minor radius jittered by ``noise`` (a scan's roughness)."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, around, endpoint=False),
                       np.linspace(0, 2 * np.pi, across, endpoint=False), indexing="ij")
    r = minor * (1 + noise * rng.standard_normal(u.shape))
    points = np.stack([(major + r * np.cos(v)) * np.cos(u), (major + r * np.cos(v)) * np.sin(u), r * np.sin(v)],
                      axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(around), np.arange(across), indexing="ij")
    a, b = i * across + j, (i + 1) % around * across + j
    c, d = (i + 1) % around * across + (j + 1) % across, i * across + (j + 1) % across
    return Surface(points, np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]))


@pytest.fixture(scope="module")
def torus():
    return _torus()


def _torus_grid(torus):
    return grid_network(torus, center=[2, 0, 0], view=[-1, 0, 0], up=[0, 0, 1], width=1.4, height=0.6, columns=5,
                        rows=3, count=4)


def test_a_clean_grid_on_a_noisy_torus_has_no_overlap(torus):
    network = _torus_grid(torus)
    assert network.problems() == {} and _brute_force_pairs(network) == set()


def test_corners_dragged_across_neighbours_on_a_noisy_torus_are_all_caught(torus):
    """The tester's case: on a noisy torus a neighbour grew over a patch and both stayed fine."""
    rng = np.random.default_rng(0)
    caught = 0
    for _ in range(4):
        network = _torus_grid(torus)
        network.update()
        inner = [c for c in network.corners if len(network.corner_sides(c)) == 4]
        for _ in range(3):
            corner = inner[rng.integers(len(inner))]
            point, _ = torus.project((network.corner(corner).position + rng.normal(0, 0.25, 3))[None])
            network.move_corner(corner, point[0])
        reported = _reported_pairs(network, with_regions_only=True)
        brute = _brute_force_pairs(network)
        # Nothing the brute-force test sees is missed (what it misses, a sliver inside one triangle holding no
        # piece's centroid, is found by the exact areas).
        assert brute <= reported
        caught += len(brute)
        problems = network.problems()
        assert all(a in problems and b in problems for a, b in reported)
    assert caught >= 10


@pytest.mark.parametrize("name, columns, rows, triangles", [
    ("bunny", 3, 3, False), ("bunny", 4, 3, True), ("spot", 3, 3, False), ("spot", 4, 3, True),
    ("fandisk", 3, 3, False), ("fandisk", 4, 3, True),
])
def test_grid_networks_on_the_real_meshes_have_no_overlap(surfaces, name, columns, rows, triangles):
    network = make_grid(surfaces[name], name, columns, rows, 6, triangles=triangles)
    assert network.problems() == {} and network.welded_mesh().n_overlapping == 0
    index = network.mesher.overlaps
    # Not for want of looking: neighbours along a side share the triangles it crosses, and six patches meet at
    # the triangle grid's inner corners, whose triangles they all share.
    beside = [(a, b) for s in network.sides if len(pair := network.side_patches(s)) == 2 for a, b in [pair]]
    for a, b in beside:
        common = np.intersect1d(index._coverage(a).triangles, index._coverage(b).triangles)
        assert len(common) >= 3
    if triangles:
        most = max(network.corners, key=lambda c: len(network.corner_sides(c)))
        around = {p for s in network.corner_sides(most) for p in network.side_patches(s)}
        assert len(around) == 6
        triangle = network.corner(most).triangle
        assert all(triangle in index._coverage(p).triangles for p in around)


def test_the_demo_session_has_no_overlap(demo_network_factory):
    network = demo_network_factory()
    assert network.problems() == {} and _brute_force_pairs(network) == set()


def test_patches_on_the_two_walls_of_a_thin_cylinder_do_not_overlap():
    surface = Surface.load(MESHES / "thin_cylinder.ply")
    network = PatchNetwork(surface)
    outer, inner = make_meshes.CYLINDER_RADIUS, make_meshes.CYLINDER_RADIUS - make_meshes.CYLINDER_WALL
    for radius, reach in ((outer + 0.005, 1.0), (inner - 0.005, 0.8)):
        # The same angles on both walls, 2% of the radius apart: one patch right behind the other.
        angles = np.radians([-30.0, 30.0, 30.0, -30.0]) * reach
        heights = [0.6, 0.6, 1.4, 1.4]
        points = [[radius * np.cos(a), radius * np.sin(a), z] for a, z in zip(angles, heights)]
        corners = [network.add_corner(p) for p in surface.project(np.array(points))[0]]
        network.add_patch([network.add_side(corners[i], corners[(i + 1) % 4], 6) for i in range(4)])
    assert network.problems() == {}
    a, b = network.patches
    assert np.intersect1d(network.mesher.coverage(a).triangles, network.mesher.coverage(b).triangles).size == 0


def test_an_edit_checks_only_the_patches_it_regenerated_and_their_neighbours(surfaces):
    network = make_grid(surfaces["bunny"], "bunny", 6, 6, 4)
    network.update()
    asked = []
    coverage = network.mesher.overlaps.coverage_of
    network.mesher.overlaps.coverage_of = lambda p: asked.append(p) or coverage(p)
    network.regenerated.clear()
    middle = max(network.corners, key=lambda c: len(network.corner_sides(c)) * 1000 - abs(c - 24))
    position = network.corner(middle).position
    network.move_corner(middle, network.surface.project((position + [0.001, 0.001, 0.0])[None])[0][0])
    assert network.problems() == {}
    regenerated = set(network.regenerated)
    assert len(regenerated) == 4
    neighbours = {q for p in regenerated for c in network.patch_corners(p) for s in network.corner_sides(c)
                  for q in network.side_patches(s)}
    assert regenerated <= set(asked) <= neighbours and len(neighbours) < len(network.patches) / 2


def test_a_session_records_the_overlaps_and_opens_without_cutting_a_region(surfaces, tmp_path, monkeypatch):
    from quadcore import mesher

    network = _moved_across(surfaces)
    problems = network.problems()
    path = tmp_path / "overlap.quadfill.json"
    save_session(network, path)
    data = json.loads(path.read_text())
    recorded = {p["id"]: p["quads"]["overlaps"] for p in data["patches"]}
    assert [q for q, _ in recorded[5]] == [0, 1, 3] and recorded[2] == []
    with monkeypatch.context() as patched:
        patched.setattr(mesher, "patch_region", lambda *a: pytest.fail("a region was cut on opening"))
        loaded = load_session(path, network.surface)
        assert loaded.problems() == problems
    assert loaded.welded_mesh().n_overlapping == network.welded_mesh().n_overlapping
    # A pair recorded on one side only still holds (patch 5's list left out, its partners name it).
    one_sided = json.loads(path.read_text())
    next(p for p in one_sided["patches"] if p["id"] == 5)["quads"]["overlaps"] = []
    path.write_text(json.dumps(one_sided))
    assert load_session(path, network.surface).problems() == problems
    # A file from before overlaps were recorded: they are checked on opening.
    for record in data["patches"]:
        record["quads"].pop("overlaps")
    path.write_text(json.dumps(data))
    assert load_session(path, network.surface).problems() == problems
    # A damaged record is refused with the field named.
    data["patches"][0]["quads"]["overlaps"] = [["five", 1.0]]
    path.write_text(json.dumps(data))
    with pytest.raises(Exception, match="'overlaps' must be a list of \\[patch id, shared area\\] pairs"):
        load_session(path, network.surface)


def test_restoring_a_removed_patch_checks_it_again(surfaces):
    network = _moved_across(surfaces)
    records = network.records(patches=[5])
    network.remove_patch(5)
    assert 5 not in network.mesher.overlaps.overlapping(0)
    assert all("overlaps patch" not in r or "5" not in r for r in network.problems().values())
    network.restore(records)
    assert "overlaps patches 0, 1 and 3" in network.problems()[5]
    assert network.mesher.overlaps.overlapping(5) == [0, 1, 3]


def _pieces_in(triangles: np.ndarray, rng) -> np.ndarray:
    """A random triangle inside each triangle (k, 3, 3), turning the same way (a positive barycentric determinant)."""
    # Each corner near a corner of the triangle (so that two pieces overlap in part, mostly), anywhere in it.
    spread = rng.random((len(triangles), 3, 3))
    weights = 0.5 * np.eye(3) + 0.5 * spread / spread.sum(axis=2, keepdims=True)
    turned = np.linalg.det(weights) < 0
    weights[turned] = weights[turned][:, [1, 0, 2]]
    return np.einsum("kij,kjd->kid", weights, triangles)


def _sampled_shared_area(triangle: np.ndarray, first: np.ndarray, second: np.ndarray, n: int = 40000) -> float:
    """The area two pieces of a triangle share, from n points spread uniformly over the triangle."""
    a, b, c = triangle
    u, v = np.random.default_rng(0).random((2, n))
    folded = u + v > 1
    u[folded], v[folded] = 1 - u[folded], 1 - v[folded]
    points = a + np.outer(u, b - a) + np.outer(v, c - a)
    normal = np.cross(b - a, c - a)

    def inside(piece):
        p, q, r = piece
        return ((np.cross(q - p, points - p) @ normal >= 0) & (np.cross(r - q, points - q) @ normal >= 0)
                & (np.cross(p - r, points - r) @ normal >= 0))

    return float((inside(first) & inside(second)).mean() * 0.5 * np.linalg.norm(normal))


def test_the_area_two_pieces_of_a_triangle_share_agrees_with_sampling_it():
    from quadcore.network.overlap import _shared_piece_areas

    rng = np.random.default_rng(7)
    triangles = rng.normal(size=(40, 3, 3))
    first, second = _pieces_in(triangles, rng), _pieces_in(triangles, rng)
    computed = _shared_piece_areas(triangles, first, second)
    sampled = np.array([_sampled_shared_area(t, f, s) for t, f, s in zip(triangles, first, second)])
    whole = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1)
    assert (sampled > 0.02 * whole).sum() >= 10  # the pairs do overlap, not only miss each other
    np.testing.assert_allclose(computed, sampled, atol=0.01 * whole.max())
    # The compiled kernel computes what its plain Python does.
    np.testing.assert_array_equal(computed, _shared_piece_areas.python(triangles, first, second))


def test_a_piece_shares_all_of_itself_with_itself_and_nothing_with_the_rest_of_its_triangle():
    from quadcore.network.overlap import _shared_piece_areas

    a, b, c = np.eye(3)
    middle = (a + b) / 2
    triangle = np.array([[a, b, c]])
    halves = np.array([[a, middle, c]]), np.array([[middle, b, c]])
    np.testing.assert_allclose(_shared_piece_areas(triangle, halves[0], halves[0]), np.sqrt(3) / 4)
    assert abs(_shared_piece_areas(triangle, halves[0], halves[1])[0]) < 1e-15
