"""The compiled loops of a patch region, each checked against an independent way of getting the same answer.

The loops (:mod:`quadcore.network.compiled`) replace array code that cut and
mapped a region; these tests do not compare them with themselves but with a
plain formula or a library: the inside walk with scipy's connected
components of the whole cut surface, the neighbour codes it works out with
the numpy code that works them out for other walks, the mean-value weights
with the half-angle formula per triangle, the band layout with the dense
matrix, the twins with a dictionary of directed edges, the split of a
crossed triangle with both of its diagonals' qualities.
"""

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.csgraph

from quadcore.layout import reference_polygon
from quadcore.network import region as region_module
from quadcore.network.connectivity import Connectivity, walk_tables
from quadcore.surface import Surface

from conftest import make_grid


def _loop_of(network, patch_id):
    patch = network.patch(patch_id)
    paths = [network.mesher.side_path(network.side(s)) for s in patch.sides]
    return [p if f else p.reversed() for p, f in zip(paths, patch.forward)]


@pytest.fixture(scope="module")
def bunny_cuts(bunny):
    """Loops of a 3 x 2 grid on the bunny, each cut into its band on a fresh connectivity."""
    network = make_grid(bunny, "bunny", columns=3, rows=2, count=4)
    topology = Connectivity(bunny.triangles, bunny.n_points)
    cuts = []
    for p in sorted(network.patches):
        loop = region_module._Loop(bunny, _loop_of(network, p))
        cuts.append((loop, region_module._cut_band(bunny, topology, loop)))
    return topology, cuts


def _reference_inside(surface, loop, band):
    """Pieces and whole triangles inside the loop: components of the whole cut surface, by scipy.

    The cut surface is every piece of the band and every untouched triangle;
    two faces are joined across an edge that exactly two of them use and that
    is not a loop segment; the inside is every component holding a piece with
    a loop segment on its left.
    """
    untouched = np.setdiff1d(np.arange(surface.n_triangles), band.touched)
    faces = np.vstack([band.pieces, surface.triangles[untouched]])
    segments = {tuple(s) for s in band.segments.tolist()}
    uses = {}
    for f, tri in enumerate(faces.tolist()):
        for j in range(3):
            u, v = tri[j], tri[(j + 1) % 3]
            uses.setdefault((min(u, v), max(u, v)), []).append(f)
    rows, cols = [], []
    for (u, v), owners in uses.items():
        if len(owners) == 2 and (u, v) not in segments and (v, u) not in segments:
            rows.append(owners[0])
            cols.append(owners[1])
    graph = scipy.sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(faces), len(faces)))
    _, label = scipy.sparse.csgraph.connected_components(graph, directed=False)
    left = {f for f, tri in enumerate(band.pieces.tolist())
            if any((tri[j], tri[(j + 1) % 3]) in segments for j in range(3))}
    inside = np.isin(label, label[sorted(left)])
    n_pieces = len(band.pieces)
    return np.flatnonzero(inside[:n_pieces]), untouched[inside[n_pieces:]]


def test_the_compiled_inside_walk_finds_the_components_scipy_finds(bunny, bunny_cuts):
    topology, cuts = bunny_cuts
    for loop, band in cuts:
        pieces, whole = region_module._inside_faces(bunny, topology, loop, band)
        expected_pieces, expected_whole = _reference_inside(bunny, loop, band)
        assert np.array_equal(pieces, expected_pieces)
        assert len(np.unique(whole)) == len(whole), "a face walked twice"
        assert np.array_equal(np.sort(whole), expected_whole)


def test_the_neighbour_codes_the_walk_works_out_are_those_numpy_works_out(bunny, bunny_cuts):
    topology, _ = bunny_cuts
    codes = walk_tables(topology)[3]
    known = np.flatnonzero((codes != 0).all(axis=1))
    assert len(known) > 1000, "the walks worked out codes"
    # A fresh connectivity works them out again by its own (array) code.
    fresh = Connectivity(bunny.triangles, bunny.n_points)
    assert np.array_equal(codes[known], fresh._work_out(known))
    assert ((codes == 0).all(axis=1) | (codes != 0).all(axis=1)).all(), "a face's codes are written together"


def test_the_walk_works_out_open_and_non_manifold_edges_as_numpy_does():
    # A fan of four triangles around vertex 0, its rim open, a fifth triangle
    # on edge (0, 1), which three triangles then share, and a sixth running
    # edge (2, 3) the way face 1 does (both non-manifold).
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0.5, 0.5, 1.0]], float)
    triangles = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [0, 1, 5], [5, 2, 3]])
    topology = Connectivity(triangles, len(points))
    flat, offsets, corner_ids, codes = walk_tables(topology)
    # Face 1 as the only piece, a loop along its edge (2, 3): the walk goes out
    # through its other edges over the fan.
    with topology.scratch() as work:
        status, pieces, whole = region_module._inside_walk(
            triangles[[1]], np.array([1]), np.array([[2, 3]]), np.array([1]), len(points), len(points), flat,
            offsets, corner_ids, codes, work.face_marks, work.touched_marks, work.face_slots, work.vertex_marks,
            work.vertex_slots, work.stamp())
    assert status == region_module._WALKED and list(pieces) == [0]
    assert sorted(whole) == [0, 2, 3]
    known = np.flatnonzero((codes != 0).all(axis=1))
    assert set(known) == {0, 1, 2, 3}
    assert {1, 2} <= set(codes[known].ravel().tolist()), "open and non-manifold edges met"
    fresh = Connectivity(triangles, len(points))
    assert np.array_equal(codes[known], fresh._work_out(known))


def test_a_touched_triangle_the_walk_reaches_from_inside_is_inside():
    # A grid; two touched triangles, whole: face 0 with a loop segment on its
    # left, face 30 with none, reached only over whole triangles.
    m = 6
    idx = np.arange(m * m).reshape(m, m)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    triangles = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    topology = Connectivity(triangles, m * m)
    with topology.scratch() as work:
        status, pieces, whole = region_module._inside_walk(
            triangles[[0, 30]], np.array([0, 30]), triangles[[0], :2], np.array([0, 30]), m * m, m * m,
            *walk_tables(topology), work.face_marks, work.touched_marks, work.face_slots, work.vertex_marks,
            work.vertex_slots, work.stamp())
    assert status == region_module._WALKED
    assert list(pieces) == [0, 1]
    assert np.array_equal(np.sort(whole), np.setdiff1d(np.arange(len(triangles)), [0, 30]))


def test_a_loop_with_nothing_on_its_left_and_one_on_both_sides_are_told_apart(bunny, bunny_cuts):
    topology, cuts = bunny_cuts
    loop, band = cuts[0]
    tables = walk_tables(topology)

    def walk(segments):
        with topology.scratch() as work:
            return region_module._inside_walk(
                band.pieces, band.parents, segments, band.touched, loop.n_vertices, bunny.n_points, *tables,
                work.face_marks, work.touched_marks, work.face_slots, work.vertex_marks, work.vertex_slots,
                work.stamp())[0]

    segments = band.segments
    assert walk(segments) == region_module._WALKED
    # The loop reversed: its left is the rest of the surface.
    assert walk(segments[:, ::-1]) == region_module._WALKED
    # No segment: nothing on the loop's left.
    assert walk(segments[:0]) == region_module._ENCLOSES_NOTHING
    # The first half forward, the second half backward (but for the segment
    # that would start at the loop's first point again): the strip of pieces
    # along the loop has segments on its left and on its right.
    half = len(segments) // 2
    assert walk(np.vstack([segments[:half], segments[half:-1, ::-1]])) == region_module._CROSSING


def _half_angle_weights(points, faces, row_of, uv, n_interior):
    """The mean-value system by the textbook formula: tan(angle / 2) / |edge| at each corner, by arccos."""
    totals = np.zeros(n_interior)
    rhs = np.zeros((n_interior, 2))
    entries = {}
    for tri in faces.tolist():
        for j in range(3):
            i, ahead, behind = tri[j], tri[(j + 1) % 3], tri[(j + 2) % 3]
            if row_of[i] < 0:
                continue
            a, b = points[ahead] - points[i], points[behind] - points[i]
            cosine = np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)
            half = np.tan(0.5 * np.arccos(cosine))
            for other, edge in ((ahead, a), (behind, b)):
                weight = half / np.linalg.norm(edge)
                totals[row_of[i]] += weight
                if row_of[other] < 0:
                    rhs[row_of[i]] += weight * uv[other]
                else:
                    key = (row_of[i], row_of[other])
                    entries[key] = entries.get(key, 0.0) + weight
    return totals, rhs, entries


def _system_of_one_patch(bunny):
    """A one-patch region of the bunny, its interior's row numbers (-1 on the boundary) and its count."""
    network = make_grid(bunny, "bunny", columns=1, rows=1, count=4)
    region = region_module.patch_region(bunny, _loop_of(network, 0), reference_polygon(4))
    boundary = np.zeros(len(region.points), dtype=bool)
    directed = {(a, b) for tri in region.faces.tolist() for a, b in zip(tri, tri[1:] + tri[:1])}
    for a, b in directed:
        if (b, a) not in directed:
            boundary[a] = boundary[b] = True
    return region, np.where(boundary, -1, np.cumsum(~boundary) - 1), int((~boundary).sum())


def test_the_compiled_mean_value_weights_are_the_half_angle_formula(bunny):
    region, row_of, n_interior = _system_of_one_patch(bunny)
    rows, cols, weights, totals, rhs, offsets, indices = region_module._mean_value_system(
        region.points, region.faces, row_of, region.uv, n_interior)
    expected_totals, expected_rhs, expected = _half_angle_weights(region.points, region.faces, row_of, region.uv,
                                                                  n_interior)
    assert np.allclose(totals, expected_totals, rtol=1e-9)
    assert np.allclose(rhs, expected_rhs, rtol=1e-9, atol=1e-12 * np.abs(expected_rhs).max())
    summed = {}
    for r, c, w in zip(rows.tolist(), cols.tolist(), weights.tolist()):
        summed[(r, c)] = summed.get((r, c), 0.0) + w
    assert summed.keys() == expected.keys()
    assert np.allclose([summed[k] for k in expected], list(expected.values()), rtol=1e-9)
    # The compressed rows hold each row's columns, as the entries list them.
    pattern = scipy.sparse.csr_matrix((np.ones(len(indices)), indices, offsets), shape=(n_interior, n_interior))
    listed = scipy.sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_interior, n_interior))
    assert (pattern != listed.tocsr()).nnz == 0


def test_a_corner_with_two_edges_of_length_zero_weighs_nothing():
    # Face 1 repeats vertex 0's position (a sliver of zero area): numpy's
    # division gives NaN there, which weighs nothing; a compiled division
    # by zero would raise instead.
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0], [1, 1, 0]], float)
    faces = np.array([[0, 1, 2], [0, 3, 1], [1, 4, 2]])
    row_of = np.array([0, -1, -1, -1, -1])
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [1.0, 1.0]])
    rows, cols, weights, totals, rhs, _, _ = region_module._mean_value_system(points, faces, row_of, uv, 1)
    assert np.isfinite(totals).all() and np.isfinite(rhs).all()
    expected_totals, expected_rhs, _ = _half_angle_weights(points, faces[[0]], row_of, uv, 1)
    assert totals[0] == pytest.approx(expected_totals[0], rel=1e-12)
    assert np.allclose(rhs, expected_rhs, rtol=1e-12)


def test_the_band_layout_holds_the_renumbered_matrix(bunny):
    region, row_of, m = _system_of_one_patch(bunny)
    rows, cols, weights, totals, rhs, offsets, indices = region_module._mean_value_system(
        region.points, region.faces, row_of, region.uv, m)
    order = np.random.default_rng(2).permutation(m)
    ranked_rows, ranked_cols, band, bands = region_module._band_system(order, rows, cols, weights, totals, 1e300)
    dense = np.diag(totals)
    np.add.at(dense, (rows, cols), -weights)
    renumbered = dense[np.ix_(order, order)]
    rank = np.argsort(order)
    assert np.array_equal(ranked_rows, rank[rows]) and np.array_equal(ranked_cols, rank[cols])
    i, j = np.nonzero(renumbered)
    assert band == np.abs(i - j).max()
    # Entry (i, j) at row 2 band + i - j of column j; nothing else in the band storage.
    rebuilt = np.zeros_like(renumbered)
    storage = bands.T
    for column in range(m):
        for row in range(max(0, column - band), min(m, column + band + 1)):
            rebuilt[row, column] = storage[2 * band + row - column, column]
    assert np.allclose(rebuilt, renumbered, rtol=1e-15, atol=0)
    assert not storage[:band].any(), "the pivoting's room is empty"
    # Beyond the limit no band is laid out.
    assert region_module._band_system(order, rows, cols, weights, totals, 0.0)[3].size == 0


def _reference_twins(faces):
    uses = {}
    for f, tri in enumerate(faces.tolist()):
        for j in range(3):
            uses.setdefault((tri[j], tri[(j + 1) % 3]), []).append(3 * f + j)
    twins = np.full(3 * len(faces), -1)
    for (u, v), here in uses.items():
        back = uses.get((v, u), [])
        if u != v and len(here) == 1 and len(back) == 1:
            twins[here[0]] = back[0]
    return twins, len({(min(u, v), max(u, v)) for u, v in uses})


def test_the_compiled_twins_pair_only_edges_with_two_opposite_uses():
    rng = np.random.default_rng(7)
    # A grid with extra faces: one edge used three times, one twice the same way, a degenerate face.
    m = 6
    idx = np.arange(m * m).reshape(m, m)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d]),
                       [[0, 1, 35], [7, 8, 20], [5, 5, 9]]])
    faces = faces[rng.permutation(len(faces))]
    twins, n_edges = region_module._twins(faces, m * m)
    expected, expected_edges = _reference_twins(faces)
    assert np.array_equal(twins, expected)
    assert n_edges == expected_edges


def test_the_local_numbering_is_the_position_among_the_distinct_vertices():
    rng = np.random.default_rng(4)
    # Ids spread like a subdivided mesh's, some of them colliding in a small table.
    faces = rng.choice(np.concatenate([np.arange(100, 400), 1_000_000 + 4096 * np.arange(300)]), size=(500, 3))
    vertex_ids = np.unique(faces)
    absent = np.setdiff1d(np.arange(90, 410), vertex_ids)[:5]
    loop_ids = np.concatenate([vertex_ids[::7], absent])
    local, loop_local = region_module._local_numbering(vertex_ids, faces, loop_ids)
    assert np.array_equal(local, np.searchsorted(vertex_ids, faces))
    assert np.array_equal(loop_local[:-5], np.arange(0, len(vertex_ids), 7))
    assert (loop_local[-5:] == -1).all()


def test_the_open_edges_are_told_apart_by_the_loop():
    # Two triangles of a square, and a third across the square's edge (1, 2).
    faces = np.array([[0, 1, 2], [0, 2, 3], [2, 1, 4]])
    twins, _ = region_module._twins(faces, 5)
    n_on_loop, other, across = region_module._open_edges(faces, twins, np.array([0, 1, 4, 2, 3]))
    # Open: 0-1, 1-4, 4-2, 2-3, 3-0, all of them the loop's.
    assert n_on_loop == 5 and len(other) == 0
    assert across.tolist() == [[-1, 2, 1], [0, -1, -1], [0, -1, -1]]
    n_on_loop, other, _ = region_module._open_edges(faces, twins, np.array([0, 1, 2, 3]))
    assert n_on_loop == 3 and other.tolist() == [7, 8]  # face 2's edges 1-4 and 4-2


def _quality(p, q, r, normal):
    """Twice the signed area along the normal over the longest edge squared."""
    area = np.cross(q - p, r - p) @ normal
    longest = max(((q - p) ** 2).sum(), ((r - q) ** 2).sum(), ((p - r) ** 2).sum())
    return area / longest


def test_a_triangle_crossed_once_is_split_by_its_better_diagonal(bunny, bunny_cuts):
    _, cuts = bunny_cuts
    checked = 0
    for loop, band in cuts:
        split, counts = np.unique(band.parents, return_counts=True)
        for face in split[counts == 3]:
            rows = np.flatnonzero(band.parents == face)
            pieces = band.pieces[rows]
            new = [v for v in np.unique(pieces) if v >= bunny.n_points]
            if len(new) != 2:
                continue  # not an in-through-one-edge, out-through-another split
            points = loop.point_array(pieces)
            normal = bunny.face_normals[face]
            # The three pieces tile the triangle, all facing along it.
            corners = bunny.points[bunny.triangles[face]]
            areas = np.cross(points[:, 1] - points[:, 0], points[:, 2] - points[:, 0]) @ normal
            parent_area = np.cross(corners[1] - corners[0], corners[2] - corners[0]) @ normal
            assert (areas > 0).all() and areas.sum() == pytest.approx(parent_area, rel=1e-9)
            # The corner triangle holds the one corner that no other piece has; the
            # other two split the quadrilateral along their shared diagonal (s, t).
            listed = pieces.tolist()
            corner = [k for k in range(3) if sum(v in listed[m] for m in range(3) for v in listed[k]
                                                 if v < bunny.n_points) == 1]
            assert len(corner) == 1
            first, second = (listed[k] for k in range(3) if k != corner[0])
            for r in range(3):
                s, t, x = first[r], first[(r + 1) % 3], first[(r + 2) % 3]
                if any((second[k], second[(k + 1) % 3]) == (t, s) for k in range(3)):
                    break
            y = next(v for v in second if v not in (s, t))
            # The quadrilateral runs t, x, s, y: the other diagonal's triangles are x, s, y and y, t, x.
            at = {v: loop.point_array(np.array([v]))[0] for v in (s, t, x, y)}
            chosen = min(_quality(at[s], at[t], at[x], normal), _quality(*(at[v] for v in second), normal))
            other = min(_quality(at[x], at[s], at[y], normal), _quality(at[y], at[t], at[x], normal))
            assert chosen >= other - 1e-12
            checked += 1
    assert checked > 50


def test_the_band_outline_is_what_the_supports_say(bunny, bunny_cuts):
    topology, cuts = bunny_cuts
    offsets, face_ids = topology.vertex_face_table
    for loop, band in cuts:
        args = (loop.ids, loop.supports, loop.hosts, loop.n_support, loop.positions, bunny.points, bunny.triangles,
                offsets, face_ids)
        status, segments, chords, on_edge, edge_t, in_face, in_face_faces, wrong, by_edge = \
            region_module._band_outline(*args)
        assert status == 0
        m = len(loop)
        assert np.array_equal(segments, np.column_stack([loop.ids, np.roll(loop.ids, -1)]))
        spans = [set(loop.supports[k][loop.supports[k] >= 0]) | set(loop.supports[(k + 1) % m][
            loop.supports[(k + 1) % m] >= 0]) for k in range(m)]
        assert chords.tolist() == [k for k in range(m) if len(spans[k]) == 3]
        assert on_edge.tolist() == [k for k in range(m) if (loop.supports[k] >= 0).sum() == 2]
        assert in_face.tolist() == [k for k in range(m) if (loop.supports[k] >= 0).sum() == 3]
        for k, t in zip(on_edge, edge_t):
            a, b = bunny.points[loop.supports[k, :2]]
            assert t == pytest.approx((loop.positions[k] - a) @ (b - a) / ((b - a) @ (b - a)), rel=1e-12, abs=1e-15)
            assert np.allclose(a + t * (b - a), loop.positions[k], atol=1e-9 * bunny.diagonal)
        assert not wrong.any()
        edges = [tuple(loop.supports[k, :2]) for k in on_edge] + [tuple(sorted(spans[k])) for k in range(m)
                                                                   if len(spans[k]) == 2]
        expected = [f for u, v in edges for f in np.flatnonzero((bunny.triangles == u).any(axis=1)
                                                                & (bunny.triangles == v).any(axis=1))]
        assert sorted(by_edge.tolist()) == sorted(expected)
        # A point two triangles away from the previous one: the segment between them leaves the surface.
        supports = loop.supports.copy()
        far = on_edge[len(on_edge) // 2]
        supports[far] = [v for v in range(bunny.n_points) if v not in set(supports[far - 1]) | set(
            supports[far + 1])][:2] + [-1]
        assert region_module._band_outline(loop.ids, supports, *args[2:])[0] == 1


def test_a_triangle_holding_a_patch_corner_is_split_into_a_fan_that_tiles_it(bunny, bunny_cuts):
    _, cuts = bunny_cuts
    checked = 0
    for loop, band in cuts:
        for k in np.flatnonzero(loop.n_support == 3):
            corner = loop.ids[k]
            face = loop.hosts[k]
            if not (np.sort(bunny.triangles[face]) == loop.supports[k]).all():
                continue
            rows = np.flatnonzero(band.parents == face)
            pieces = band.pieces[rows]
            assert (pieces == corner).any(axis=1).all(), "every piece of the fan has the corner"
            points = loop.point_array(pieces)
            normal = bunny.face_normals[face]
            areas = np.cross(points[:, 1] - points[:, 0], points[:, 2] - points[:, 0]) @ normal
            triangle = bunny.points[bunny.triangles[face]]
            whole = np.cross(triangle[1] - triangle[0], triangle[2] - triangle[0]) @ normal
            assert (areas > 0).all() and areas.sum() == pytest.approx(whole, rel=1e-9)
            # The rim: the triangle's corners and every loop point on its edges, each once.
            rim = pieces[:, 1:]
            edge_points = {loop.ids[j] for j in np.flatnonzero(loop.n_support == 2)
                           if set(loop.supports[j, :2]) <= set(bunny.triangles[face])}
            assert sorted(rim[:, 0].tolist()) == sorted(set(bunny.triangles[face]) | edge_points)
            assert sorted(rim[:, 0].tolist()) == sorted(rim[:, 1].tolist())
            checked += 1
    assert checked >= 6


def test_side_arcs_are_each_points_share_of_its_sides_length():
    from quadcore.network.region import _side_arcs

    rng = np.random.default_rng(11)
    lengths = np.array([5, 2, 9, 3])
    sides = [rng.normal(size=(n, 3)) for n in lengths]
    sides[1][1] = sides[1][0]  # a side of no length
    joined = np.concatenate(sides)
    steps = np.linalg.norm(joined[1:] - joined[:-1], axis=1)
    expected = []
    for points in sides:
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        expected.append(along[:-1] / (along[-1] if along[-1] > 0 else 1.0))
    np.testing.assert_array_equal(_side_arcs(steps, lengths), np.concatenate(expected))
