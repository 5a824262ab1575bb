"""The network stays visible over a scan: noise and inward-wound triangles do not hide it."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv


def noisy_ellipsoid(inward: bool, sigma: float = 0.006) -> "quadcore.Surface":  # noqa: F821
    """An ellipsoid with scan-like noise along its normals (sigma 0.006 is 0.2% of its diagonal)."""
    from quadcore import Surface

    mesh = pv.ParametricEllipsoid(1.2, 0.7, 0.8, u_res=90, v_res=60).triangulate().clean()
    # pyvista's ellipsoid is wound inwards, as many exported scans are.
    normals = -mesh.compute_normals(auto_orient_normals=False, consistent_normals=False).point_data["Normals"]
    rng = np.random.default_rng(7)
    points = mesh.points + normals * rng.normal(0.0, sigma, (mesh.n_points, 1))
    triangles = mesh.faces.reshape(-1, 4)[:, 1:]
    if not inward:
        triangles = triangles[:, ::-1]
    return Surface(points, triangles)


def render_grid(surface):
    """Render a 2 x 2 grid on the front (-y) of the surface as ``quadfill render`` does."""
    from app import scene
    from app.viewport import Viewport
    from quadcore.network.builders import grid_network

    network = grid_network(surface, center=[0.0, 0.0, 0.0], view=[0, 1, 0], up=[0, 0, 1],
                           width=1.0, height=0.6, columns=2, rows=2)
    plotter = pv.Plotter(off_screen=True, window_size=[640, 480])
    viewport = Viewport(plotter)
    viewport.set_surface(surface)
    scene.show_network(viewport, network)
    scene.home_view(viewport, network)
    image = plotter.screenshot(return_img=True)
    return network, viewport, plotter, image


def pixels_at(viewport, image, points, reach: int = 0) -> np.ndarray:
    """The RGB pixels (int) around where these world points are drawn, (n, (2 reach + 1)^2, 3)."""
    xy = viewport.world_to_display(points)[:, :2]
    steps = np.arange(-reach, reach + 1)
    cols = np.round(xy[:, 0]).astype(int)[:, None, None] + steps[None, None, :]
    rows = image.shape[0] - 1 - np.round(xy[:, 1]).astype(int)[:, None, None] + steps[None, :, None]
    cols = np.clip(cols, 0, image.shape[1] - 1)
    rows = np.clip(rows, 0, image.shape[0] - 1)
    return image[rows, cols].reshape(len(points), -1, 3).astype(int)


def blue_over_red(pixels: np.ndarray) -> np.ndarray:
    """How much bluer than red each pixel is: the grey surface about 0, lit quads about 50, sides over 100."""
    return pixels[..., 2] - pixels[..., 0]


@pytest.mark.parametrize("inward, sigma", [(False, 0.012), (True, 0.006)], ids=["rough", "inward-wound"])
def test_quads_and_sides_show_over_a_noisy_scan(inward, sigma):
    # Rough: noise of 0.4% of the diagonal, whose bumps rose through a fixed lift. Inward-wound:
    # normals into the model, along which everything was lifted into it and the camera looked from behind.
    network, viewport, plotter, image = render_grid(noisy_ellipsoid(inward, sigma))
    try:
        assert len(network.patches) == 4
        for patch in network.patches:
            mesh = network.patch_mesh(patch)
            assert mesh is not None
            # Points inside every quad, a quarter of the way in from each corner and the centre.
            corners = mesh.points[mesh.faces]
            centre = corners.mean(axis=1, keepdims=True)
            inside = np.concatenate([centre[:, 0], (0.5 * corners + 0.5 * centre).reshape(-1, 3)])
            shown = (blue_over_red(pixels_at(viewport, image, inside))[:, 0] > 25).mean()
            assert shown > 0.95, f"patch {patch}: only {shown:.0%} of its quads' area shows the quad colour"
        for side in network.sides:
            curve = network.side(side).curve
            ends = 0.1 * len(curve)  # the corners' marks cover the ends
            middle = curve[int(ends): len(curve) - int(ends)]
            # The side is drawn off the surface, so within a few pixels of where its curve projects.
            near = blue_over_red(pixels_at(viewport, image, 0.5 * (middle[1:] + middle[:-1]), reach=5))
            shown = (near.max(axis=1) > 90).mean()
            assert shown > 0.9, f"side {side}: only {shown:.0%} of its curve is drawn"
    finally:
        plotter.close()
