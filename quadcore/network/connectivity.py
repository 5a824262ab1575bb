"""Which triangles of a surface meet which: the faces around each vertex, and face neighbours across edges.

Side curves and patch regions walk the surface triangle by triangle, so they
need its connectivity.  :class:`Connectivity` holds it and is found again
through :func:`connectivity`.  Only one thing is built for the whole mesh,
on first use: the faces around every vertex, as compressed rows (a counting
sort of the corners, linear in the mesh: about 50 ms per million
triangles).  Face neighbours are worked out only for the faces a walk asks
about, from those rows, and remembered; so a walk costs what it touches,
never the whole mesh.

An edge joins its two triangles only if it has exactly two, running in
opposite directions (a consistently oriented manifold edge).  An open
boundary edge (one triangle) and a non-manifold edge (three or more
triangles, or two with clashing orientations) have no neighbour across them:
walks stop there.
"""

from __future__ import annotations

import contextlib
import threading
import weakref

import numpy as np
import scipy.sparse

__all__ = ["Connectivity", "Scratch", "connectivity", "distinct", "equal_runs", "gather_rows",
           "EDGE_INTERIOR", "EDGE_OPEN", "EDGE_NON_MANIFOLD"]

#: Kinds of triangle edge (:meth:`Connectivity.edge_kinds`).
EDGE_INTERIOR, EDGE_OPEN, EDGE_NON_MANIFOLD = 0, 1, 2

# Stored neighbour codes: 0 not worked out yet, 1 open, 2 non-manifold, 3 + f face f.
_UNKNOWN, _OPEN, _NON_MANIFOLD, _FACE = 0, 1, 2, 3


def gather_rows(offsets: np.ndarray, values: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The entries of several rows of a compressed-row table, concatenated.

    Parameters
    ----------
    offsets : ndarray of shape (n_rows + 1,)
        Row ``r`` is ``values[offsets[r]:offsets[r + 1]]``.
    values : ndarray
    rows : ndarray of int

    Returns
    -------
    entries : ndarray
        The rows' entries, row after row.
    owners : ndarray of int
        For each entry, its position in ``rows``.
    """
    starts = offsets[rows]
    counts = offsets[rows + 1] - starts
    owners = np.repeat(np.arange(len(rows)), counts)
    index = np.arange(len(owners)) + np.repeat(starts - (np.cumsum(counts) - counts), counts)
    return values[index], owners


def distinct(values: np.ndarray) -> np.ndarray:
    """The distinct values, increasing (``np.unique``'s values; numpy 2.4 answers that call by hashing, ten to
    twenty times slower than this sort on the integer arrays walks make)."""
    ordered = np.sort(np.asarray(values).ravel())
    return ordered[np.concatenate(([True], ordered[1:] != ordered[:-1]))] if len(ordered) else ordered


def equal_runs(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Group equal keys: the sorting order, where each run of equal keys starts in it, and each run's length.

    Entries ``order[starts[r]:starts[r] + lengths[r]]`` of ``keys`` are equal
    (for edges keyed by their two ends: the uses of one edge), in no
    particular order within a run (numpy's default sort: several times
    faster than a stable one on the integer keys walks make).
    """
    order = np.argsort(keys)
    ordered = keys[order]
    starts = np.flatnonzero(np.concatenate(([True], ordered[1:] != ordered[:-1])))
    return order, starts, np.diff(np.concatenate((starts, [len(keys)])))


class Connectivity:
    """The faces around each vertex of a triangle mesh, and face neighbours worked out on demand.

    Parameters
    ----------
    triangles : ndarray of shape (n_faces, 3)
    n_points : int

    Notes
    -----
    Safe to share between threads: tables are built under a lock, the
    neighbour cache only ever gains entries that any thread would compute
    alike, and the scratch arrays are lent to one walk at a time.
    """

    def __init__(self, triangles: np.ndarray, n_points: int) -> None:
        self.triangles = np.asarray(triangles, dtype=np.int64)
        self.n_points = int(n_points)
        self.n_faces = len(self.triangles)
        self._vertex_faces = None
        self._corner_table = None
        # Zero-filled scratch is allocated lazily by the system (pages on first
        # touch), so these cost nothing until a walk reaches their parts.
        self._neighbour_codes = None
        self._scratch = None
        self._lock = threading.Lock()
        self._scratch_lock = threading.Lock()

    # ------------------------------------------------------------ vertex fans
    @property
    def vertex_face_table(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offsets, face_ids)``: the faces around v are ``face_ids[offsets[v]:offsets[v + 1]]``, increasing."""
        table = self._vertex_faces
        if table is None:
            with self._lock:
                if self._vertex_faces is None:
                    # 32-bit ids where they fit: the sparse constructor then
                    # neither converts nor checks them (three times faster).
                    small = max(self.n_points, self.n_faces) < 2 ** 31
                    kind = np.int32 if small else np.int64
                    corners = self.triangles.ravel().astype(kind)
                    faces = np.repeat(np.arange(self.n_faces, dtype=kind), 3)
                    # The sparse constructor's row conversion is a counting
                    # sort that keeps each row's entries in input order
                    # (increasing face ids); a face repeating a vertex is
                    # summed into one entry.
                    incidence = scipy.sparse.csr_matrix(
                        (np.ones(len(corners), dtype=np.int8), (corners, faces)),
                        shape=(self.n_points, self.n_faces))
                    self._vertex_faces = (incidence.indptr, incidence.indices)
                table = self._vertex_faces
        return table

    def _vertex_corners(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offsets, corner_ids)``: the corners (3 f + j) at each vertex, as :attr:`vertex_face_table` lists faces."""
        table = self._corner_table
        if table is None:
            with self._lock:
                if self._corner_table is None:
                    small = 3 * self.n_faces < 2 ** 31
                    kind = np.int32 if small else np.int64
                    corners = self.triangles.ravel().astype(kind)
                    incidence = scipy.sparse.csr_matrix(
                        (np.ones(len(corners), dtype=np.int8), (corners, np.arange(len(corners), dtype=kind))),
                        shape=(self.n_points, len(corners)))
                    self._corner_table = (incidence.indptr, incidence.indices)
                table = self._corner_table
        return table

    def vertex_faces(self, vertex: int) -> np.ndarray:
        """Faces around one vertex, increasing."""
        offsets, ids = self.vertex_face_table
        return ids[offsets[vertex]:offsets[vertex + 1]]

    def faces_of_vertices(self, vertices: np.ndarray) -> np.ndarray:
        """Every face touching any of the (distinct) vertices, each once."""
        vertices, faces, owner, corners, marked = self._fans(vertices)
        # Each face once: from its first corner among the vertices.
        first = corners[np.arange(len(faces)), np.argmax(marked, axis=1)]
        return faces[first == vertices[owner]]

    def _fans(self, vertices: np.ndarray):
        """The faces around each vertex, the vertex each came from, their corners, and which corners are among them."""
        vertices = np.asarray(vertices, dtype=np.int64)
        offsets, ids = self.vertex_face_table
        faces, owner = gather_rows(offsets, ids, vertices)
        corners = self.triangles[faces]
        with self.scratch() as work:
            stamp = work.stamp()
            work.vertex_marks[vertices] = stamp
            marked = work.vertex_marks[corners] == stamp
        return vertices, faces, owner, corners, marked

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

    # ------------------------------------------------------------- neighbours
    def neighbours(self, faces: np.ndarray) -> np.ndarray:
        """The face across each edge of the given faces, -1 where there is none (see the module notes).

        Parameters
        ----------
        faces : ndarray of int, shape (k,)

        Returns
        -------
        ndarray of shape (k, 3)
            Column j is the face across the edge from corner j to corner j + 1.
        """
        codes = self._codes(faces)
        return np.where(codes >= _FACE, codes - _FACE, -1)

    def edge_kinds(self, faces: np.ndarray) -> np.ndarray:
        """:data:`EDGE_INTERIOR`, :data:`EDGE_OPEN` or :data:`EDGE_NON_MANIFOLD` for each edge of the faces, (k, 3)."""
        codes = self._codes(faces)
        return np.where(codes >= _FACE, EDGE_INTERIOR, np.where(codes == _OPEN, EDGE_OPEN, EDGE_NON_MANIFOLD))

    def _codes(self, faces: np.ndarray) -> np.ndarray:
        faces = np.asarray(faces, dtype=np.int64)
        if self._neighbour_codes is None:
            with self._lock:
                if self._neighbour_codes is None:
                    self._neighbour_codes = np.zeros((self.n_faces, 3), dtype=np.int64)
        store = self._neighbour_codes
        codes = store[faces]
        unknown = (codes == _UNKNOWN).any(axis=1)
        if unknown.any():
            todo = distinct(faces[unknown])
            store[todo] = self._work_out(todo)
            codes = store[faces]
        return codes

    def _work_out(self, faces: np.ndarray) -> np.ndarray:
        """Neighbour codes of the faces' edges, from the corners around each edge's start."""
        offsets, corner_ids = self._vertex_corners()
        flat = self.triangles.ravel()
        corners = self.triangles[faces]
        starts = corners.ravel()
        ends = corners[:, [1, 2, 0]].ravel()
        candidates, edge = gather_rows(offsets, corner_ids, starts)
        # Corner c = 3 g + j of face g sits at the edge's start; the corners
        # after and before it in g tell which way g runs the edge, if it has it.
        j = candidates % 3
        base = candidates - j
        after = flat[base + (j + 1) % 3]
        before = flat[base + (j + 2) % 3]
        other = base // 3 != np.repeat(faces, 3)[edge]
        target = ends[edge]
        opposite = other & (before == target)
        same = other & (after == target)
        n_opposite = np.bincount(edge[opposite], minlength=len(starts))
        n_same = np.bincount(edge[same], minlength=len(starts))
        codes = np.full(len(starts), _NON_MANIFOLD, dtype=np.int64)
        codes[(n_opposite == 0) & (n_same == 0)] = _OPEN
        glued = opposite & (n_opposite[edge] == 1) & (n_same[edge] == 0)
        codes[edge[glued]] = _FACE + base[glued] // 3
        # A degenerate edge (both ends one vertex) joins nothing.
        codes[starts == ends] = _NON_MANIFOLD
        return codes.reshape(-1, 3)

    # ---------------------------------------------------------------- scratch
    @contextlib.contextmanager
    def scratch(self):
        """Exclusive use of the mesh-sized scratch arrays (see :class:`Scratch`) while the block runs."""
        with self._scratch_lock:
            if self._scratch is None:
                self._scratch = Scratch(self.n_faces, self.n_points)
            yield self._scratch


class Scratch:
    """Mesh-sized mark arrays for walks, and stamps to mark with.

    A walk stamps the faces and vertices it has seen with a number no
    earlier walk used (:meth:`stamp`), so no array of the mesh's size is
    made or cleared per walk.  The arrays are zero-filled on creation, which
    the system does lazily, page by page, as walks reach them.

    Attributes
    ----------
    face_marks, touched_marks, face_slots : ndarray of shape (n_faces,)
    vertex_marks, vertex_slots : ndarray of shape (n_points,)
        ``vertex_slots`` and ``face_slots`` hold any per-vertex or per-face
        number a walk needs (valid where the walk wrote them).
    """

    def __init__(self, n_faces: int, n_points: int) -> None:
        self.face_marks = np.zeros(n_faces, dtype=np.int64)
        self.touched_marks = np.zeros(n_faces, dtype=np.int64)
        self.face_slots = np.zeros(n_faces, dtype=np.int64)
        self.vertex_marks = np.zeros(n_points, dtype=np.int64)
        self.vertex_slots = np.zeros(n_points, dtype=np.int64)
        self._generation = 0

    def stamp(self) -> int:
        """A number no earlier mark used."""
        self._generation += 1
        return self._generation


_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_CACHE_LOCK = threading.Lock()


def connectivity(surface) -> Connectivity:
    """The :class:`Connectivity` of a surface, made on first use and kept as long as the surface lives."""
    with _CACHE_LOCK:
        found = _CACHE.get(surface)
        if found is None:
            found = _CACHE[surface] = Connectivity(surface.triangles, surface.n_points)
        return found


def walk_tables(topology: Connectivity) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What a compiled walk needs to work out face neighbours itself, as :meth:`Connectivity.neighbours` does.

    A compiled loop cannot call back into numpy per face, so it reads the
    tables behind :meth:`Connectivity.neighbours` directly and writes the
    codes it works out into the same store (codes: 0 not worked out yet, 1
    open, 2 non-manifold, 3 + f face f; a face's three codes are written
    together, as ``neighbours`` does, so any reader sees either none of them
    or the ones it would have computed itself).

    Returns
    -------
    triangles : ndarray of shape (n_faces * 3,)
        The mesh's corners, face after face.
    corner_offsets, corner_ids : ndarray
        The corners (``3 f + j``) at each vertex, as compressed rows.
    codes : ndarray of shape (n_faces, 3)
        The shared store of neighbour codes.
    """
    offsets, corner_ids = topology._vertex_corners()
    if topology._neighbour_codes is None:
        with topology._lock:
            if topology._neighbour_codes is None:
                topology._neighbour_codes = np.zeros((topology.n_faces, 3), dtype=np.int64)
    return topology.triangles.reshape(-1), offsets, corner_ids, topology._neighbour_codes
