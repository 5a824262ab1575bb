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

For the patches filled by a single quad (1/1/2 triangles), it then prints
what their boundary forces: the quad's interior angle at the middle of the
2-edge side, about the normal the quad is scored against and about that
vertex's own surface normal (above 180 degrees: folded), and how a fill the
library does not have, a ring of four quads round a fifth, embeds through
the same region and boundary points.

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


def side_samples(network, p):
    """The patch's boundary points and their surface triangles, side by side in the patch's order."""
    patch = network.patch(p)
    points, triangles = [], []
    for s, forward in zip(patch.sides, patch.forward):
        side_points, side_triangles = network.mesher.side_samples(network.side(s))
        points.append(side_points if forward else side_points[::-1])
        triangles.append(side_triangles if forward else side_triangles[::-1])
    return points, triangles


def ring_fill(quad):
    """A fill of the same sides with a ring of quads round the lone quad's shrunk copy (not a pattern of the paper).

    Every boundary vertex then has valence 3: the middle of the 2-edge side
    gets two corners of about 90 degrees instead of one of 180.
    """
    from types import SimpleNamespace

    uv = np.asarray(quad.uv, dtype=float)
    boundary = np.asarray(quad.boundary)
    n = len(uv)
    inner = uv.mean(axis=0) + 0.5 * (uv[boundary] - uv.mean(axis=0))
    ring = [[boundary[i], boundary[(i + 1) % 4], n + (i + 1) % 4, n + i] for i in range(4)]
    return SimpleNamespace(faces=np.array(ring + [[n, n + 1, n + 2, n + 3]]), uv=np.vstack([uv, inner]),
                           boundary=boundary, corners=np.asarray(quad.corners))


def lone_quads(network):
    """For every patch filled by one quad: its corner at the middle of its 2-edge side, and the ring fill's result.

    Returns (interior angle there in degrees about the normal the quad is
    scored against, the same about that vertex's own surface normal,
    whether the quad folds, folded quads and smallest scaled Jacobian of
    the ring fill embedded through the same region and boundary points).
    """
    from quadcore.embed import EmbeddingPrecompute, embed_in_region, quad_normals
    from quadcore.region import PatchRegion

    found = []
    for p in network.patches:
        mesh = network.patch_mesh(p)
        if mesh is None or mesh.n_faces != 1:
            continue
        topology = mesh.embedded.topology
        corners = set(np.asarray(topology.patch.corners).tolist())
        face = topology.faces[0].tolist()
        k = next(i for i, v in enumerate(face) if v not in corners)
        at, following, preceding = (mesh.points[face[i % 4]] for i in (k, k + 1, k - 1))
        u, w = following - at, preceding - at
        angles = []
        for normal in (quad_normals(topology, mesh.embedded.triangles, network.surface)[0],
                       network.surface.face_normals[mesh.embedded.triangles[face[k]]]):
            angles.append(np.degrees(np.arctan2(np.cross(u, w) @ normal, u @ w)) % 360.0)
        region = network.mesher.region(network.patch(p))
        ring = None
        if isinstance(region, PatchRegion):
            points, triangles = side_samples(network, p)
            embedded = embed_in_region(EmbeddingPrecompute(ring_fill(topology.patch)), points, triangles, region,
                                       network.surface, rounds=network.smoothing_rounds)
            ring = (len(embedded.folded_faces), embedded.min_scaled_jacobian)
        found.append((angles[0], angles[1], bool(mesh.n_folded), ring))
    return found


def kinds(network):
    """Folded quads pinned by the boundary, of those avoidable by another fill, and folded quads with such fills."""
    from quadcore.embed import EmbeddingPrecompute, embed_in_region, pinned_quads, quad_normals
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
        points, triangles = side_samples(network, p)
        embedded = embed_in_region(EmbeddingPrecompute(better), points, triangles, region, network.surface,
                                   rounds=network.smoothing_rounds)
        with_fills += len(embedded.folded_faces)
    return pinned, avoidable, with_fills


def main() -> None:
    totals = [0, 0, 0, 0, 0]
    lone = {}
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
                lone[name] = lone.get(name, []) + lone_quads(network)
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

    if any(lone.values()):
        print("patches of one quad (1/1/2 triangles: the only fill the library has), its corner at the middle of "
              "the 2-edge side, an interior angle the boundary points alone decide (above 180 degrees: folded):")
        for name, found in lone.items():
            folded = [f for f in found if f[2]]
            scored = [f[0] for f in found]
            own = [f[1] for f in found]
            rings = [f[3] for f in found if f[3] is not None]
            line = (f"  {name:8s} {len(found)} patches, {len(folded)} folded: {min(scored):.1f} to {max(scored):.1f} "
                    f"degrees about the normal the quad is scored against, {min(own):.1f} to {max(own):.1f} about "
                    f"that vertex's own surface normal (folded by that one: {sum(a > 180 for a in own)})")
            if rings:
                line += (f"; a ring of 4 quads round a fifth (valence 3 all round, not a pattern of the paper) "
                         f"through the same boundary: {sum(r[0] for r in rings)} folded of {5 * len(rings)}, "
                         f"min scaled Jacobian {min(r[1] for r in rings):+.3f}")
            print(line)

    from quadcore.session import load_session

    network = load_session(ROOT / "assets" / "demo_session.json")
    point, _ = network.surface.project(np.array([[-0.2, -1.0, -0.2]]))
    network.move_corner(1, point[0])
    folded, faces, worst, problems, _ = summary(network)
    print(f"demo, corner 1 dragged past corner 2 (its sides cross): {folded} folded of {faces}, "
          f"min scaled Jacobian {worst:+.3f}, {problems} listed by problems()")


if __name__ == "__main__":
    main()
