"""OBJ and ASCII PLY text hold every number exactly, for meshes longer than one formatting block."""

import numpy as np
import pytest

from quadcore.export import obj_bytes, ply_bytes

ROWS = 40_000  # more than one block of rows is formatted at a time


@pytest.fixture
def mesh():
    rng = np.random.default_rng(7)
    points = rng.normal(size=(ROWS, 3)) * 10.0 ** rng.integers(-8, 8, size=(ROWS, 1))
    faces = rng.integers(0, ROWS, size=(ROWS + 123, 4))
    return points, faces


def test_obj_text_round_trips_every_point_and_face(mesh):
    points, faces = mesh
    lines = obj_bytes(points, faces).decode("ascii").splitlines()
    assert lines[0] == f"# quadfill quad mesh: {ROWS} vertices, {len(faces)} faces"
    v = np.array([line.split()[1:] for line in lines[1 : ROWS + 1]], dtype=np.float64)
    f = np.array([line.split()[1:] for line in lines[ROWS + 1 :]], dtype=np.int64)
    assert all(line.startswith("v ") for line in lines[1 : ROWS + 1])
    assert all(line.startswith("f ") for line in lines[ROWS + 1 :])
    assert np.array_equal(v, points) and np.array_equal(f, faces + 1)


def test_ascii_ply_round_trips_every_point_and_face(mesh):
    points, faces = mesh
    text = ply_bytes(points, faces, binary=False).decode("ascii")
    body = text.split("end_header\n", 1)[1].splitlines()
    assert len(body) == ROWS + len(faces)
    assert np.array_equal(np.array([line.split() for line in body[:ROWS]], dtype=np.float64), points)
    counted = np.array([line.split() for line in body[ROWS:]], dtype=np.int64)
    assert np.array_equal(counted[:, 0], np.full(len(faces), 4)) and np.array_equal(counted[:, 1:], faces)


def test_written_files_get_the_umask_or_keep_the_replaced_files_mode(tmp_path):
    import os
    import stat

    from quadcore.export import atomic_write_bytes

    old_mask = os.umask(0o027)
    try:
        new = tmp_path / "new.obj"
        atomic_write_bytes(new, b"v 0 0 0\n")
        assert stat.S_IMODE(new.stat().st_mode) == 0o640  # 0o666 under umask 027, not a temp file's 0o600
        kept = tmp_path / "kept.obj"
        kept.write_bytes(b"old")
        kept.chmod(0o604)
        atomic_write_bytes(kept, b"new")
        assert kept.read_bytes() == b"new" and stat.S_IMODE(kept.stat().st_mode) == 0o604
    finally:
        os.umask(old_mask)


def test_a_missing_folder_is_named_with_the_destination(tmp_path):
    from quadcore.export import atomic_write_bytes

    target = tmp_path / "no-such-folder" / "mesh.obj"
    with pytest.raises(FileNotFoundError) as error:
        atomic_write_bytes(target, b"")
    assert error.value.filename == str(target) and "no-such-folder" in error.value.strerror
    assert not list(tmp_path.iterdir())
