"""Coarse block layouts: how every pattern is described.

Every pattern of the paper is described here the same way: as a *coarse
layout*, a small quad mesh (a handful of "blocks") in which each coarse edge
carries an edge count. A block whose sides carry counts ``nu`` and ``nv``
becomes a regular ``nu x nv`` grid of quads. Opposite sides of a block must
carry the same count, so counts are constant along each *chord* (a strip of
blocks crossed through opposite sides); the whole patch is therefore fixed by
one count per chord, and the patterns make those counts linear in the paper's
parameters (α, β, the paddings). Inserting an edge flow or a padding loop is
then nothing but raising the count of one chord, and the builder
(:mod:`quadcore.fill`) never needs to know which pattern it is building.

All irregular vertices of a patch are coarse vertices: the fine vertices that
the builder adds inside blocks and along coarse edges are regular by
construction. That is why the irregular vertices and their valences are read
off the coarse layout, without looking at the fine mesh.

"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

__all__ = ["CoarseLayout", "REGULAR_VALENCE", "chord_members", "reference_polygon"]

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
        2 for the lens (two tips one unit apart; its sides are circular arcs
        leaving the line between them at 60 degrees), 3 for the equilateral
        unit triangle, 4 for the unit square, 5 and 6 for the regular polygons
        with unit sides, corner 0 at the origin and side 0 along +x.

    Returns
    -------
    numpy.ndarray
        ``(n_sides, 2)`` corner positions, counter-clockwise, corner 0 first.
    """
    from .shapes import SHAPES

    if n_sides not in SHAPES:
        raise ValueError(f"a reference polygon has {min(SHAPES)} to {max(SHAPES)} sides, not {n_sides}")
    return SHAPES[n_sides].corners.copy()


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
        Number of patch sides.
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
