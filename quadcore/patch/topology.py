"""Topological checks of quad meshes, vectorised: what "a valid patch" means.

Used by the tests and by anything that wants to verify a mesh before
trusting it (a welded network, a file read back).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MeshReport", "inspect_quad_mesh", "vertex_valences", "signed_corner_areas"]


@dataclass(frozen=True)
class MeshReport:
    """Facts about a quad mesh; :attr:`problems` is empty for a valid disk."""

    n_vertices: int
    n_faces: int
    n_edges: int
    euler_characteristic: int
    boundary_loops: list[np.ndarray]
    problems: list[str]

    @property
    def is_valid_disk(self) -> bool:
        return not self.problems


def _half_edges(faces: np.ndarray) -> np.ndarray:
    return np.stack((faces, np.roll(faces, -1, axis=1)), axis=-1).reshape(-1, 2)


def _edge_keys(half: np.ndarray, n: int, directed: bool) -> np.ndarray:
    """One int64 per edge, ``a * n + b`` (``a < b`` unless ``directed``).

    ``np.unique`` of scalars sorts numbers; of ``(M, 2)`` rows it sorts opaque
    byte strings, about ten times slower on a million-quad mesh.
    """
    a, b = half[:, 0].astype(np.int64), half[:, 1].astype(np.int64)
    if not directed:
        a, b = np.minimum(a, b), np.maximum(a, b)
    return a * n + b


def vertex_valences(faces: np.ndarray, n_vertices: int | None = None) -> np.ndarray:
    """Number of distinct edges at each vertex."""
    faces = np.asarray(faces)
    n = int(n_vertices if n_vertices is not None else faces.max() + 1)
    if faces.size == 0:
        return np.zeros(n, dtype=np.int64)
    n = max(n, int(faces.max()) + 1)  # ids past n_vertices still get their own key
    # Sorted, not np.unique: without counts it hashes, ten times slower here on a million quads.
    keys = np.sort(_edge_keys(_half_edges(faces), n, directed=False))
    edges = keys[np.concatenate(([True], keys[1:] != keys[:-1]))]
    return np.bincount(edges // n, minlength=n) + np.bincount(edges % n, minlength=n)


def signed_corner_areas(faces: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Cross product at each corner of each face, ``(F, 4)``; all positive for convex CCW quads."""
    p = uv[faces]
    prev = p - np.roll(p, 1, axis=1)
    nxt = np.roll(p, -1, axis=1) - p
    return prev[..., 0] * nxt[..., 1] - prev[..., 1] * nxt[..., 0]


def inspect_quad_mesh(faces: np.ndarray, n_vertices: int | None = None) -> MeshReport:
    """Check that ``faces`` form a consistently oriented, manifold quad disk.

    Parameters
    ----------
    faces : numpy.ndarray
        ``(F, 4)`` vertex ids.
    n_vertices : int, optional
        Number of vertices; every one must be used by some face.

    Returns
    -------
    MeshReport
    """
    faces = np.asarray(faces)
    problems: list[str] = []
    if faces.ndim != 2 or faces.shape[1] != 4:
        return MeshReport(0, 0, 0, 0, [], [f"faces must be (F, 4), got shape {faces.shape}"])
    n = int(n_vertices if n_vertices is not None else faces.max() + 1)
    if faces.size and (faces.min() < 0 or faces.max() >= n):
        return MeshReport(n, faces.shape[0], 0, 0, [], [f"face vertex ids must be in 0..{n - 1}"])
    if (np.sort(faces, axis=1)[:, 1:] == np.sort(faces, axis=1)[:, :-1]).any():
        problems.append("a face repeats a vertex")
    used = np.bincount(faces.ravel(), minlength=n)
    if (used == 0).any():
        problems.append(f"{int((used == 0).sum())} vertices belong to no face")

    half = _half_edges(faces)
    # Orientation: a directed edge used twice means two faces disagree.
    directed, directed_uses = np.unique(_edge_keys(half, n, directed=True), return_counts=True)
    if (directed_uses > 1).any():
        problems.append("faces are not consistently oriented (a directed edge is used twice)")
    undirected, uses = np.unique(_edge_keys(half, n, directed=False), return_counts=True)
    if (uses > 2).any():
        problems.append("non-manifold: an edge is shared by more than two faces")

    # Boundary half-edges are those whose twin does not exist (a sorted search: np.isin
    # hashes, and is slower than the whole check on a million quads).
    twin = _edge_keys(half[:, ::-1], n, directed=True)
    at = np.minimum(np.searchsorted(directed, twin), directed.size - 1)
    is_boundary = directed[at] != twin
    boundary = half[is_boundary]
    loops: list[np.ndarray] = []
    if boundary.size:
        nxt = np.full(n, -1, dtype=np.int64)
        starts_per_vertex = np.bincount(boundary[:, 0], minlength=n)
        if (starts_per_vertex > 1).any():
            problems.append("non-manifold boundary: a vertex starts two boundary edges")
        nxt[boundary[:, 0]] = boundary[:, 1]
        remaining = set(boundary[:, 0].tolist())
        while remaining:
            start = remaining.pop()
            loop = [start]
            v = int(nxt[start])
            while v != start and v in remaining:
                remaining.discard(v)
                loop.append(v)
                v = int(nxt[v])
            loops.append(np.array(loop))
    if len(loops) != 1:
        problems.append(f"expected one boundary loop, found {len(loops)}")
    euler = n - undirected.shape[0] + faces.shape[0]
    if euler != 1:
        problems.append(f"Euler characteristic is {euler}, not 1 (not a disk)")
    return MeshReport(n, faces.shape[0], undirected.shape[0], euler, loops, problems)
