"""What symmetrizing a scan costs (issue 15): finding its near plane, cutting and mirroring it, saving it.

Run: .venv/bin/python bench/bench_symmetrize.py [--repeats N]

Two surfaces of about 100k triangles: Spot subdivided twice (93,696
triangles) with seeded noise of 0.1% of its size on every vertex (nearly
symmetric about x = 0, its triangulation not), and the Stanford bunny
(69,451 triangles, not symmetric: cut at x = -0.0267 as
``tests/data/symmetric_bunny.ply`` was).  Timed per surface:
:func:`find_near_symmetry` (Spot only; the bunny has no near plane),
:func:`symmetrized_surface`, and :meth:`Surface.save` to OBJ (which reads
the file back to check it).  Best and median of the repeats (the machine is
shared: the best is the fairer figure).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from quadcore.network.symmetrize import find_near_symmetry, symmetrized_surface
from quadcore.surface import Surface

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"


def noisy_spot() -> Surface:
    import pyvista as pv

    mesh = pv.read(DATA / "spot.obj").triangulate().clean().subdivide(2, "linear")
    points = np.asarray(mesh.points, dtype=np.float64)
    triangles = np.asarray(mesh.faces).reshape(-1, 4)[:, 1:]
    surface = Surface(points, triangles)
    rng = np.random.default_rng(7)
    return Surface(points + rng.normal(scale=0.001 * surface.diagonal, size=points.shape), triangles)


def timed(repeats: int, work) -> tuple[float, float, object]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times)), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    cases = [("Spot x4, noisy", noisy_spot(), None),
             ("Stanford bunny", Surface.load(DATA / "stanford-bunny.obj"), ("x", -0.0267))]
    print("| surface | triangles | find_near_symmetry | symmetrized_surface | result | save (OBJ, read back) |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for name, surface, plane in cases:
            surface.build_queries()  # the editor has them built when the surface opens
            found = "-"
            if plane is None:
                best, median, plane = timed(args.repeats, lambda: find_near_symmetry(surface))
                found = f"{best * 1e3:.0f} ms (median {median * 1e3:.0f})"
            best, median, result = timed(args.repeats, lambda: symmetrized_surface(surface, *plane))
            made = f"{best * 1e3:.0f} ms (median {median * 1e3:.0f})"
            path = Path(folder) / "symmetric.obj"
            save_best, save_median, _ = timed(args.repeats, lambda: result.save(path))
            print(f"| {name} | {surface.n_triangles:,} | {found} | {made} | {result.n_triangles:,} triangles | "
                  f"{save_best * 1e3:.0f} ms (median {save_median * 1e3:.0f}) |")


if __name__ == "__main__":
    main()
