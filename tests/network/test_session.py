"""Sessions: lossless round trips, and every damaged file refused without side effects."""

import json
import shutil

import numpy as np
import pytest

from quadcore.session import SessionError, load_session, save_session
from quadcore.surface import Surface

from conftest import ASSETS, GRIDS, MESHES, make_grid


@pytest.fixture()
def saved(surfaces, tmp_path):
    surface_file = tmp_path / "spot.obj"
    shutil.copy(MESHES / "spot.obj", surface_file)
    surface = Surface.load(surface_file)
    network = make_grid(surface, "spot", columns=2, rows=2, count=4, triangles=False)
    network.set_controls(0, {})
    path = tmp_path / "net.quadfill.json"
    save_session(network, path)
    return network, path, surface_file


def test_round_trip_is_lossless(saved):
    network, path, _ = saved
    loaded = load_session(path)
    assert loaded.target_edge_length == network.target_edge_length
    for p in network.patches:
        assert loaded.patch(p).sides == network.patch(p).sides
        assert loaded.patch(p).forward == network.patch(p).forward
    for c in network.corners:
        assert np.array_equal(loaded.corner(c).position, network.corner(c).position)
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.faces, again.faces)
    assert np.array_equal(original.points, again.points)
    # New ids continue after the saved ones.
    assert loaded.add_corner(network.corner(0).position) == max(network.corners) + 1


def test_saving_again_gives_the_same_file(saved, tmp_path):
    _, path, _ = saved
    again = tmp_path / "again.quadfill.json"
    save_session(load_session(path), again)
    assert json.loads(again.read_text()) == json.loads(path.read_text())



DAMAGES = {
    "wrong version": lambda d: d.update(version=3),
    "not a session": lambda d: d.update(format="something-else"),
    "missing corners": lambda d: d.pop("corners"),
    "corner off the surface": lambda d: d["corners"][0].update(position=[9.0, 9.0, 9.0]),
    "corner not finite": lambda d: d["corners"][0].update(position=[0.0, "x", 0.0]),
    "duplicate corner id": lambda d: d["corners"][1].update(id=d["corners"][0]["id"]),
    "side to nowhere": lambda d: d["sides"][0].update(corners=[0, 999]),
    "zero count": lambda d: d["sides"][0].update(count=0),
    "count not a number": lambda d: d["sides"][0].update(count="4"),
    "patch with unknown side": lambda d: d["patches"][0].update(sides=[0, 1, 2, 999]),
    "patch not a loop": lambda d: d["patches"][0].update(forward=[not f for f in d["patches"][0]["forward"]][:3] + [True]),
    "patch of two sides": lambda d: d["patches"][0].update(sides=d["patches"][0]["sides"][:2]),
    "reused next id": lambda d: d["next_ids"].update(corner=0),
    "surface hash": lambda d: d["surface"].update(sha256="0" * 64),
    "surface missing": lambda d: d["surface"].update(path="no-such-surface.obj"),
    "controls not an object": lambda d: d["patches"][0].update(controls=[1]),
    "side source not text": lambda d: d["sides"][0].update(source=[1]),
    "unknown side source": lambda d: d["sides"][0].update(source="sketched"),
    "drawn side without its points": lambda d: d["sides"][0].update(source="drawn"),
    "drawn side through a point off the surface": lambda d: d["sides"][0].update(source="drawn", through=[[9.0, 9.0, 9.0]]),
    "smoothing rounds past the maximum": lambda d: d.update(smoothing_rounds=10**9),
    "target edge length too large for a float": lambda d: d.update(target_edge_length=10**400),
    "target edge length as text": lambda d: d.update(target_edge_length="1"),
    "corner coordinate too large for a float": lambda d: d["corners"][0].update(position=[10**400, 0, 0]),
}


@pytest.mark.parametrize("damage", sorted(DAMAGES))
def test_damaged_sessions_are_refused_without_side_effects(saved, damage):
    network, path, surface_file = saved
    data = json.loads(path.read_text())
    DAMAGES[damage](data)
    path.write_text(json.dumps(data))
    on_disk = path.read_bytes()
    before = network.welded_mesh()
    with pytest.raises(SessionError):
        load_session(path)
    assert path.read_bytes() == on_disk
    after = network.welded_mesh()
    assert np.array_equal(before.points, after.points) and np.array_equal(before.faces, after.faces)


@pytest.mark.parametrize("cut", [0, 1, 10, 100, -2])
def test_truncated_sessions_are_refused(saved, cut):
    _, path, _ = saved
    text = path.read_bytes()
    path.write_bytes(text[:cut] if cut >= 0 else text[:len(text) + cut])
    with pytest.raises(SessionError, match="JSON|session"):
        load_session(path)


@pytest.mark.parametrize(
    "text",
    ['{"format": ' + "1" * 5000 + "}", "[" * 100_000 + "]" * 100_000],
    ids=["a number longer than Python reads", "nested 100,000 deep"],
)
def test_unreadable_json_values_are_refused(saved, text):
    _, path, _ = saved
    path.write_text(text)
    with pytest.raises(SessionError, match="cannot read|nested too deeply"):
        load_session(path)


def test_binary_garbage_and_missing_files_are_refused(saved, tmp_path):
    _, path, _ = saved
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SessionError):
        load_session(path)
    with pytest.raises(SessionError, match="cannot read"):
        load_session(tmp_path / "nothing.json")


def test_changed_surface_file_is_refused(saved):
    _, path, surface_file = saved
    surface_file.write_bytes(surface_file.read_bytes() + b"\n# edited\n")
    with pytest.raises(SessionError, match="changed"):
        load_session(path)


def test_given_surface_must_match(saved, surfaces):
    _, path, _ = saved
    with pytest.raises(SessionError, match="not the session's surface"):
        load_session(path, surface=surfaces["bunny"])
    assert load_session(path, surface=Surface.load(MESHES / "spot.obj")).patches


def test_failed_save_leaves_the_old_file(saved, monkeypatch):
    network, path, _ = saved
    on_disk = path.read_bytes()
    network.set_counts({network.patch(0).sides[0]: 6})

    def disk_full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("os.fsync", disk_full)
    with pytest.raises(SessionError, match="No space left"):
        save_session(network, path)
    assert path.read_bytes() == on_disk
    assert [p.name for p in path.parent.iterdir() if p.name.endswith(".tmp")] == []


# -------------------------------------------------------- format version 2
def _as_version_1(data):
    """A version-2 session dict as the version-1 file of the same network (no curves)."""
    data = json.loads(json.dumps(data))
    data["version"] = 1
    for side in data["sides"]:
        del side["curve"]
    return data


def test_sessions_store_side_curves_and_open_without_tracing(saved, monkeypatch):
    from quadcore import side_curves

    network, path, _ = saved
    data = json.loads(path.read_text())
    assert data["version"] == 2
    for record in data["sides"]:
        assert np.array_equal(np.array(record["curve"]), network.side(record["id"]).curve)  # exact floats
    monkeypatch.setattr(side_curves, "trace_path", lambda *a: pytest.fail("a side was traced on opening"))
    loaded = load_session(path)
    for s in network.sides:
        assert np.array_equal(loaded.side(s).curve, network.side(s).curve)
        assert loaded.side(s).length == network.side(s).length
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)


def test_the_file_holds_one_record_per_line(saved):
    network, path, _ = saved
    lines = path.read_text().splitlines()
    assert len(lines) < 20 + len(network.corners) + len(network.sides) + len(network.patches)
    assert sum('"curve":' in line for line in lines) == len(network.sides)


def test_version_1_sessions_still_open_and_trace_their_sides(saved, tmp_path, demo_network_factory):
    network, path, _ = saved
    old = tmp_path / "old.quadfill.json"
    old.write_text(json.dumps(_as_version_1(json.loads(path.read_text()))))
    loaded = load_session(old)
    # Traced again from the corners, as when it was written: the quads of the network that was saved.
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)
    # Saving it again writes version 2.
    save_session(loaded, old)
    assert json.loads(old.read_text())["version"] == 2
    # The shipped demo session is a version-2 file (its two-sided patch has a drawn side, which
    # version 1 cannot hold), and opens clean.
    assert json.loads((ASSETS / "demo_session.json").read_text())["version"] == 2
    assert demo_network_factory().problems() == {}


def _middle(curve):
    return len(curve) // 2


CURVE_DAMAGES = {
    "no curve": (lambda s: s.pop("curve"), "no 'curve'"),
    "curve not a list": (lambda s: s.update(curve="along the ear"), "'curve' must be a list"),
    "one point": (lambda s: s.update(curve=s["curve"][:1]), "2 to 1,048,576 points"),
    "ragged": (lambda s: s["curve"][_middle(s["curve"])].pop(), "points of three numbers"),
    "text in a point": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(0, "x"), "points of three numbers"),
    "true in a point": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(0, True), "decimal numbers only"),
    "whole numbers": (lambda s: s.update(curve=[[0, 0, 0]] * len(s["curve"])), "decimal numbers only"),
    "number beyond a float": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(0, 10**400),
                              "points of three numbers"),
    "not finite": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(0, float("nan")), "must be finite"),
    "absurd magnitude": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(0, 1e155), "must be finite, within"),
    "off the surface": (lambda s: s["curve"][_middle(s["curve"])].__setitem__(2, s["curve"][_middle(s["curve"])][2] + 0.05),
                        "leaves the surface"),
    "reversed": (lambda s: s.update(curve=s["curve"][::-1]), "does not run from corner"),
    "skips across triangles": (lambda s: s.update(curve=[s["curve"][0], s["curve"][_middle(s["curve"])], s["curve"][-1]]),
                               "leaves the surface between two of its points"),
    "shortened": (lambda s: s.update(curve=s["curve"][:-3]), "does not run from corner"),
}


@pytest.mark.parametrize("damage", sorted(CURVE_DAMAGES))
def test_damaged_curves_are_refused(saved, damage):
    network, path, _ = saved
    data = json.loads(path.read_text())
    change, message = CURVE_DAMAGES[damage]
    change(data["sides"][1])
    path.write_text(json.dumps(data))
    with pytest.raises(SessionError, match=message):
        load_session(path)


@pytest.fixture()
def meshed(saved, tmp_path):
    """The saved network meshed (one patch with a fold problem made up) and saved again: with its quads."""
    network, path, _ = saved
    network.update()
    network.mesher.problems[0] = "made-up problem text, kept as it was"
    save_session(network, path)
    return network, path


def test_sessions_store_up_to_date_quads_and_open_without_meshing(meshed, monkeypatch):
    from quadcore import mesher, side_curves

    network, path = meshed
    data = json.loads(path.read_text())
    assert all("quads" in p for p in data["patches"])
    monkeypatch.setattr(mesher, "patch_region", lambda *a: pytest.fail("a region was cut on opening"))
    monkeypatch.setattr(side_curves, "trace_path", lambda *a: pytest.fail("a side was traced on opening"))
    loaded = load_session(path)
    assert loaded.update() == []  # nothing left to regenerate
    assert loaded.problems() == network.problems()
    for p in network.patches:
        a, b = network.patch_mesh(p), loaded.patch_mesh(p)
        assert np.array_equal(a.points, b.points) and np.array_equal(a.faces, b.faces)
        assert np.array_equal(a.embedded.triangles, b.embedded.triangles)
        assert np.array_equal(a.embedded.jacobians, b.embedded.jacobians)
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)


def test_a_loaded_network_edits_as_the_saved_one_does(meshed):
    network, path = meshed
    loaded = load_session(path)
    side = network.patch(0).sides[0]
    for net in (network, loaded):
        net.set_count(side, net.side(side).count + 2)
        net.update()
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)


def test_stale_patches_are_saved_without_quads_and_meshed_on_opening(meshed):
    network, path = meshed
    network.set_count(network.patch(1).sides[0], network.side(network.patch(1).sides[0]).count + 2)
    save_session(network, path)
    stored = {p["id"]: "quads" in p for p in json.loads(path.read_text())["patches"]}
    assert stored[0] and not stored[1]
    loaded = load_session(path)
    assert loaded.update() == [1]
    assert np.array_equal(loaded.welded_mesh().points, network.welded_mesh().points)


QUAD_DAMAGES = {
    "triangle that does not exist": (lambda q, d: q["triangles"].__setitem__(0, 10**6), "triangle ids of the surface"),
    "triangle as text": (lambda q, d: q["triangles"].__setitem__(0, "7"), "triangle ids of the surface"),
    "problem not text": (lambda q, d: q.update(problem=5), "'problem' must be text or null"),
    "no problem entry": (lambda q, d: q.pop("problem"), "no 'problem'"),
    "inner vertex as whole numbers": (lambda q, d: q["interior"].__setitem__(0, [0, 0, 0]), "decimal numbers only"),
    "quads not an object": (lambda q, d: q.update(interior="inside"), "must be a list"),
}

#: Stored quads that do not fit: the patch is meshed again from its (checked) sides instead.
QUAD_MISFITS = {
    "one inner vertex too few": lambda q, d: q.update(interior=q["interior"][:-1]),
    "one triangle too many": lambda q, d: q.update(triangles=q["triangles"] + [0]),
    "inner vertex off the surface": lambda q, d: q["interior"][0].__setitem__(2, q["interior"][0][2] + 0.05),
    "wrong triangle under a vertex": lambda q, d: q["triangles"].__setitem__(-1, (q["triangles"][-1] + 999) % 5856),
    "counts changed under the quads": lambda q, d: d["sides"][0].update(count=d["sides"][0]["count"] + 2),
}


def _damage_first_patch(path, change):
    data = json.loads(path.read_text())
    patch = next(p for p in data["patches"] if data["sides"][0]["id"] in p["sides"])
    assert patch["quads"]["interior"], "the test needs a patch with inner vertices"
    change(patch["quads"], data)
    path.write_text(json.dumps(data))
    return patch["id"], data


@pytest.mark.parametrize("damage", sorted(QUAD_DAMAGES))
def test_damaged_stored_quads_are_refused(meshed, damage):
    _, path = meshed
    change, message = QUAD_DAMAGES[damage]
    _damage_first_patch(path, change)
    with pytest.raises(SessionError, match=message):
        load_session(path)


@pytest.mark.parametrize("misfit", sorted(QUAD_MISFITS))
def test_stored_quads_that_do_not_fit_are_made_again(meshed, misfit):
    network, path = meshed
    patch_id, data = _damage_first_patch(path, QUAD_MISFITS[misfit])
    loaded = load_session(path)
    assert loaded.update() == [patch_id]
    if misfit.startswith("counts"):
        side = data["sides"][0]["id"]
        network.set_count(side, data["sides"][0]["count"])
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)


def test_a_patch_spanning_a_hole_opens_with_the_quads_it_had(tmp_path):
    # The bunny's base has holes; one patch of this grid (bench_network.py's big one) covers one,
    # and its quads leave the surface there.
    from quadcore.builders import grid_network

    surface_file = tmp_path / "bunny.obj"
    shutil.copy(MESHES / "stanford-bunny.obj", surface_file)
    network = grid_network(Surface.load(surface_file), rows=11, columns=14, target_edge_length=0.00105,
                           **GRIDS["bunny"])
    problems = network.problems()
    assert any("hole" in text for text in problems.values())
    save_session(network, tmp_path / "bunny.quadfill.json")
    loaded = load_session(tmp_path / "bunny.quadfill.json")
    assert loaded.problems() == problems
    original, again = network.welded_mesh(), loaded.welded_mesh()
    assert np.array_equal(original.points, again.points) and np.array_equal(original.faces, again.faces)
