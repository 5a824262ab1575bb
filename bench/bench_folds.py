"""Folded quads on grid networks with lopsided counts, on the project's real meshes (prints figures; asserts nothing).

Run: .venv/bin/python bench/bench_folds.py

For every mesh and every count scheme, a grid network is built as the tests
build theirs (tests/network/conftest.py), its sides set by direction
(across, up, diagonal), any odd patch fixed with the minimal parity fix, and
the welded mesh's folded quads (scaled Jacobian <= 0 against the surface
normal) and the smallest scaled Jacobian are printed, with how many patches
problems() lists.  The last line drags a corner of the demo session past its
neighbour, where the sides cross and no fold-free fill exists.

Only public API is used, so the same script measures an older checkout
(run it with that checkout first on PYTHONPATH, from its folder).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from quadcore.builders import grid_network
from quadcore.surface import Surface

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "data"
GRIDS = {
    "bunny": ("stanford-bunny.obj",
              dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06)),
    "spot": ("spot.obj", dict(center=[0.013, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.5, height=0.9)),
    "fandisk": ("fandisk.obj",
                dict(center=[3.2, 14.85, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=1.5, height=1.0)),
}
#: (name, triangles, count across, count up, count along diagonals)
SCHEMES = [
    ("even 6", False, 6, 6, 6),
    ("2 across, 15 up", False, 2, 15, 0),
    ("15 across, 2 up", False, 15, 2, 0),
    ("1 across, 3 up", False, 1, 3, 0),
    ("triangles 6", True, 6, 6, 6),
    ("triangles 15/1/2", True, 15, 1, 2),
    ("triangles 2/2/14", True, 2, 2, 14),
    ("triangles 1/1/2", True, 1, 1, 2),
]


def lopsided(surface, grid, triangles, across, up, diagonal, columns=3, rows=2):
    network = grid_network(surface, columns=columns, rows=rows, count=4, triangles=triangles, **grid)
    view = np.asarray(grid["view"], dtype=float)
    upward = np.asarray(grid["up"], dtype=float)
    upward -= (upward @ view) * view / (view @ view)
    upward /= np.linalg.norm(upward)
    counts = {}
    for s, side in network.sides.items():
        a, b = (network.corner(c).position for c in side.corners)
        direction = (b - a) - ((b - a) @ view) * view / (view @ view)
        direction /= np.linalg.norm(direction)
        along_up = abs(direction @ upward)
        counts[s] = up if along_up > 0.9 else across if along_up < 0.1 else diagonal
    network.set_counts(counts)
    network.apply_parity_fix()
    return network


def summary(network):
    start = time.perf_counter()
    network.update()
    seconds = time.perf_counter() - start
    mesh = network.welded_mesh()
    meshes = [network.patch_mesh(p) for p in network.patches]
    meshes = [m for m in meshes if m is not None]
    worst = min(m.min_scaled_jacobian for m in meshes)
    return mesh.n_folded, mesh.n_faces, worst, len(network.problems()), seconds


def main() -> None:
    totals = [0, 0]
    for name, (file, grid) in GRIDS.items():
        surface = Surface.load(MESHES / file)
        for label, triangles, across, up, diagonal in SCHEMES:
            network = lopsided(surface, grid, triangles, across, up, diagonal)
            folded, faces, worst, problems, seconds = summary(network)
            totals[0] += folded
            totals[1] += faces
            print(f"{name:8s} {label:18s} {len(network.patches):3d} patches {faces:5d} quads: "
                  f"{folded:3d} folded, min scaled Jacobian {worst:+.3f}, {problems} listed by problems(), "
                  f"meshed in {seconds * 1e3:.0f} ms")
    print(f"all grids: {totals[0]} folded quads of {totals[1]}")

    from quadcore.session import load_session

    network = load_session(ROOT / "assets" / "demo_session.json")
    point, _ = network.surface.project(np.array([[-0.2, -1.0, -0.2]]))
    network.move_corner(1, point[0])
    folded, faces, worst, problems, _ = summary(network)
    print(f"demo, corner 1 dragged past corner 2 (its sides cross): {folded} folded of {faces}, "
          f"min scaled Jacobian {worst:+.3f}, {problems} listed by problems()")


if __name__ == "__main__":
    main()
