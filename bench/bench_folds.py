"""Folded quads on grid networks with lopsided counts, on the project's real meshes (prints figures; asserts nothing).

Run: .venv/bin/python bench/bench_folds.py

For every mesh and every count scheme, a grid network is built as the tests
build theirs (tests/network/conftest.py), its sides set by direction
(across, up, diagonal), any odd patch fixed with the minimal parity fix, and
the welded mesh's folded quads (scaled Jacobian <= 0 against the surface
normal) and the smallest scaled Jacobian are printed, with how many patches
problems() lists.  The last line drags a corner of the demo session past its
neighbour, where the sides cross and no fold-free fill exists.

Each folded quad is then put in one of three kinds:

* pinned by the boundary: it folds at a corner whose three vertices are all
  on the patch's boundary (a side vertex of valence 2, where the layout
  puts two edges of one quad along a side: a 180 degree corner, whose sign
  is rounding and curvature; or a quad of boundary vertices only, as the
  one quad of a 1/1/2 triangle).  No embedding of that layout with those
  boundary points avoids it;
* of those, avoidable by the layout: another fill of the same counts
  (``quadcore.alternatives``) has no side vertex of valence 2;
* the rest: the embedding's.

A second figure re-embeds every patch whose layout has a side vertex of
valence 2 with the first alternative fill that has none (fewest irregular
vertices on the boundary first), through the same region and boundary
points, as ``selection="quality"`` will choose: the folds that remain
"avoidable by the layout" removed.

The fold counts use only public API, so the same script measures an older
checkout (run it with that checkout first on PYTHONPATH, from its folder);
the kinds and the second figure need this checkout's internals and are left
out where those are missing.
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


def flat_side_vertices(quad) -> int:
    """Side vertices (not corners) of a planar patch that only one quad uses: 180 degree corners on a straight side."""
    uses = np.bincount(np.asarray(quad.faces).ravel(), minlength=len(quad.uv))
    corners = set(np.asarray(quad.corners).tolist())
    return sum(1 for v in np.asarray(quad.boundary).tolist() if v not in corners and uses[v] == 1)


def fill_without_flat_vertices(counts):
    """The alternative fill with no side vertex of valence 2 and fewest boundary irregular vertices, or None."""
    import quadcore

    best = None
    for alternative in quadcore.alternatives(list(counts), all_controls=True):
        quad = alternative.build()
        if flat_side_vertices(quad):
            continue
        on_boundary = sum(1 for v in quad.irregular if v.location != "interior")
        if best is None or on_boundary < best[0]:
            best = (on_boundary, quad)
    return None if best is None else best[1]


def kinds(network):
    """Folded quads pinned by the boundary, of those avoidable by another fill, and folded quads with such fills."""
    from quadcore.embed import PatchTopology, embed_in_region, pinned_quads, quad_normals
    from quadcore.region import PatchRegion

    pinned = avoidable = with_fills = 0
    for p in network.patches:
        mesh = network.patch_mesh(p)
        if mesh is None:
            continue
        counts = network.patch_counts(p)
        folded = mesh.folded_faces
        topology = mesh.embedded.topology
        normals = quad_normals(topology, mesh.embedded.triangles, network.surface)
        fixed = pinned_quads(topology, mesh.points, normals)[folded]
        better = fill_without_flat_vertices(counts) if flat_side_vertices(mesh.quad) else None
        pinned += int(fixed.sum())
        if better is not None:
            avoidable += int(fixed.sum())
        region = network.mesher.region(network.patch(p))
        if better is None or not isinstance(region, PatchRegion):
            with_fills += len(folded)
            continue
        patch = network.patch(p)
        points, triangles = [], []
        for s, forward in zip(patch.sides, patch.forward):
            side_points, side_triangles = network.mesher.side_samples(network.side(s))
            points.append(side_points if forward else side_points[::-1])
            triangles.append(side_triangles if forward else side_triangles[::-1])
        embedded = embed_in_region(PatchTopology(better), points, triangles, region, network.surface,
                                   rounds=network.smoothing_rounds)
        with_fills += len(embedded.folded_faces)
    return pinned, avoidable, with_fills


def main() -> None:
    totals = [0, 0, 0, 0, 0]
    for name, (file, grid) in GRIDS.items():
        surface = Surface.load(MESHES / file)
        for label, triangles, across, up, diagonal in SCHEMES:
            network = lopsided(surface, grid, triangles, across, up, diagonal)
            folded, faces, worst, problems, seconds = summary(network)
            totals[0] += folded
            totals[1] += faces
            line = (f"{name:8s} {label:18s} {len(network.patches):3d} patches {faces:5d} quads: "
                    f"{folded:3d} folded, min scaled Jacobian {worst:+.3f}, {problems} listed by problems(), "
                    f"meshed in {seconds * 1e3:.0f} ms")
            try:
                pinned, avoidable, with_fills = kinds(network)
            except (ImportError, AttributeError):
                pass
            else:
                totals[2] += pinned
                totals[3] += avoidable
                totals[4] += with_fills
                if folded:
                    line += (f"; pinned by the boundary {pinned} (avoidable by the layout {avoidable}), "
                             f"with fills free of flat side vertices {with_fills} folded")
            print(line)
    print(f"all grids: {totals[0]} folded quads of {totals[1]}")
    if totals[2] or totals[4]:
        print(f"  pinned by the boundary {totals[2]} (avoidable by the layout {totals[3]}), the embedding's "
              f"{totals[0] - totals[2]}; with fills free of flat side vertices where one exists: {totals[4]} folded")

    from quadcore.session import load_session

    network = load_session(ROOT / "assets" / "demo_session.json")
    point, _ = network.surface.project(np.array([[-0.2, -1.0, -0.2]]))
    network.move_corner(1, point[0])
    folded, faces, worst, problems, _ = summary(network)
    print(f"demo, corner 1 dragged past corner 2 (its sides cross): {folded} folded of {faces}, "
          f"min scaled Jacobian {worst:+.3f}, {problems} listed by problems()")


if __name__ == "__main__":
    main()
