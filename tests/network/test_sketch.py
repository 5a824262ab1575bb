"""Strokes on real meshes: crossings become corners, closed loops patches, open ends open sides; undo and sessions.

Strokes are drawn as the editor draws them: points where rays from a view
plane hit the surface, in drawing order (for the thin cylinder, points
beside its outer wall).  Geometry is checked against the surface and the
stroke as drawn, not against the network's own bookkeeping.
"""

import numpy as np
import pytest

from quadcore.network import NetworkChange, NetworkError, PatchNetwork
from quadcore.network.strokes import removed_records
from quadcore.network.surface_walk import walk_path
from quadcore.session import load_session, save_session
from quadcore.surface import Surface

from conftest import GRIDS, MESHES, check_on_surface_and_facing, check_welded

import make_meshes  # noqa: E402  (tests/data is on the path, see conftest)


class Pen:
    """Draws strokes on a surface seen along ``view``: (x, y) in units of the placement's width and height."""

    def __init__(self, surface, center, view, up, width, height):
        self.surface = surface
        self.center, self.view = np.asarray(center, float), np.asarray(view, float)
        self.up = np.asarray(up, float)
        self.across = np.cross(self.view, self.up)
        self.width, self.height = width, height

    def points(self, xy):
        xy = np.asarray(xy, dtype=float)
        origins = (self.center + xy[:, :1] * self.width * self.across + xy[:, 1:] * self.height * self.up
                   - self.view * 4 * self.surface.diagonal)
        hits = self.surface.ray_pick(origins, np.broadcast_to(self.view, origins.shape))
        assert hits.hit.all()
        return hits.points

    def line(self, a, b, n=100):
        t = np.linspace(0.0, 1.0, n)[:, None]
        return self.points(np.asarray(a) * (1 - t) + np.asarray(b) * t)

    def ring(self, centre, radius, n=100, turns=1.0, start=0.0):
        angles = start + np.linspace(0.0, 2 * np.pi * turns, n)
        return self.points(np.asarray(centre) + radius * np.column_stack([np.cos(angles), np.sin(angles)]))


PENS = {name: (lambda surface, g=GRIDS[name]: Pen(surface, **g)) for name in GRIDS}

#: A hash: two strokes across, two up, crossing in a square in the middle (x, y in the placement's units).
HASH = [((-0.4, -0.2), (0.4, -0.2)), ((-0.4, 0.2), (0.4, 0.2)), ((-0.2, -0.4), (-0.2, 0.4)), ((0.2, -0.4), (0.2, 0.4))]


def _distance_to_polyline(point, polyline):
    a, b = polyline[:-1], polyline[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return float(np.linalg.norm(a + t[:, None] * d - point, axis=1).min())


def _draw_hash(network, pen):
    return [network.add_stroke(pen.line(a, b)) for a, b in HASH]


@pytest.mark.parametrize("name", ["bunny", "spot", "fandisk"])
def test_a_hash_of_strokes_makes_corners_at_its_crossings_and_a_patch_in_its_middle(surfaces, name):
    surface = surfaces[name]
    network = PatchNetwork(surface)
    pen = PENS[name](surface)
    for a, b in HASH[:2]:
        network.add_stroke(pen.line(a, b))
    across = {s: network.side(s).curve.copy() for s in network.sides}
    assert len(across) == 2 and not network.patches
    crossings = []
    for a, b in HASH[2:]:
        plan = network.plan_stroke(pen.line(a, b))
        assert plan.touched["sides"]  # it crosses both strokes across
        change = network.add_stroke(plan)
        assert change.sides_removed == frozenset(plan.touched["sides"])
        for c in change.corners_added:
            position = network.corner(c).position
            if len(network.corner_sides(c)) == 4:
                crossings.append(c)
                # On the surface, on the stroke as walked and on the side it crossed, as it was.
                assert surface.closest_points(position).distances[0] < 1e-9 * surface.diagonal
                assert _distance_to_polyline(position, plan.walk.points) < 1e-9 * surface.diagonal
                assert min(_distance_to_polyline(position, curve) for curve in across.values() if len(curve)) \
                    < 1e-9 * surface.diagonal
    assert len(crossings) == 4
    # Where the lines cross, seen along the view (a few mesh edges of slack for the surface's relief).
    expected = pen.points([(x, y) for x in (-0.2, 0.2) for y in (-0.2, 0.2)])
    found = np.array([network.corner(c).position for c in crossings])
    gaps = np.linalg.norm(found[:, None] - expected[None], axis=2).min(axis=0)
    assert gaps.max() < 0.05 * np.linalg.norm(expected[0] - expected[3])
    # One patch, in the middle: its corners are the four crossings.
    assert len(network.patches) == 1
    patch = next(iter(network.patches))
    assert sorted(network.patch_corners(patch)) == sorted(crossings)
    assert network.patch(patch).n_sides == 4 and network.odd_patches() == []
    assert network.problems() == {}
    check_on_surface_and_facing(network, patch)
    check_welded(network)
    # The stroke ends past the outer crossings stay open sides: one side at each free end.
    free = [c for c in network.corners if len(network.corner_sides(c)) == 1]
    assert len(free) == 8
    assert network.unfilled_loops() == []


@pytest.fixture
def spot(surfaces):
    return surfaces["spot"]


@pytest.fixture
def spot_hash(spot):
    network = PatchNetwork(spot)
    _draw_hash(network, PENS["spot"](spot))
    return network


def test_a_stroke_across_a_patch_splits_it_in_two_keeping_parity(spot, spot_hash):
    network = spot_hash
    (old,) = network.patches
    totals = sum(network.patch_counts(old))
    change = network.add_stroke(PENS["spot"](spot).line((0.0, -0.4), (0.0, 0.4)))
    assert change.patches_removed == {old} and len(change.patches_added) == 2
    assert len(change.sides_removed) == 2  # the patch's bottom and top, split where the stroke crosses them
    for p in network.patches:
        assert network.patch(p).n_sides == 4
        check_on_surface_and_facing(network, p)
    # The split sides' pieces add up to what they were: the two halves' totals add up to the old one plus
    # the new middle side twice.
    middle = set(network.patch(min(network.patches)).sides) & set(network.patch(max(network.patches)).sides)
    assert len(middle) == 1
    assert sum(sum(network.patch_counts(p)) for p in network.patches) == \
        totals + 2 * network.side(middle.pop()).count
    assert network.odd_patches() == [] and network.problems() == {}
    check_welded(network)


def test_ends_snap_to_corners_and_sides_and_an_end_in_the_open_stays_open(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    network.add_stroke(pen.line((-0.3, 0.0), (0.0, 0.0)))
    assert len(network.corners) == 2 and all(len(network.corner_sides(c)) == 1 for c in network.corners)
    end = max(network.corners, key=lambda c: network.corner(c).position @ pen.across)
    # A stroke starting a little beside that end joins it; it ends in the open.
    gap = 0.3 * network.target_edge_length / pen.width
    change = network.add_stroke(pen.line((gap, 0.0), (0.3, 0.1)))
    assert len(change.corners_added) == 1 and end in network.side(next(iter(change.sides_added))).corners
    assert len(network.corner_sides(end)) == 2
    # A stroke ending just short of the first side splits it there (a T).
    first = min(network.sides)
    curve = network.side(first).curve.copy()
    change = network.add_stroke(pen.line((-0.15, 0.3), (-0.15, 0.3 * gap)))
    assert first in change.sides_removed and len(change.corners_added) == 2
    tee = next(c for c in change.corners_added if len(network.corner_sides(c)) == 3)
    assert _distance_to_polyline(network.corner(tee).position, curve) < 1e-9 * spot.diagonal
    assert not network.patches


def test_a_loop_of_seven_sides_is_reported_not_filled_and_a_chord_fills_it(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    angles = 0.3 + np.arange(7) * 2 * np.pi / 7
    ring = [(0.3 * np.cos(a) * 0.9 / 0.5, 0.3 * np.sin(a)) for a in angles]   # round on the surface
    ring = [(x * 0.5 / 0.9, y) for x, y in ring]
    for k in range(7):
        network.add_stroke(pen.line(ring[k], ring[(k + 1) % 7], n=40))
    assert len(network.corners) == 7 and len(network.sides) == 7
    assert not network.patches
    loops = network.unfilled_loops()
    assert len(loops) == 1 and sorted(loops[0]) == sorted(network.sides)
    # A chord from corner 0 to corner 3: a quad and a pentagon.
    change = network.add_stroke(pen.line(ring[0], ring[3], n=60))
    assert sorted(network.patch(p).n_sides for p in change.patches_added) == [4, 5]
    assert network.unfilled_loops() == []
    for p in network.patches:
        check_on_surface_and_facing(network, p)
    assert network.odd_patches() == []


def test_a_stroke_closing_on_itself_is_a_two_sided_patch(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    change = network.add_stroke(pen.ring((0.0, 0.1), 0.15, turns=1.0))
    assert len(network.sides) == 2 and len(network.corners) == 2
    (patch,) = change.patches_added
    assert network.patch(patch).n_sides == 2
    check_on_surface_and_facing(network, patch)


def test_a_stroke_crossing_itself_makes_one_corner_there(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    # In from the left, round a loop, and out to the right across its own way in.
    t = np.linspace(0.0, 1.0, 150)
    angle = -np.pi / 2 + 2.2 * np.pi * t
    xy = np.column_stack([-0.4 + 0.8 * t + 0.15 * np.cos(angle), 0.15 + 0.15 * np.sin(angle)])
    network.add_stroke(pen.points(xy))
    meeting = [c for c in network.corners if len(network.corner_sides(c)) == 4]
    assert len(meeting) == 1
    # The loop between the two passes is a patch of two sides.
    assert [network.patch(p).n_sides for p in network.patches] == [2]


def test_auto_patches_off_leaves_loops_unfilled(spot):
    network = PatchNetwork(spot)
    network.auto_patches = False
    _draw_hash(network, PENS["spot"](spot))
    assert not network.patches and len(network.corners) == 12


def _without_next_ids(data):
    return {k: v for k, v in data.items() if k != "next_ids"}


@pytest.mark.parametrize("stroke", ["closing", "splitting"])
def test_undo_and_redo_of_a_stroke_through_records_are_bit_exact(spot, stroke):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    strokes = HASH if stroke == "splitting" else HASH[:3]
    for a, b in strokes:
        network.add_stroke(pen.line(a, b))
    last = pen.line((0.0, -0.4), (0.0, 0.4)) if stroke == "splitting" else pen.line(*HASH[3])
    network.update()
    before_all = network.to_dict()
    # What the editor does: plan, keep the records of what the stroke may remove, draw.
    plan = network.plan_stroke(last)
    before = network.records(**plan.touched)
    change = network.add_stroke(plan)
    assert change.patches_added
    network.update()
    after_all = network.to_dict()
    added = network.records(corners=sorted(change.corners_added), sides=sorted(change.sides_added),
                            patches=sorted(change.patches_added))
    removed = removed_records(before, change)
    # Undo: what it added goes, what it removed comes back.
    for p in change.patches_added:
        network.remove_patch(p)
    for s in change.sides_added:
        network.remove_side(s)
    for c in change.corners_added:
        network.remove_corner(c)
    network.restore(removed)
    assert network.update() == []  # every patch came back with its quads
    assert _without_next_ids(network.to_dict()) == _without_next_ids(before_all)
    # Redo.
    for p in [r["id"] for r in removed["patches"]]:
        network.remove_patch(p)
    for s in [r["id"] for r in removed["sides"]]:
        network.remove_side(s)
    network.restore(added)
    assert network.update() == []
    assert network.to_dict() == after_all


def test_a_stroke_plan_made_before_another_edit_is_refused(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    plan = network.plan_stroke(pen.line((-0.3, 0.0), (0.3, 0.0)))
    network.add_corner(pen.points([(0.0, 0.3)])[0])
    before = network.to_dict()
    with pytest.raises(NetworkError, match="plan it again"):
        network.add_stroke(plan)
    assert network.to_dict() == before


@pytest.mark.parametrize("points, message", [
    ([[9.0, 9.0, 9.0], [9.0, 9.1, 9.0]], "from the surface"),
    ("a stroke", "finite 3D points"),
])
def test_a_bad_stroke_is_refused_and_changes_nothing(spot, points, message):
    network = PatchNetwork(spot)
    with pytest.raises(NetworkError, match=message):
        network.add_stroke(points)
    pen = PENS["spot"](spot)
    with pytest.raises(NetworkError, match="two different points"):
        network.add_stroke(pen.points([(0.0, 0.0)] * 3))
    assert network.to_dict()["corners"] == [] and network.to_dict()["sides"] == []


def test_sketched_sessions_round_trip_and_deform_alike(spot, tmp_path):
    import shutil

    surface_file = tmp_path / "spot.obj"
    shutil.copy(MESHES / "spot.obj", surface_file)
    surface = Surface.load(surface_file)
    network = PatchNetwork(surface)
    pen = PENS["spot"](surface)
    _draw_hash(network, pen)
    network.add_stroke(pen.line((0.0, -0.4), (0.0, 0.4)))
    network.update()
    save_session(network, tmp_path / "sketch.json")
    loaded = load_session(tmp_path / "sketch.json")
    assert loaded.update() == []
    assert loaded.to_dict() == network.to_dict()
    corner = next(c for c in network.corners if len(network.corner_sides(c)) == 4)
    target = network.corner(corner).position + 0.3 * network.target_edge_length * pen.up
    for net in (network, loaded):
        net.move_corner(corner, surface.project(target[None])[0][0])
    assert loaded.to_dict() == network.to_dict()
    for p in network.patches:
        check_on_surface_and_facing(network, p)


@pytest.fixture(scope="module")
def cylinder():
    return Surface.load(MESHES / "thin_cylinder.ply")


def _outer_wall(points):
    return np.linalg.norm(points[:, :2], axis=1) > make_meshes.CYLINDER_RADIUS - 0.5 * make_meshes.CYLINDER_WALL


def test_strokes_on_the_thin_cylinder_stay_on_its_outer_wall(cylinder):
    network = PatchNetwork(cylinder)
    r = make_meshes.CYLINDER_RADIUS * 1.005

    def around(z, a0, a1, n):
        a = np.linspace(a0, a1, n)
        return np.column_stack([r * np.cos(a), r * np.sin(a), np.full(n, z)])

    def along(a, z0, z1, n):
        z = np.linspace(z0, z1, n)
        return np.column_stack([np.full(n, r * np.cos(a)), np.full(n, r * np.sin(a)), z])

    # Sparse points: the chords between them pass nearer the inner wall than the outer one.
    for z in (0.8, 1.2):
        network.add_stroke(around(z, 0.0, np.radians(150), 8))
    for a in np.radians([40, 110]):
        network.add_stroke(along(a, 0.5, 1.5, 6))
    assert len(network.patches) == 1
    for s in network.sides:
        assert _outer_wall(network.side(s).curve).all(), f"side {s} reaches the inner wall"
    patch = next(iter(network.patches))
    mesh = network.patch_mesh(patch)
    assert _outer_wall(mesh.points).all()
    check_on_surface_and_facing(network, patch)
    # A drawn side deforms with a moved corner and stays on the outer wall.
    corner = network.patch_corners(patch)[0]
    moved = network.corner(corner).position + np.array([0.0, 0.0, 0.1])
    network.move_corner(corner, cylinder.project(moved[None])[0][0])
    for s in network.corner_sides(corner):
        assert _outer_wall(network.side(s).curve).all()
    assert _outer_wall(network.patch_mesh(patch).points).all()


def test_strokes_round_the_hole_of_an_open_sheet_make_a_patch_that_says_so():
    surface = Surface.load(MESHES / "holed_sheet.ply")
    network = PatchNetwork(surface)
    pen = Pen(surface, center=[0, 0, 0], view=[0, 0, -1], up=[0, 1, 0], width=1.0, height=1.0)
    for a, b in [((-0.5, -0.4), (0.7, -0.4)), ((-0.5, 0.4), (0.7, 0.4)), ((-0.4, -0.5), (-0.4, 0.5)),
                 ((0.4, -0.5), (0.4, 0.5)), ((0.6, -0.5), (0.6, 0.5))]:
        network.add_stroke(pen.line(a, b))
    assert len(network.patches) == 2
    holed = [p for p in network.patches if network.problem(p)]
    assert len(holed) == 1 and "hole" in network.problem(holed[0])
    clear = [p for p in network.patches if p not in holed]
    check_on_surface_and_facing(network, clear[0])


def test_a_walk_between_points_stays_on_the_surface_and_its_sheet(cylinder, spot):
    rng = np.random.default_rng(3)
    for surface in (spot, cylinder):
        start = surface.points[surface.triangles[rng.integers(surface.n_triangles)]].mean(axis=0)
        steps = rng.normal(size=(60, 3)) * surface.mean_edge_length
        points, faces = surface.project(start + np.cumsum(steps, axis=0))
        keep = np.r_[True, (np.diff(points, axis=0) != 0).any(axis=1)]
        path = walk_path(surface, points[keep], faces[keep])
        assert surface.closest_points(path.points).distances.max() < 1e-9 * surface.diagonal
        # Every given point is on the path, in order.
        index = [int(np.flatnonzero((path.points == p).all(axis=1))[0]) for p in points[keep]]
        assert index == sorted(index)
        if surface is cylinder:
            outer = _outer_wall(points[keep])
            assert _outer_wall(path.points).all() == outer.all()


def test_oversketching_a_side_redraws_it_and_regenerates_both_patches(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    _draw_hash(network, pen)
    network.add_stroke(pen.line((0.0, -0.4), (0.0, 0.4)))
    network.update()
    shared = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    ends = [network.corner(c).position for c in network.side(shared).corners]
    before, saved = network.to_dict(), network.records(sides=[shared])
    bulge = 0.5 * (ends[0] + ends[1]) + 0.5 * network.target_edge_length * pen.across
    through = spot.project(np.array([0.75 * ends[0] + 0.25 * ends[1], bulge, 0.25 * ends[0] + 0.75 * ends[1]]))[0]
    change = network.set_side_curve(shared, through)
    assert change.sides_changed == {shared}
    assert change.patches_changed == frozenset(network.side_patches(shared))
    curve = network.side(shared).curve
    assert network.side(shared).source.kind == "drawn"
    assert all(np.linalg.norm(curve - p, axis=1).min() < 1e-9 for p in through)
    assert spot.closest_points(curve).distances.max() < 1e-9 * spot.diagonal
    for p in network.side_patches(shared):
        check_on_surface_and_facing(network, p)
    network.restore_sides(saved)
    network.update()
    assert network.to_dict() == before
    with pytest.raises(NetworkError, match="no side"):
        network.set_side_curve(10**6, through)


def test_a_diagonal_stroke_between_corners_of_a_patch_splits_it_into_triangles(spot, spot_hash):
    network = spot_hash
    (old,) = network.patches
    corners = network.patch_corners(old)
    a, c = (network.corner(k).position for k in (corners[0], corners[2]))
    t = np.linspace(0.0, 1.0, 60)[:, None]
    points = spot.project(a * (1 - t) + c * t)[0]
    plan = network.plan_stroke(points)
    assert old in plan.touched["patches"] and not plan.touched["sides"]
    change = network.add_stroke(plan)
    assert change.patches_removed == {old} and not change.corners_added and len(change.sides_added) == 1
    assert sorted(network.patch(p).n_sides for p in network.patches) == [3, 3]
    for p in network.patches:
        check_on_surface_and_facing(network, p)


def test_a_crossing_near_a_corner_of_the_crossed_side_takes_that_corner(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    network.add_stroke(pen.line((-0.3, 0.0), (0.3, 0.0)))
    end = max(network.corners, key=lambda c: network.corner(c).position @ pen.across)
    # Across the side a little inside its end: within the snap distance of the corner.
    inside = 0.2 * network.target_edge_length / pen.width
    change = network.add_stroke(pen.line((0.3 - inside, -0.3), (0.3 - inside, 0.3)))
    assert not change.sides_removed and len(change.corners_added) == 2
    assert len(network.corner_sides(end)) == 3


@pytest.mark.parametrize("rest", [[[0.0, 0.0, 0.0]], "here", [[0.0, 0.0, 0.0], [float("nan"), 0.0, 0.0]]])
def test_a_drawn_side_record_with_bad_rest_ends_is_refused(spot, rest):
    network = PatchNetwork(spot)
    network.add_stroke(PENS["spot"](spot).line((-0.3, 0.0), (0.3, 0.0)))
    data = network.to_dict()
    assert "rest_ends" in data["sides"][0]
    data["sides"][0]["rest_ends"] = rest
    with pytest.raises(NetworkError, match="'rest_ends' must be two points"):
        PatchNetwork.from_dict(data, spot)


def test_a_stroke_starting_just_before_two_sides_keeps_both_crossings(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    gap = 0.15 * network.target_edge_length / pen.height
    for y in (0.0, 1.5 * gap):
        network.add_stroke(pen.line((-0.3, y), (0.3, y)))
    # Starts a little below the lower side: crosses both within the snap distance of its start.
    change = network.add_stroke(pen.line((0.0, -gap), (0.0, 0.3)))
    assert len(change.sides_removed) == 2
    meeting = [c for c in change.corners_added if len(network.corner_sides(c)) >= 3]
    assert len(meeting) == 2


def test_a_plan_says_where_the_corners_go_and_how_its_ends_snap_before_anything_changes(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    network.add_stroke(pen.line((-0.3, 0.0), (0.3, 0.0)))
    end = max(network.corners, key=lambda c: network.corner(c).position @ pen.across)
    side = next(iter(network.sides))
    gap = 0.3 * network.target_edge_length / pen.width
    before = network.to_dict()
    # From beside the corner, across nothing, into the open: a corner joined.
    plan = network.plan_stroke(pen.line((0.3 + gap, 0.0), (0.3, 0.3)))
    assert network.to_dict() == before
    assert plan.end_snaps == (("corner", end), ("open", None))
    # From the open to just short of the side: the side split there.
    plan = network.plan_stroke(pen.line((0.0, 0.3), (0.0, 0.3 * gap)))
    assert plan.end_snaps == (("open", None), ("side", side))
    assert len(plan.corner_points) == 2
    assert spot.closest_points(plan.walk.points).distances.max() < 1e-9 * spot.diagonal
    ring = network.plan_stroke(pen.ring((0.0, 0.3), 0.1))
    assert ring.end_snaps == (("open", None), ("closed", None))


def _curve_through(curve, original, tolerance):
    """Whether ``curve`` is ``original`` with extra points on it (a split and joined side)."""
    kept = [bool((curve == p).all(axis=1).any()) for p in original]
    extra = [p for p in curve if not (original == p).all(axis=1).any()]
    return all(kept) and all(_distance_to_polyline(p, original) < tolerance for p in extra)


def test_joining_the_sides_a_stroke_split_gives_back_one_side_with_its_curve_and_the_patch(spot, spot_hash):
    network = spot_hash
    (old,) = network.patches
    old_sides = {s: network.side(s).curve.copy() for s in network.patch(old).sides}
    change = network.add_stroke(PENS["spot"](spot).line((0.0, -0.4), (0.0, 0.4)))
    split = sorted(c for c in change.corners_added if len(network.corner_sides(c)) == 4)
    assert len(split) == 2
    # The stroke's own sides (its middle and open ends): those not lying along a side that was there.
    stroke_sides = [s for s in change.sides_added
                    if not any(all(_distance_to_polyline(p, curve) < 1e-9 * spot.diagonal
                                   for p in network.side(s).curve) for curve in old_sides.values())]
    piece_counts = {c: sum(network.side(s).count for s in network.corner_sides(c) if s not in stroke_sides)
                    for c in split}
    with pytest.raises(NetworkError, match="exactly two sides"):
        network.join_sides(split[0])
    for s in stroke_sides:
        network.remove_side(s)
    for c in [c for c in network.corners if not network.corner_sides(c)]:
        network.remove_corner(c)
    assert all(len(network.corner_sides(c)) == 2 for c in split)
    network.update()
    before_all = network.to_dict()
    records = network.records(corners=split, sides={s for c in split for s in network.corner_sides(c)},
                              patches={p for c in split for s in network.corner_sides(c)
                                       for p in network.side_patches(s)})
    joined = [network.join_sides(c) for c in split]
    # The corners are gone, each pair of pieces one side along the curve the side had before the stroke.
    assert not set(split) & set(network.corners)
    for c, got in zip(split, joined):
        assert got.corners_removed == {c} and len(got.sides_added) == 1 and len(got.sides_removed) == 2
        (side,) = got.sides_added
        assert network.side(side).count == piece_counts[c]
        originals = [curve for curve in old_sides.values() if _curve_through(network.side(side).curve, curve,
                                                                              1e-9 * spot.diagonal)]
        assert len(originals) == 1
    # The stroke's loop is a face again: a patch, as the hash made it.
    (patch,) = network.patches
    assert network.patch(patch).n_sides == 4
    assert network.odd_patches() == []
    assert network.problems() == {}
    check_on_surface_and_facing(network, patch)
    check_welded(network)
    # Undo by records: remove what the joins added, restore what they removed.
    added = set().union(*(g.sides_added for g in joined))
    assert patch in joined[-1].patches_added  # the first join filled a 5-sided face, the second made it 4
    network.remove_patch(patch)
    for s in added:
        network.remove_side(s)
    network.restore(records)
    assert network.update() == []
    assert _without_next_ids(network.to_dict()) == _without_next_ids(before_all)


def test_a_corner_whose_two_sides_end_at_the_same_corner_is_not_joined(spot):
    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    network.add_stroke(pen.ring((0.0, 0.0), 0.2))
    (patch,) = network.patches
    corner = network.patch_corners(patch)[0]
    with pytest.raises(NetworkError, match="loop on one corner"):
        network.join_sides(corner)
    with pytest.raises(NetworkError, match="there is no corner"):
        network.join_sides(10_000)


def test_a_patch_on_two_joined_sides_keeps_its_loop_with_one_side_fewer(spot, spot_hash):
    network = spot_hash
    (old,) = network.patches
    # A stub from outside the square ending on its bottom side: the side splits there, the patch has 5 sides.
    change = network.add_stroke(PENS["spot"](spot).line((0.05, -0.35), (0.05, -0.2)))
    (patch,) = network.patches
    assert network.patch(patch).n_sides == 5
    (corner,) = [c for c in change.corners_added if len(network.corner_sides(c)) == 3]
    stub = [s for s in network.corner_sides(corner) if not network.side_patches(s)]
    total = sum(network.patch_counts(patch))
    network.remove_side(stub[0])
    network.remove_corner(next(c for c in network.corners if not network.corner_sides(c)))
    got = network.join_sides(corner)
    assert got.patches_removed == {patch} and len(got.patches_added) == 1
    (again,) = network.patches
    assert network.patch(again).n_sides == 4 and sum(network.patch_counts(again)) == total
    assert network.odd_patches() == [] and network.problems() == {}
    check_on_surface_and_facing(network, again)


def test_a_stroke_looks_only_at_the_sides_near_it_and_sees_sides_where_they_are_now(spot, monkeypatch):
    from conftest import make_grid

    network = make_grid(spot, "spot", columns=6, rows=6, count=4)
    pen = PENS["spot"](spot)
    cell = 1.0 / 6
    snap = 0.05 * cell * GRIDS["spot"]["width"]
    asked = set()
    real = network.mesher.side_path
    monkeypatch.setattr(network.mesher, "side_path", lambda side: asked.add(side.id) or real(side))
    plan = network.plan_stroke(pen.line((0.5 * cell, -0.3 * cell), (0.5 * cell, 0.3 * cell)), snap=snap)
    assert len(plan.touched["sides"]) == 1
    # Only the sides whose boxes meet the stroke's were looked at: a few of the 84.
    assert len(network.sides) == 84 and 1 <= len(asked) <= 8
    # The boxes follow a side's curve: a corner moved far takes its sides' boxes with it.
    corner = next(c for c in network.corners if len(network.corner_sides(c)) == 2)  # a corner of the grid
    side = network.corner_sides(corner)[0]
    old_middle = network.side(side).curve[len(network.side(side).curve) // 2].copy()
    network.move_corner(corner, pen.points(np.array([[0.1, 0.1]]))[0])
    new_middle = network.side(side).curve[len(network.side(side).curve) // 2]
    tiny = 1e-9 * spot.diagonal
    assert side in network.graph.side_boxes.meeting(new_middle - tiny, new_middle + tiny)
    assert side not in network.graph.side_boxes.meeting(old_middle - tiny, old_middle + tiny)
    # ... and a removed side's box goes with it.
    network.remove_side(side)
    assert side not in network.graph.side_boxes.meeting(new_middle - tiny, new_middle + tiny)


# ------------------------------------------------------------ shortcuts that must give what the plain way gives
def test_a_strokes_drawn_points_are_found_in_its_walk_in_order_minus_zero_included():
    from quadcore.network.strokes import _indices_in_walk

    walk = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.5, 0.0], [-0.0, 1.0, 0.0], [1.0, 0.0, 0.0],
                     [2.0, 2.0, 2.0]])
    drawn = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [2.0, 2.0, 2.0]])
    # The plain way: the first equal walk point at or after the one before (== takes -0.0 for 0.0).
    plain, k = [], 0
    for point in drawn:
        while not np.array_equal(walk[k], point):
            k += 1
        plain.append(k)
    assert plain == [0, 3, 4, 5]  # the second [1, 0, 0] of the walk: the first lies before [0, 1, 0]
    assert _indices_in_walk(walk, drawn).tolist() == plain
    with pytest.raises(NetworkError, match="draw it again"):
        _indices_in_walk(walk, drawn[::-1])


@pytest.mark.parametrize("spacing", [0.01, 0.2])
def test_a_sides_direction_at_a_corner_is_read_as_far_along_the_curve_however_dense(spacing):
    from quadcore.network.loops import DIRECTION_HEAD, DIRECTION_REACH, _leaving_direction

    t = np.arange(0.0, 4.0, spacing)
    curve = np.column_stack([t, np.sin(t), 0.1 * t * t])
    length = float(np.linalg.norm(np.diff(curve, axis=0), axis=1).sum())
    steps = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    reach = min(length / 3.0, DIRECTION_REACH * 1.0)
    k = int(np.searchsorted(np.cumsum(steps), reach)) + 1
    assert (k > DIRECTION_HEAD) == (spacing == 0.01)  # the dense curve's point lies beyond the head searched first
    assert np.array_equal(_leaving_direction(curve, length, 1.0), curve[min(k, len(curve) - 1)] - curve[0])


def test_a_side_drawn_again_is_seen_leaving_its_corners_the_new_way(spot):
    from quadcore.network.loops import Rotation, _leaving_direction, _side_directions

    network = PatchNetwork(spot)
    pen = PENS["spot"](spot)
    _draw_hash(network, pen)
    network.unfilled_loops()  # every corner's rotation worked out, and kept
    side = next(s for s in network.sides if len(network.side_patches(s)) == 1)
    corner = network.side(side).corners[0]
    edge = spot.mean_edge_length
    before = _side_directions(network.graph.sides[side], edge)[0]
    ends = [network.corner(c).position for c in network.side(side).corners]
    bulge = 0.5 * (ends[0] + ends[1]) + 2.0 * network.target_edge_length * pen.across
    network.set_side_curve(side, spot.project(np.array([0.9 * ends[0] + 0.1 * ends[1], bulge]))[0])
    drawn = network.graph.sides[side]
    now = _side_directions(drawn, edge)[0]
    assert np.array_equal(now, _leaving_direction(drawn.curve, drawn.length, edge))
    assert not np.allclose(now, before)  # it does leave another way
    order = Rotation(network.graph, spot).leaving(corner)
    # The corner's kept rotation was worked out again, from the new curve.
    assert any(kept[2] is drawn.curve for kept in network.graph.corners[corner]._rotation[2])
    for c in network.corners:  # what a rotation made afresh (nothing kept) says
        network.graph.corners[c]._rotation = None
    assert Rotation(network.graph, spot).leaving(corner) == order


def test_a_loop_a_stroke_fills_is_summed_for_its_facing_once(spot, spot_hash, monkeypatch):
    network = spot_hash
    summed, real = [], network.mesher.facing

    def counted(sides, forward):
        summed.append([s.id for s in sides])
        return real(sides, forward)

    monkeypatch.setattr(network.mesher, "facing", counted)
    change = network.add_stroke(PENS["spot"](spot).line((0.0, -0.4), (0.0, 0.4)))
    assert len(change.patches_added) == 2
    # Each loop found is summed to tell which way it faces; making its patch takes that sum.
    assert len(summed) == 2 and {frozenset(s) for s in summed} == \
        {frozenset(network.patch(p).sides) for p in change.patches_added}
