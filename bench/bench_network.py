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

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data"
BUNNY_GRID = dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06)


def best_of(repeats, function):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times))


def drag_corner(surface, network, label, repeats=12) -> None:
    """Time one step of a corner drag, split into tracing, region cutting and embedding."""
    import quadcore.network as network_module

    network.update()
    corner = [c for c in network.corners if len(network.corner_sides(c)) == 4][10]
    patches = {p for s in network.corner_sides(corner) for p in network.side_patches(s)}
    quads = sum(network.patch_mesh(p).n_faces for p in patches)
    triangles = sum(network._regions[p][2].n_faces for p in patches)
    home = network.corner(corner).position.copy()
    spent = {}

    def timed(name):
        original = getattr(network_module, name)

        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[name] = spent.get(name, 0.0) + time.perf_counter() - start
        return original, wrapper

    saved = {}
    for name in ("trace_path", "patch_region", "embed_in_region"):
        saved[name], wrapper = timed(name)
        setattr(network_module, name, wrapper)
    try:
        steps = []
        for k in range(repeats):
            spent.clear()
            offset = np.array([0.0004, 0.0003, 0.0]) * (k % 2)
            target = surface.project((home + offset)[None])[0][0]
            start = time.perf_counter()
            network.move_corner(corner, target)
            network.update()
            steps.append((time.perf_counter() - start, dict(spent)))
    finally:
        for name, original in saved.items():
            setattr(network_module, name, original)
    total, parts = min(steps, key=lambda item: item[0])
    print(f"one corner drag step ({label}: 4 sides, 4 patches, {quads} quads, {triangles} region triangles): "
          f"best {total * 1e3:.1f} ms (tracing {parts['trace_path'] * 1e3:.1f}, cutting and mapping regions "
          f"{parts['patch_region'] * 1e3:.1f}, embedding {parts['embed_in_region'] * 1e3:.1f}), "
          f"median {np.median([t for t, _ in steps]) * 1e3:.1f} ms")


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

    # A corner dragged a little (as each mouse move of a drag does): its four
    # sides traced again, its four patches cut out again and embedded.
    drag_corner(bunny, network, "22 edges a side")
    drag_corner(bunny, grid_network(bunny, columns=7, rows=6, count=32, **BUNNY_GRID), "32 edges a side")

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

    for resolution, label, repeats in ((224, "100k", 3), (708, "1M", 2)):
        sphere = pv.Sphere(theta_resolution=resolution, phi_resolution=resolution).triangulate()
        path = Path("/tmp") / f"quadfill-bench-sphere-{label}.ply"
        sphere.save(path)
        loads, structures, firsts, nexts, closests, rays = [], {}, [], [], [], []
        for _ in range(repeats):
            start = time.perf_counter()
            surface = Surface.load(path)
            loads.append(time.perf_counter() - start)
            # Each structure on its own (build_queries builds all four).
            for name, build in (("closest-point AABB", surface._ensure_queries),
                                ("ray locator", surface._ensure_ray_queries),
                                ("vertex tree", surface._ensure_vertex_tree),
                                ("edge graph", lambda: surface.edge_graph)):
                t0 = time.perf_counter()
                build()
                structures.setdefault(name, []).append(time.perf_counter() - t0)
            # Near the surface, as projections during embedding are.
            rng = np.random.default_rng(0)
            queries = surface.points[rng.integers(0, surface.n_points, 10000)] * (
                1 + rng.normal(scale=0.01, size=(10000, 1)))
            t0 = time.perf_counter()
            surface.closest_points(queries)
            closests.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            surface.ray_pick([0, 0, 2], [0, 0, -1])
            rays.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            net = PatchNetwork(surface)
            a = net.add_corner([0.3, 0.3, 0.3])
            b = net.add_corner([0.3, -0.3, 0.3])
            net.add_side(a, b)
            firsts.append(time.perf_counter() - t0)
            # Sides of an editing session: a tenth of the sphere's diameter.
            for k in range(5):
                c = net.add_corner([0.3, 0.3 - 0.1 * (k + 1), 0.3])
                t0 = time.perf_counter()
                net.add_side(a if k == 0 else c - 1, c)
                nexts.append(time.perf_counter() - t0)
        built = min(loads) + sum(min(v) for v in structures.values())
        print(f"{label} triangles ({surface.n_triangles}): load {min(loads):.2f} s, load + every query structure "
              f"{built:.2f} s (" + ", ".join(f"{k} {min(v):.2f} s" for k, v in structures.items()) + "), "
              f"10k closest points {min(closests) * 1e3:.1f} ms, one pick {min(rays) * 1e3:.2f} ms, "
              f"first side (0.6 diameters) traced {min(firsts) * 1e3:.0f} ms, "
              f"then a 0.1-diameter side {min(nexts) * 1e3:.1f} ms best, {np.median(nexts) * 1e3:.1f} ms median "
              f"(best of {repeats})")
        path.unlink()


if __name__ == "__main__":
    main()
