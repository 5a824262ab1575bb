"""A network serialises itself (to_dict / from_dict) and brings removed elements back under their ids (records / restore)."""

import json

import numpy as np
import pytest

import quadcore
from quadcore import FillChoice, PatchNetwork, QuadcoreError
from quadcore.network import NetworkError

from conftest import check_welded, make_grid


@pytest.fixture
def grid(surfaces):
    network = make_grid(surfaces["spot"], "spot", columns=2, rows=2, count=4)
    network.update()
    return network


def everything(network):
    """Every element's record and the welded quads: what a lossless round trip keeps."""
    mesh = network.welded_mesh()
    return (json.dumps(network.to_dict(), sort_keys=True),
            mesh.points.tobytes(), mesh.faces.tobytes())


def test_to_dict_is_json_and_from_dict_gives_the_same_network_bit_for_bit(grid):
    grid.set_fill(0, FillChoice(pattern="rect-0"))
    grid.update()
    data = json.loads(json.dumps(grid.to_dict()))
    again = PatchNetwork.from_dict(data, grid.surface)
    assert everything(again) == everything(grid)
    assert again.patch(0).fill == FillChoice(pattern="rect-0")
    assert again.update() == []  # the recorded quads are used, nothing is embedded again
    # Ids continue where the saved network stopped.
    assert again.add_corner(grid.corner(0).position) == max(grid.corners) + 1


def test_from_dict_refuses_bad_data_with_the_record_named(grid):
    data = json.loads(json.dumps(grid.to_dict()))
    data["sides"][1]["corners"] = [0, 10**6]
    with pytest.raises(NetworkError, match="side #1: 'corners' must name two different existing corners"):
        PatchNetwork.from_dict(data, grid.surface)
    data = json.loads(json.dumps(grid.to_dict()))
    data["next_ids"]["patch"] = 1
    with pytest.raises(NetworkError, match="would reuse an existing id"):
        PatchNetwork.from_dict(data, grid.surface)


def test_undo_of_a_corner_removal_restores_it_and_its_sides_and_patches_under_their_ids(grid):
    before = everything(grid)
    corner = next(c for c in grid.corners if len(grid.corner_sides(c)) == 4)  # the middle of the 2x2 grid
    sides, patches = grid.corner_sides(corner), sorted({p for s in grid.corner_sides(corner)
                                                        for p in grid.side_patches(s)})
    assert len(patches) == 4
    records = grid.records(corners=[corner], sides=sides, patches=patches)
    grid.remove_corner(corner)
    assert not grid.patches
    changes = []
    grid.subscribe(changes.append)
    grid.restore(json.loads(json.dumps(records)))
    assert len(changes) == 1
    assert changes[0].corners_added == {corner} and changes[0].sides_added == set(sides)
    assert changes[0].patches_added == set(patches)
    assert everything(grid) == before
    check_welded(grid)


def test_a_removal_and_its_restore_in_one_batch_are_told_as_a_change_not_a_removal(grid):
    corner = next(c for c in grid.corners if len(grid.corner_sides(c)) == 4)
    sides = grid.corner_sides(corner)
    patches = sorted({p for s in sides for p in grid.side_patches(s)})
    records = grid.records(corners=[corner], sides=sides, patches=patches)
    changes = []
    grid.subscribe(changes.append)
    with grid.batch():  # an editor's undo: what the edit made goes, what it replaced comes back
        grid.remove_corner(corner)
        grid.restore(records)
    (change,) = changes
    # Each is there after the batch, perhaps not as before: a listener must fetch it again, not drop it.
    assert not (change.corners_removed or change.sides_removed or change.patches_removed)
    assert change.corners_moved == {corner} and change.sides_changed == set(sides)
    assert change.patches_changed == set(patches)
    # One added and removed in one batch was never seen: it is in neither.
    changes.clear()
    with grid.batch():
        extra = grid.add_corner(grid.corner(0).position)
        grid.remove_corner(extra)
    assert not changes
    # Removed, back and removed again: removed.
    with grid.batch():
        grid.remove_patch(patches[0])
        grid.restore(grid.records(patches=[]) | {"patches": records["patches"][:1]})
        grid.remove_patch(patches[0])
    (change,) = changes
    assert change.patches_removed == {patches[0]} and patches[0] not in change.patches_changed


def test_restored_quads_are_reused_not_embedded_again(grid, monkeypatch):
    from quadcore import mesher as mesher_module

    records = grid.records(patches=[0])
    grid.remove_patch(0)
    monkeypatch.setattr(mesher_module, "embed_in_region", lambda *a, **k: pytest.fail("embedded again"))
    monkeypatch.setattr(mesher_module, "embed_patch", lambda *a, **k: pytest.fail("embedded again"))
    grid.restore(records)
    assert grid.update() == [] and grid.patch_mesh(0) is not None


def test_restore_refuses_ids_in_use_or_never_issued_and_changes_nothing(grid):
    before = everything(grid)
    with pytest.raises(NetworkError, match="patch 0 exists: only removed elements can be restored"):
        grid.restore(grid.records(patches=[0]))
    records = grid.records(corners=[0])
    records["corners"][0]["id"] = 99
    with pytest.raises(NetworkError, match="corner 99 was never made by this network"):
        grid.restore(records)
    # Records of which one part is in use are refused as a whole: the patch is not half-added.
    records = grid.records(sides=[grid.patch(3).sides[0]], patches=[3])
    grid.remove_patch(3)
    with pytest.raises(NetworkError, match="side .* exists"):
        grid.restore(records)
    grid.restore({**records, "sides": []})
    assert everything(grid) == before


def test_ids_are_never_given_to_another_element(grid):
    corner = grid.add_corner(grid.corner(0).position + [0.0, 0.0, 0.01])
    grid.remove_corner(corner)
    assert grid.add_corner(grid.corner(0).position + [0.0, 0.0, 0.01]) == corner + 1


def test_set_fill_replaces_how_a_patch_is_filled(grid):
    bottom, _, top, _ = grid.patch(0).sides
    grid.set_counts({bottom: 6, top: 2})
    grid.update()
    alternative = next(a for a in quadcore.alternatives(grid.patch_counts(0)) if a.pattern != grid.patch_mesh(0).pattern)
    grid.set_fill(0, alternative.choice)
    assert grid.update() == [0]
    assert grid.patch(0).fill == alternative.choice and grid.patch_mesh(0).pattern == alternative.pattern
    with pytest.raises(NetworkError, match="quadcore.FillChoice"):
        grid.set_fill(0, {"pattern": "rect-0"})
    assert grid.patch(0).fill == alternative.choice


def test_add_patch_takes_a_fill_choice(grid):
    sides = list(grid.patch(0).sides)
    grid.remove_patch(0)
    patch = grid.add_patch(sides, fill=FillChoice(pattern="rect-0", rotation=1))
    grid.update()
    assert grid.patch_mesh(patch).pattern == "rect-0"
    assert grid.patch(patch).fill == FillChoice(pattern="rect-0", rotation=1)


def test_every_library_error_is_a_quadcore_error():
    from quadcore.curves import CurveError
    from quadcore.export import ExportError
    from quadcore.parity import ParityError
    from quadcore.region import RegionError
    from quadcore.session import SessionError
    from quadcore.surface import SurfaceError

    for error in (quadcore.InvalidSides, SurfaceError, NetworkError, SessionError, ParityError, CurveError,
                  RegionError, ExportError):
        assert issubclass(error, QuadcoreError) and issubclass(error, ValueError)


def test_saving_a_mesh_into_a_missing_folder_says_what_to_change(grid, tmp_path):
    from quadcore.export import ExportError

    target = tmp_path / "no-such-folder" / "quads.obj"
    with pytest.raises(ExportError, match="the folder .*no-such-folder' does not exist; create it"):
        grid.welded_mesh().save(target)
    assert not target.parent.exists()
    with pytest.raises(ExportError, match="use .obj or .ply|with .obj or .ply"):
        grid.welded_mesh().save(tmp_path / "quads.stl")
