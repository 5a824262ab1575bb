"""A few hundred random edits with undo and redo; the model's invariants after each.

The last test drives the real window with random key and mouse events
(``soak_input.py``) in a child process, with a new seed every run.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
from PySide6.QtGui import QUndoStack
from quadcore.patch.shapes import NETWORK_SIDES

from app import commands as cmd
from app.document import Document
from app_helpers import ASSETS


def check_invariants(doc):
    net = doc.network
    for sid, side in net.sides.items():
        assert all(c in net.corners for c in side.corners)
        users = net.side_patches(sid)
        assert len(users) <= 2 and all(p in net.patches for p in users)
    for pid, patch in net.patches.items():
        assert patch.n_sides in NETWORK_SIDES
        assert all(s in net.sides for s in patch.sides)
        mesh = net.patch_mesh(pid)
        odd = sum(net.patch_counts(pid)) % 2 == 1
        if mesh is None:
            assert net.problem(pid) is not None
        elif mesh.n_folded:  # filled, but some quads fold: it says so
            assert net.problem(pid) is not None
        if odd:
            assert mesh is None
        if mesh is not None:
            assert mesh.faces.shape[1] == 4 and np.isfinite(mesh.points).all()
    welded = net.welded_mesh()
    assert welded.n_faces == net.predicted_face_count()


def snapshot(doc):
    net = doc.network
    return (sorted((c, tuple(np.round(k.position, 12))) for c, k in net.corners.items()),
            sorted((s, v.count) for s, v in net.sides.items()),
            sorted((p, tuple(v.sides)) for p, v in net.patches.items()))


def test_random_edits_with_undo_redo_keep_the_model_valid():
    rng = random.Random(1234)
    doc = Document.open_surface(ASSETS / "demo_surface.ply")
    stack = QUndoStack()
    net = doc.network
    # A 3x3 grid of candidate corner spots on the front of the pebble.
    spots = []
    for x in (-0.6, -0.1, 0.4):
        for z in (-0.25, 0.05, 0.35):
            hit = doc.surface.ray_pick(np.array([x + 1e-4, -5.0, z + 1e-4]), np.array([0.0, 1.0, 0.0]))
            spots.append(hit.points[0])
    history = []
    refused = 0
    for step in range(300):
        action = rng.choice(["corner", "patch", "patch", "count", "count", "delete", "parity",
                             "undo", "undo", "redo", "strip", "density", "stroke", "stroke", "erase"])
        try:
            if action == "corner":
                cmd.run(stack, cmd.AddCorner(doc, spots[rng.randrange(len(spots))] + rng.uniform(-0.03, 0.03)))
            elif action == "patch" and len(net.corners) >= 3:
                corners = rng.sample(sorted(net.corners), rng.choice([3, 4]) if len(net.corners) >= 4 else 3)
                cmd.run(stack, cmd.MakePatch(doc, corners))
            elif action == "count" and net.sides:
                s = rng.choice(sorted(net.sides))
                cmd.run(stack, cmd.SetCount(doc, s, max(1, net.side(s).count + rng.choice([-2, -1, 1, 2]))))
            elif action == "delete" and net.corners:
                kind = rng.choice(["corner", "side", "patch"])
                table = {"corner": net.corners, "side": net.sides, "patch": net.patches}[kind]
                if table:
                    cmd.run(stack, cmd.DeleteItems(doc, **{{"corner": "corners", "side": "sides", "patch": "patches"}[kind]: [rng.choice(sorted(table))]}))
            elif action == "stroke":
                (x0, z0), (x1, z1) = [(rng.uniform(-0.7, 0.5), rng.uniform(-0.35, 0.45)) for _ in range(2)]
                t = np.linspace(0.0, 1.0, 12)
                rays = np.column_stack([x0 + t * (x1 - x0), np.full(12, -5.0), z0 + t * (z1 - z0)])
                hits = doc.surface.ray_pick(rays, np.tile([0.0, 1.0, 0.0], (12, 1)))
                cmd.run(stack, cmd.AddStroke(doc, hits.points[hits.hit]))
            elif action == "erase" and net.sides:
                gone = rng.sample(sorted(net.sides), min(2, len(net.sides)))
                cmd.run(stack, cmd.DeleteItems(doc, sides=gone, text="Erase"))
            elif action == "strip" and net.sides:
                cmd.run(stack, cmd.StepStrip(doc, rng.choice(sorted(net.sides)), rng.choice([-1, 1])))
            elif action == "density":
                cmd.run(stack, cmd.SetTargetEdgeLength(doc, net.target_edge_length * rng.choice([0.8, 1.25])))
            elif action == "parity" and net.odd_patches():
                cmd.run(stack, cmd.FixParity(doc))
            elif action == "undo" and stack.canUndo():
                stack.undo()
            elif action == "redo" and stack.canRedo():
                stack.redo()
        except cmd.NetworkError:
            refused += 1  # an invalid random patch: refused with the model unchanged
        check_invariants(doc)
        history.append((stack.index(), snapshot(doc)))
    # Walking the whole history back and forth reproduces every state.
    states = {}
    for index, snap in history:
        states.setdefault(index, snap)
    final = snapshot(doc)
    top = stack.index()
    while stack.canUndo():
        stack.undo()
        check_invariants(doc)
    assert not net.corners and not net.sides and not net.patches
    while stack.index() < top:
        stack.redo()
    assert snapshot(doc) == final
    assert refused < 300
    # The walk really built networks, not just refused edits.
    assert max(len(snap[2]) for _, snap in history) >= 3
    assert sum(1 for _, snap in history if snap[2]) > 50


def test_random_edits_in_the_window_keep_the_view_in_step_with_the_model(make_window):
    """The view redraws only what change events name; after any mix of edits,
    undos and redos it must still show exactly the model."""
    w = make_window(surface=ASSETS / "demo_surface.ply")
    rng = random.Random(99)
    doc, net, vp = w.doc, w.doc.network, w.viewport
    spots = []
    for x in (-0.5, 0.0, 0.5):
        for z in (-0.2, 0.25):
            hit = doc.surface.ray_pick(np.array([x + 1e-4, -5.0, z + 1e-4]), np.array([0.0, 1.0, 0.0]))
            spots.append(hit.points[0])
    most = busy = 0
    for step in range(80):
        action = rng.choice(["corner", "patch", "count", "delete", "undo", "redo", "select", "stroke", "strip"])
        if action == "corner":
            w.run(cmd.AddCorner(doc, spots[rng.randrange(len(spots))]))
        elif action == "patch" and len(net.corners) >= 3:
            w.run(cmd.MakePatch(doc, rng.sample(sorted(net.corners), 3 if len(net.corners) < 4 else rng.choice([3, 4]))))
        elif action == "count" and net.sides:
            s = rng.choice(sorted(net.sides))
            w.editor.set_count(s, max(1, net.side(s).count + rng.choice([-1, 1, 2])))
        elif action == "delete" and net.sides:
            w.editor.select(("side", rng.choice(sorted(net.sides))))
            w.editor.delete_selection()
        elif action == "undo" and w.stack.canUndo():
            w.stack.undo()
        elif action == "redo" and w.stack.canRedo():
            w.stack.redo()
        elif action == "select" and net.patches:
            w.editor.select(("patch", rng.choice(sorted(net.patches))))
        elif action == "stroke":
            (x0, z0), (x1, z1) = [(rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.4)) for _ in range(2)]
            t = np.linspace(0.0, 1.0, 10)
            rays = np.column_stack([x0 + t * (x1 - x0), np.full(10, -5.0), z0 + t * (z1 - z0)])
            hits = doc.surface.ray_pick(rays, np.tile([0.0, 1.0, 0.0], (10, 1)))
            w.editor.add_stroke(hits.points[hits.hit])
        elif action == "strip" and net.sides:
            w.editor.select(("strip", rng.choice(sorted(net.sides))))
            w.editor.step_selected_count(rng.choice([-1, 1]))
        assert sorted(vp.drawn_patches) == sorted(net.patches), step
        assert sorted(vp.drawn_sides) == sorted(net.sides), step
        assert sorted(vp._corners) == sorted(net.corners), step
        for p in net.patches:
            slot = vp._patch_actors[p]
            if net.patch_mesh(p) is None:
                assert "quads" not in slot and "odd" in slot, step
            else:
                drawn = slot["quads"].GetMapper().GetInput()
                assert drawn.GetNumberOfCells() == net.patch_mesh(p).n_faces, step
        assert w.figures_label.text() == doc.figures().text()
        most = max(most, len(net.patches))
        busy += bool(net.patches)
    # The walk really exercised patches, not just corners.
    assert most >= 2 and busy > 20


#: Steps of the input soak per run (about 30 s on the 2-core CI machine).
INPUT_STEPS = 300


def test_random_real_input_keeps_the_editor_alive_and_the_model_valid(tmp_path):
    seed = int(os.environ.get("QUADFILL_SOAK_SEED") or random.SystemRandom().randrange(1, 10**6))
    print(f"input soak seed {seed}")  # shown by pytest -s, and in the failure message below
    env = dict(os.environ)
    env.pop("QT_QPA_PLATFORM", None)  # the child uses this process's Xvfb display
    script = Path(__file__).resolve().parent / "soak_input.py"
    result = subprocess.run([sys.executable, str(script), "--seed", str(seed), "--steps", str(INPUT_STEPS),
                             "--folder", str(tmp_path)], capture_output=True, text=True, timeout=600, env=env)
    tail = "\n".join((result.stdout + result.stderr).strip().splitlines()[-40:])
    assert result.returncode == 0, (f"input soak with seed {seed} ended with status {result.returncode} "
                                    f"(reproduce: QUADFILL_SOAK_SEED={seed} scripts/test "
                                    f"tests/app/test_soak.py -k real_input):\n{tail}")
    assert f"survived {INPUT_STEPS} steps" in result.stdout
