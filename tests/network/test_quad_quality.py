"""The scaled Jacobian that every fold report rests on, checked on quads whose angles are known."""

import numpy as np

from quadcore.network.embed import scaled_jacobians

UP = np.array([[0.0, 0.0, 1.0]])


def _quad(*corners):
    return np.array(corners, dtype=float), np.array([[0, 1, 2, 3]])


def test_a_square_scores_one_and_a_rhombus_the_sine_of_its_sharpest_angle():
    points, faces = _quad((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0))
    np.testing.assert_allclose(scaled_jacobians(points, faces, UP), [1.0])
    angle = np.radians(50)
    points, faces = _quad((0, 0, 0), (1, 0, 0), (1 + np.cos(angle), np.sin(angle), 0), (np.cos(angle), np.sin(angle), 0))
    np.testing.assert_allclose(scaled_jacobians(points, faces, UP), [np.sin(angle)])


def test_a_quad_turned_against_the_surface_or_folded_scores_negative():
    points, faces = _quad((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0))
    np.testing.assert_allclose(scaled_jacobians(points, faces, -UP), [-1.0])
    # A bow tie: two corners swapped.
    points, faces = _quad((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0))
    assert scaled_jacobians(points, faces, UP)[0] < 0


def test_a_quad_with_an_edge_of_no_length_counts_as_folded():
    points, faces = _quad((0, 0, 0), (1, 0, 0), (1, 0, 0), (0, 1, 0))
    assert scaled_jacobians(points, faces, UP)[0] == -1.0


def test_many_quads_score_as_their_corners_measured_one_by_one():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(400, 3))
    faces = rng.integers(0, 400, size=(100, 4))
    normals = rng.normal(size=(100, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    expected = []
    for quad, normal in zip(faces, normals):
        sines = []
        for k in range(4):
            here, ahead, behind = points[quad[k]], points[quad[(k + 1) % 4]], points[quad[(k - 1) % 4]]
            a, b = ahead - here, behind - here
            sines.append(np.cross(a, b) @ normal / (np.linalg.norm(a) * np.linalg.norm(b)))
        expected.append(min(sines))
    np.testing.assert_allclose(scaled_jacobians(points, faces, normals), expected, atol=1e-12)
