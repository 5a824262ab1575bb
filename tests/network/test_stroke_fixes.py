"""Strokes where a tester found them wrong (issue 14): across a crease, overshooting a shallow crossing, sessions.

Strokes are drawn as the editor draws them: points where rays from the
viewer hit the surface, in drawing order, or the very points an editor drag
gave the model.
"""

import numpy as np
import pytest

from quadcore.network import NetworkError, PatchNetwork
from quadcore.session import load_session, save_session
from quadcore.surface import Surface

from conftest import ASSETS, MESHES, check_on_surface_and_facing, check_welded


def _roof() -> Surface:
    """An open sheet of two planes meeting at a sharp ridge along x = 0, facing -y (81 x 65 grid points)."""
    x, z = np.meshgrid(np.linspace(-1, 1, 81), np.linspace(-0.8, 0.8, 65))
    points = np.column_stack([x.ravel(), -0.5 + 0.9 * np.abs(x.ravel()), z.ravel()])
    first = ((np.arange(64)[:, None] * 81) + np.arange(80)[None, :]).ravel()
    a, b, c, d = first, first + 1, first + 82, first + 81
    return Surface(points, np.r_[np.c_[a, b, c], np.c_[a, c, d]])


@pytest.fixture(scope="module")
def roof():
    return _roof()


def _seen_from_front(surface, xz, n=14):
    """Surface points seen from -y at the given (x, z)."""
    xz = np.asarray(xz, dtype=float)
    origins = np.column_stack([xz[:, 0], np.full(len(xz), -5.0), xz[:, 1]])
    hits = surface.ray_pick(origins, np.broadcast_to([0.0, 1.0, 0.0], origins.shape))
    assert hits.hit.all()
    return hits.points


def _line(surface, a, b, n=14):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return _seen_from_front(surface, np.asarray(a) * (1 - t) + np.asarray(b) * t)


#: The 14 points an editor drag across the roof at z = 0 gave the model (a pixel's jitter in z): resampled
#: between them, a point on the ridge's left sheet grazes a mesh edge and its projection back onto the sheet
#: misses.
RIDGE_CROSSING = np.array([
    [-0.5018, -0.0484, 0.0024], [-0.4252, -0.1173, -0.0006], [-0.3435, -0.1908, 0.0032],
    [-0.2705, -0.2566, 0.0002], [-0.1926, -0.3266, -0.0023], [-0.1166, -0.3950, 0.0013],
    [-0.0364, -0.4673, -0.0009], [0.0364, -0.4673, -0.0009], [0.1166, -0.3950, 0.0013],
    [0.1926, -0.3266, -0.0023], [0.2705, -0.2566, 0.0002], [0.3435, -0.1908, 0.0032],
    [0.4252, -0.1173, -0.0006], [0.5018, -0.0484, 0.0024]])


def _no_two_corners_at_one_point(network):
    positions = np.array([network.corner(c).position for c in network.corners])
    gaps = np.linalg.norm(positions[:, None] - positions[None], axis=2) + np.eye(len(positions))
    assert gaps.min() > 1e-3 * network.surface.diagonal, "two corners at one point"


def test_a_stroke_across_a_crease_alone_is_one_side_between_its_ends(roof):
    network = PatchNetwork(roof)
    plan = network.plan_stroke(RIDGE_CROSSING)
    # The stroke on the surface runs one way: it never steps back along x.
    assert (np.diff(plan.through[:, 0]) > 0).all()
    change = network.add_stroke(plan)
    assert len(network.corners) == 2 and len(network.sides) == 1 and not change.patches_added


def test_a_grid_of_strokes_over_a_ridge_makes_corners_only_at_crossings_and_four_rectangles(roof):
    network = PatchNetwork(roof)
    for z in (-0.3, 0.3):
        network.add_stroke(_line(roof, (-0.5, z), (0.5, z)))
    network.add_stroke(RIDGE_CROSSING)
    for x in (-0.35, 0.0, 0.35):  # the middle one along the ridge
        network.add_stroke(_line(roof, (x, -0.45), (x, 0.45)))
    crossings = [c for c in network.corners if len(network.corner_sides(c)) == 4]
    assert len(crossings) == 9
    assert len(network.corners) == 9 + 12  # and the strokes' open ends
    for c in crossings:
        x, _, z = network.corner(c).position
        assert min(abs(x - v) for v in (-0.35, 0.0, 0.35)) < 0.02 and min(abs(z - v) for v in (-0.3, 0.0, 0.3)) < 0.02
    _no_two_corners_at_one_point(network)
    assert sorted(network.patch(p).n_sides for p in network.patches) == [4, 4, 4, 4]
    network.update()
    for p in network.patches:
        check_on_surface_and_facing(network, p)
    check_welded(network)


def test_a_stroke_doubling_back_a_little_round_a_tiny_loop_makes_no_corner_and_no_patch(roof):
    network = PatchNetwork(roof)
    # Across the left sheet, back 0.03 (under one target edge length) and on across its own way: a loop
    # some 0.08 round, which smoothing shrinks further.
    legs = [(-0.5, 0.0), (-0.2, 0.0), (-0.23, 0.02), (-0.21, -0.01), (0.5, -0.01)]
    xz = np.concatenate([np.linspace(a, b, 30, endpoint=False) for a, b in zip(legs, legs[1:])] + [legs[-1:]])
    network.add_stroke(_seen_from_front(roof, xz))
    assert len(network.corners) == 2 and len(network.sides) == 1 and not network.patches


@pytest.mark.parametrize("on_side", [False, True], ids=["start-near-the-side", "start-moved-onto-the-side"])
def test_a_short_overshoot_at_a_shallow_crossing_is_cut_back_to_the_crossing(roof, on_side):
    network = PatchNetwork(roof)
    (side,) = network.add_stroke(_line(roof, (-0.9, 0.0), (-0.1, 0.0), n=40)).sides_added
    snap = 0.5 * network.target_edge_length
    # At 30 degrees (as seen from the front) from 1.3 snap distances before the crossing as seen, 1.65 on the
    # sloping sheet: more than a snap distance along the stroke, 0.65 across from the side (its end snaps there).
    direction = np.array([np.cos(np.radians(30)), np.sin(np.radians(30))])
    crossing = np.array([-0.5, 0.0])
    t = np.linspace(-1.3 * snap, 0.3, 40)[:, None]
    points = _seen_from_front(roof, crossing + t * direction)
    if on_side:  # as the editor does when the press is within its pick's pixels of the side
        curve = network.side(side).curve
        points[0] = curve[np.linalg.norm(curve - points[0], axis=1).argmin()]
    change = network.add_stroke(points)
    assert not change.patches_added and not network.patches
    on_the_first_stroke = [c for c in network.corners if len(network.corner_sides(c)) >= 3]
    assert len(on_the_first_stroke) == 1  # one corner where the strokes cross, none beside it
    x, _, z = network.corner(on_the_first_stroke[0]).position
    assert abs(x - crossing[0]) < 0.2 * snap and abs(z) < 0.2 * snap
    assert len(network.corners) == 4 and len(network.sides) == 3  # the crossed side in two, the stroke one


@pytest.mark.parametrize("radius", [0.2, 0.25])
def test_a_heptagon_drawn_with_overshoots_is_one_loop_of_seven_reported_and_no_sliver(roof, radius):
    network = PatchNetwork(roof)
    angles = np.pi / 2 + 2 * np.pi * np.arange(7) / 7
    vertices = np.c_[-0.5 + radius * np.cos(angles), radius * np.sin(angles)]
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0)):
        network.add_stroke(_line(roof, a - 0.2 * (b - a), b + 0.2 * (b - a), n=40))
    assert not network.patches
    assert [len(loop) for loop in network.unfilled_loops()] == [7]
    for vertex in _seen_from_front(roof, vertices):
        near = [c for c in network.corners
                if np.linalg.norm(network.corner(c).position - vertex) < 0.5 * network.target_edge_length]
        assert len(near) == 1
    _no_two_corners_at_one_point(network)


@pytest.mark.parametrize("symmetric", [False, True], ids=["plain", "mirrored"])
def test_a_sketched_session_reads_back_to_the_same_network(tmp_path, symmetric):
    surface = Surface.load(ASSETS / "demo_surface.ply")
    network = PatchNetwork(surface)
    if symmetric:  # the demo pebble is symmetric about y = 0: the strokes drawn in front are mirrored behind
        network.set_symmetry(*network.suggested_symmetry())
    for a, b in [((-0.6, 0.0), (0.6, 0.0)), ((-0.6, 0.3), (0.6, 0.3)), ((-0.4, -0.2), (-0.4, 0.5)),
                 ((0.3, -0.2), (0.3, 0.5))]:
        network.add_stroke(_line(surface, a, b, n=30))
    assert network.patches
    save_session(network, tmp_path / "sketch.json")
    assert load_session(tmp_path / "sketch.json").to_dict() == network.to_dict()


def test_the_demo_session_reads_back_to_the_same_network(tmp_path, demo_network_factory):
    network = demo_network_factory()
    save_session(network, tmp_path / "demo.json")
    assert load_session(tmp_path / "demo.json").to_dict() == network.to_dict()


# ------------------------------------------------------------------ issue 15: strokes all or nothing
class _Seen:
    """Points where rays along ``view`` hit the surface, at (u, v) across and up from ``center``."""

    def __init__(self, surface, center, view, up):
        self.surface = surface
        self.view = np.asarray(view, float) / np.linalg.norm(view)
        up = np.asarray(up, float) - self.view * (np.asarray(up, float) @ self.view)
        self.up = up / np.linalg.norm(up)
        self.across = np.cross(self.view, self.up)
        self.center = np.asarray(center, float)

    def points(self, uv):
        uv = np.asarray(uv, dtype=float)
        origins = (self.center + uv[:, :1] * self.across + uv[:, 1:] * self.up
                   - self.view * 10 * self.surface.diagonal)
        hits = self.surface.ray_pick(origins, np.broadcast_to(self.view, origins.shape))
        return hits.points[hits.hit]

    def line(self, a, b, n=120):
        t = np.linspace(0.0, 1.0, n)[:, None]
        return self.points(np.asarray(a) * (1 - t) + np.asarray(b) * t)


@pytest.fixture(scope="module")
def fandisk_grid():
    """A 4 x 4 grid of strokes over Fandisk's creased side, seen along -x (9 patches), as its records."""
    surface = Surface.load(MESHES / "fandisk.obj")
    seen = _Seen(surface, [2.4, 15.2, -1.34], [-1, 0, 0], [0, 0, 1])
    # As the tester wrote them (the last bits matter: the stroke below fails at a crease only on this grid).
    us = [12.9 - 15.2, 13.6 - 15.2, 14.3 - 15.2, 15.0 - 15.2]
    vs, ext = [-2.0 + 1.34, -1.4 + 1.34, -0.9 + 1.34, -0.4 + 1.34], 0.12
    network = PatchNetwork(surface)
    for v in vs:
        network.add_stroke(seen.line((us[0] - ext, v), (us[-1] + ext, v)))
    for u in us:
        network.add_stroke(seen.line((u, vs[0] - ext), (u, vs[-1] + ext)))
    assert len(network.patches) == 9
    return surface, network.to_dict()


def _fandisk_corners(network):
    inner = [c for c in network.corners if len(network.corner_sides(c)) == 4]
    return network.corner(inner[0]).position, network.corner(inner[-1]).position


def _self_crossing_loops(network):
    """A stroke of 8 loops, each crossing the last, over the grid's middle (on the surface)."""
    first, last = _fandisk_corners(network)
    surface, length = network.surface, network.target_edge_length
    normal = surface.face_normals[surface.closest_points(first[None]).triangles[0]]
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    t = np.linspace(0, 2 * np.pi * 8, 640)
    x, y = 1.2 * t / (2 * np.pi) + 2.5 * np.sin(t), 2.5 * np.cos(t)
    x -= x.mean()
    return surface.project(0.5 * (first + last) + length * (x[:, None] * u + y[:, None] * v))[0]


@pytest.mark.parametrize("symmetric", [False, True], ids=["plain", "mirrored"])
def test_any_failure_inside_a_stroke_puts_everything_back(monkeypatch, symmetric):
    """A failure at the last step of a stroke that split sides and removed patches: all of it is undone, no
    listener hears of it, and the network goes on as if the stroke had never been tried."""
    import quadcore.network.strokes as strokes
    from quadcore.network.curves import CurveError

    surface = Surface.load(ASSETS / "demo_surface.ply")
    network = PatchNetwork(surface)
    if symmetric:
        network.set_symmetry(*network.suggested_symmetry())
    for a, b in [((-0.6, 0.0), (0.6, 0.0)), ((-0.6, 0.3), (0.6, 0.3)), ((-0.4, -0.2), (-0.4, 0.5)),
                 ((-0.1, -0.2), (-0.1, 0.5))]:
        network.add_stroke(_line(surface, a, b, n=30))
    network.update()
    before, patches = network.to_dict(), set(network.patches)
    assert patches
    across = _line(surface, (-0.25, -0.2), (-0.25, 0.5), n=30)
    told = []
    network.subscribe(told.append)

    def fails(*args, **kwargs):
        raise CurveError("a side curve leaves the surface between two of its points")

    with monkeypatch.context() as patched:
        patched.setattr(strokes, "_patch_loops", fails)
        with pytest.raises(NetworkError, match="nothing was changed"):
            network.add_stroke(across)
        with network.batch():  # inside a caller's batch too; what the batch did before stays to be told
            network.add_corner(_line(surface, (0.5, 0.4), (0.5, 0.4), n=1)[0])
            with pytest.raises(NetworkError, match="nothing was changed"):
                network.add_stroke(across)
    assert len(told) == 1 and set(told[0].corners_added) == set(network.corners) - {c["id"] for c in before["corners"]}
    network.remove_corner(max(network.corners))
    assert {k: v for k, v in network.to_dict().items() if k != "next_ids"} == \
        {k: v for k, v in before.items() if k != "next_ids"}
    assert network.problems() == {} and set(network.patches) == patches
    # The stroke made now is the one a network that never saw the failure makes.
    fresh = PatchNetwork.from_dict(before, surface)
    network = PatchNetwork.from_dict(before, surface)
    with monkeypatch.context() as patched:
        patched.setattr(strokes, "_patch_loops", fails)
        with pytest.raises(NetworkError):
            network.add_stroke(across)
    assert network.to_dict() == before
    network.add_stroke(across)
    fresh.add_stroke(across)
    assert network.to_dict() == fresh.to_dict()
    check_welded(network)


def _through_a_corner(network):
    """A stroke along the grid's diagonal, through its corners, on past them to the crease at the top."""
    first, last = _fandisk_corners(network)
    return network.surface.project(np.linspace(first - 0.3 * (last - first), last + 0.3 * (last - first), 120))[0]


@pytest.mark.parametrize("stroke", [_through_a_corner, _self_crossing_loops], ids=["through-a-corner", "loops"])
def test_a_stroke_over_a_crease_is_made_and_reads_back(fandisk_grid, stroke):
    surface, before = fandisk_grid
    network = PatchNetwork.from_dict(before, surface)
    network.add_stroke(stroke(network))
    assert len(network.patches) > 9
    assert PatchNetwork.from_dict(network.to_dict(), surface).to_dict() == network.to_dict()


def test_a_walk_ending_a_hair_inside_a_face_at_a_square_crease_is_located_there_and_reads_back():
    """A drawn point on a 90 degree crease, moved a hair inside its face (inside_faces), also projects onto the
    face across the crease (on its edge): the walk must end in the point's own face, or its curve, read back
    from its points (a session), jumps a triangle."""
    from quadcore.network.curves import locate_path
    from quadcore.network.surface_walk import inside_faces, walk_path

    x, z = np.meshgrid(np.linspace(-1, 1, 81), np.linspace(-0.8, 0.8, 33))
    points = np.column_stack([x.ravel(), -0.5 + np.abs(x.ravel()), z.ravel()])  # sheets at 45 degrees
    first = ((np.arange(32)[:, None] * 81) + np.arange(80)[None, :]).ravel()
    a, b, c, d = first, first + 1, first + 82, first + 81
    square = Surface(points, np.r_[np.c_[a, b, c], np.c_[a, c, d]])
    for start in ((0.3, 0.013), (-0.3, 0.02)):
        for height in np.linspace(-0.3, 0.3, 7):
            ends = _seen_from_front(square, [start, (0.0, height)])  # the second on the ridge
            faces = square.closest_points(ends).triangles
            walk = walk_path(square, inside_faces(square, ends, faces), faces)
            assert np.array_equal(locate_path(square, walk.points).points, walk.points)


def test_a_loop_closing_near_its_start_after_crossing_a_side_ends_at_its_start_corner(roof):
    """A loop stroke that crosses a side and ends within the snap distance of its start (not at a corner) closes
    on its start: its last side runs to the start's corner, so the network reads back."""
    network = PatchNetwork(roof)
    network.add_stroke(_line(roof, (-0.9, 0.0), (-0.1, 0.0), n=40))
    length = network.target_edge_length
    angles = np.linspace(0.0, 2 * np.pi - 0.4 * length / 0.2, 60)  # the end 0.4 target edge lengths short
    network.add_stroke(_seen_from_front(roof, np.c_[-0.5 + 0.2 * np.cos(angles), 0.1 + 0.2 * np.sin(angles)]))
    assert len(network.patches) == 2
    for s in network.sides:
        curve, ends = network.side(s).curve, [network.corner(c).position for c in network.side(s).corners]
        assert np.array_equal(curve[0], ends[0]) and np.array_equal(curve[-1], ends[1])
    assert PatchNetwork.from_dict(network.to_dict(), roof).to_dict() == network.to_dict()


# ------------------------------------------------------------------ issue 15: no corner a hair from another
def test_a_loop_from_a_corner_back_to_it_joins_that_corner_at_both_ends(bunny):
    """A loop stroke drawn from a grid corner round and back to it crosses itself at the corner: it joins the
    corner, with no new corner a hair away (a side of no length, vertices at one point left unwelded)."""
    from conftest import make_grid

    network = make_grid(bunny, "bunny")
    inner = [c for c in network.corners if len(network.corner_sides(c)) == 4]
    corner = network.corner(inner[0]).position
    normal = bunny.face_normals[network.corner(inner[0]).triangle]
    u = np.cross(normal, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    angles = np.linspace(0.0, 2 * np.pi, 60)
    length = network.target_edge_length
    loop = bunny.project(corner + 3 * length * ((np.cos(angles) - 1)[:, None] * u + np.sin(angles)[:, None] * v))[0]
    plan = network.plan_stroke(loop)
    assert plan.end_snaps == (("corner", inner[0]), ("corner", inner[0]))
    change = network.add_stroke(plan)
    for c in change.corners_added:
        assert np.linalg.norm(network.corner(c).position - corner) > 0.5 * plan.snap
    assert change.patches_added
    check_welded(network)  # no two vertices at one point
    assert PatchNetwork.from_dict(network.to_dict(), bunny).to_dict() == network.to_dict()


@pytest.mark.parametrize("gap", [0.0, 1e-9, 0.4], ids=["one-point", "a-hair", "under-the-snap"])
def test_a_stroke_no_longer_than_the_snap_distance_is_refused(bunny, gap):
    network = PatchNetwork(bunny)
    centre = bunny.points[0]
    step = gap * network.target_edge_length if gap else 0.0
    points = bunny.project(np.array([centre, centre + [step, 0.0, 0.0]]))[0]
    with pytest.raises(NetworkError, match="drag further|two different points"):
        network.add_stroke(points)
    assert not network.corners and not network.sides


# ------------------------------------------------------------------ issue 15: loops round other sides
def _ring(surface, centre, radius, n=60):
    angles = np.linspace(0.0, 2 * np.pi, n)
    return _seen_from_front(surface, np.asarray(centre) + radius * np.c_[np.cos(angles), np.sin(angles)])


def test_a_loop_drawn_round_sides_it_does_not_touch_is_not_a_patch(roof):
    network = PatchNetwork(roof)
    (island,) = network.add_stroke(_ring(roof, (-0.5, 0.0), 0.1)).patches_added
    box = [(-0.8, -0.3), (-0.2, -0.3), (-0.2, 0.3), (-0.8, 0.3), (-0.8, -0.3)]
    change = network.add_stroke(np.vstack([_line(roof, a, b, n=30)[:-1] for a, b in zip(box, box[1:])]))
    assert change.sides_added and not change.patches_added
    assert set(network.patches) == {island} and network.problems() == {}
    # Beside the island (not round it) the same box is a patch.
    network.add_stroke(np.vstack([_line(roof, (a[0] + 1.0, a[1]), (b[0] + 1.0, b[1]), n=30)[:-1]
                                  for a, b in zip(box, box[1:])]))
    assert len(network.patches) == 2



# ------------------------------------------------------------------ issue 15: retracing a side
@pytest.mark.parametrize("reverse", [False, True], ids=["along", "back-along"])
def test_a_stroke_retracing_a_side_makes_no_second_side_along_it(bunny, reverse):
    """A stroke along a side between its corners (an oversketch drawn with the sketch tool) is refused: a second
    side there would bound a two-sided patch of no width. Past the corners, the rest of it is made."""
    from conftest import make_grid

    network = make_grid(bunny, "bunny")
    side = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    along = network.side_points(side).copy()
    along = along[::-1] if reverse else along
    before = network.to_dict()
    with pytest.raises(NetworkError, match=f"runs along side {side}.*select tool"):
        network.add_stroke(along)
    assert network.to_dict() == before
    # Bowed away from it by an edge length, between the same corners, it is a side of its own.
    a, b = (network.corner(c) for c in network.side(side).corners)
    bow = np.cross(bunny.face_normals[a.triangle], b.position - a.position)
    bow *= network.target_edge_length / np.linalg.norm(bow)
    t = np.linspace(0.0, 1.0, 20)[:, None]
    change = network.add_stroke(bunny.project(a.position + t * (b.position - a.position) + np.sin(np.pi * t) * bow)[0])
    assert len(change.sides_added) == 1 and change.patches_added


def test_a_stroke_there_and_back_again_makes_its_way_once(bunny):
    """A scribble from one corner of a grid to another and back along its way: the way back crosses the sides
    where the way there did (the same corners) and runs along the sides it made (not made twice)."""
    from conftest import make_grid

    network = make_grid(bunny, "bunny")
    # From the middle of the first patch to the middle of the last, across the grid's sides, and back.
    a, b = (np.mean([network.corner(c).position for c in network.patch_corners(p)], axis=0)
            for p in (min(network.patches), max(network.patches)))
    there = np.linspace(a, b, 40)
    change = network.add_stroke(bunny.project(np.vstack([there, there[::-1]]))[0])
    assert change.patches_added and network.problems() == {}
    positions = np.array([network.corner(c).position for c in network.corners])
    gaps = np.linalg.norm(positions[:, None] - positions[None], axis=2) + np.eye(len(positions))
    assert gaps.min() > 0.25 * network.target_edge_length
    check_welded(network)
