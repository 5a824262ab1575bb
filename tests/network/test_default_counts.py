"""Default counts: even, matched along quad strips, recounted by the global density; user-set counts kept."""

import numpy as np
import pytest

from quadcore.builders import grid_network
from quadcore.network import NetworkError, PatchNetwork
from quadcore.session import load_session, save_session

from conftest import ASSETS, GRIDS, MESHES, check_welded, make_grid


def _strip_counts(network):
    """The set of counts on each strip of the network."""
    return [{network.side(t).count for t in network.strip(s)} for s in network.sides]


@pytest.mark.parametrize("name", ["bunny", "spot", "fandisk"])
def test_a_grid_sketched_with_default_counts_is_even_matched_and_a_grid(surfaces, name):
    surface = surfaces[name]
    network = PatchNetwork(surface, target_edge_length=surface.diagonal / 80)
    grid_network(surface, columns=3, rows=2, network=network, **GRIDS[name])
    assert all(network.side(s).count_is_default for s in network.sides)
    assert all(network.side(s).count % 2 == 0 for s in network.sides)
    # Opposite sides of every 4-sided patch match: one count per strip.
    assert all(len(counts) == 1 for counts in _strip_counts(network))
    assert network.odd_patches() == [] and network.parity_fix() == {}
    assert {network.patch_mesh(p).pattern for p in network.patches} == {"rect-0"}
    check_welded(network)


def test_a_users_count_spreads_to_the_default_sides_of_its_strip(bunny):
    network = make_grid(bunny, "bunny", columns=3, rows=1, count=None)
    side = network.strip(next(iter(network.sides)))
    assert len(side) == 2  # bottom and top of one column
    # A new column beside the grid, one of its sides set by the user: the opposite default side follows it.
    corners = network.patch_corners(max(network.patches))
    right = next(s for s in network.patch(max(network.patches)).sides
                 if set(network.side(s).corners) == {corners[1], corners[2]})
    offset = network.corner(corners[1]).position - network.corner(corners[0]).position
    far = [network.add_corner(p) for p in bunny.project(
        np.array([network.corner(c).position + 0.5 * offset for c in (corners[1], corners[2])]))[0]]
    bottom = network.add_side(corners[1], far[0], 10)
    top = network.add_side(corners[2], far[1])
    outer = network.add_side(far[0], far[1])
    before_right = network.side(right).count
    network.add_patch([bottom, outer, top, right])
    assert network.side(top).count == 10 and network.side(top).count_is_default
    assert not network.side(bottom).count_is_default
    # The across strip (right, outer, and every default side of the row) shares one even count.
    across = network.strip(right)
    assert outer in across and len({network.side(t).count for t in across}) == 1
    assert network.side(right).count % 2 == 0 and before_right % 2 == 0
    assert network.odd_patches() == []


def test_the_global_density_recounts_default_sides_only_in_one_undoable_step(bunny):
    network = make_grid(bunny, "bunny", columns=3, rows=2, count=None)
    user = next(iter(network.sides))
    network.set_count(user, 7)
    assert network.odd_patches()  # one side stepped on its own
    network.update()
    before, record = network.to_dict(), network.density_record()
    counts = {s: network.side(s).count for s in network.sides}
    heard = []
    network.subscribe(heard.append)
    change = network.set_target_edge_length(network.target_edge_length / 2)
    assert len(heard) == 1 and heard[0] == change
    assert network.side(user).count == 7 and not network.side(user).count_is_default
    recounted = {s for s in network.sides if network.side(s).count != counts[s]}
    assert recounted and change.sides_changed == frozenset(recounted) and user not in recounted
    # The user's count spreads along its strip; elsewhere halving the edges' length about doubles the
    # counts, even and matched along strips.
    strip = network.strip(user)
    assert {network.side(s).count for s in strip} == {7}
    for s in recounted - set(strip):
        assert network.side(s).count % 2 == 0
        assert network.side(s).count >= 1.5 * counts[s]
    assert all(len(counts) == 1 for counts in _strip_counts(network))
    assert network.odd_patches() == []
    network.update()
    network.restore_density(record)
    network.update()
    assert network.to_dict() == before


def test_a_bad_target_edge_length_is_refused_and_changes_nothing(bunny):
    network = make_grid(bunny, "bunny", columns=2, rows=2, count=None)
    before = network.to_dict()
    for bad, message in [(0.0, "positive number"), ("1", "positive number"), (1e-300, "at least")]:
        with pytest.raises(NetworkError, match=message):
            network.set_target_edge_length(bad)
    with pytest.raises(NetworkError, match="density record"):
        network.restore_density({"target_edge_length": 1.0})
    assert network.to_dict() == before


def test_sessions_keep_which_counts_are_defaults(bunny, tmp_path):
    network = make_grid(bunny, "bunny", columns=2, rows=2, count=None)
    network.set_count(next(iter(network.sides)), 9)
    save_session(network, tmp_path / "s.json")
    loaded = load_session(tmp_path / "s.json", bunny)
    assert loaded.to_dict() == network.to_dict()
    target = network.target_edge_length / 3
    network.set_target_edge_length(target)
    loaded.set_target_edge_length(target)
    assert loaded.to_dict() == network.to_dict()


def test_an_old_session_opens_with_every_count_as_set(demo_network_factory):
    network = demo_network_factory()
    counts = {s: network.side(s).count for s in network.sides}
    assert not any(network.side(s).count_is_default for s in network.sides)
    change = network.set_target_edge_length(network.target_edge_length / 2)
    assert not change.sides_changed
    assert {s: network.side(s).count for s in network.sides} == counts


def test_a_record_whose_default_flag_is_not_true_or_false_is_refused(bunny):
    network = make_grid(bunny, "bunny", columns=1, rows=1, count=None)
    data = network.to_dict()
    data["sides"][0]["count_is_default"] = "yes"
    with pytest.raises(NetworkError, match="'count_is_default' must be true or false"):
        PatchNetwork.from_dict(data, bunny)
