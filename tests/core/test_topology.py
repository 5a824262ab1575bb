"""The mesh checker every patch test relies on: it must accept a good disk and name each fault."""

import numpy as np
import pytest

from quadcore.topology import inspect_quad_mesh, vertex_valences


def grid(rows: int, columns: int) -> np.ndarray:
    ids = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    return np.stack((ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]), axis=-1).reshape(-1, 4)


def test_a_grid_is_a_valid_disk_with_its_counts_and_one_boundary_loop():
    report = inspect_quad_mesh(grid(2, 3))
    assert report.is_valid_disk, report.problems
    assert (report.n_vertices, report.n_faces, report.n_edges, report.euler_characteristic) == (12, 6, 17, 1)
    assert len(report.boundary_loops) == 1 and sorted(report.boundary_loops[0]) == [0, 1, 2, 3, 4, 7, 8, 9, 10, 11]


def test_valences_of_a_grid():
    valence = vertex_valences(grid(2, 2))
    assert valence.tolist() == [2, 3, 2, 3, 4, 3, 2, 3, 2]


@pytest.mark.parametrize(
    "faces, n_vertices, words",
    [
        (np.vstack((grid(1, 2)[:1], grid(1, 2)[1:, ::-1])), None, "not consistently oriented"),
        (np.array([[0, 1, 4, 3], [1, 2, 5, 4], [1, 4, 7, 6]]), None, "non-manifold"),
        (np.array([[0, 1, 2, 3], [4, 5, 6, 7]]), None, "found 2"),
        (grid(1, 1), 5, "1 vertices belong to no face"),
        (np.array([[0, 1, 1, 2]]), None, "repeats a vertex"),
        (grid(1, 1), 3, "must be in 0..2"),
        (np.array([[0, 1, 2]]), None, "must be (F, 4)"),
    ],
    ids=["flipped face", "three faces on an edge", "two pieces", "unused vertex", "repeated vertex", "id out of range", "triangle"],
)
def test_each_fault_is_named(faces, n_vertices, words):
    report = inspect_quad_mesh(faces, n_vertices)
    assert not report.is_valid_disk
    assert any(words in problem for problem in report.problems), report.problems


def test_valences_of_no_faces_and_of_ids_past_the_vertex_count():
    assert vertex_valences(np.empty((0, 4), dtype=np.int64), 5).tolist() == [0] * 5
    # A caller's n_vertices too small must not make two edges share a key.
    assert vertex_valences(grid(2, 2), 4).tolist() == vertex_valences(grid(2, 2)).tolist()
