"""Bad input to the network and its sessions is refused with a message that says what to change, and loses nothing."""

import json
import shutil

import numpy as np
import pytest

import quadcore
from quadcore.network import MAX_CORNER_DISTANCE, MAX_SIDE_COUNT, NetworkError, PatchNetwork
from quadcore.session import SessionError, load_session, save_session
from quadcore.surface import Surface

from conftest import MESHES, make_grid


def state(network):
    """Everything an edit could change, compared before and after a refused one."""
    return (
        {c: network.corner(c).position.tolist() for c in network.corners},
        {s: (network.side(s).corners, network.side(s).count, network.side(s).curve.tolist()) for s in network.sides},
        {p: (network.patch(p).sides, network.patch(p).forward, network.patch(p).controls) for p in network.patches},
    )


@pytest.fixture
def grid(surfaces):
    return make_grid(surfaces["bunny"], "bunny", columns=1, rows=1, count=4)


def test_the_limits_are_consistent_with_quadcore():
    assert MAX_SIDE_COUNT == quadcore.MAX_FACES
    # A side of MAX_SIDE_COUNT + 1 edges has no patch within MAX_FACES quads: the thinnest has one fewer quad.
    assert len(quadcore.quadrangulate([40, 1, 1]).faces) == 39


def test_a_corner_far_from_the_surface_is_refused(grid):
    bunny = grid.surface
    before = state(grid)
    on = grid.corner(0).position
    for point, distance in ((on + [0, 0, 1e6], "1e+06"), (on + [0, 0.1 * bunny.diagonal, 0], None)):
        with pytest.raises(NetworkError, match="farther than the .* a corner may be .*MAX_CORNER_DISTANCE") as error:
            grid.add_corner(point)
        if distance:
            assert distance in str(error.value)
        with pytest.raises(NetworkError, match="place corners on the surface"):
            grid.move_corner(0, point)
    assert state(grid) == before
    # Just inside the limit a point is still snapped onto the surface.
    normal = bunny.face_normals[grid.corner(0).triangle]
    near = on + 0.5 * MAX_CORNER_DISTANCE * bunny.diagonal * normal
    corner = grid.add_corner(near)
    assert bunny.closest_points(grid.corner(corner).position).distances[0] < 1e-12


def test_a_corner_high_above_a_terrain_is_refused():
    # A 1 km square terrain, gently rolling; a point 100 units above it.
    x, y = np.meshgrid(np.linspace(0, 1000, 41), np.linspace(0, 1000, 41))
    z = 20 * np.sin(x / 150) * np.cos(y / 200)
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    ids = np.arange(41 * 41).reshape(41, 41)
    quads = np.stack([ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]], axis=-1).reshape(-1, 4)
    terrain = Surface(points, np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))
    network = PatchNetwork(terrain)
    with pytest.raises(NetworkError, match=r"is 99.5 from the surface, farther than the 28.3"):
        network.add_corner([500.0, 500.0, 20 * np.sin(500 / 150) * np.cos(500 / 200) + 100.0])
    assert network.corners == {}
    network.add_corner([500.0, 500.0, 5.0])  # a few units off: snapped


@pytest.mark.parametrize("point, message", [
    ([1e155, 0.0, 0.0], "within 1e\\+50"),   # used to store a corner at uninitialised memory (~6.9e-310)
    ([0.0, -1e300, 0.0], "within 1e\\+50"),
    ([np.nan, 0.0, 0.0], "finite 3D point"),
    ([0.0, 0.0], "finite 3D point"),
    (None, "finite 3D point"),
])
def test_absurd_corner_coordinates_are_refused_before_any_query(grid, point, message):
    before = state(grid)
    with pytest.raises(NetworkError, match=message):
        grid.add_corner(point)
    with pytest.raises(NetworkError, match=message):
        grid.move_corner(0, point)
    assert state(grid) == before


@pytest.mark.parametrize("count", [10**400 + 1, MAX_SIDE_COUNT + 1, 10**9], ids=["10**400+1", "maximum+1", "10**9"])
def test_a_count_beyond_the_maximum_is_refused_with_the_fix(grid, count):
    side = grid.patch(0).sides[0]
    before = state(grid)
    with pytest.raises(NetworkError, match="at most 10,000,000 .*MAX_SIDE_COUNT.*use fewer edges"):
        grid.set_count(side, count)
    with pytest.raises(NetworkError, match="at most 10,000,000"):
        grid.set_counts({side: count})
    with pytest.raises(NetworkError, match="at most 10,000,000"):
        grid.add_side(0, 3, count)
    assert state(grid) == before
    assert grid.parity_fix() == {}  # was OverflowError after 10**400 + 1 was accepted


def test_a_huge_count_in_the_error_message_is_named_by_its_size(grid):
    with pytest.raises(NetworkError, match="a number of 401 digits"):
        grid.set_count(grid.patch(0).sides[0], 10**400 + 1)


@pytest.mark.parametrize("side_ids, message", [
    (5, "a list of 2 to 6 side ids, got 5"),
    ([None, 1, 2, 3], "side ids are whole numbers, got None"),
    (["x", 1, 2, 3], "side ids are whole numbers, got 'x'"),
    ([0.0, 1, 2, 3], "side ids are whole numbers, got 0.0"),
    ([True, 1, 2, 3], "side ids are whole numbers, got True"),
    ("0123", "a list of 2 to 6 side ids"),
    ({0: 1, 1: 2, 2: 3}, "a list of 2 to 6 side ids"),
    ({0, 1, 2, 3}, "a list of 2 to 6 side ids"),
    ([0, 1, 2, 999], "there is no side 999"),
])
def test_add_patch_refuses_what_is_not_a_list_of_side_ids(surfaces, side_ids, message):
    network = make_grid(surfaces["bunny"], "bunny", columns=1, rows=1, count=4)
    network.remove_patch(0)
    before = state(network)
    with pytest.raises(NetworkError, match=message):
        network.add_patch(side_ids)
    assert state(network) == before
    # A tuple or an array of ids is as good as a list.
    assert network.add_patch(tuple(np.array(sorted(network.sides))[[0, 3, 1, 2]])) is not None


@pytest.mark.parametrize("controls, message", [
    (5, "a dict of control names"),
    ([("pX_left", 1)], "a dict of control names"),
    ({1: 2}, "control names are text"),
])
def test_controls_must_be_a_dict_of_names(grid, controls, message):
    sides = list(grid.patch(0).sides)
    grid.remove_patch(0)
    before = state(grid)
    with pytest.raises(NetworkError, match=message):
        grid.add_patch(sides, controls)
    assert state(grid) == before
    patch = grid.add_patch(sides)
    with pytest.raises(NetworkError, match=message):
        grid.set_controls(patch, controls)
    assert grid.patch(patch).controls == {}


@pytest.mark.parametrize("edit, message", [
    (lambda n: n.set_counts([(0, 4)]), "a dict of side ids"),
    (lambda n: n.corner(True), "corner ids are whole numbers"),
    (lambda n: n.side(1.0), "side ids are whole numbers"),
    (lambda n: n.remove_patch("0"), "patch ids are whole numbers"),
    (lambda n: n.add_side(0, [1]), "corner ids are whole numbers"),
    (lambda n: n.default_count(float("inf")), "finite number"),
    (lambda n: n.default_count("long"), "finite number"),
])
def test_other_edits_refuse_wrong_types(grid, edit, message):
    before = state(grid)
    with pytest.raises(NetworkError, match=message):
        edit(grid)
    assert state(grid) == before


def test_a_listener_that_cannot_be_called_is_refused_before_it_breaks_an_edit(grid):
    with pytest.raises(NetworkError, match="a listener is a function"):
        grid.subscribe("print")
    grid.set_count(grid.patch(0).sides[0], 6)  # raised TypeError after changing the count
    assert grid.side(grid.patch(0).sides[0]).count == 6


def test_default_counts_stay_within_the_maximum(grid):
    assert grid.default_count(1e300) == MAX_SIDE_COUNT
    assert grid.default_count(0.0) == 2  # default counts are even: the fewest is 2


@pytest.mark.parametrize("surface, target, message", [
    ("stanford-bunny.obj", None, "lives on a quadcore.Surface"),
    (None, 1e-12, "more than 10,000,000 edges .* use at least"),
])
def test_network_settings_that_cannot_work_are_refused(surfaces, surface, target, message):
    with pytest.raises(NetworkError, match=message):
        PatchNetwork(surface if surface else surfaces["bunny"], target_edge_length=target)


# ------------------------------------------------------------------ sessions
@pytest.fixture
def saved(tmp_path):
    surface_file = tmp_path / "spot.obj"
    shutil.copy(MESHES / "spot.obj", surface_file)
    network = make_grid(Surface.load(surface_file), "spot", columns=2, rows=1, count=4)
    path = tmp_path / "net.quadfill.json"
    save_session(network, path)
    return network, path


def test_saving_into_a_missing_folder_names_the_folder(saved, tmp_path):
    network, _ = saved
    target = tmp_path / "no" / "such" / "folder" / "net.json"
    with pytest.raises(SessionError, match=f"folder {str(target.parent)!r} does not exist"):
        save_session(network, target)
    assert not (tmp_path / "no").exists()


def test_saving_over_a_folder_is_a_session_error(saved, tmp_path):
    network, path = saved
    (tmp_path / "taken").mkdir()
    with pytest.raises(SessionError, match="cannot write the session"):
        save_session(network, tmp_path / "taken")


@pytest.mark.parametrize("call, message", [
    (lambda n, p: save_session("network", p), "a PatchNetwork"),
    (lambda n, p: save_session(n, 5), "a path"),
    (lambda n, p: load_session(5), "a path"),
    (lambda n, p: load_session(p, surface="spot.obj"), "a quadcore.Surface"),
])
def test_session_functions_refuse_wrong_types(saved, call, message):
    network, path = saved
    text = path.read_text()
    with pytest.raises(SessionError, match=message):
        call(network, path)
    assert path.read_text() == text


SESSION_DAMAGES = {
    "count beyond the maximum": (lambda d: d["sides"][0].update(count=10**9), "at most 10,000,000"),
    "count of 400 digits": (lambda d: d["sides"][0].update(count=10**400 + 1), "at most 10,000,000"),
    "corner at 1e155": (lambda d: d["corners"][0].update(position=[1e155, 0.0, 0.0]), "within 1e\\+50"),
    "id beyond 64 bits": (lambda d: d["patches"][0].update(id=2**63), "below 2\\*\\*63"),
    "next id beyond 64 bits": (lambda d: d["next_ids"].update(patch=2**64), "below 2\\*\\*63"),
    "tiny target edge length": (lambda d: d.update(target_edge_length=1e-300), "more than 10,000,000 edges"),
}


@pytest.mark.parametrize("damage", sorted(SESSION_DAMAGES))
def test_sessions_with_absurd_numbers_are_refused(saved, damage):
    _, path = saved
    data = json.loads(path.read_text())
    change, message = SESSION_DAMAGES[damage]
    change(data)
    path.write_text(json.dumps(data))
    with pytest.raises(SessionError, match=message):
        load_session(path)
