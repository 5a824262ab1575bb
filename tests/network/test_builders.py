"""grid_network's arguments: bad ones are refused with a NetworkError that says what to change."""

import numpy as np
import pytest

from quadcore.builders import MAX_GRID_DIVISIONS, grid_network
from quadcore.network import MAX_SIDE_COUNT, NetworkError, PatchNetwork

from conftest import GRIDS

SPOT = dict(GRIDS["spot"], columns=2, rows=1, count=4)


@pytest.mark.parametrize("change, message", [
    (dict(center=[0, 0]), r"center must be a 3D point \(3 numbers\)"),
    (dict(center="middle"), r"center must be a 3D point"),
    (dict(center=[0, np.nan, 0]), r"center must be finite"),
    (dict(center=[0, 1e200, 0]), r"center must be finite, within 1e\+50"),
    (dict(view=[0, 0, 0]), r"view must be a non-zero 3D direction"),
    (dict(view=[0, -1, 0, 0]), r"view must be a non-zero 3D direction \(3 numbers\).*shape \(4,\)"),
    (dict(view=[0, -1e-320, 0]), r"view must be a non-zero 3D direction"),
    (dict(view=None), r"view must be a non-zero 3D direction"),
    (dict(up=[0, 0, 0]), r"up must be a non-zero 3D direction"),
    (dict(up=[0, 2, 0]), r"up must not be parallel to view"),
    (dict(up=[0, 0, np.inf]), r"up must be finite"),
    (dict(width=0), r"width must be a positive, finite length"),
    (dict(height=-0.5), r"height must be a positive, finite length"),
    (dict(width=np.inf), r"width must be a positive, finite length"),
    (dict(width="wide"), r"width must be a positive number"),
    (dict(height=True), r"height must be a positive number"),
    (dict(columns=0), r"columns must be in 1\.\.1,000 \(patches across"),
    (dict(rows=MAX_GRID_DIVISIONS + 1), r"rows must be in 1\.\.1,000 \(patches up"),
    (dict(columns=2.0), r"columns must be a whole number"),
    (dict(rows="3"), r"rows must be a whole number"),
    (dict(count=0), r"count must be in 1\.\.[0-9,]+ \(edges on every side"),
    (dict(count=MAX_SIDE_COUNT + 1), r"count must be in 1\.\.[0-9,]+ .*MAX_SIDE_COUNT"),
    (dict(count=2.5), r"count must be a whole number"),
    (dict(triangles="yes"), r"triangles must be True .* or False"),
    (dict(center=[5.0, 0.0, 0.2]), r"of the grid's 6 rays miss the surface; move center onto the model"),
])
def test_bad_grid_arguments_are_refused_with_what_to_change(surfaces, change, message):
    with pytest.raises(NetworkError, match=message):
        grid_network(surfaces["spot"], **{**SPOT, **change})


def test_a_surface_and_a_network_must_go_together(surfaces):
    with pytest.raises(NetworkError, match="surface must be a quadcore Surface"):
        grid_network("spot.obj", **SPOT)
    with pytest.raises(NetworkError, match="network must be a PatchNetwork"):
        grid_network(surfaces["spot"], network={}, **SPOT)
    with pytest.raises(NetworkError, match="network lies on another surface; pass network.surface"):
        grid_network(surfaces["spot"], network=PatchNetwork(surfaces["bunny"]), **SPOT)
    with pytest.raises(NetworkError, match="target_edge_length is for a new network"):
        grid_network(surfaces["spot"], network=PatchNetwork(surfaces["spot"]), target_edge_length=0.1, **SPOT)


def test_any_length_of_direction_and_numpy_numbers_give_the_same_grid(surfaces):
    plain = grid_network(surfaces["spot"], **SPOT)
    scaled = grid_network(surfaces["spot"], **{**SPOT, "view": (0, -7.0, 0), "up": np.array([0, 0.5, 3.0]),
                                               "columns": np.int64(2), "rows": np.int32(1), "count": np.int64(4),
                                               "width": np.float32(0.5)})
    assert len(scaled.patches) == len(plain.patches) == 2
    for a, b in zip(sorted(plain.corners), sorted(scaled.corners)):
        assert np.allclose(plain.corner(a).position, scaled.corner(b).position, atol=1e-6)


def test_a_refused_grid_leaves_the_given_network_as_it_was(surfaces, monkeypatch):
    network = grid_network(surfaces["spot"], **SPOT)
    state = (dict(network.corners), dict(network.sides), dict(network.patches))
    with pytest.raises(NetworkError):
        grid_network(surfaces["spot"], network=network, **{**SPOT, "count": 0})
    # A refusal half-way through (an edit the network turns down) takes back what the grid added.
    calls = []

    def refuse_the_second(sides, *args, **kwargs):
        calls.append(sides)
        if len(calls) == 2:
            raise NetworkError("refused")
        return PatchNetwork.add_patch(network, sides, *args, **kwargs)

    monkeypatch.setattr(network, "add_patch", refuse_the_second)
    with pytest.raises(NetworkError, match="refused"):
        grid_network(surfaces["spot"], network=network, **{**SPOT, "center": [0.013, 0.0, 0.25]})
    assert len(calls) == 2
    assert (dict(network.corners), dict(network.sides), dict(network.patches)) == state
