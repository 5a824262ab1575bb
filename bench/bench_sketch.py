"""Benchmark of the sketch workflow (issue 14): a stroke that closes two patches, and a strip step (asserts nothing).

Run: .venv/bin/python bench/bench_sketch.py

* ``stroke``: our work from a 100-sample stroke's release to the model updated
  (``add_stroke``: projection, smoothing, the walk on the surface, its
  crossings, the crossed sides split, the loops found; then ``update``: the
  two new patches' regions cut and their quads embedded), on the bunny
  (69k triangles), Spot cut into 94k and the bunny cut into 278k.  The
  stroke crosses a patch between two strokes across, splitting it in two.
* ``strip``: one ``step_strip`` through a row of 5 to 40 patches, then
  ``update`` (every patch of the strip re-embedded in its region).
* ``patches``: a short stroke across one side of grids of 16 to 576 patches
  on the bunny cut into 278k triangles: what the network's size adds (the
  index of the sides' boxes built beforehand, as in a network in use; its
  one-time build on a network just opened beside it).

Each figure is the best of several runs, each on a fresh copy of the network
(built untimed), with the CPU time beside it; the load average is printed,
since the machine is shared.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_network import cut_surface  # noqa: E402  (the same cut the network benchmark uses)

from quadcore.builders import grid_network  # noqa: E402
from quadcore.network import PatchNetwork  # noqa: E402
from quadcore.surface import Surface  # noqa: E402

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data"
PLACEMENTS = {
    "bunny": dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06),
    "spot": dict(center=[0.013, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.5, height=0.9),
}
REPEATS = 7


def pen(surface, center, view, up, width, height):
    """Stroke points where rays from the view plane hit the surface, (x, y) in the placement's units."""
    center, view, up = (np.asarray(v, dtype=float) for v in (center, view, up))
    across = np.cross(view, up)

    def line(a, b, n=100):
        t = np.linspace(0.0, 1.0, n)[:, None]
        xy = np.asarray(a) * (1 - t) + np.asarray(b) * t
        origins = center + xy[:, :1] * width * across + xy[:, 1:] * height * up - view * 4 * surface.diagonal
        hits = surface.ray_pick(origins, np.broadcast_to(view, origins.shape))
        return hits.points[hits.hit]

    return line


def best(repeats, setup, work):
    """Best wall and CPU milliseconds of ``work(setup())`` over ``repeats`` runs."""
    walls, cpus = [], []
    for _ in range(repeats):
        state = setup()
        wall, cpu = time.perf_counter(), time.process_time()
        work(state)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return 1e3 * min(walls), 1e3 * min(cpus)


def stroke_section(surfaces) -> None:
    print("stroke closing 2 patches (100 samples): add_stroke | + update (2 patches meshed) | quads, walk points, "
          "triangles under the 2 patches")
    for label, (surface, placement) in surfaces.items():
        line = pen(surface, **PLACEMENTS[placement])
        strokes = [line((-0.4, -0.2), (0.4, -0.2)), line((-0.4, 0.2), (0.4, 0.2)),
                   line((-0.3, -0.4), (-0.3, 0.4)), line((0.3, -0.4), (0.3, 0.4))]
        last = line((0.0, -0.4), (0.0, 0.4))
        assert len(last) == 100

        def setup():
            network = PatchNetwork(surface)
            for points in strokes:
                network.add_stroke(points)
            network.update()
            return network

        network = setup()
        change = network.add_stroke(last)
        assert len(change.patches_added) == 2, change
        network.update()
        quads = sum(network.patch_mesh(p).n_faces for p in change.patches_added)
        under = sum(len(network.mesher.regions[p][2].faces) for p in change.patches_added)
        walk = len(network.plan_stroke(line((0.0, -0.4), (0.05, 0.4))).walk.points)
        alone = best(REPEATS, setup, lambda net: net.add_stroke(last))
        whole = best(REPEATS, setup, lambda net: (net.add_stroke(last), net.update()))
        print(f"  {label:28s} {alone[0]:6.1f} ms (CPU {alone[1]:5.1f}) | {whole[0]:6.1f} ms (CPU {whole[1]:5.1f}) "
              f"| {quads} quads, {walk} walk points, {under:,} region triangles")


def strip_section(surface, placement) -> None:
    print("strip step (+1 on every side of a strip across a row of patches): step_strip | + update (the strip's "
          "patches re-embedded)")
    for columns in (5, 10, 20, 40):
        grid = dict(PLACEMENTS[placement])
        grid["height"] = 2.0 * grid["width"] / columns  # cells twice as tall as wide, whatever their number
        network = grid_network(surface, columns=columns, rows=1, count=6, **grid)
        network.update()
        side = next(s for s in network.sides if len(network.strip(s)) == columns + 1)
        steps = iter([1, -1] * REPEATS * 4)
        alone = best(REPEATS * 2, network.update, lambda _: network.step_strip(side, next(steps)))

        def work(_):
            network.step_strip(side, next(steps))
            network.update()

        wall, cpu = best(REPEATS * 2, lambda: None, work)
        quads = sum(network.patch_mesh(p).n_faces for p in network.patches)
        problems = len(network.problems())
        print(f"  {columns:3d} patches ({quads:5d} quads, {problems} with a problem): {alone[0]:5.2f} ms "
              f"(CPU {alone[1]:5.2f}) | {wall:6.1f} ms (CPU {cpu:5.1f})")


def patches_section(surface, placement) -> None:
    print("a short stroke across one side in the middle of a grid (100 samples; the side split, its 2 patches "
          "back as pentagons): add_stroke, by the network's size")
    for columns in (4, 12, 24):
        grid = dict(PLACEMENTS[placement])
        base = grid_network(surface, columns=columns, rows=columns, count=4, **grid)
        base.update()
        line = pen(surface, **grid)
        cell = 1.0 / columns
        stroke = line((-0.3 * cell, 0.5 * cell), (0.3 * cell, 0.5 * cell))
        records = base.to_dict()

        def fresh():
            return PatchNetwork.from_dict(records, surface)

        def setup():
            network = fresh()
            network.graph.side_boxes.meeting(np.zeros(3), np.zeros(3))  # the side index built (once a network)
            return network

        snap = 0.05 * cell * grid["width"]  # the default (half an edge of diagonal / 40) would span the cell
        change = setup().add_stroke(stroke, snap=snap)
        assert len(change.sides_removed) == 1, change
        wall, cpu = best(REPEATS, setup, lambda net: net.add_stroke(stroke, snap=snap))
        index, _ = best(REPEATS, fresh, lambda net: net.graph.side_boxes.meeting(np.zeros(3), np.zeros(3)))
        print(f"  {columns * columns:4d} patches, {len(base.sides):5d} sides: {wall:6.1f} ms (CPU {cpu:5.1f}); "
              f"building the side index once: {index:5.2f} ms")


def main() -> None:
    print(f"load average at the start: {os.getloadavg()[0]:.1f} (2 cores)")
    with tempfile.TemporaryDirectory() as folder:
        bunny = Surface.load(MESHES / "stanford-bunny.obj")
        spot_cut = Surface.load(cut_surface(MESHES / "spot.obj", 4, Path(folder)))
        bunny_cut = Surface.load(cut_surface(MESHES / "stanford-bunny.obj", 2, Path(folder)))
        for surface in (bunny, spot_cut, bunny_cut):
            surface.build_queries()
        surfaces = {f"bunny ({bunny.n_triangles:,} triangles)": (bunny, "bunny"),
                    f"Spot cut ({spot_cut.n_triangles:,})": (spot_cut, "spot"),
                    f"bunny cut ({bunny_cut.n_triangles:,})": (bunny_cut, "bunny")}
        stroke_section(surfaces)
        strip_section(spot_cut, "spot")
        patches_section(bunny_cut, "bunny")
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
