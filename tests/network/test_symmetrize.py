"""Symmetrizing a nearly symmetric surface (issue 15): one half cut at the plane, mirrored and welded to it.

Run on Spot (its vertices symmetric about x = 0, 108 of its triangles with no
mirror image, so symmetry is refused on it as it is), on Spot and the
symmetric bunny scan with seeded noise added (near symmetric only), and on
small sheets made to put vertices just off the plane.
"""

from __future__ import annotations

import numpy as np
import pytest

import quadcore
from quadcore.builders import grid_network
from quadcore.network import NetworkError, PatchNetwork
from quadcore.network.symmetry import SymmetryPlane, find_symmetry, mirror_maps
from quadcore.network.symmetrize import (NEAR_SYMMETRY_TOLERANCE, PLANE_SNAP, find_near_symmetry, near_asymmetry,
                                         symmetrized_surface)
from quadcore.surface import Surface, SurfaceError

from conftest import MESHES
from test_symmetry import assert_symmetric


def noisy(surface: Surface, amount: float, seed: int) -> Surface:
    """The surface with every vertex moved at random, ``amount`` of its diagonal (standard deviation) per axis."""
    rng = np.random.default_rng(seed)
    return Surface(surface.points + rng.normal(scale=amount * surface.diagonal, size=surface.points.shape),
                   surface.triangles)


@pytest.fixture(scope="module")
def noisy_spot(surfaces):
    return noisy(surfaces["spot"], 0.001, seed=5)


@pytest.fixture(scope="module")
def noisy_scan():
    return noisy(Surface.load(MESHES / "symmetric_bunny.ply"), 0.0005, seed=3)


def directed_edges(triangles: np.ndarray) -> np.ndarray:
    return np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])


def fans_per_vertex(triangles: np.ndarray) -> np.ndarray:
    """How many fans (triangles joined through edges at the vertex) meet at each vertex: 1 where it is manifold."""
    n_triangles = len(triangles)
    node = np.arange(3 * n_triangles).reshape(-1, 3)  # one node per (triangle, corner)
    links = []
    edges = {}
    for t, corners in enumerate(triangles.tolist()):
        for i in range(3):
            a, b = corners[i], corners[(i + 1) % 3]
            edges.setdefault((min(a, b), max(a, b)), []).append((t, i, (i + 1) % 3))
    for uses in edges.values():
        for (t, i, j), (u, k, m) in zip(uses, uses[1:]):
            # The edge's two vertices: corner i/j of t is the same vertex as one of corners k/m of u.
            for corner in (i, j):
                vertex = triangles[t, corner]
                other = k if triangles[u, k] == vertex else m
                links.append((node[t, corner], node[u, other]))
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    links = np.array(links, dtype=np.int64).reshape(-1, 2)
    graph = scipy.sparse.coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])),
                                    shape=(3 * n_triangles, 3 * n_triangles))
    labels = connected_components(graph, directed=False)[1]
    pairs = np.unique(np.stack([triangles.ravel(), labels], axis=1), axis=0)
    return np.bincount(pairs[:, 0])


def check_exactly_symmetric(result: Surface, axis: str, offset: float) -> None:
    """Every vertex's mirror image is a vertex, every triangle's a triangle; the seam exactly on the plane;
    manifold and consistently oriented."""
    plane = SymmetryPlane("xyz".index(axis), offset)
    vertices, triangles = mirror_maps(result, plane, tolerance=1e-12)
    assert np.array_equal(vertices[vertices], np.arange(result.n_points))
    assert np.array_equal(triangles[triangles], np.arange(result.n_triangles))
    mirrored = result.points[vertices]
    assert np.array_equal(mirrored, plane.reflect(result.points)) or \
        np.abs(mirrored - plane.reflect(result.points)).max() <= 1e-15 * result.diagonal
    on_plane = vertices == np.arange(result.n_points)
    assert on_plane.any() and (result.points[on_plane, plane.axis] == offset).all()
    # No triangle crosses the plane: each lies on one side, touching it at most along an edge.
    height = plane.distance(result.points)[result.triangles]
    assert not ((height > 0).any(axis=1) & (height < 0).any(axis=1)).any()
    # Consistently oriented (no directed edge twice) and manifold at edges and at vertices.
    directed = directed_edges(result.triangles)
    assert len(np.unique(directed, axis=0)) == len(directed)
    undirected, uses = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert uses.max() <= 2
    assert np.bincount(undirected[uses == 1].ravel(), minlength=result.n_points).max() <= 2
    assert fans_per_vertex(result.triangles).max() == 1, "two fans of triangles meet at a vertex"


def check_shape_kept(result: Surface, original: Surface, axis: str, offset: float, keep: str) -> None:
    """The result lies on the original's kept half (within twice the snap distance), covers it, and faces its way
    on both halves."""
    plane = SymmetryPlane("xyz".index(axis), offset)
    sign = 1 if keep == "positive" else -1
    snap = PLANE_SNAP * original.mean_edge_length
    kept = sign * plane.distance(result.points) >= 0
    assert original.closest_points(result.points[kept]).distances.max() <= 2 * snap + 1e-12
    # Every vertex of the original's kept half is on the result.
    side = sign * plane.distance(original.points) > 2 * snap
    assert result.closest_points(original.points[side]).distances.max() <= 1e-9 * original.diagonal
    # Facing the way the original does, on the kept half and (mirrored) on the other.
    corners = result.points[result.triangles]
    centres = corners.mean(axis=1)
    mine = sign * plane.distance(centres) > 0
    closest = original.closest_points(centres[mine])
    facing = np.einsum("ij,ij->i", result.face_normals[mine], original.face_normals[closest.triangles])
    assert (facing > 0).mean() > 0.99
    # The mirrored half faces the way the original's other half does (Spot and the scans are nearly symmetric).
    closest = original.closest_points(centres[~mine])
    facing = np.einsum("ij,ij->i", result.face_normals[~mine], original.face_normals[closest.triangles])
    assert (facing > 0).mean() > 0.99


# ---------------------------------------------------------------- the plane
def test_near_symmetry_is_found_on_spot_and_noisy_scans_and_not_on_asymmetric_shapes(surfaces, noisy_spot,
                                                                                     noisy_scan):
    spot = surfaces["spot"]
    assert find_symmetry(spot) is None  # its triangles are not mirrored: not symmetric bit for bit
    axis, offset = find_near_symmetry(spot)
    assert axis == "x" and abs(offset) <= 1e-9 and near_asymmetry(spot, axis, offset) < 1e-9
    assert find_near_symmetry(spot, axis="x") == (axis, offset) and find_near_symmetry(spot, axis="z") is None
    axis, offset = find_near_symmetry(noisy_spot)
    assert axis == "x" and abs(offset) < 1e-3 * spot.diagonal
    assert near_asymmetry(noisy_spot, axis, offset) < NEAR_SYMMETRY_TOLERANCE
    axis, offset = find_near_symmetry(noisy_scan)
    assert axis == "x" and offset == pytest.approx(-0.0267, abs=2e-4)
    # The scanned bunny and Fandisk are not symmetric even loosely.
    for name in ("bunny", "fandisk"):
        assert find_near_symmetry(surfaces[name]) is None
    # The exact finder is unchanged: it still refuses a noisy scan.
    assert find_symmetry(noisy_scan) is None and PatchNetwork(noisy_scan).suggested_symmetry() is None


# ---------------------------------------------------------------- symmetrizing
def test_spot_symmetrized_takes_symmetry_and_exports_an_exactly_symmetric_mesh(surfaces):
    spot = surfaces["spot"]
    with pytest.raises(NetworkError, match="symmetrize the surface"):
        PatchNetwork(spot).set_symmetry("x")
    result = symmetrized_surface(spot, "x", 0.0)
    check_exactly_symmetric(result, "x", 0.0)
    check_shape_kept(result, spot, "x", 0.0, "positive")
    assert result.n_boundary_loops == 0 and result.path is None
    network = PatchNetwork(result)
    network.set_symmetry("x", 0.0)
    grid_network(result, center=[0.125, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.25, height=0.5,
                 columns=2, rows=3, count=6, network=network)
    assert len(network.patches) == 12 and not network.problems()
    assert_symmetric(network, result)


@pytest.mark.parametrize("keep", ["positive", "negative"])
def test_a_noisy_scan_symmetrized_about_its_near_plane_is_exactly_symmetric_and_keeps_its_shape(noisy_spot, keep):
    axis, offset = find_near_symmetry(noisy_spot)
    result = symmetrized_surface(noisy_spot, axis, offset, keep=keep)
    check_exactly_symmetric(result, axis, offset)
    check_shape_kept(result, noisy_spot, axis, offset, keep)
    assert result.n_boundary_loops == 0
    network = PatchNetwork(result)
    network.set_symmetry(axis, offset)
    x = offset + (0.125 if keep == "positive" else -0.125)
    grid_network(result, center=[x, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.25, height=0.5,
                 columns=2, rows=3, count=6, network=network)
    assert len(network.patches) == 12
    assert_symmetric(network, result)


def test_a_noisy_scan_with_holes_stays_open_where_it_was_and_takes_symmetry(noisy_scan):
    axis, offset = find_near_symmetry(noisy_scan)
    result = symmetrized_surface(noisy_scan, axis, offset)
    check_exactly_symmetric(result, axis, offset)
    check_shape_kept(result, noisy_scan, axis, offset, "positive")
    # Its holes off the plane stay open (two mirror pairs and one across it); the crack of 4 edges that lay
    # along the plane is welded shut.
    assert result.n_boundary_loops == 3
    PatchNetwork(result).set_symmetry(axis, offset)


def sheet(xs, ys, wave=0.05):
    """A wavy open sheet over a grid of x and y values, triangulated with diagonals all one way."""
    x, y = np.meshgrid(xs, ys, indexing="ij")
    points = np.stack([x.ravel(), y.ravel(), wave * np.sin(3 * x.ravel()) * np.cos(2 * y.ravel())], axis=1)
    nx, ny = len(xs), len(ys)
    index = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    return Surface(points, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))


def test_vertices_just_off_the_plane_are_snapped_onto_it_and_no_sliver_is_cut():
    # Columns of vertices a hair on either side of x = 0.3, one just inside the snap distance: each cut would
    # leave a sliver, so they go onto the plane; the result's triangles stay well shaped.
    xs = np.array([0.0, 0.1, 0.2, 0.3 - 1e-4, 0.4, 0.5, 0.6])
    surface = sheet(xs, np.linspace(0.0, 0.6, 7))
    result = symmetrized_surface(surface, "x", 0.3, keep="negative")
    check_exactly_symmetric(result, "x", 0.3)
    assert (result.points[:, 0] <= 0.6 + 1e-12).all() and result.n_boundary_loops == 1
    # The near column is on the plane, moved by 1e-4 only along x: no new vertex was cut next to it.
    assert result.n_points == 7 * 7 and np.isclose(result.points[:, 0], 0.3, atol=0).sum() == 7
    corners = result.points[result.triangles]
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    assert area.min() > 0.25 * area.max()


def test_a_surface_touching_the_plane_without_crossing_it_is_lifted_off_it_there():
    # z = x^2 (1 - x^2) + 0.3 y^2 crosses z = 0 at |x| = 1 and touches it from above at the origin: welded
    # there, its mirror would meet it at that one vertex (two fans); the vertex goes a snap distance up.
    xs, ys = np.linspace(-1.5, 1.5, 7), np.linspace(-1.0, 1.0, 5)
    x, y = (v.ravel() for v in np.meshgrid(xs, ys, indexing="ij"))
    surface = Surface(np.stack([x, y, x ** 2 * (1 - x ** 2) + 0.3 * y ** 2], axis=1), sheet(xs, ys).triangles)
    result = symmetrized_surface(surface, "z", 0.0)
    check_exactly_symmetric(result, "z", 0.0)
    middle = result.points[np.linalg.norm(result.points[:, :2], axis=1) == 0.0]
    assert sorted(middle[:, 2]) == pytest.approx([-PLANE_SNAP * surface.mean_edge_length,
                                                  PLANE_SNAP * surface.mean_edge_length])
    # Where it crosses the plane (|x| = 1), the two halves are welded: one piece.
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    edges = directed_edges(result.triangles)
    graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])),
                                    shape=(result.n_points, result.n_points))
    assert connected_components(graph, directed=False)[0] == 1


def test_a_half_whose_rim_lies_on_the_plane_is_welded_to_its_mirror_there(surfaces):
    whole = symmetrized_surface(surfaces["spot"], "x", 0.0)
    half = Surface(whole.points, whole.triangles[(whole.points[whole.triangles, 0] >= 0.0).all(axis=1)])
    assert half.n_boundary_loops == 1 and half.points[:, 0].min() == 0.0
    again = symmetrized_surface(half, "x", 0.0)
    check_exactly_symmetric(again, "x", 0.0)
    assert again.n_boundary_loops == 0 and again.n_triangles == whole.n_triangles
    assert np.array_equal(np.unique(again.points, axis=0), np.unique(whole.points, axis=0))
    # A closed surface that only touches the plane is not cut by it: nothing to weld.
    xs = np.linspace(-1.0, 1.0, 5)
    x, y = (v.ravel() for v in np.meshgrid(xs, xs, indexing="ij"))
    bowl = Surface(np.stack([x, y, x ** 2 + y ** 2], axis=1), sheet(xs, xs).triangles)
    with pytest.raises(SurfaceError, match="does not cut the surface"):
        symmetrized_surface(bowl, "z", 0.0)


def test_bad_planes_and_halves_are_refused_saying_what_to_give(surfaces):
    spot = surfaces["spot"]
    top = float(spot.points[:, 2].max())
    cases = [
        (dict(axis="w"), "'x', 'y' or 'z'"),
        (dict(axis=0), "'x', 'y' or 'z'"),
        (dict(axis="x", offset=float("nan")), "finite number"),
        (dict(axis="x", offset="0"), "finite number"),
        (dict(axis="x", keep="left"), "'positive' or 'negative'"),
        (dict(axis="z", offset=top + 1.0, keep="negative"), "does not cut the surface.*runs from"),
        (dict(axis="z", offset=top + 1.0), "no part of the surface lies on the positive side"),
        (dict(axis="z", offset=top), "no part of the surface lies on the positive side"),
        (dict(axis="x", offset=-5.0, keep="negative"), "no part of the surface lies on the negative side"),
    ]
    for arguments, message in cases:
        with pytest.raises(SurfaceError, match=message):
            symmetrized_surface(spot, **arguments)


# ---------------------------------------------------------------- saving
def test_a_symmetrized_surface_saves_reads_back_bit_for_bit_and_sessions_refer_to_it(noisy_spot, tmp_path):
    axis, offset = find_near_symmetry(noisy_spot)
    result = symmetrized_surface(noisy_spot, axis, offset)
    for suffix in (".obj", ".vtp"):
        saved = result.save(tmp_path / f"spot{suffix}")
        assert np.array_equal(saved.points, result.points) and np.array_equal(saved.triangles, result.triangles)
        assert saved.path == (tmp_path / f"spot{suffix}").resolve()
        assert saved.content_hash == quadcore.surface.file_sha256(saved.path)
    for name in ("spot.ply", "spot.stl", "spot"):
        with pytest.raises(SurfaceError, match=r"saved as \.obj or \.vtp"):
            result.save(tmp_path / name)
    with pytest.raises(SurfaceError, match="cannot write"):
        result.save(tmp_path / "no such folder" / "spot.obj")
    # Opened again later, it offers its plane to the bit: the seam's coordinate, not the middle of its box
    # (which the rounding of the reflection moves by a few units in the last place).
    assert offset != 0.5 * (saved.points[:, 0].min() + saved.points[:, 0].max())
    assert find_symmetry(saved) == (axis, offset) and PatchNetwork(saved).suggested_symmetry() == (axis, offset)
    network = PatchNetwork(saved)
    network.set_symmetry(axis, offset)
    grid_network(saved, center=[offset + 0.125, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.25,
                 height=0.5, columns=2, rows=2, count=4, network=network)
    quadcore.save_session(network, tmp_path / "session.json")
    loaded = quadcore.load_session(tmp_path / "session.json")
    assert loaded.symmetry == (axis, offset) and loaded.surface.content_hash == saved.content_hash
    assert np.array_equal(loaded.welded_mesh().points, network.welded_mesh().points)
