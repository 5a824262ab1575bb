"""The shipped demo: made by the project's own script, using every pattern family."""

from __future__ import annotations

import importlib.util

import numpy as np
import pyvista as pv

from app_helpers import ASSETS


def load_make_demo():
    spec = importlib.util.spec_from_file_location("make_demo", ASSETS / "make_demo.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_demo_session_uses_every_shape_and_every_pattern_family_of_the_paper():
    from quadcore import SHAPES
    from quadcore.session import load_session

    net = load_session(ASSETS / "demo_session.json")
    assert not net.problems()
    assert {p.n_sides for p in net.patches.values()} == set(SHAPES)
    patterns = {net.patch_mesh(p).pattern for p in net.patches}
    assert patterns >= {"rect-0", "rect-1", "rect-2", "rect-3", "rect-4", "tri-1", "tri-2", "tri-3"}
    # Neighbours share sides, as in real use.
    assert any(len(net.side_patches(s)) == 2 for s in net.sides)


def test_demo_files_are_what_the_script_makes(tmp_path):
    make_demo = load_make_demo()
    surface, session = tmp_path / "demo_surface.ply", tmp_path / "demo_session.json"
    assert make_demo.main(["-o", str(surface), "--session", str(session)]) == 0
    shipped, made = pv.read(ASSETS / "demo_surface.ply"), pv.read(surface)
    assert shipped.n_cells == made.n_cells == 20480
    np.testing.assert_allclose(made.points, shipped.points, atol=1e-6)
    from quadcore.session import load_session

    ours, theirs = load_session(session), load_session(ASSETS / "demo_session.json")
    assert sorted(s.count for s in ours.sides.values()) == sorted(s.count for s in theirs.sides.values())
    assert ours.predicted_face_count() == theirs.predicted_face_count()
