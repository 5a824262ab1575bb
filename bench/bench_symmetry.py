"""What a mirrored edit costs against the same edit with symmetry off (issue 15: at most 2.2x).

Run: .venv/bin/python bench/bench_symmetry.py [--repeats N]

On the symmetric scan (``tests/data/symmetric_bunny.ply``, 66k triangles) a
grid of patches covers the face's right half, its left column on the plane;
with symmetry on, its mirror covers the left half.  The same edits are timed
on both networks, each edit followed by the regeneration it causes (what a
frame of the editor waits for): a corner inside the half moved back and
forth, a corner on the plane moved along it (it has no twin: its sides on
both halves move; with symmetry on, those along the plane follow the
surface's section instead of being traced), a count stepped up and down by
two (both its patches stay fillable).  Best and median of the
repeats (the machine is shared: the best is the fairer figure).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from quadcore.builders import grid_network
from quadcore.network import PatchNetwork
from quadcore.network.symmetry import find_symmetry
from quadcore.surface import Surface

SCAN = Path(__file__).resolve().parents[1] / "tests" / "data" / "symmetric_bunny.ply"


def half_grid(surface, offset: float, mirrored: bool, columns: int, rows: int, count: int) -> PatchNetwork:
    network = PatchNetwork(surface)
    if mirrored:
        network.set_symmetry("x", offset)
    grid_network(surface, center=[offset + 0.01 * columns, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0],
                 width=0.02 * columns, height=0.06, columns=columns, rows=rows, count=count, network=network)
    network.update()
    return network


def timed(repeats: int, edit) -> tuple[float, float]:
    times = []
    for k in range(repeats):
        start = time.perf_counter()
        edit(k)
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times))


def edits(network, offset: float):
    """The three edits on a network (the same corners and side whichever the symmetry)."""
    inner = min((c for c in network.corners if len(network.corner_sides(c)) == 4
                 and network.corner(c).position[0] > offset + 1e-9),
                key=lambda c: network.corner(c).position[0])
    on_plane = next(c for c in network.corners if len(network.corner_sides(c)) == 3
                    and abs(network.corner(c).position[0] - offset) < 1e-12)
    side = next(s for s in network.sides if len(network.side_patches(s)) == 2
                and min(network.corner(c).position[0] for c in network.side(s).corners) > offset + 1e-9)
    starts = {c: network.corner(c).position.copy() for c in (inner, on_plane)}
    shifts = {inner: np.array([0.0008, 0.0006, 0.0]), on_plane: np.array([0.0, 0.0008, 0.0])}

    def move(corner):
        def edit(k):
            target = starts[corner] + (shifts[corner] if k % 2 == 0 else 0.0)
            point, _ = network.surface.project(target[None])
            network.move_corner(corner, point[0])
            network.update()
        return edit

    count = network.side(side).count

    def step(k):
        network.set_count(side, count + (2 if k % 2 == 0 else 0))  # by two: both patches stay even
        network.update()

    return {"corner moved": move(inner), "corner on the plane moved": move(on_plane), "count step": step}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--columns", type=int, default=2)
    parser.add_argument("--rows", type=int, default=3)
    parser.add_argument("--count", type=int, default=8)
    args = parser.parse_args()
    surface = Surface.load(SCAN)
    axis, offset = find_symmetry(surface)
    networks = {mirrored: half_grid(surface, offset, mirrored, args.columns, args.rows, args.count)
                for mirrored in (False, True)}
    quads = {m: n.predicted_face_count() for m, n in networks.items()}
    print(f"{SCAN.name}: {surface.n_triangles} triangles, plane {axis} = {offset:.6g}; "
          f"{len(networks[False].patches)} patches ({quads[False]} quads) off, "
          f"{len(networks[True].patches)} ({quads[True]} quads) mirrored")
    figures = {m: edits(n, offset) for m, n in networks.items()}
    for name in figures[False]:
        # Interleaved, so that a busy spell of the machine weighs on both alike.
        results = {False: [], True: []}
        for _ in range(3):
            for mirrored in (False, True):
                results[mirrored].append(timed(args.repeats // 3 * 2, figures[mirrored][name]))
        off = min(r[0] for r in results[False])
        on = min(r[0] for r in results[True])
        print(f"  {name:28s} off {off * 1e3:7.2f} ms   mirrored {on * 1e3:7.2f} ms   x{on / off:.2f}   "
              f"(medians {np.median([r[1] for r in results[False]]) * 1e3:.2f} / "
              f"{np.median([r[1] for r in results[True]]) * 1e3:.2f} ms)")


if __name__ == "__main__":
    main()
