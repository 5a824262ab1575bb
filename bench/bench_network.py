"""Benchmark of the patch network on the Stanford bunny (prints figures; asserts nothing).

Run: .venv/bin/python bench/bench_network.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from quadcore.builders import grid_network
from quadcore.network import PatchNetwork
from quadcore.surface import Surface

MESHES = Path(__file__).resolve().parents[1] / ".." / "shared" / "meshes"
BUNNY_GRID = dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06)


def best_of(repeats, function):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times))


def main() -> None:
    start = time.perf_counter()
    bunny = Surface.load(MESHES / "stanford-bunny.obj")
    bunny.build_queries()
    print(f"bunny load + queries: {time.perf_counter() - start:.3f} s ({bunny.n_triangles} triangles, "
          f"closest points by {bunny.backend})")

    start = time.perf_counter()
    network = grid_network(bunny, columns=7, rows=6, count=22, **BUNNY_GRID)
    print(f"build 42-patch network (corners, side curves): {time.perf_counter() - start:.3f} s")
    start = time.perf_counter()
    network.update()
    print(f"first meshing of all patches: {time.perf_counter() - start:.3f} s, "
          f"{network.predicted_face_count()} quads")

    def from_scratch():
        # Same network, every patch out of date and no cached topology.
        network._topologies.clear()
        network._stale |= set(network.patches)
        network.update()

    def remesh_all():
        network._stale |= set(network.patches)
        network.update()

    low, median = best_of(5, from_scratch)
    print(f"whole network from scratch (quadrangulate + factorise + embed, cold caches): "
          f"best {low * 1e3:.1f} ms, median {median * 1e3:.1f} ms (goal < 300 ms)")
    low, median = best_of(5, remesh_all)
    print(f"whole network re-embedded (topologies cached): best {low * 1e3:.1f} ms, median {median * 1e3:.1f} ms")
    start = time.perf_counter()
    mesh = network.welded_mesh()
    print(f"welded mesh: {mesh.n_faces} quads, {mesh.n_vertices} vertices in {(time.perf_counter() - start) * 1e3:.1f} ms")

    # One side count change on a shared side, by two so both patches stay even.
    shared = next(s for s in network.sides if len(network.side_patches(s)) == 2)
    quads = sum(network.patch_mesh(p).n_faces for p in network.side_patches(shared))
    counts = [22 + 2, 22]
    state = {"i": 0}

    def one_change():
        state["i"] += 1
        network.set_count(shared, counts[(state["i"] + 1) % 2])
        network.update()

    low, median = best_of(20, one_change)
    print(f"one side count change (2 patches, ~{quads} quads touched, topology cached after first): "
          f"best {low * 1e3:.2f} ms, median {median * 1e3:.2f} ms (goal 16 ms for ~500 quads)")

    def one_change_cold():
        network._topologies.clear()
        one_change()

    low, median = best_of(10, one_change_cold)
    print(f"one side count change, new topology (quadrangulate + factorise): "
          f"best {low * 1e3:.2f} ms, median {median * 1e3:.2f} ms")

    # A 500-quad patch pair: a coarser network on the same surface.
    small = grid_network(bunny, columns=7, rows=6, count=16, **BUNNY_GRID)
    small.update()
    shared_small = next(s for s in small.sides if len(small.side_patches(s)) == 2)
    quads_small = sum(small.patch_mesh(p).n_faces for p in small.side_patches(shared_small))
    state_small = {"i": 0}

    def one_change_small():
        small._topologies.clear()
        state_small["i"] += 1
        small.set_count(shared_small, 16 + 2 * (state_small["i"] % 2))
        small.update()

    low, median = best_of(10, one_change_small)
    print(f"one side count change, ~{quads_small} quads touched, cold topology: "
          f"best {low * 1e3:.2f} ms, median {median * 1e3:.2f} ms")

    # Surfaces of 100k and 1M triangles: subdivided spheres.
    import pyvista as pv

    for resolution, label in ((224, "100k"), (708, "1M")):
        sphere = pv.Sphere(theta_resolution=resolution, phi_resolution=resolution).triangulate()
        path = Path("/tmp") / f"quadfill-bench-sphere-{label}.ply"
        sphere.save(path)
        start = time.perf_counter()
        surface = Surface.load(path)
        loaded = time.perf_counter() - start
        surface.build_queries()
        built = time.perf_counter() - start
        # Near the surface, as projections during embedding are.
        rng = np.random.default_rng(0)
        queries = surface.points[rng.integers(0, surface.n_points, 10000)] * (1 + rng.normal(scale=0.01, size=(10000, 1)))
        t0 = time.perf_counter()
        surface.closest_points(queries)
        closest = time.perf_counter() - t0
        t0 = time.perf_counter()
        surface.ray_pick([0, 0, 2], [0, 0, -1])
        ray = time.perf_counter() - t0
        t0 = time.perf_counter()
        net = PatchNetwork(surface)
        a = net.add_corner([0.3, 0.3, 0.3])
        b = net.add_corner([0.3, -0.3, 0.3])
        net.add_side(a, b)
        side_time = time.perf_counter() - t0
        print(f"{label} triangles ({surface.n_triangles}): load {loaded:.2f} s, load + queries {built:.2f} s, "
              f"10k closest points {closest * 1e3:.1f} ms, one pick {ray * 1e3:.2f} ms, "
              f"first side traced {side_time * 1e3:.0f} ms")
        path.unlink()


if __name__ == "__main__":
    main()
