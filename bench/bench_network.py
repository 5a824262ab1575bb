"""Benchmark of the patch network on the Stanford bunny (prints figures; asserts nothing).

Run: .venv/bin/python bench/bench_network.py [SECTION ...]

Sections: ``edits`` (a 42-patch network's edits and surface loading),
``big`` (a 333-side network on the bunny and on the bunny cut into
2.5M triangles), ``sessions`` (building against opening a session of 100 and
of 5,000 patches on the demo pebble cut into 184k triangles), ``shapes`` (one
patch of each shape, 2 to 6 sides, of about 6,000 quads), ``scaling`` (what
building and one edit of a network cost as the mesh grows from 10k to 2.5M
triangles under the same network, and as the patches of a network on 2.5M
triangles grow from 42 to 616).  All but ``scaling`` by default.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from quadcore.builders import grid_network
from quadcore.network import PatchNetwork
from quadcore.session import load_session, save_session
from quadcore.surface import Surface

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data"
ASSETS = Path(__file__).resolve().parents[1] / "assets"
BUNNY_GRID = dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06)
#: The big network: 11 x 14 quads, 333 sides, about 6,000 quads on the bunny.
BIG_NETWORK = dict(rows=11, columns=14, target_edge_length=0.00105, **BUNNY_GRID)
#: The front of the demo pebble, for the session sizes.
DEMO_GRID = dict(center=[0, 0, 0], view=[0, 1, 0], up=[0, 0, 1], width=1.8, height=0.9)


def best_of(repeats, function):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times), float(np.median(times))


def drag_corner(surface, network, label, repeats=12) -> None:
    """Time one step of a corner drag, split into tracing, region cutting and embedding."""
    import quadcore.mesher
    import quadcore.side_curves

    network.update()
    corner = [c for c in network.corners if len(network.corner_sides(c)) == 4][10]
    patches = {p for s in network.corner_sides(corner) for p in network.side_patches(s)}
    quads = sum(network.patch_mesh(p).n_faces for p in patches)
    triangles = sum(network.mesher.regions[p][2].n_faces for p in patches)
    home = network.corner(corner).position.copy()
    spent = {}

    def owner(name):
        return quadcore.side_curves if name == "trace_path" else quadcore.mesher

    def timed(name):
        original = getattr(owner(name), name)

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
        setattr(owner(name), name, wrapper)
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
            setattr(owner(name), name, original)
    total, parts = min(steps, key=lambda item: item[0])
    print(f"one corner drag step ({label}: 4 sides, 4 patches, {quads} quads, {triangles} region triangles): "
          f"best {total * 1e3:.1f} ms (tracing {parts['trace_path'] * 1e3:.1f}, cutting and mapping regions "
          f"{parts['patch_region'] * 1e3:.1f}, embedding {parts['embed_in_region'] * 1e3:.1f}), "
          f"median {np.median([t for t, _ in steps]) * 1e3:.1f} ms")


def edits() -> None:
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
        network.mesher.precomputes.clear()
        network.mesher.stale |= set(network.patches)
        network.update()

    def remesh_all():
        network.mesher.stale |= set(network.patches)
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
        network.mesher.precomputes.clear()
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
        small.mesher.precomputes.clear()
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
                                ("ray scenes", surface._ensure_ray_queries),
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
            # Corners are placed on the surface (as clicks are): project the points first.
            a = net.add_corner(surface.project([0.3, 0.3, 0.3])[0][0])
            b = net.add_corner(surface.project([0.3, -0.3, 0.3])[0][0])
            net.add_side(a, b)
            firsts.append(time.perf_counter() - t0)
            # Sides of an editing session: a tenth of the sphere's diameter.
            for k in range(5):
                c = net.add_corner(surface.project([0.3, 0.3 - 0.1 * (k + 1), 0.3])[0][0])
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


def split_triangles(points: np.ndarray, triangles: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every triangle cut into ``n * n`` of the same shape (flat: the surface does not change).

    Points on an edge are computed once from the edge's lower vertex id, so
    the neighbours share them and the result is as welded as the input.
    """
    n_vertices = len(points)
    keys = np.sort(np.stack([triangles, np.roll(triangles, -1, axis=1)], axis=2), axis=2)  # ab, bc, ca
    edges, slot = np.unique(keys[..., 0] * n_vertices + keys[..., 1], return_inverse=True)
    slot = slot.reshape(-1, 3)
    low, high = edges // n_vertices, edges % n_vertices
    steps = np.arange(1, n) / n
    edge_points = points[low][:, None] + steps[None, :, None] * (points[high] - points[low])[:, None]
    lattice = [(i, j) for i in range(n + 1) for j in range(n + 1 - i)]  # a + i/n (b - a) + j/n (c - a)
    index = {p: k for k, p in enumerate(lattice)}
    inner = [(i, j) for i, j in lattice if i and j and i + j < n]
    ids = np.empty((len(triangles), len(lattice)), dtype=np.int64)
    a, b, c = triangles.T

    def on_edge(k, start, step):
        e = slot[:, k]
        along = np.where(low[e] == start, step, n - step)
        return n_vertices + e * (n - 1) + along - 1

    for (i, j), k in index.items():
        if i + j in (0, n) and (i, j) in ((0, 0), (n, 0), (0, n)):
            ids[:, k] = {(0, 0): a, (n, 0): b, (0, n): c}[i, j]
        elif j == 0:
            ids[:, k] = on_edge(0, a, i)
        elif i + j == n:
            ids[:, k] = on_edge(1, b, j)
        elif i == 0:
            ids[:, k] = on_edge(2, c, n - j)
    first_inner = n_vertices + len(edges) * (n - 1)
    for k, (i, j) in enumerate(inner):
        ids[:, index[i, j]] = first_inner + np.arange(len(triangles)) * len(inner) + k
    weights = np.array(inner, dtype=np.float64).reshape(-1, 2) / n
    pa, pb, pc = points[a], points[b], points[c]
    inner_points = pa[:, None] + weights[None, :, :1] * (pb - pa)[:, None] + weights[None, :, 1:] * (pc - pa)[:, None]
    small = [(index[i, j], index[i + 1, j], index[i, j + 1]) for i in range(n) for j in range(n - i)]
    small += [(index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]) for i in range(n) for j in range(n - i - 1)]
    faces = ids[:, np.array(small)].reshape(-1, 3)
    return np.vstack([points, edge_points.reshape(-1, 3), inner_points.reshape(-1, 3)]), faces


def cut_surface(source: Path, n: int, folder: Path) -> Path:
    """A surface file with every triangle cut into n * n, written as PLY in ``folder``."""
    import pyvista as pv

    surface = Surface.load(source)
    points, faces = split_triangles(surface.points, surface.triangles, n)
    path = folder / f"{source.stem}-cut-{n}.ply"
    cells = np.hstack([np.full((len(faces), 1), 3, dtype=np.int64), faces]).ravel()
    pv.PolyData(points, cells).save(path)
    return path


class QueryClock:
    """Time spent in a surface's closest-point, ray and vertex queries (wrapping its methods)."""

    NAMES = ("closest_points", "project_along", "ray_pick", "nearest_vertices", "edge_graph_near")

    def __init__(self, surface: Surface) -> None:
        self.spent = dict.fromkeys(self.NAMES, 0.0)
        self._surface = surface
        for name in self.NAMES:
            setattr(surface, name, self._timed(name, getattr(surface, name)))

    def _timed(self, name, method):
        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                self.spent[name] += time.perf_counter() - start
        return timed

    @contextlib.contextmanager
    def measure(self):
        before = dict(self.spent)
        start, cpu = time.perf_counter(), time.process_time()
        result = {}
        yield result
        result["total"] = time.perf_counter() - start
        result["cpu"] = time.process_time() - cpu
        result.update({k: self.spent[k] - before[k] for k in self.NAMES})

    @staticmethod
    def describe(result) -> str:
        queries = sum(result[k] for k in QueryClock.NAMES)
        parts = ", ".join(f"{k} {result[k]:.2f}" for k in QueryClock.NAMES if result[k] >= 0.005)
        return (f"{result['total']:.2f} s (CPU {result['cpu']:.2f} s; {queries / result['total']:.0%} in surface "
                f"queries: {parts})")


def best_edit(clock: QueryClock, repeats: int, edit) -> str:
    """Run ``edit(k)`` for k in range(repeats); the fastest, and its time in surface queries."""
    results = []
    for k in range(repeats):
        with clock.measure() as result:
            edit(k)
        results.append(result)
    best = min(results, key=lambda r: r["total"])
    return (f"best of {repeats}: {best['total'] * 1e3:.1f} ms (CPU {best['cpu'] * 1e3:.1f} ms), "
            f"{sum(best[k] for k in QueryClock.NAMES) * 1e3:.1f} ms of it in surface queries")


def longest_pause_while(work) -> tuple[float, float]:
    """Run ``work`` in a thread while this one ticks every millisecond: (seconds, longest tick gap)."""
    ticks = []
    worker = threading.Thread(target=work)
    start = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    total = time.perf_counter() - start
    ticks.append(time.perf_counter())
    return total, float(np.diff([start] + ticks).max())


def big() -> None:
    """The 333-side network on the bunny (69k triangles) and on the bunny cut into 2.5M triangles."""
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for label, path in (("bunny, 69,451 triangles", MESHES / "stanford-bunny.obj"),
                            ("bunny cut 6 x 6, 2,500,236 triangles",
                             cut_surface(MESHES / "stanford-bunny.obj", 6, folder))):
            start = time.perf_counter()
            surface = Surface.load(path)
            loaded = time.perf_counter() - start
            queries, pause = longest_pause_while(surface.build_queries)
            print(f"{label}: load {loaded:.2f} s, every query structure {queries:.2f} s in a worker thread "
                  f"(longest pause of the main thread {pause * 1e3:.0f} ms)")
            clock = QueryClock(surface)
            builds = []
            for _ in range(3):
                with clock.measure() as built:
                    network = grid_network(surface, **BIG_NETWORK)
                    network.update()
                builds.append(built)
            built = min(builds, key=lambda r: r["total"])
            print(f"  build the network ({len(network.sides)} sides, {len(network.patches)} patches, "
                  f"{network.predicted_face_count()} quads), best of 3: {QueryClock.describe(built)}")
            # Edits away from patches with a problem (a fold or a hole: their
            # embedding costs otherwise, measured below).
            problems = network.problems()
            clean = [s for s in sorted(network.sides) if len(network.side_patches(s)) == 2
                     and not set(network.side_patches(s)) & set(problems)]
            shared = clean[len(clean) // 2]
            count = network.side(shared).count

            def step_count(k, side=shared, count=count):
                network.set_count(side, count + 2 * (k % 2 == 0))
                network.update()

            print(f"  one count change (2 patches regenerated), {best_edit(clock, 20, step_count)}")
            corner = next(c for c in sorted(network.corners) if len(network.corner_sides(c)) == 4
                          and not {p for s in network.corner_sides(c) for p in network.side_patches(s)} & set(problems))
            home = network.corner(corner).position.copy()
            step = network.side(network.corner_sides(corner)[0]).length * 0.1

            def move(k):
                target = home + (np.array([step, 0.0, 0.0]) if k % 2 == 0 else 0.0)
                network.move_corner(corner, surface.project(target[None])[0][0])
                network.update()

            print(f"  one corner moved (4 sides traced, 4 patches regenerated), {best_edit(clock, 10, move)}")
            if problems:
                troubled = next(s for s in sorted(network.sides) if set(network.side_patches(s)) & set(problems))
                patch = next(p for p in network.side_patches(troubled) if p in problems)
                edit = functools.partial(step_count, side=troubled, count=network.side(troubled).count)
                print(f"  one count change on a side of patch {patch} ({problems[patch].split(':')[0].split(';')[0]}), "
                      f"{best_edit(clock, 6, edit)}")
            session = folder / "big.quadfill.json"
            start = time.perf_counter()
            save_session(network, session)
            saved = time.perf_counter() - start
            start = time.perf_counter()
            opened = load_session(session)
            reopened = time.perf_counter() - start
            start = time.perf_counter()
            opened.update()
            meshed = time.perf_counter() - start
            print(f"  session: save {saved:.2f} s ({session.stat().st_size / 1e6:.1f} MB), open {reopened:.2f} s "
                  f"(surface load included) + {meshed:.2f} s meshing")


def decimated_surface(source: Path, triangles: int, folder: Path) -> Path:
    """The surface decimated to about ``triangles`` (topology kept), written as PLY in ``folder``."""
    import pyvista as pv

    mesh = pv.read(source).triangulate().clean()
    path = folder / f"{source.stem}-{triangles}.ply"
    mesh.decimate_pro(1.0 - triangles / mesh.n_cells, preserve_topology=True).save(path)
    return path


def cpu_best(repeats: int, edit) -> tuple[float, float]:
    """``edit(k)`` for k in range(repeats): the smallest CPU time and the smallest wall time, in seconds."""
    cpu, wall = [], []
    for k in range(repeats):
        start, used = time.perf_counter(), time.process_time()
        edit(k)
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - used)
    return min(cpu), min(wall)


def edit_costs(surface: Surface, network: PatchNetwork) -> str:
    """A count step and a corner move away from patches with a problem, best CPU time of several."""
    problems = set(network.problems())
    shared = [s for s in sorted(network.sides) if len(network.side_patches(s)) == 2
              and not set(network.side_patches(s)) & problems]
    side = shared[len(shared) // 2]
    count = network.side(side).count

    def step_count(k):
        network.set_count(side, count + 2 * (k % 2 == 0))
        network.update()

    inner = [c for c in sorted(network.corners) if len(network.corner_sides(c)) == 4
             and not {p for s in network.corner_sides(c) for p in network.side_patches(s)} & problems]
    # The corner nearest the middle of the grid as seen (the same spot of the
    # bunny on every mesh and for every grid size).
    seen = np.array([network.corner(c).position[:2] for c in inner]) - np.asarray(BUNNY_GRID["center"][:2])
    corner = inner[int(np.argmin((seen * seen).sum(axis=1)))]
    home = network.corner(corner).position.copy()
    step = network.side(network.corner_sides(corner)[0]).length * 0.1
    patches = {p for s in network.corner_sides(corner) for p in network.side_patches(s)}

    def move(k):
        target = home + (np.array([step, 0.0, 0.0]) if k % 2 == 0 else 0.0)
        network.move_corner(corner, surface.project(target[None])[0][0])
        network.update()

    counted, moved = cpu_best(20, step_count), cpu_best(10, move)
    triangles = sum(network.mesher.regions[p][2].n_faces for p in patches)
    return (f"count step {counted[0] * 1e3:.1f} ms, corner move {moved[0] * 1e3:.1f} ms "
            f"(4 sides, 4 patches of {triangles:,} region triangles; wall {moved[1] * 1e3:.1f} ms)")


def scaling() -> None:
    """Building the 333-side network and editing it as the mesh grows, then more patches on 2.5M triangles."""
    bunny = MESHES / "stanford-bunny.obj"
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        meshes = [decimated_surface(bunny, 10_000, folder), bunny, cut_surface(bunny, 2, folder),
                  cut_surface(bunny, 4, folder), cut_surface(bunny, 6, folder)]
        for path in meshes:
            surface = Surface.load(path)
            surface.build_queries()
            grid_network(surface, **BIG_NETWORK).update()  # the surface's own tables, made once
            builds = []
            for _ in range(2):
                start, used = time.perf_counter(), time.process_time()
                network = grid_network(surface, **BIG_NETWORK)
                network.update()
                builds.append((time.process_time() - used, time.perf_counter() - start))
            cpu, wall = min(builds)
            print(f"{surface.n_triangles:>9,} triangles, {len(network.patches)} patches: build CPU {cpu:.2f} s "
                  f"(wall {wall:.2f} s); {edit_costs(surface, network)}", flush=True)
        surface = Surface.load(meshes[-1])
        surface.build_queries()
        for rows, columns in ((6, 7), (11, 14), (22, 28)):
            network = grid_network(surface, **dict(BIG_NETWORK, rows=rows, columns=columns))
            network.update()
            start, used = time.perf_counter(), time.process_time()
            network = grid_network(surface, **dict(BIG_NETWORK, rows=rows, columns=columns))
            network.update()
            cpu, wall = time.process_time() - used, time.perf_counter() - start
            print(f"{surface.n_triangles:,} triangles, {len(network.patches)} patches ({len(network.sides)} sides, "
                  f"{network.predicted_face_count():,} quads): build CPU {cpu:.2f} s (wall {wall:.2f} s); "
                  f"{edit_costs(surface, network)}", flush=True)


def sessions() -> None:
    """Building a network against opening its session (version 2, and version 1 for comparison)."""
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        path = cut_surface(ASSETS / "demo_surface.ply", 3, folder)
        surface = Surface.load(path)
        surface.build_queries()
        for rows, columns, count in ((10, 10, 4), (50, 100, 2)):
            start = time.perf_counter()
            network = grid_network(surface, rows=rows, columns=columns, count=count, **DEMO_GRID)
            traced = time.perf_counter() - start
            network.update()
            built = time.perf_counter() - start
            session = folder / f"grid-{rows}x{columns}.quadfill.json"
            save_session(network, session)
            # The same network as a version-1 file (no curves: traced on opening).
            old = json.loads(session.read_text())
            old["version"] = 1
            for side in old["sides"]:
                side.pop("curve", None)
            old_session = folder / f"grid-{rows}x{columns}-v1.quadfill.json"
            old_session.write_text(json.dumps(old))
            opened = {}
            for label, file in (("v2", session), ("v1", old_session)):
                start = time.perf_counter()
                loaded = load_session(file, surface)
                read = time.perf_counter() - start
                loaded.update()
                opened[label] = (time.perf_counter() - start, read,
                                 np.array_equal(loaded.welded_mesh().points, network.welded_mesh().points))
            print(f"{len(network.patches)} patches ({len(network.sides)} sides, {network.predicted_face_count()} "
                  f"quads, demo pebble cut 3 x 3, {surface.n_triangles} triangles): build {built:.2f} s "
                  f"({traced:.2f} s corners and sides)")
            for label, (total, read, same) in opened.items():
                size = (session if label == "v2" else old_session).stat().st_size / 1e6
                print(f"  open the {label} session: {total:.2f} s ({read:.2f} s reading it, {size:.1f} MB), "
                      f"{total / built:.0%} of building; same quads: {same}")


def shapes() -> None:
    """One patch of each shape of about 6,000 quads on the bunny: first meshing and a count step."""
    surface = Surface.load(MESHES / "stanford-bunny.obj")
    view, up = np.array(BUNNY_GRID["view"], float), np.array(BUNNY_GRID["up"], float)
    across, centre = np.cross(view, up), np.array(BUNNY_GRID["center"], float)

    def on_surface(plane):
        points = centre + plane[:, :1] * across + plane[:, 1:] * up
        return surface.ray_pick(points - view * surface.diagonal * 2.0, np.broadcast_to(view, points.shape)).points

    for n in (2, 3, 4, 5, 6):
        network = PatchNetwork(surface, target_edge_length=surface.diagonal / 600)
        if n == 2:
            a, b = (network.add_corner(p) for p in on_surface(np.array([[-0.02, 0.0], [0.02, 0.0]])))
            drawn = on_surface(np.array([[-0.012, 0.014], [0.0, 0.018], [0.012, 0.014]]))
            sides = [network.add_side(a, b), network.add_side(a, b, curve=drawn)]
        else:
            angles = 0.3 + 2 * np.pi * np.arange(n) / n
            corners = [network.add_corner(p) for p in on_surface(0.022 * np.column_stack([np.cos(angles), np.sin(angles)]))]
            sides = [network.add_side(a, b) for a, b in zip(corners, corners[1:] + corners[:1])]
        patch = network.add_patch(sides)
        start = time.perf_counter()
        mesh = network.patch_mesh(patch)
        first = time.perf_counter() - start
        side, count = sides[0], network.side(sides[0]).count
        steps = {"i": 0}

        def step():
            steps["i"] += 1
            network.set_count(side, count + 2 * (steps["i"] % 2))
            network.update()

        low, median = best_of(10, step)
        print(f"{n} sides {network.patch_counts(patch)}: {mesh.n_faces} quads ({mesh.pattern}), first meshing "
              f"{first * 1e3:.0f} ms, a count step best {low * 1e3:.1f} ms, median {median * 1e3:.1f} ms, "
              f"smallest scaled Jacobian {mesh.min_scaled_jacobian:.2f}")


SECTIONS = {"edits": edits, "big": big, "sessions": sessions, "shapes": shapes, "scaling": scaling}
DEFAULT = ("edits", "big", "sessions", "shapes")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sections", nargs="*", choices=sorted(SECTIONS), help="what to run (default: all)")
    for name in parser.parse_args().sections or DEFAULT:
        SECTIONS[name]()


if __name__ == "__main__":
    main()
