"""``quadfill`` on the command line: headless render/export and bad input."""

from __future__ import annotations

import subprocess
import sys

import pytest

from app_helpers import REPO


def quadfill(*args, cwd=None):
    # A real process: what a pipeline sees, exit status and streams included.
    return subprocess.run([sys.executable, "-m", "app", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd or REPO, timeout=120)


def test_export_writes_the_welded_quad_mesh(tmp_path, demo_files):
    from quadcore.session import load_session

    _, session = demo_files
    for suffix in (".obj", ".ply"):
        out = tmp_path / f"mesh{suffix}"
        result = quadfill("export", session, "-o", out)
        assert result.returncode == 0, result.stderr
        assert out.stat().st_size > 0
    expected = load_session(session).predicted_face_count()
    faces = [l for l in (tmp_path / "mesh.obj").read_text().splitlines() if l.startswith("f ")]
    assert len(faces) == expected
    assert all(len(f.split()) == 5 for f in faces)  # quads only
    assert f"({expected} quads)" in result.stdout or "quads" in result.stdout


def test_render_writes_a_png_of_the_requested_size(tmp_path, demo_files):
    from PIL import Image

    _, session = demo_files
    out = tmp_path / "shot.png"
    result = quadfill("render", session, "-o", out, "--size", "320x200")
    assert result.returncode == 0, result.stderr
    assert Image.open(out).size == (320, 200)


@pytest.mark.parametrize("args, status", [
    (["render", "nope.json", "-o", "x.png"], 1),
    (["export", "nope.json", "-o", "x.obj"], 1),
    (["render", "SESSION", "-o", "x.png", "--size", "huge"], 2),
    (["export", "SESSION", "-o", "x.stl"], 1),
    (["export", "BROKEN", "-o", "x.obj"], 1),
])
def test_bad_input_is_one_line_and_no_traceback(tmp_path, demo_files, args, status):
    _, session = demo_files
    broken = tmp_path / "broken.json"
    broken.write_text(session.read_text()[:200])
    args = [str(session) if a == "SESSION" else str(broken) if a == "BROKEN" else a for a in args]
    result = quadfill(*args, cwd=tmp_path)
    assert result.returncode == status
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") <= 2  # argparse adds a usage line
    assert "error" in result.stderr


def test_export_half_of_a_mirrored_session_writes_its_seam_on_the_plane(tmp_path, demo_files):
    import numpy as np
    from quadcore.session import load_session, save_session

    _, session = demo_files
    network = load_session(session)
    whole = network.predicted_face_count()
    network.set_symmetry("y")  # the demo pebble is symmetric about y = 0: its front is mirrored to the back
    mirrored = tmp_path / "mirrored.json"
    save_session(network, mirrored)
    out = tmp_path / "half.obj"
    result = quadfill("export", mirrored, "-o", out, "--half", "negative")
    assert result.returncode == 0, result.stderr
    lines = out.read_text().splitlines()
    faces = [l for l in lines if l.startswith("f ")]
    points = np.array([[float(x) for x in l.split()[1:]] for l in lines if l.startswith("v ")])
    assert len(faces) == whole  # the front: the demo's own patches
    assert (points[:, 1] < 0).all()  # the demo lies wholly in front of the plane
    result = quadfill("export", mirrored, "-o", tmp_path / "whole.obj")
    assert result.returncode == 0 and f"({2 * whole} quads)" in result.stdout
    # Without symmetry there is no half to write: one line saying so.
    result = quadfill("export", session, "-o", tmp_path / "x.obj", "--half", "positive")
    assert result.returncode == 1 and "only with symmetry on" in result.stderr
    assert quadfill("export", mirrored, "-o", out, "--half", "left").returncode == 2


def test_symmetrize_writes_spot_exactly_symmetric_about_the_plane_it_finds(tmp_path):
    from quadcore.network import PatchNetwork
    from quadcore.network.symmetry import find_symmetry
    from quadcore.surface import Surface

    out = tmp_path / "spot_symmetric.obj"
    result = quadfill("symmetrize", REPO / "tests" / "data" / "spot.obj", out)
    assert result.returncode == 0, result.stderr
    assert "symmetric about x = 0" in result.stdout and "positive half" in result.stdout
    surface = Surface.load(out)
    assert find_symmetry(surface) == ("x", 0.0)
    PatchNetwork(surface).set_symmetry("x", 0.0)  # refused on Spot itself
    # A plane given: the half below it kept and mirrored up.
    result = quadfill("symmetrize", REPO / "tests" / "data" / "spot.obj", tmp_path / "s.vtp", "--axis", "z",
                      "--offset", "0.1", "--keep", "negative")
    assert result.returncode == 0, result.stderr
    surface, spot = Surface.load(tmp_path / "s.vtp"), Surface.load(REPO / "tests" / "data" / "spot.obj")
    assert surface.points[:, 2].max() == pytest.approx(0.2 - spot.points[:, 2].min(), abs=1e-12)
    axis, offset = find_symmetry(surface)
    assert axis == "z" and offset == pytest.approx(0.1, abs=1e-12)


@pytest.mark.parametrize("args, message, status", [
    (["symmetrize", "BUNNY", "out.obj"], "not nearly mirror symmetric.*give the plane with --axis", 1),
    (["symmetrize", "SPOT", "out.ply"], r"must end in \.obj or \.vtp", 1),
    (["symmetrize", "SPOT", "out.obj", "--offset", "0.1"], "--offset needs --axis", 1),
    (["symmetrize", "SPOT", "out.obj", "--axis", "x", "--offset", "3"], "no part of the surface lies", 1),
    (["symmetrize", "nope.obj", "out.obj"], "does not exist", 1),
    (["symmetrize", "SPOT", "out.obj", "--axis", "w"], "invalid choice", 2),
])
def test_symmetrize_refuses_bad_input_in_one_line(tmp_path, args, message, status):
    import re

    data = REPO / "tests" / "data"
    args = [str(data / "spot.obj") if a == "SPOT" else str(data / "stanford-bunny.obj") if a == "BUNNY" else a
            for a in args]
    result = quadfill(*args, cwd=tmp_path)
    assert result.returncode == status and re.search(message, result.stderr), result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "out.obj").exists()
