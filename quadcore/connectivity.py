"""Which triangles of a surface meet which: face neighbours across edges and the faces around each vertex.

Side curves and patch regions walk the surface triangle by triangle, so they
need its connectivity: :class:`Connectivity` holds it as flat arrays, built
once per surface (one sort of the half-edges, linear in the mesh) and found
again through :func:`connectivity`.  Everything that uses it afterwards
touches only the triangles it walks over, never the whole mesh.

An edge joins its two triangles only if it has exactly two, running in
opposite directions (a consistently oriented manifold edge).  An open
boundary edge (one triangle) and a non-manifold edge (three or more
triangles, or two with clashing orientations) have no neighbour across them:
walks stop there.
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

__all__ = ["Connectivity", "connectivity", "EDGE_INTERIOR", "EDGE_OPEN", "EDGE_NON_MANIFOLD"]

#: Kinds of triangle edge (:attr:`Connectivity.edge_kinds`).
EDGE_INTERIOR, EDGE_OPEN, EDGE_NON_MANIFOLD = 0, 1, 2


class Connectivity:
    """Face adjacency and vertex fans of a triangle mesh.

    Parameters
    ----------
    triangles : ndarray of shape (n_faces, 3)
    n_points : int

    Attributes
    ----------
    face_neighbours : ndarray of shape (n_faces, 3)
        The face across edge j of face f (from corner j to corner j+1), -1
        where there is none (see the module notes).
    edge_kinds : ndarray of shape (n_faces, 3)
        :data:`EDGE_INTERIOR`, :data:`EDGE_OPEN` or :data:`EDGE_NON_MANIFOLD`.
    vertex_face_offsets, vertex_face_ids : ndarray
        The faces around vertex v are
        ``vertex_face_ids[vertex_face_offsets[v]:vertex_face_offsets[v + 1]]``
        (increasing).
    """

    def __init__(self, triangles: np.ndarray, n_points: int) -> None:
        t = np.asarray(triangles, dtype=np.int64)
        n_faces = len(t)
        self.triangles = t
        starts = t.ravel()
        ends = t[:, [1, 2, 0]].ravel()
        keys = np.minimum(starts, ends) * np.int64(n_points) + np.maximum(starts, ends)
        order = np.argsort(keys)
        ordered = keys[order]
        run_starts = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])
        run_lengths = np.diff(np.r_[run_starts, len(keys)])
        kinds = np.full(3 * n_faces, EDGE_NON_MANIFOLD, dtype=np.int8)
        kinds[order[run_starts[run_lengths == 1]]] = EDGE_OPEN
        pairs = run_starts[run_lengths == 2]
        first, second = order[pairs], order[pairs + 1]
        opposite = starts[first] == ends[second]
        first, second = first[opposite], second[opposite]
        neighbours = np.full(3 * n_faces, -1, dtype=np.int64)
        neighbours[first] = second // 3
        neighbours[second] = first // 3
        kinds[first] = EDGE_INTERIOR
        kinds[second] = EDGE_INTERIOR
        self.face_neighbours = neighbours.reshape(n_faces, 3)
        self.edge_kinds = kinds.reshape(n_faces, 3)
        by_vertex = np.argsort(starts, kind="stable")
        self.vertex_face_ids = by_vertex // 3
        self.vertex_face_offsets = np.r_[0, np.cumsum(np.bincount(starts, minlength=n_points))]
        # Scratch marks for walks: a walk stamps the faces it has seen with a
        # number of its own, so no per-walk array of the mesh's size is made
        # or cleared.
        self._marks = np.zeros((2, n_faces), dtype=np.int64)
        self._generation = 0
        self._lock = threading.Lock()

    def vertex_faces(self, vertex: int) -> np.ndarray:
        """Faces around one vertex, increasing."""
        return self.vertex_face_ids[self.vertex_face_offsets[vertex]:self.vertex_face_offsets[vertex + 1]]

    def faces_of_vertices(self, vertices: np.ndarray) -> np.ndarray:
        """Every face touching any of the vertices, each once, increasing."""
        vertices = np.asarray(vertices, dtype=np.int64)
        starts = self.vertex_face_offsets[vertices]
        counts = self.vertex_face_offsets[vertices + 1] - starts
        index = np.repeat(starts - np.cumsum(np.r_[0, counts[:-1]]), counts) + np.arange(counts.sum())
        return np.unique(self.vertex_face_ids[index])

    def faces_within(self, vertices: np.ndarray) -> np.ndarray:
        """Faces whose three corners are all among ``vertices`` (which must be unique), increasing."""
        vertices = np.asarray(vertices, dtype=np.int64)
        starts = self.vertex_face_offsets[vertices]
        counts = self.vertex_face_offsets[vertices + 1] - starts
        index = np.repeat(starts - np.cumsum(np.r_[0, counts[:-1]]), counts) + np.arange(counts.sum())
        faces, uses = np.unique(self.vertex_face_ids[index], return_counts=True)
        return faces[uses == 3]

    def face_with(self, vertices) -> int:
        """The lowest-numbered face having all the given vertices (one to three), or -1."""
        vertices = [int(v) for v in vertices]
        candidates = self.vertex_faces(vertices[0])
        for v in vertices[1:]:
            candidates = candidates[(self.triangles[candidates] == v).any(axis=1)]
        return int(candidates[0]) if len(candidates) else -1

    def faces_with_edge(self, a: int, b: int) -> np.ndarray:
        """Every face having the edge (a, b), increasing."""
        candidates = self.vertex_faces(a)
        return candidates[(self.triangles[candidates] == b).any(axis=1)]

    def new_marks(self) -> tuple[np.ndarray, int]:
        """Two scratch mark arrays of one entry per face, and a stamp no earlier walk used (see the class notes)."""
        with self._lock:
            self._generation += 1
            return self._marks, self._generation


_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_CACHE_LOCK = threading.Lock()


def connectivity(surface) -> Connectivity:
    """The :class:`Connectivity` of a surface, built on first use and kept as long as the surface lives."""
    with _CACHE_LOCK:
        found = _CACHE.get(surface)
        if found is None:
            found = _CACHE[surface] = Connectivity(surface.triangles, surface.n_points)
        return found
