"""Generate the demo surface shipped in ``assets/``.

The demo surface is a smooth, slightly lumpy pebble: an icosphere (uniform
triangles, no poles, so picking and projection behave the same everywhere)
stretched into an ellipsoid and displaced along its normals by a few low
frequency bumps. It is closed, manifold and small (20 480 triangles), so it
loads instantly and keeps the test suite fast, yet curved enough that the
quads visibly have to follow the surface.

Run ``python assets/make_demo.py`` to rewrite ``assets/demo_surface.ply``;
the output is deterministic, so the file only changes when this script does.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pyvista as pv

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "demo_surface.ply"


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


def main(argv: list[str] | None = None) -> int:
    """Write the demo surface; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--subdivisions", type=int, default=5)
    args = parser.parse_args(argv)
    surf = make_demo_surface(args.subdivisions)
    surf.save(args.output, binary=True)
    print(f"wrote {args.output} ({surf.n_cells} triangles, {surf.n_points} vertices)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
