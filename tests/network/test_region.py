"""The cut region of a patch and the surface connectivity it walks, checked against the surface itself.

A region must be exactly the part of the surface inside the patch's loop:
its faces lie in their parent triangles and face the same way, its boundary
is the loop and nothing else, and a loop and its reverse cut a closed
surface into two parts whose areas add up to the surface's.  The map onto
the reference polygon must be one-to-one (every face keeps its orientation
in the plane), and locating a point of the polygon must find the face that
holds it.
"""

import numpy as np
import pytest

from quadcore.connectivity import EDGE_INTERIOR, EDGE_NON_MANIFOLD, EDGE_OPEN, Connectivity
from quadcore.layout import reference_polygon
from quadcore.region import RegionError, patch_region
from quadcore.surface import Surface

from conftest import MESHES, make_grid


def _brute_force_neighbours(triangles):
    """Face across every edge by a dictionary of directed edges, and the edge kinds."""
    uses = {}
    for f, tri in enumerate(triangles.tolist()):
        for j in range(3):
            uses.setdefault(frozenset((tri[j], tri[(j + 1) % 3])), []).append((f, tri[j], tri[(j + 1) % 3]))
    neighbours = np.full(triangles.shape, -1)
    kinds = np.full(triangles.shape, EDGE_NON_MANIFOLD)
    for f, tri in enumerate(triangles.tolist()):
        for j in range(3):
            a, b = tri[j], tri[(j + 1) % 3]
            users = uses[frozenset((a, b))]
            if a == b:
                continue
            if len(users) == 1:
                kinds[f, j] = EDGE_OPEN
            elif len(users) == 2:
                (g, c, d), = [u for u in users if u[0] != f] or [(f, a, b)]
                if (c, d) == (b, a) and g != f:
                    neighbours[f, j], kinds[f, j] = g, EDGE_INTERIOR
    return neighbours, kinds


@pytest.mark.parametrize("name", ["holed_sheet.ply", "two_fingers.ply", "folded_sheet.ply"])
def test_face_neighbours_worked_out_on_demand_match_a_brute_force_count(name):
    surface = Surface.load(MESHES / name)
    triangles = surface.triangles
    # Non-manifold on purpose: a triangle repeated, one repeated the wrong way round.
    triangles = np.vstack([triangles, triangles[:1], triangles[7:8, ::-1]])
    expected, kinds = _brute_force_neighbours(triangles)
    topology = Connectivity(triangles, surface.n_points)
    rng = np.random.default_rng(1)
    # Asked in scattered batches, as walks ask, then all at once from the cache.
    for batch in np.array_split(rng.permutation(len(triangles)), 7):
        assert (topology.neighbours(batch) == expected[batch]).all()
    everything = np.arange(len(triangles))
    assert (topology.neighbours(everything) == expected).all()
    assert (topology.edge_kinds(everything) == kinds).all()
    assert (kinds == EDGE_NON_MANIFOLD).any()
    assert (kinds == EDGE_OPEN).any() == (surface.n_boundary_loops > 0)


def _region_of(network, patch_id, reverse=False):
    patch = network.patch(patch_id)
    paths = [network.mesher.side_path(network.side(s)) for s in patch.sides]
    loop = [p if f else p.reversed() for p, f in zip(paths, patch.forward)]
    if reverse:
        loop = [p.reversed() for p in loop[::-1]]
    return loop, patch_region(network.surface, loop, reference_polygon(len(loop)))


def _areas(points, faces):
    corners = points[faces]
    return np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])


def _check_region(surface, loop, region):
    """Faces in their parents, facing as they do; the boundary is the loop, in its direction."""
    faces = region.faces[:region.n_surface_faces]
    parents = region.parents[:region.n_surface_faces]
    normals = _areas(region.points, faces)
    assert (np.einsum("ij,ij->i", normals, surface.face_normals[parents]) > 0).all(), "a face is flipped"
    # Every corner of a face lies in its parent triangle (barycentric coordinates in [0, 1], on its plane).
    corners = surface.points[surface.triangles[parents]]
    for k in range(3):
        point = region.points[faces[:, k]]
        offset = ((point - corners[:, 0]) * surface.face_normals[parents]).sum(axis=1)
        assert np.abs(offset).max() < 1e-9 * surface.diagonal
        e1, e2, d = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0], point - corners[:, 0]
        gram = np.stack([np.stack([(e1 * e1).sum(1), (e1 * e2).sum(1)], 1),
                         np.stack([(e1 * e2).sum(1), (e2 * e2).sum(1)], 1)], 1)
        st = np.linalg.solve(gram, np.stack([(d * e1).sum(1), (d * e2).sum(1)], 1)[..., None])[..., 0]
        bary = np.column_stack([1 - st.sum(1), st])
        assert bary.min() > -1e-7, "a face of the region sticks out of its parent triangle"
    # The open edges are the loop's segments, in the loop's direction.
    directed = {(a, b) for tri in region.faces.tolist() for a, b in zip(tri, tri[1:] + tri[:1])}
    open_edges = {(a, b) for a, b in directed if (b, a) not in directed}
    loop_points = np.vstack([p.points[:-1] for p in loop])
    index = {tuple(p): i for i, p in enumerate(region.points.tolist())}
    ids = [index[tuple(p)] for p in loop_points.tolist()]
    assert open_edges == set(zip(ids, ids[1:] + ids[:1]))
    # One-to-one onto the polygon: every face keeps its orientation there.
    uv = region.uv[region.faces]
    signed = (uv[:, 1, 0] - uv[:, 0, 0]) * (uv[:, 2, 1] - uv[:, 0, 1]) \
        - (uv[:, 1, 1] - uv[:, 0, 1]) * (uv[:, 2, 0] - uv[:, 0, 0])
    assert (signed > 0).all()


@pytest.mark.parametrize("name", ["spot", "fandisk"])
@pytest.mark.parametrize("triangles", [False, True])
def test_a_loop_and_its_reverse_cut_a_closed_surface_into_two_exact_parts(surfaces, name, triangles):
    surface = surfaces[name]
    network = make_grid(surface, name, columns=3, rows=2, count=5, triangles=triangles)
    total = 0.5 * np.linalg.norm(_areas(surface.points, surface.triangles), axis=1).sum()
    # A patch whose sides touch (two geodesics through one saddle vertex of Fandisk) has no region;
    # the network says so, and the rest are checked.
    touching = {p for p, reason in network.problems().items() if "touch" in reason}
    assert len(touching) <= 1
    for p in sorted(set(network.patches) - touching):
        loop, inside = _region_of(network, p)
        back, outside = _region_of(network, p, reverse=True)
        _check_region(surface, loop, inside)
        _check_region(surface, back, outside)
        area = sum(0.5 * np.linalg.norm(_areas(r.points, r.faces), axis=1).sum() for r in (inside, outside))
        assert area == pytest.approx(total, rel=1e-9)
        # Each surface triangle is covered exactly once by the two parts together.
        covered = np.zeros(surface.n_triangles)
        for r in (inside, outside):
            np.add.at(covered, r.parents, 0.5 * np.linalg.norm(_areas(r.points, r.faces), axis=1))
        whole = 0.5 * np.linalg.norm(_areas(surface.points, surface.triangles), axis=1)
        assert np.allclose(covered, whole, rtol=1e-7, atol=1e-15 * whole.max())


def test_regions_of_lopsided_patches_on_the_bunny_are_exact(bunny):
    network = make_grid(bunny, "bunny", columns=3, rows=2, count=3, triangles=True)
    for p in network.patches:
        loop, region = _region_of(network, p)
        _check_region(bunny, loop, region)


def _one_patch_region(bunny):
    network = make_grid(bunny, "bunny", columns=1, rows=1, count=4)
    return _region_of(network, 0)[1]


def _assert_located(region, uv, faces, bary):
    """The faces hold the points, at those barycentric coordinates."""
    corners = region.uv[region.faces[faces]]
    assert np.abs(np.einsum("nk,nkd->nd", bary, corners) - uv).max() < 1e-9
    assert bary.min() >= 0.0


def test_locating_points_of_the_polygon_finds_the_face_that_holds_them(bunny):
    region = _one_patch_region(bunny)
    rng = np.random.default_rng(3)
    uv = rng.uniform(0.0, 1.0, size=(2000, 2))
    faces, bary = region.locate(uv)
    _assert_located(region, uv, faces, bary)
    # Walking from a face nearby finds the same point.
    start, _ = region.locate(np.clip(uv + rng.normal(scale=0.05, size=uv.shape), 0.0, 1.0))
    walked, walked_bary = region.locate(uv, hint=start)
    assert np.abs(np.einsum("nk,nkd->nd", walked_bary, region.uv[region.faces[walked]]) - uv).max() < 1e-9
    # A point outside the polygon gets the nearest boundary point's face.
    faces, bary = region.locate(np.array([[1.5, 0.5], [-0.2, -0.2]]), hint=faces[:2])
    points = np.einsum("nk,nkd->nd", bary, region.uv[region.faces[faces]])
    assert np.allclose(points, [[1.0, 0.5], [0.0, 0.0]], atol=1e-3)


def test_the_walk_from_a_neighbouring_face_reaches_the_face_holding_each_point(bunny):
    from quadcore.network.region import INSIDE, WALK_STEPS, _walk_to_faces

    region = _one_patch_region(bunny)
    rng = np.random.default_rng(5)
    uv = rng.uniform(0.05, 0.95, size=(500, 2))
    holding, _ = region.locate(uv)
    across = region._build_across()
    # Start each walk on a face next to the one holding the point (or on it, at the rim).
    hint = across[holding, rng.integers(0, 3, size=len(uv))]
    hint = np.where(hint >= 0, hint, holding)

    def walk(function):
        faces, bary = np.full(len(uv), -1, dtype=np.int64), np.zeros((len(uv), 3))
        function(uv, hint, region.uv, region.faces, across, WALK_STEPS, INSIDE, faces, bary)
        return faces, bary

    faces, bary = walk(_walk_to_faces)
    reached = faces >= 0
    assert reached.mean() > 0.95  # a step or two; the rest go to the bucket grid
    corners = region.uv[region.faces[faces[reached]]]
    assert np.abs(np.einsum("nk,nkd->nd", bary[reached], corners) - uv[reached]).max() < 1e-9
    assert bary[reached].min() >= -INSIDE
    python_faces, python_bary = walk(_walk_to_faces.python)
    np.testing.assert_array_equal(faces, python_faces)
    np.testing.assert_array_equal(bary, python_bary)

    # With no hints, each walk starts where the one before ended (the first at the nearest centroid):
    # every point of a patch's layout is reached, and one outside the polygon is left to the grid.
    layout = np.array([[x, y] for y in np.linspace(0.1, 0.9, 9) for x in np.linspace(0.1, 0.9, 9)])
    layout = np.insert(layout, 40, [1.5, 0.5], axis=0)
    faces, bary = np.full(len(layout), -1, dtype=np.int64), np.zeros((len(layout), 3))
    _walk_to_faces(layout, np.full(len(layout), -1), region.uv, region.faces, across, len(region.faces), INSIDE,
                   faces, bary)
    assert faces[40] == -1 and (np.delete(faces, 40) >= 0).all()
    reached = faces >= 0
    corners = region.uv[region.faces[faces[reached]]]
    assert np.abs(np.einsum("nk,nkd->nd", bary[reached], corners) - layout[reached]).max() < 1e-9


def test_a_loop_whose_sides_cross_is_refused(bunny):
    network = make_grid(bunny, "bunny", columns=1, rows=1, count=4)
    loop, _ = _region_of(network, 0)
    # Swap two sides' order: the loop then runs into itself.
    with pytest.raises(RegionError):
        patch_region(bunny, [loop[0], loop[2].reversed(), loop[1].reversed(), loop[3]], reference_polygon(4))


def _mean_value_residual(region):
    """How far each interior vertex's image is from the mean-value average of its neighbours' images."""
    n = len(region.points)
    faces = region.faces
    boundary = np.zeros(n, dtype=bool)
    directed = {(a, b) for tri in faces.tolist() for a, b in zip(tri, tri[1:] + tri[:1])}
    for a, b in directed:
        if (b, a) not in directed:
            boundary[a] = boundary[b] = True
    totals = np.zeros(n)
    sums = np.zeros((n, 2))
    for tri in faces:
        for j in range(3):
            i, k, m = tri[j], tri[(j + 1) % 3], tri[(j + 2) % 3]
            a, b = region.points[k] - region.points[i], region.points[m] - region.points[i]
            half = np.tan(0.5 * np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))
            for other, edge in ((k, a), (m, b)):
                weight = half / np.linalg.norm(edge)
                totals[i] += weight
                sums[i] += weight * region.uv[other]
    inner = ~boundary
    return np.abs(sums[inner] / totals[inner, None] - region.uv[inner]).max()


def test_the_band_solve_and_the_sparse_solve_give_the_same_mean_value_map(bunny, monkeypatch):
    import quadcore.region as region_module

    network = make_grid(bunny, "bunny", columns=3, rows=2, count=4)
    calls = []
    band_solve = region_module.scipy.linalg.lapack.dgbsv
    monkeypatch.setattr(region_module.scipy.linalg.lapack, "dgbsv",
                        lambda *args, **kwargs: calls.append(1) or band_solve(*args, **kwargs))
    loop, banded = _region_of(network, 0)
    assert calls, "a patch of the bunny's 3 x 2 grid is solved as a band"
    monkeypatch.setattr(region_module, "BAND_SOLVE_LIMIT", 0)
    _, sparse = _region_of(network, 0)
    assert len(calls) == 1, "with no band allowed, the sparse LU solves it"
    assert np.array_equal(banded.faces, sparse.faces)
    assert np.abs(banded.uv - sparse.uv).max() < 1e-12
    # Both are the mean-value map: every interior vertex at the weighted mean of its neighbours.
    assert _mean_value_residual(banded) < 1e-9
    _check_region(bunny, loop, banded)


def test_a_few_points_of_the_polygon_are_located_without_the_bucket_grid(bunny):
    region = _one_patch_region(bunny)
    rng = np.random.default_rng(5)
    uv = rng.uniform(0.0, 1.0, size=(40, 2))
    faces, bary = region.locate(uv)
    assert region._grid is None, "a few points walk from the nearest centroid's face"
    _assert_located(region, uv, faces, bary)
    # Asked for many points, the grid is made, and finds them too.
    many, many_bary = region.locate(np.vstack([uv, rng.uniform(0.0, 1.0, size=(len(region.faces), 2))]))
    assert region._grid is not None
    _assert_located(region, uv, many[:40], many_bary[:40])


def test_a_region_with_one_interior_vertex_maps_it_to_its_neighbours_mean():
    # A 3 x 3 grid of vertices in the plane, the patch on its border: the
    # centre is the only interior vertex, and has no interior neighbour.
    from quadcore.network import PatchNetwork

    xs, ys = np.meshgrid(np.arange(3.0), np.arange(3.0))
    points = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(9)])
    cells = [(3 * j + i, 3 * j + i + 1, 3 * j + i + 4, 3 * j + i + 3) for j in range(2) for i in range(2)]
    triangles = np.array([t for a, b, c, d in cells for t in ((a, b, c), (a, c, d))])
    surface = Surface(points, triangles)
    network = PatchNetwork(surface)
    corners = [network.add_corner(points[v]) for v in (0, 2, 8, 6)]
    sides = [network.add_side(corners[k], corners[(k + 1) % 4], 2) for k in range(4)]
    patch = network.add_patch(sides)
    loop, region = _region_of(network, patch)
    centre = np.flatnonzero((region.points == [1.0, 1.0, 0.0]).all(axis=1))
    assert len(centre) == 1
    assert np.allclose(region.uv[centre[0]], [0.5, 0.5], atol=1e-12)
    _check_region(surface, loop, region)
    assert network.patch_mesh(patch).n_faces == 4
