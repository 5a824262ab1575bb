"""Quad strips: walking across 4-sided patches from side to opposite side, and stepping a strip's counts together."""

import numpy as np
import pytest

from quadcore.network import MAX_SIDE_COUNT, NetworkChange, NetworkError, PatchNetwork
from quadcore.surface import Surface

from conftest import MESHES, check_welded, make_grid

import make_meshes  # noqa: E402  (tests/data is on the path, see conftest)


def _opposite_in_a_quad(network, a, b):
    """Whether sides a and b are opposite sides of one 4-sided patch."""
    for p in set(network.side_patches(a)) & set(network.side_patches(b)):
        loop = network.patch(p).sides
        if len(loop) == 4 and loop[(loop.index(a) + 2) % 4] == b:
            return True
    return False


@pytest.fixture(scope="module")
def grid(bunny):
    return make_grid(bunny, "bunny", columns=4, rows=2, count=4)


def test_every_strip_of_a_grid_runs_from_border_to_border_through_opposite_sides(grid):
    lengths = set()
    for s in grid.sides:
        strip = grid.strip(s)
        assert s in strip and len(set(strip)) == len(strip)
        assert all(_opposite_in_a_quad(grid, a, b) for a, b in zip(strip, strip[1:]))
        # Both ends on the border of the network: one patch each.
        assert len(grid.side_patches(strip[0])) == 1 and len(grid.side_patches(strip[-1])) == 1
        # Every side of the strip finds the same strip.
        assert all(sorted(grid.strip(t)) == sorted(strip) for t in strip)
        lengths.add(len(strip))
    # Across 2 rows: 3 sides; across 4 columns: 5.
    assert lengths == {3, 5}


def test_step_strip_changes_every_count_of_the_strip_at_once_and_keeps_parity(bunny):
    network = make_grid(bunny, "bunny", columns=4, rows=2, count=4)
    side = next(s for s in network.sides if len(network.strip(s)) == 5)
    strip = network.strip(side)
    before = {s: network.side(s).count for s in network.sides}
    heard = []
    network.subscribe(heard.append)
    change = network.step_strip(side, 1)
    assert len(heard) == 1 and heard[0] == change
    assert isinstance(change, NetworkChange)
    assert change.sides_changed == frozenset(strip)
    assert change.patches_changed == frozenset(p for s in strip for p in network.side_patches(s))
    for s, count in before.items():
        assert network.side(s).count == count + (1 if s in strip else 0)
    # Odd steps on single sides would leave odd patches; a strip step leaves none.
    assert network.odd_patches() == [] and network.problems() == {}
    check_welded(network)
    network.step_strip(side, -3)
    assert {network.side(s).count for s in strip} == {2}
    assert network.odd_patches() == []


def test_a_strip_step_that_would_leave_a_side_without_edges_is_refused_and_changes_nothing(bunny):
    network = make_grid(bunny, "bunny", columns=2, rows=2, count=3)
    side = next(iter(network.sides))
    strip = network.strip(side)
    network.set_count(strip[-1], 1)
    before = network.to_dict()
    with pytest.raises(NetworkError, match=rf"side {strip[-1]} with 0 edges.*at least 1"):
        network.step_strip(side, -1)
    with pytest.raises(NetworkError, match="MAX_SIDE_COUNT"):
        network.step_strip(side, MAX_SIDE_COUNT)
    with pytest.raises(NetworkError, match="whole number"):
        network.step_strip(side, 1.0)
    with pytest.raises(NetworkError, match="there is no side"):
        network.strip(10**6)
    assert network.to_dict() == before
    assert network.step_strip(side, 0) == NetworkChange()


def test_a_strip_stops_at_a_patch_of_another_shape(bunny):
    network = make_grid(bunny, "bunny", columns=3, rows=1, count=4)
    last = max(network.patches)
    loop = network.patch(last).sides
    corners = network.patch_corners(last)
    network.remove_patch(last)
    diagonal = network.add_side(corners[0], corners[2], 6)
    network.add_patch([loop[0], loop[1], diagonal])
    network.add_patch([diagonal, loop[2], loop[3]])
    # The vertical side shared by the middle quad and the two triangles' cell.
    shared = next(s for s in loop if len(network.side_patches(s)) == 2 and
                  any(len(network.patch(p).sides) == 4 for p in network.side_patches(s)))
    strip = network.strip(shared)
    assert len(strip) == 3 and shared in (strip[0], strip[-1])
    assert all(_opposite_in_a_quad(network, a, b) for a, b in zip(strip, strip[1:]))
    # A side of the triangles alone is a strip of its own.
    assert network.strip(diagonal) == [diagonal]


@pytest.fixture(scope="module")
def cylinder():
    return Surface.load(MESHES / "thin_cylinder.ply")


def test_a_strip_round_the_thin_cylinder_closes_on_itself(cylinder):
    network = PatchNetwork(cylinder)
    r = make_meshes.CYLINDER_RADIUS
    angles = np.radians([0, 72, 144, 216, 288])
    bottom = [network.add_corner(cylinder.project([[r * np.cos(a), r * np.sin(a), 0.7]])[0][0]) for a in angles]
    top = [network.add_corner(cylinder.project([[r * np.cos(a), r * np.sin(a), 1.3]])[0][0]) for a in angles]
    lower = [network.add_side(bottom[i], bottom[(i + 1) % 5], 4) for i in range(5)]
    upper = [network.add_side(top[i], top[(i + 1) % 5], 4) for i in range(5)]
    rising = [network.add_side(bottom[i], top[i], 4) for i in range(5)]
    for i in range(5):
        network.add_patch([lower[i], rising[(i + 1) % 5], upper[i], rising[i]])
    strip = network.strip(rising[2])
    assert strip[0] == rising[2] and sorted(strip) == sorted(rising)
    assert all(_opposite_in_a_quad(network, a, b) for a, b in zip(strip, strip[1:] + strip[:1]))
    assert sorted(network.strip(lower[1])) == sorted([lower[1], upper[1]])
    network.step_strip(rising[0], 1)
    assert {network.side(s).count for s in rising} == {5} and network.odd_patches() == []
