"""Networks fill their patches quality first by default; sessions keep the rule they were made with."""

import json
import shutil

from quadcore.builders import grid_network

import numpy as np
import pytest

from quadcore.network import NetworkError, PatchNetwork
from quadcore.session import SessionError, load_session, save_session
from quadcore.surface import Surface

from conftest import ASSETS, GRIDS, MESHES


def _triangle_with_counts(network, counts):
    """Give the network's first triangle these counts (in its loop order) and return its id."""
    patch = min(network.patches)
    network.set_counts(dict(zip(network.patch(patch).sides, counts)))
    return patch


@pytest.mark.parametrize("selection, pattern", [("quality", {"tri-2", "tri-3"}), ("paper", {"tri-1"})])
def test_the_network_setting_chooses_the_fill(bunny, selection, pattern):
    network = PatchNetwork(bunny, selection=selection)
    grid_network(bunny, columns=1, rows=1, count=10, triangles=True, network=network, **GRIDS["bunny"])
    patch = _triangle_with_counts(network, [30, 20, 10])
    mesh = network.patch_mesh(patch)
    assert mesh.pattern in pattern
    on_boundary = [v for v in mesh.quad.irregular if v.location != "interior"]
    # The paper's tri-1 leaves a flat vertex (valence 2) on the 30-edge side; the quality fill none.
    assert bool(on_boundary) == (selection == "paper")


def test_the_default_is_quality_first(bunny):
    assert PatchNetwork(bunny).selection == "quality"


@pytest.mark.parametrize("selection", ["best", None, 1, "Paper"])
def test_an_unknown_selection_is_refused(bunny, selection):
    with pytest.raises(NetworkError, match="selection must be 'quality' or 'paper'"):
        PatchNetwork(bunny, selection=selection)


@pytest.fixture()
def spot_copy(tmp_path):
    surface_file = tmp_path / "spot.obj"
    shutil.copy(MESHES / "spot.obj", surface_file)
    return Surface.load(surface_file)


@pytest.mark.parametrize("selection", ["quality", "paper"])
def test_sessions_record_the_selection(spot_copy, tmp_path, selection):
    network = PatchNetwork(spot_copy, selection=selection)
    grid_network(spot_copy, columns=2, rows=1, count=6, triangles=True, network=network, **GRIDS["spot"])
    path = tmp_path / "net.json"
    save_session(network, path)
    assert json.loads(path.read_text())["selection"] == selection
    loaded = load_session(path)
    assert loaded.selection == selection
    assert np.array_equal(loaded.welded_mesh().faces, network.welded_mesh().faces)


def test_a_session_without_a_selection_loads_with_the_papers_rule(spot_copy, tmp_path):
    network = PatchNetwork(spot_copy, selection="paper")
    grid_network(spot_copy, columns=2, rows=1, count=6, triangles=True, network=network, **GRIDS["spot"])
    _triangle_with_counts(network, [30, 20, 10])
    path = tmp_path / "old.json"
    save_session(network, path)
    data = json.loads(path.read_text())
    del data["selection"]  # as every file written before the setting existed
    path.write_text(json.dumps(data))
    loaded = load_session(path)
    assert loaded.selection == "paper"
    assert np.array_equal(loaded.welded_mesh().faces, network.welded_mesh().faces)
    assert np.array_equal(loaded.welded_mesh().points, network.welded_mesh().points)


@pytest.mark.parametrize("value, message", [("best", "selection must be"), (3, "'selection' must be text")])
def test_a_bad_selection_in_a_session_is_refused(spot_copy, tmp_path, value, message):
    network = PatchNetwork(spot_copy)
    path = tmp_path / "net.json"
    save_session(network, path)
    data = json.loads(path.read_text())
    data["selection"] = value
    path.write_text(json.dumps(data))
    with pytest.raises(SessionError, match=message):
        load_session(path)


def test_the_demo_session_keeps_the_papers_fills():
    # The shipped demo shows every pattern family of the paper; quality first would fill two of
    # its patches otherwise (rect-2 mirrored the other way, tri-2 for its tri-3).
    assert json.loads((ASSETS / "demo_session.json").read_text())["selection"] == "paper"
    demo = load_session(ASSETS / "demo_session.json")
    assert demo.selection == "paper"
    patterns = {demo.patch_mesh(p).pattern for p in demo.patches if demo.patch(p).n_sides in (3, 4)}
    assert patterns == {"rect-0", "rect-1", "rect-2", "rect-3", "rect-4", "tri-1", "tri-2", "tri-3"}
