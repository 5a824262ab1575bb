"""A 330-side network on a 2M-triangle surface: where building and editing it spends its time (prints figures).

Run: .venv/bin/python bench/bench_big_network.py [--triangles 2000000]

The surface is the Stanford bunny decimated and then Loop-subdivided three
times (about 2M triangles; made on the fly and kept in the temporary folder,
never committed).  A 15 x 10 grid network (325 sides, 150 patches, about
6,000 quads, as the issue's) is built on it as ``grid_network`` builds one,
then meshed, then edited: one count step on a shared side, one corner dragged
a little.  The surface's own structures (closest points, ray picks, the
vertex tree) are built first and timed apart, and so are the queries each
phase makes of them; the rest (tracing the sides, cutting and mapping the
regions, embedding the quads, the check for patches lying over one another
(``overlaps``: :meth:`quadcore.network.overlap.OverlapIndex.refresh`), the
network's bookkeeping) is ours; the last line splits a corner move further (the
libraries' part of it: potpourri3d's solver made, used and freed, scipy's reverse Cuthill-McKee, LAPACK's
band LU).  Wall and
CPU time are both printed: this machine's two cores are shared.  Issue 11's targets on such a network: build within 3 s, one edit
within 20 ms of our work.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

import quadcore.mesher
import quadcore.side_curves
from quadcore.builders import grid_network
from quadcore.network.overlap import OverlapIndex
from quadcore.surface import Surface

ROOT = Path(__file__).resolve().parents[1]
BUNNY = ROOT / "tests" / "data" / "stanford-bunny.obj"
#: A front view of the bunny that every ray of the grid hits.
GRID = dict(center=[-0.01, 0.078, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.088, height=0.068)


def subdivided_bunny(triangles: int) -> Path:
    """The bunny decimated to ``triangles / 64`` and Loop-subdivided three times, cached in the temporary folder."""
    import pyvista as pv

    path = Path(tempfile.gettempdir()) / f"quadfill-bench-bunny-{triangles}.ply"
    if not path.exists():
        mesh = pv.read(BUNNY).triangulate().clean()
        coarse = mesh.decimate_pro(1.0 - (triangles / 64) / mesh.n_cells, preserve_topology=True)
        coarse.subdivide(3, "loop").save(path)
    return path


class Timers:
    """Seconds spent in named functions of the network module (wrapped in place while active)."""

    PHASES = ("trace_path", "patch_region", "embed_in_region", "embed_patch", "overlaps")
    SURFACE = ("closest_points", "ray_pick", "_ensure_vertex_tree")

    def __init__(self, surface):
        self.surface = surface
        self.seconds = defaultdict(float)
        self.calls = defaultdict(int)
        self._saved = {}

    def _wrap(self, owner, name, label):
        original = getattr(owner, name)
        self._saved[(owner, name)] = original

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds[label] += time.perf_counter() - start
                self.calls[label] += 1

        setattr(owner, name, timed)

    def __enter__(self):
        for name in self.PHASES:
            if name == "overlaps":  # the check for patches lying over one another, after every update
                self._wrap(OverlapIndex, "refresh", name)
            else:
                self._wrap(quadcore.side_curves if name == "trace_path" else quadcore.mesher, name, name)
        # The surface's own queries and structures (closest points, ray
        # picks, the vertex tree), built on first use inside these phases.
        for name in self.SURFACE:
            self._wrap(self.surface, name, "surface")
        self.cpu = time.process_time()
        return self

    def __exit__(self, *exc):
        self.cpu = time.process_time() - self.cpu
        for (owner, name), original in self._saved.items():
            if owner is self.surface:
                delattr(owner, name)
            else:
                setattr(owner, name, original)

    def line(self, total: float) -> str:
        queries = self.seconds["surface"]
        parts = [f"{name} {self.seconds[name] * 1e3:.0f} ms ({self.calls[name]})" for name in self.PHASES
                 if self.calls[name]]
        return (f"{total * 1e3:.0f} ms ({self.cpu * 1e3:.0f} ms of CPU): " + ", ".join(parts)
                + f"; the surface's queries and structures inside these {queries * 1e3:.0f} ms "
                f"({self.calls['surface']} calls); ours {(total - queries) * 1e3:.0f} ms")


#: The parts of a corner move timed apart by :func:`corner_move_parts`: (label, owner's dotted name, attribute).
MOVE_PARTS = (
    ("tracing", "quadcore.network.side_curves", "trace_path"),
    ("edge paths", "quadcore.network.curves", "_edge_path"),
    ("their Dijkstra (compiled)", "quadcore.network.curves", "_edge_search"),
    ("geodesic pieces", "quadcore.network.curves", "_geodesic_in_piece"),
    ("potpourri3d's solver made", "potpourri3d.EdgeFlipGeodesicSolver", "__init__"),
    ("its path", "potpourri3d.EdgeFlipGeodesicSolver", "find_geodesic_path"),
    ("its solver freed", "potpourri3d.EdgeFlipGeodesicSolver", "__del__"),
    ("regions", "quadcore.network.mesher", "patch_region"),
    ("loops", "quadcore.network.region", "_Loop"),
    ("bands cut", "quadcore.network.region", "_cut_band"),
    ("inside walks", "quadcore.network.region", "_inside_faces"),
    ("mean-value maps", "quadcore.network.region", "_mean_value_map"),
    ("reverse Cuthill-McKee", "scipy.sparse.csgraph", "reverse_cuthill_mckee"),
    ("LAPACK's band LU", "scipy.linalg.lapack", "dgbsv"),
    ("embedding", "quadcore.network.mesher", "embed_in_region"),
    ("overlaps", "quadcore.network.overlap.OverlapIndex", "refresh"),
)
#: The parts of :data:`MOVE_PARTS` that are the libraries' work, not ours (none holds another).
LIBRARY_PARTS = ("potpourri3d's solver made", "its path", "its solver freed", "reverse Cuthill-McKee",
                 "LAPACK's band LU")


def _free_solver(solver) -> None:
    """Drop a potpourri3d solver's bound C++ manager (its mesh and flip network): where freeing it can be
    timed (the class has no ``__del__`` of its own; this one is put on it while a move is timed)."""
    solver.__dict__.pop("bound_solver", None)


def _owner(dotted: str):
    """The module, or the class in a module, that a dotted name names."""
    import importlib

    try:
        return importlib.import_module(dotted)
    except ImportError:
        module, _, name = dotted.rpartition(".")
        return getattr(importlib.import_module(module), name)


def corner_move_parts(surface, network, corner, offsets, repeats: int = 12) -> str:
    """One corner's move, ``repeats`` times between its place and ``offsets`` away: the best CPU time of a step
    and the median CPU time of each part (inclusive: a part's figure holds the parts listed after it within it,
    up to the next part at its level: tracing holds edge paths to its path, regions hold loops to the band LU)."""
    spent = defaultdict(float)
    saved = []
    for label, path, name in MOVE_PARTS:
        owner = _owner(path)
        original = getattr(owner, name, None)
        saved.append((owner, name, original))
        if original is None:  # a destructor the class lacks: one that frees what it holds, timed
            original = _free_solver

        # CPU time, which waiting for the shared cores does not blur.
        def wrapper(*args, _original=original, _label=label, **kwargs):
            start = time.process_time()
            try:
                return _original(*args, **kwargs)
            finally:
                spent[_label] += time.process_time() - start

        setattr(owner, name, wrapper)
    home = network.corner(corner).position.copy()
    steps = []
    try:
        for k in range(repeats):
            spent.clear()
            target = surface.project((home + offsets * (k % 2 == 0))[None])[0][0]
            cpu = time.process_time()
            network.move_corner(corner, target)
            network.update()
            steps.append((time.process_time() - cpu, dict(spent)))
    finally:
        for owner, name, original in reversed(saved):
            if original is None:
                delattr(owner, name)
            else:
                setattr(owner, name, original)
    best = min(cpu for cpu, _ in steps)
    parts = ", ".join(f"{label} {np.median([s.get(label, 0.0) for _, s in steps]) * 1e3:.1f}"
                      for label, _, _ in MOVE_PARTS)
    # Issue 11's target is on our work: each step less what the libraries spent in it.
    ours = [cpu - sum(s.get(label, 0.0) for label in LIBRARY_PARTS) for cpu, s in steps]
    return (f"best step {best * 1e3:.1f} ms of CPU; medians in ms: {parts}; our work (a step less the "
            f"libraries' parts: {', '.join(LIBRARY_PARTS)}) best {min(ours) * 1e3:.1f} ms, median "
            f"{np.median(ours) * 1e3:.1f} ms")


def timed(surface, function):
    with Timers(surface) as timers:
        start = time.perf_counter()
        function()
        total = time.perf_counter() - start
    return timers, total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triangles", type=int, default=2_000_000)
    parser.add_argument("--columns", type=int, default=15)
    parser.add_argument("--rows", type=int, default=10)
    parser.add_argument("--count", type=int, default=None, help="edges per side (default: from the edge length)")
    parser.add_argument("--edge", type=float, default=0.00117, help="target edge length for default counts")
    options = parser.parse_args()

    path = subdivided_bunny(options.triangles)
    start = time.perf_counter()
    surface = Surface.load(path)
    print(f"surface: {surface.n_triangles} triangles, loaded in {time.perf_counter() - start:.2f} s")
    start = time.perf_counter()
    surface.closest_points(surface.points[:1])
    surface.ray_pick(surface.points[:1] + [0.0, 0.0, 1.0], [0.0, 0.0, -1.0])
    surface.nearest_vertices(surface.points[:1])
    print(f"surface structures (closest points, ray picks, vertex tree) built in {time.perf_counter() - start:.2f} s")

    holder = {}

    def build():
        holder["network"] = grid_network(surface, columns=options.columns, rows=options.rows, count=options.count,
                                         target_edge_length=options.edge, **GRID)

    timers, total = timed(surface, build)
    network = holder["network"]
    print(f"build, {len(network.sides)} sides and {len(network.patches)} patches (corners, side curves): "
          + timers.line(total))
    timers, total = timed(surface, network.update)
    print(f"first meshing, {network.predicted_face_count()} quads: " + timers.line(total))
    problems = network.problems()
    print(f"patches listed by problems(): {len(problems)}; folded quads {network.welded_mesh().n_folded}")

    shared = [s for s in network.sides if len(network.side_patches(s)) == 2]
    middle = shared[len(shared) // 2]
    count = network.side(middle).count
    steps = []
    for k in range(10):
        def step():
            network.set_count(middle, count + 2 * ((k + 1) % 2))
            network.update()
        steps.append(timed(surface, step))
    best = min(steps, key=lambda item: item[1])
    print(f"one count step (2 patches, {sum(network.patch_mesh(p).n_faces for p in network.side_patches(middle))} "
          f"quads), best of 10: " + best[0].line(best[1]))

    # A corner in the middle of the grid, dragged along the surface by a tenth of a patch and back.
    corner = max(network.corners, key=lambda c: len(network.corner_sides(c)) * 1000
                 - abs(c - len(network.corners) // 2))
    home = network.corner(corner).position.copy()
    width = GRID["width"] / options.columns
    drags = []
    for k in range(6):
        offset = np.array([1.0, 0.5, 0.0]) * width * 0.1 * (1 if k % 2 == 0 else 0)

        def drag():
            network.move_corner(corner, surface.project((home + offset)[None])[0][0])
            network.update()
        drags.append(timed(surface, drag))
    best = min(drags, key=lambda item: item[1])
    patches = {p for s in network.corner_sides(corner) for p in network.side_patches(s)}
    print(f"one corner drag step ({len(network.corner_sides(corner))} sides traced, {len(patches)} patches cut "
          f"and embedded, {sum(network.patch_mesh(p).n_faces for p in patches)} quads), best of 6: "
          + best[0].line(best[1]))
    print("the same corner's move in parts (best of 12 steps with the parts timed; each part's median): "
          + corner_move_parts(surface, network, corner, np.array([1.0, 0.5, 0.0]) * width * 0.1))


if __name__ == "__main__":
    main()
