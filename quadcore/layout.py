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

import functools
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

__all__ = ["CoarseLayout", "FineMesh", "REGULAR_VALENCE", "reference_polygon"]

Edge = tuple[int, int]


#: Valence of a regular vertex at each place in a patch.
REGULAR_VALENCE = {"corner": 2, "side": 3, "interior": 4}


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


def chord_members(faces: Sequence[tuple[int, int, int, int]], representatives: Sequence[Edge]) -> list[list[Edge]]:
    """The coarse edges of each chord, given one edge of every chord.

    Raises
    ------
    ValueError
        If two representatives share a chord or some edge is on no listed
        chord; this is a bug in a pattern's description, never a user error.
    """
    opposite: dict[Edge, list[Edge]] = {}
    for a, b, c, d in faces:
        for e1, e2 in (((a, b), (c, d)), ((b, c), (d, a))):
            k1, k2 = _key(*e1), _key(*e2)
            opposite.setdefault(k1, []).append(k2)
            opposite.setdefault(k2, []).append(k1)
    owner: dict[Edge, int] = {}
    members: list[list[Edge]] = []
    for index, edge in enumerate(representatives):
        members.append([])
        stack = [_key(*edge)]
        while stack:
            e = stack.pop()
            if e in owner:
                if owner[e] != index:
                    raise ValueError(f"coarse edge {e} is reached from two chord representatives")
                continue
            owner[e] = index
            members[index].append(e)
            stack.extend(opposite[e])
    missing = set(opposite) - set(owner)
    if missing:
        raise ValueError(f"coarse edges {sorted(missing)} belong to no chord with a count")
    return members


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
        self._arrays: tuple[np.ndarray, np.ndarray] | None = None

    # ------------------------------------------------------------------ build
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

    @functools.cached_property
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
            location = "corner" if v in corners else "side" if v in on_boundary else "interior"
            if degree[v] != REGULAR_VALENCE[location]:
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
        # A few dozen coarse vertices: plain Python beats numpy's per-call cost here.
        placed: dict[int, tuple[float, float]] = {}
        for side in range(self.n_sides):
            w = self.side_vertices(side)
            steps = [self.counts[_key(a, b)] for a, b in zip(w, w[1:])]
            (x0, y0), (x1, y1) = polygon[side].tolist(), polygon[(side + 1) % self.n_sides].tolist()
            total, done = sum(steps), 0
            for v, step in zip(w, [0] + steps):
                done += step
                f = done / total
                placed[v] = (x0 + f * (x1 - x0), y0 + f * (y1 - y0))
        pos = np.zeros((n, 2))
        fixed = np.zeros(n, dtype=bool)
        pos[list(placed)] = list(placed.values())
        fixed[list(placed)] = True
        free = np.flatnonzero(~fixed)
        if free.size == 0:
            return pos
        edges, counts = self._edge_arrays()
        weight = 1.0 / counts
        index = np.full(n, -1)
        index[free] = np.arange(free.size)
        lap = np.zeros((free.size, free.size))
        rhs = np.zeros((free.size, 2))
        for u, v in ((edges[:, 0], edges[:, 1]), (edges[:, 1], edges[:, 0])):
            row = index[u]
            at_free = row >= 0
            np.add.at(lap, (row[at_free], row[at_free]), weight[at_free])
            both = at_free & (index[v] >= 0)
            np.add.at(lap, (row[both], index[v][both]), -weight[both])
            to_fixed = at_free & (index[v] < 0)
            np.add.at(rhs, row[to_fixed], weight[to_fixed, None] * pos[v[to_fixed]])
        pos[free] = np.linalg.solve(lap, rhs)
        return pos

    def _edge_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if self._arrays is None:
            edges = np.array(list(self.counts), dtype=np.int64).reshape(-1, 2)
            counts = np.fromiter(self.counts.values(), dtype=np.int64, count=len(self.counts))
            self._arrays = edges, counts
        return self._arrays

    def realize(self, pos: np.ndarray, reverse: bool = False) -> FineMesh:
        """Build the fine quad mesh and its planar layout.

        Parameters
        ----------
        pos : numpy.ndarray
            ``(n_vertices, 2)`` positions of the coarse vertices (from
            :meth:`coarse_positions`, possibly moved by an affine map: the
            bilinear fill commutes with affine maps, so mapping the few
            coarse vertices maps the whole patch).
        reverse : bool
            Emit every face clockwise in the layout's frame: what a mirrored
            placement needs to be counter-clockwise in the caller's frame.

        Notes
        -----
        Fine vertex ids: coarse vertices keep their ids; then come the inner
        vertices of every coarse edge (contiguous per edge, in the direction
        of its sorted key), then the inner vertices of every block
        (contiguous per block, row-major). Each block costs a fixed number of
        numpy operations whatever its size.
        """
        edges, counts = self._edge_arrays()
        n_coarse = self.n_vertices
        n_edge_inner = int(counts.sum() - counts.size)
        # All edge polylines [a, inner..., b] in one array; a block side is a view of it.
        line_end = np.cumsum(counts + 1)
        line_start = line_end - counts - 1
        lines = np.empty(int(line_end[-1]), dtype=np.int64)
        is_inner = np.ones(lines.size, dtype=bool)
        is_inner[line_start] = False
        is_inner[line_end - 1] = False
        lines[is_inner] = np.arange(n_coarse, n_coarse + n_edge_inner)
        lines[line_start] = edges[:, 0]
        lines[line_end - 1] = edges[:, 1]
        where = dict(zip(map(tuple, edges.tolist()), zip(line_start.tolist(), line_end.tolist())))

        def line(a: int, b: int) -> np.ndarray:
            if a < b:
                s, e = where[(a, b)]
                return lines[s:e]
            s, e = where[(b, a)]
            return lines[s:e][::-1]

        n_faces = self.n_faces
        n_total = n_coarse + n_edge_inner + sum(
            (self.counts[_key(a, b)] - 1) * (self.counts[_key(b, c)] - 1) for a, b, c, _ in self.faces
        )
        uv = np.empty((n_total, 2))
        uv[:n_coarse] = pos
        inner_count = counts - 1
        first = np.repeat(edges[:, 0], inner_count)
        last = np.repeat(edges[:, 1], inner_count)
        rank = np.arange(n_edge_inner) - np.repeat(np.cumsum(inner_count) - inner_count, inner_count) + 1
        t = (rank / np.repeat(counts, inner_count))[:, None]
        uv[n_coarse : n_coarse + n_edge_inner] = pos[first] + t * (pos[last] - pos[first])

        faces = np.empty((n_faces, 4), dtype=np.int64)
        vertex_start = n_coarse + n_edge_inner
        face_start = 0
        for c0, c1, c2, c3 in self.faces:
            if reverse:
                c1, c3 = c3, c1
            bottom, left = line(c0, c1), line(c0, c3)
            nu, nv = bottom.size - 1, left.size - 1
            n_inner = (nu - 1) * (nv - 1)
            grid = np.empty((nu + 1, nv + 1), dtype=np.int64)
            # Outer sums write straight into their destination: a temporary the
            # size of the block would cost as much again in fresh memory pages.
            np.add.outer(np.arange(nu - 1) * (nv - 1), np.arange(vertex_start, vertex_start + nv - 1), out=grid[1:-1, 1:-1])
            grid[:, 0] = bottom
            grid[-1, :] = line(c1, c2)
            grid[:, -1] = line(c3, c2)
            grid[0, :] = left
            block = faces[face_start : face_start + nu * nv].reshape(nu, nv, 4)
            block[..., 0] = grid[:-1, :-1]
            block[..., 1] = grid[1:, :-1]
            block[..., 2] = grid[1:, 1:]
            block[..., 3] = grid[:-1, 1:]
            face_start += nu * nv
            if n_inner:
                # Bilinear map written as a blend between the bottom and top rows.
                # Each coordinate is filled as a 2-D array: a trailing axis of
                # length 2 would make every numpy inner loop two elements long.
                s = (np.arange(1, nu) / nu)[:, None]
                t = np.arange(1, nv) / nv
                lower = pos[c0] + s * (pos[c1] - pos[c0])
                rise = pos[c3] + s * (pos[c2] - pos[c3]) - lower
                out = uv[vertex_start : vertex_start + n_inner].reshape(nu - 1, nv - 1, 2)
                for k in (0, 1):
                    np.multiply.outer(rise[:, k], t, out=out[..., k])
                    out[..., k] += lower[:, k, None]
            vertex_start += n_inner

        loop = self.boundary[::-1] if reverse else self.boundary
        boundary = np.concatenate([line(a, b)[:-1] for a, b in zip(loop, loop[1:] + loop[:1])])
        return FineMesh(faces=faces, uv=uv, boundary=boundary, corners=np.array(self.corners, dtype=np.int64))
