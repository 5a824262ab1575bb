"""Coarse block layouts and the one builder that realises any of them.

Every pattern of the paper is described here the same way: as a *coarse
layout*, a small quad mesh (a handful of "blocks") in which each coarse edge
carries an edge count. A block whose sides carry counts ``nu`` and ``nv``
becomes a regular ``nu x nv`` grid of quads. Opposite sides of a block must
carry the same count, so counts are constant along each *chord* (a strip of
blocks crossed through opposite sides); the whole patch is therefore fixed by
one count per chord, and the patterns make those counts linear in the paper's
parameters (α, β, the paddings). Inserting an edge flow or a padding loop is
then nothing but raising the count of one chord, and the builder below never
needs to know which pattern it is building.

All irregular vertices of a patch are coarse vertices: the fine vertices that
the builder adds inside blocks and along coarse edges are regular by
construction. That is why the irregular vertices and their valences are read
off the coarse layout, without looking at the fine mesh.

The planar layout is closed-form: the few coarse vertices are placed by a
convex-combination (Tutte) map of the coarse graph with the boundary fixed on
the reference polygon, each coarse edge weighted by the inverse of its count
(a chain of ``n`` unit springs is one spring of stiffness ``1/n``), which is a
direct solve of a system with one row per interior coarse vertex. Every block
is then filled by the bilinear map of its four coarse corners.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

__all__ = ["CoarseLayout", "FineMesh", "reference_polygon"]

Edge = tuple[int, int]


def _key(a: int, b: int) -> Edge:
    return (a, b) if a < b else (b, a)


def reference_polygon(n_sides: int) -> np.ndarray:
    """Corners of the reference polygon a patch is laid out in.

    Parameters
    ----------
    n_sides : int
        3 for the equilateral unit triangle, 4 for the unit square.

    Returns
    -------
    numpy.ndarray
        ``(n_sides, 2)`` corner positions, counter-clockwise, corner 0 first.
    """
    if n_sides == 4:
        return np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    if n_sides == 3:
        return np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3.0) / 2.0]])
    raise ValueError(f"a reference polygon has 3 or 4 sides, not {n_sides}")


@dataclass(frozen=True)
class FineMesh:
    """The quad mesh a coarse layout realises, in the layout's own frame."""

    faces: np.ndarray
    uv: np.ndarray
    boundary: np.ndarray
    corners: np.ndarray


class CoarseLayout:
    """A patch as a coarse quad mesh with one edge count per coarse edge.

    Parameters
    ----------
    n_sides : int
        Number of patch sides (3 or 4).
    faces : sequence of 4-tuples of int
        Coarse blocks, vertex ids counter-clockwise.
    boundary : sequence of int
        The coarse boundary loop, counter-clockwise, starting at corner 0.
    corners : sequence of int
        Coarse vertex ids of the patch corners; side ``i`` runs along the
        boundary from ``corners[i]`` to ``corners[i + 1]``.
    counts : mapping of (int, int) to int
        Edge count of every coarse edge, keyed by the sorted vertex pair.
    """

    def __init__(
        self,
        n_sides: int,
        faces: Sequence[tuple[int, int, int, int]],
        boundary: Sequence[int],
        corners: Sequence[int],
        counts: Mapping[Edge, int],
    ) -> None:
        self.n_sides = n_sides
        self.faces = [tuple(f) for f in faces]
        self.boundary = list(boundary)
        self.corners = list(corners)
        self.counts = dict(counts)
        self.n_vertices = 1 + max(v for f in self.faces for v in f)

    # ------------------------------------------------------------------ build
    @classmethod
    def from_chords(
        cls,
        n_sides: int,
        faces: Sequence[tuple[int, int, int, int]],
        boundary: Sequence[int],
        corners: Sequence[int],
        chord_counts: Mapping[Edge, int],
    ) -> "CoarseLayout":
        """Build a layout from one count per chord.

        Parameters
        ----------
        chord_counts : mapping of (int, int) to int
            For every chord of the coarse mesh, one of its edges (any
            orientation) and the count of that chord.

        Raises
        ------
        ValueError
            If a chord is given two counts or none; this is a bug in a
            pattern's description, never a user error.
        """
        opposite: dict[Edge, list[Edge]] = {}
        for a, b, c, d in faces:
            for e1, e2 in (((a, b), (c, d)), ((b, c), (d, a))):
                k1, k2 = _key(*e1), _key(*e2)
                opposite.setdefault(k1, []).append(k2)
                opposite.setdefault(k2, []).append(k1)
        counts: dict[Edge, int] = {}
        for edge, count in chord_counts.items():
            stack = [_key(*edge)]
            while stack:
                e = stack.pop()
                if e in counts:
                    if counts[e] != count:
                        raise ValueError(f"coarse edge {e} lies on two chords with counts {counts[e]} and {count}")
                    continue
                counts[e] = count
                stack.extend(opposite[e])
        missing = set(opposite) - set(counts)
        if missing:
            raise ValueError(f"coarse edges {sorted(missing)} belong to no chord with a count")
        return cls(n_sides, faces, boundary, corners, counts)

    def with_strip(self, side: int, count: int) -> "CoarseLayout":
        """Return the layout with a padding strip of ``count`` rows along a side.

        The strip runs the whole length of the side, from one neighbouring
        side to the other, and adds ``count`` edges to each of those two
        neighbours. The old corners become ordinary side vertices.
        """
        if count <= 0:
            return self
        stretch = self.side_vertices(side)
        start = self.boundary.index(stretch[0])
        loop = self.boundary[start:] + self.boundary[:start]
        rest = loop[len(stretch) :]
        outer = list(range(self.n_vertices, self.n_vertices + len(stretch)))
        faces = list(self.faces)
        counts = dict(self.counts)
        for j in range(len(stretch) - 1):
            faces.append((outer[j], outer[j + 1], stretch[j + 1], stretch[j]))
            counts[_key(outer[j], outer[j + 1])] = self.counts[_key(stretch[j], stretch[j + 1])]
        for inner, new in zip(stretch, outer):
            counts[_key(inner, new)] = count
        corners = list(self.corners)
        corners[side] = outer[0]
        corners[(side + 1) % self.n_sides] = outer[-1]
        loop = outer + [stretch[-1]] + rest + [stretch[0]]
        first = loop.index(corners[0])
        return CoarseLayout(self.n_sides, faces, loop[first:] + loop[:first], corners, counts)

    # ---------------------------------------------------------------- queries
    def side_vertices(self, side: int) -> list[int]:
        """Coarse vertices of one side, from its first corner to its last."""
        start = self.boundary.index(self.corners[side])
        end = self.boundary.index(self.corners[(side + 1) % self.n_sides])
        if end <= start:
            end += len(self.boundary)
        loop = self.boundary + self.boundary
        return loop[start : end + 1]

    def side_counts(self) -> list[int]:
        """Number of fine edges on each side."""
        result = []
        for side in range(self.n_sides):
            w = self.side_vertices(side)
            result.append(sum(self.counts[_key(a, b)] for a, b in zip(w, w[1:])))
        return result

    @property
    def n_faces(self) -> int:
        """Number of fine quads the layout realises."""
        return sum(self.counts[_key(a, b)] * self.counts[_key(b, c)] for a, b, c, _ in self.faces)

    def valences(self) -> np.ndarray:
        """Valence of every coarse vertex (equal to its valence in the fine mesh)."""
        degree = np.zeros(self.n_vertices, dtype=np.int64)
        for a, b in self.counts:
            degree[a] += 1
            degree[b] += 1
        return degree

    def irregular(self) -> list[tuple[int, int, str]]:
        """Irregular vertices as ``(coarse id, valence, location)``.

        ``location`` is ``"corner"``, ``"side"`` or ``"interior"``; the
        regular valences there are 2, 3 and 4.
        """
        degree = self.valences()
        corners = set(self.corners)
        on_boundary = set(self.boundary)
        result = []
        for v in range(self.n_vertices):
            if v in corners:
                location, regular = "corner", 2
            elif v in on_boundary:
                location, regular = "side", 3
            else:
                location, regular = "interior", 4
            if degree[v] != regular:
                result.append((v, int(degree[v]), location))
        return result

    # --------------------------------------------------------------- geometry
    def coarse_positions(self, polygon: np.ndarray) -> np.ndarray:
        """Place the coarse vertices in the reference polygon.

        Boundary coarse vertices sit on their side at the fraction of the
        side's fine edges before them; interior ones solve the weighted
        convex-combination system described in the module docstring.
        """
        n = self.n_vertices
        pos = np.zeros((n, 2))
        fixed = np.zeros(n, dtype=bool)
        for side in range(self.n_sides):
            w = self.side_vertices(side)
            steps = np.array([self.counts[_key(a, b)] for a, b in zip(w, w[1:])], dtype=float)
            t = np.concatenate(([0.0], np.cumsum(steps))) / steps.sum()
            p0, p1 = polygon[side], polygon[(side + 1) % self.n_sides]
            pos[w] = p0 + t[:, None] * (p1 - p0)
            fixed[w] = True
        free = np.flatnonzero(~fixed)
        if free.size:
            index = np.full(n, -1)
            index[free] = np.arange(free.size)
            lap = np.zeros((free.size, free.size))
            rhs = np.zeros((free.size, 2))
            for (a, b), count in self.counts.items():
                w = 1.0 / count
                for u, v in ((a, b), (b, a)):
                    if index[u] < 0:
                        continue
                    lap[index[u], index[u]] += w
                    if index[v] >= 0:
                        lap[index[u], index[v]] -= w
                    else:
                        rhs[index[u]] += w * pos[v]
            pos[free] = np.linalg.solve(lap, rhs)
        return pos

    def realize(self, polygon: np.ndarray) -> FineMesh:
        """Build the fine quad mesh and its planar layout.

        Fine vertex ids: coarse vertices keep their ids; then come the inner
        vertices of every coarse edge (contiguous per edge, in the direction
        of the sorted key), then the inner vertices of every block
        (contiguous per block, row-major). Each block costs a fixed number of
        numpy operations whatever its size, so the cost is linear in the
        number of faces with a small constant per block.
        """
        pos = self.coarse_positions(polygon)
        edges = list(self.counts)
        edge_count = np.array([self.counts[e] for e in edges], dtype=np.int64)
        n_coarse = self.n_vertices
        edge_offset = n_coarse + np.concatenate(([0], np.cumsum(edge_count - 1)))
        lines: dict[Edge, np.ndarray] = {}
        n_vertices = int(edge_offset[-1])
        uv_chunks = [pos]
        for i, (a, b) in enumerate(edges):
            inner = np.arange(edge_offset[i], edge_offset[i + 1], dtype=np.int64)
            line = np.concatenate(([a], inner, [b]))
            lines[(a, b)] = line
            lines[(b, a)] = line[::-1]
            t = np.arange(1, edge_count[i])[:, None] / edge_count[i]
            uv_chunks.append(pos[a] + t * (pos[b] - pos[a]))

        n_faces = self.n_faces
        faces = np.empty((n_faces, 4), dtype=np.int64)
        face_start = 0
        for c0, c1, c2, c3 in self.faces:
            bottom, right = lines[(c0, c1)], lines[(c1, c2)]
            top, left = lines[(c3, c2)], lines[(c0, c3)]
            nu, nv = bottom.size - 1, left.size - 1
            grid = np.empty((nu + 1, nv + 1), dtype=np.int64)
            n_inner = (nu - 1) * (nv - 1)
            grid[1:-1, 1:-1] = np.arange(n_vertices, n_vertices + n_inner).reshape(nu - 1, nv - 1)
            grid[:, 0] = bottom
            grid[-1, :] = right
            grid[:, -1] = top
            grid[0, :] = left
            block = faces[face_start : face_start + nu * nv].reshape(nu, nv, 4)
            block[..., 0] = grid[:-1, :-1]
            block[..., 1] = grid[1:, :-1]
            block[..., 2] = grid[1:, 1:]
            block[..., 3] = grid[:-1, 1:]
            face_start += nu * nv
            if n_inner:
                s = (np.arange(1, nu) / nu)[:, None, None]
                t = (np.arange(1, nv) / nv)[None, :, None]
                p0, p1, p2, p3 = pos[c0], pos[c1], pos[c2], pos[c3]
                inner_uv = p0 + s * (p1 - p0) + t * (p3 - p0) + (s * t) * (p0 - p1 + p2 - p3)
                uv_chunks.append(inner_uv.reshape(-1, 2))
            n_vertices += n_inner
        uv = np.concatenate(uv_chunks)

        boundary = np.concatenate(
            [lines[(a, b)][:-1] for a, b in zip(self.boundary, self.boundary[1:] + self.boundary[:1])]
        )
        return FineMesh(faces=faces, uv=uv, boundary=boundary, corners=np.array(self.corners, dtype=np.int64))
