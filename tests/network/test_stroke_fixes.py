"""Strokes where a tester found them wrong (issue 14): across a crease, overshooting a shallow crossing, sessions.

Strokes are drawn as the editor draws them: points where rays from the
viewer hit the surface, in drawing order, or the very points an editor drag
gave the model.
"""

import numpy as np
import pytest

from quadcore.network import PatchNetwork
from quadcore.surface import Surface

from conftest import check_on_surface_and_facing, check_welded


def _roof() -> Surface:
    """An open sheet of two planes meeting at a sharp ridge along x = 0, facing -y (81 x 65 grid points)."""
    x, z = np.meshgrid(np.linspace(-1, 1, 81), np.linspace(-0.8, 0.8, 65))
    points = np.column_stack([x.ravel(), -0.5 + 0.9 * np.abs(x.ravel()), z.ravel()])
    first = ((np.arange(64)[:, None] * 81) + np.arange(80)[None, :]).ravel()
    a, b, c, d = first, first + 1, first + 82, first + 81
    return Surface(points, np.r_[np.c_[a, b, c], np.c_[a, c, d]])


@pytest.fixture(scope="module")
def roof():
    return _roof()


def _seen_from_front(surface, xz, n=14):
    """Surface points seen from -y at the given (x, z)."""
    xz = np.asarray(xz, dtype=float)
    origins = np.column_stack([xz[:, 0], np.full(len(xz), -5.0), xz[:, 1]])
    hits = surface.ray_pick(origins, np.broadcast_to([0.0, 1.0, 0.0], origins.shape))
    assert hits.hit.all()
    return hits.points


def _line(surface, a, b, n=14):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return _seen_from_front(surface, np.asarray(a) * (1 - t) + np.asarray(b) * t)


#: The 14 points an editor drag across the roof at z = 0 gave the model (a pixel's jitter in z): resampled
#: between them, a point on the ridge's left sheet grazes a mesh edge and its projection back onto the sheet
#: misses.
RIDGE_CROSSING = np.array([
    [-0.5018, -0.0484, 0.0024], [-0.4252, -0.1173, -0.0006], [-0.3435, -0.1908, 0.0032],
    [-0.2705, -0.2566, 0.0002], [-0.1926, -0.3266, -0.0023], [-0.1166, -0.3950, 0.0013],
    [-0.0364, -0.4673, -0.0009], [0.0364, -0.4673, -0.0009], [0.1166, -0.3950, 0.0013],
    [0.1926, -0.3266, -0.0023], [0.2705, -0.2566, 0.0002], [0.3435, -0.1908, 0.0032],
    [0.4252, -0.1173, -0.0006], [0.5018, -0.0484, 0.0024]])


def _no_two_corners_at_one_point(network):
    positions = np.array([network.corner(c).position for c in network.corners])
    gaps = np.linalg.norm(positions[:, None] - positions[None], axis=2) + np.eye(len(positions))
    assert gaps.min() > 1e-3 * network.surface.diagonal, "two corners at one point"


def test_a_stroke_across_a_crease_alone_is_one_side_between_its_ends(roof):
    network = PatchNetwork(roof)
    plan = network.plan_stroke(RIDGE_CROSSING)
    # The stroke on the surface runs one way: it never steps back along x.
    assert (np.diff(plan.through[:, 0]) > 0).all()
    change = network.add_stroke(plan)
    assert len(network.corners) == 2 and len(network.sides) == 1 and not change.patches_added


def test_a_grid_of_strokes_over_a_ridge_makes_corners_only_at_crossings_and_four_rectangles(roof):
    network = PatchNetwork(roof)
    for z in (-0.3, 0.3):
        network.add_stroke(_line(roof, (-0.5, z), (0.5, z)))
    network.add_stroke(RIDGE_CROSSING)
    for x in (-0.35, 0.0, 0.35):  # the middle one along the ridge
        network.add_stroke(_line(roof, (x, -0.45), (x, 0.45)))
    crossings = [c for c in network.corners if len(network.corner_sides(c)) == 4]
    assert len(crossings) == 9
    assert len(network.corners) == 9 + 12  # and the strokes' open ends
    for c in crossings:
        x, _, z = network.corner(c).position
        assert min(abs(x - v) for v in (-0.35, 0.0, 0.35)) < 0.02 and min(abs(z - v) for v in (-0.3, 0.0, 0.3)) < 0.02
    _no_two_corners_at_one_point(network)
    assert sorted(network.patch(p).n_sides for p in network.patches) == [4, 4, 4, 4]
    network.update()
    for p in network.patches:
        check_on_surface_and_facing(network, p)
    check_welded(network)


def test_a_stroke_doubling_back_a_little_round_a_tiny_loop_makes_no_corner_and_no_patch(roof):
    network = PatchNetwork(roof)
    # Across the left sheet, back 0.03 (under one target edge length) and on across its own way: a loop
    # some 0.08 round, which smoothing shrinks further.
    legs = [(-0.5, 0.0), (-0.2, 0.0), (-0.23, 0.02), (-0.21, -0.01), (0.5, -0.01)]
    xz = np.concatenate([np.linspace(a, b, 30, endpoint=False) for a, b in zip(legs, legs[1:])] + [legs[-1:]])
    network.add_stroke(_seen_from_front(roof, xz))
    assert len(network.corners) == 2 and len(network.sides) == 1 and not network.patches
