"""Generate the demo surface shipped in ``assets/``.

The demo surface is a smooth, slightly lumpy pebble: an icosphere (uniform
triangles, no poles, so picking and projection behave the same everywhere)
stretched into an ellipsoid and displaced along its normals by a few low
frequency bumps. It is closed, manifold and small (20 480 triangles), so it
loads instantly and keeps the test suite fast, yet curved enough that the
quads visibly have to follow the surface.

The demo session (``assets/demo_session.json``) puts a band of five
rectangular patches across the front of the pebble, three triangles above
it, a pentagon and a hexagon below it and a two-sided patch at its right end
(over the band's last vertical and a side drawn beside it), so every shape
is there, with side counts chosen so that between them they use every
pattern family of the paper: rect-0 (the plain grid) to rect-4 and tri-1 to
tri-3. Neighbouring patches share their sides (the rectangles their
verticals, the pentagon and the hexagon a rectangle's bottom, the two-sided
patch the band's end), so each count there serves two patches, as in real
use.

Run ``python assets/make_demo.py`` to rewrite both files; the output is
deterministic, so the files only change when this script does.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pyvista as pv

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "demo_surface.ply"
DEFAULT_SESSION = HERE / "demo_session.json"

#: x positions of the band's vertical sides and z of its bottom and top rows.
BAND_X = (-1.05, -0.75, -0.4, 0.0, 0.7, 1.05)
BAND_Z = (-0.2, 0.15)
#: (bottom, top) count of each band rectangle and the count of each vertical.
BAND_COUNTS = ((3, 3), (4, 3), (6, 3), (11, 3), (3, 4))
VERTICAL_COUNTS = (3, 3, 4, 3, 3, 12)
#: Triangles above rectangles 1-3: counts of the (left, right) sides running
#: up to their apex; the third side is the rectangle's top.
TRIANGLE_COUNTS = {1: (3, 4), 2: (3, 8), 3: (4, 9)}
APEX_Z = 0.45
#: Below rectangles 1 and 3: the (x, z) of the corners a pentagon and a hexagon add under the
#: rectangle's bottom side (from its right end round to its left), and the counts of their sides
#: after the shared one, in the same order.
BELOW = {1: ([(-0.33, -0.45), (-0.575, -0.64), (-0.82, -0.45)], (3, 3, 3, 3)),
         3: ([(0.82, -0.42), (0.58, -0.63), (0.12, -0.63), (-0.12, -0.42)], (4, 3, 5, 3, 4))}
#: The point the two-sided patch's drawn side passes through, right of the band, and its count.
LENS_THROUGH, LENS_COUNT = (1.3, -0.02), 6
#: What the counts above must give, checked when the session is written.
EXPECTED_PATTERNS = ("rect-0", "rect-1", "rect-2", "rect-3", "rect-4", "tri-1", "tri-2", "tri-3", "pent-0", "hex-2",
                     "digon-0")


def make_demo_surface(subdivisions: int = 5) -> pv.PolyData:
    """Build the demo pebble.

    Parameters
    ----------
    subdivisions : int, optional
        Icosphere subdivision level; ``5`` gives 20 480 triangles.

    Returns
    -------
    pyvista.PolyData
        A closed triangle surface about 3 x 2 x 1.6 units, centred on the
        origin, with point normals.
    """
    sphere = pv.Icosphere(radius=1.0, nsub=subdivisions)
    p = np.asarray(sphere.points, dtype=float)
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    x, y, z = p.T
    # Low-frequency bumps (spherical-harmonic-like products) give the pebble
    # character without creating folds: their amplitude is small against the
    # radius, so the displaced surface stays star-shaped and manifold.
    bump = 0.10 * np.sin(3.0 * x + 1.0) * np.cos(2.0 * y) + 0.06 * np.cos(4.0 * z + 0.5 * x)
    r = 1.0 + bump
    pts = p * r[:, None] * np.array([1.5, 1.0, 0.8])
    surf = pv.PolyData(pts, sphere.faces)
    return surf.compute_normals(cell_normals=False, auto_orient_normals=True)


def make_demo_network(surface_path: Path):
    """Build the demo patch network on the surface stored at ``surface_path``.

    Returns
    -------
    quadcore.network.PatchNetwork
        Eleven patches of every shape, using every pattern family of the paper (see the module
        docstring).

    Raises
    ------
    RuntimeError
        If the counts no longer give every pattern family (e.g. after a
        change to the selection rules), so a stale demo is never written.
    """
    from quadcore.network import PatchNetwork
    from quadcore.surface import Surface

    surface = Surface.load(surface_path)
    net = PatchNetwork(surface, selection="paper")  # the demo shows every pattern of the paper's rule

    def front_point(x: float, z: float) -> np.ndarray:
        # Shoot a ray from in front (-y) as a click in a front view would;
        # the tiny offset keeps the ray off mesh vertices and edges.
        hit = surface.ray_pick(np.array([x + 1e-4, -3.0, z + 1.3e-4]), np.array([0.0, 1.0, 0.0]))
        if not hit.hit[0]:
            raise RuntimeError(f"the demo layout misses the surface at x={x}, z={z}")
        return hit.points[0]

    def on_front(x: float, z: float) -> int:
        return net.add_corner(front_point(x, z))

    bottom = [on_front(x, BAND_Z[0]) for x in BAND_X]
    top = [on_front(x, BAND_Z[1]) for x in BAND_X]
    verticals = [net.add_side(b, t) for b, t in zip(bottom, top)]
    counts = {}
    for i, (nb, nt) in enumerate(BAND_COUNTS):
        b = net.add_side(bottom[i], bottom[i + 1])
        t = net.add_side(top[i + 1], top[i])
        net.add_patch([b, verticals[i + 1], t, verticals[i]], make_even=False)
        counts.update({b: nb, t: nt})
        if i in TRIANGLE_COUNTS:
            apex = on_front(0.5 * (BAND_X[i] + BAND_X[i + 1]), APEX_Z)
            left = net.add_side(top[i], apex)
            right = net.add_side(top[i + 1], apex)
            net.add_patch([t, right, left], make_even=False)
            counts.update({left: TRIANGLE_COUNTS[i][0], right: TRIANGLE_COUNTS[i][1]})
    for i, (xz, side_counts) in BELOW.items():
        # Made last, so the band's and the triangles' ids stay as they were.
        loop = [bottom[i], bottom[i + 1]] + [on_front(x, z) for x, z in xz]
        (band_bottom,) = set(net.corner_sides(bottom[i])) & set(net.corner_sides(bottom[i + 1]))
        sides = [band_bottom] + [net.add_side(a, b) for a, b in zip(loop[1:], loop[2:] + loop[:1])]
        net.add_patch(sides, make_even=False)
        counts.update(dict(zip(sides[1:], side_counts)))
    drawn = net.add_side(bottom[-1], top[-1], LENS_COUNT, curve=[front_point(*LENS_THROUGH)])
    net.add_patch([verticals[-1], drawn], make_even=False)
    counts.update(dict(zip(verticals, VERTICAL_COUNTS)))
    net.set_counts(counts)
    problems = net.problems()
    patterns = sorted(net.patch_mesh(p).pattern for p in net.patches if p not in problems)
    if problems or patterns != sorted(EXPECTED_PATTERNS):
        raise RuntimeError(f"the demo counts no longer give every pattern: {patterns}, problems {problems}")
    return net


def main(argv: list[str] | None = None) -> int:
    """Write the demo surface and session; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--session", type=Path, default=DEFAULT_SESSION)
    parser.add_argument("--subdivisions", type=int, default=5)
    args = parser.parse_args(argv)
    surf = make_demo_surface(args.subdivisions)
    surf.save(args.output, binary=True)
    print(f"wrote {args.output} ({surf.n_cells} triangles, {surf.n_points} vertices)")
    from quadcore.session import save_session

    net = make_demo_network(args.output)
    save_session(net, args.session)
    print(f"wrote {args.session} ({len(net.patches)} patches, {net.predicted_face_count()} quads)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
