"""Topological checks of quad meshes, vectorised: what "a valid patch" means.

Used by the tests, by the command line and by anything that wants to verify
a mesh before trusting it (a welded network, a file read back).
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


def vertex_valences(faces: np.ndarray, n_vertices: int | None = None) -> np.ndarray:
    """Number of distinct edges at each vertex."""
    half = _half_edges(np.asarray(faces))
    edges = np.unique(np.sort(half, axis=1), axis=0)
    n = int(n_vertices if n_vertices is not None else faces.max() + 1)
    return np.bincount(edges.ravel(), minlength=n)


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
    if (np.sort(faces, axis=1)[:, 1:] == np.sort(faces, axis=1)[:, :-1]).any():
        problems.append("a face repeats a vertex")
    used = np.bincount(faces.ravel(), minlength=n)
    if (used == 0).any():
        problems.append(f"{int((used == 0).sum())} vertices belong to no face")

    half = _half_edges(faces)
    # Orientation: a directed edge used twice means two faces disagree.
    directed, directed_uses = np.unique(half, axis=0, return_counts=True)
    if (directed_uses > 1).any():
        problems.append("faces are not consistently oriented (a directed edge is used twice)")
    undirected, uses = np.unique(np.sort(half, axis=1), axis=0, return_counts=True)
    if (uses > 2).any():
        problems.append("non-manifold: an edge is shared by more than two faces")

    # Boundary half-edges are those whose twin does not exist.
    key = half[:, 0].astype(np.int64) * n + half[:, 1]
    twin = half[:, 1].astype(np.int64) * n + half[:, 0]
    is_boundary = ~np.isin(twin, key)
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
