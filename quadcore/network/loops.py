"""The loops of the network's sides on the surface: the faces of the graph the sides draw.

The sides at each corner are ordered counter-clockwise about the surface
normal there, by the direction each leaves the corner in.  Walking along a
side and, at its end corner, turning onto the next side clockwise from it
(the sharpest left turn) walks round one face of the drawing with that face
on the left: a loop of sides with no other side inside it that touches it.
A side with a free end is walked out and back along (it appears twice in
its face's walk), so a face with a dangling side inside is not a simple
loop.  Walks are counter-clockwise about the normal round the region they
enclose; the complement of a small loop (the rest of a closed surface) is
walked clockwise round the small one, and has a negative facing.

A face walk sees only the sides joined to it: a part of the drawing that
touches no side of the loop (an island drawn inside it) is not in its walk,
though the loop goes round it.  :func:`drawing_parts` tells the parts apart,
so that strokes can look inside a loop for the others.

Used by strokes (:mod:`quadcore.network.strokes`) to find the loops a new
stroke closes, and by :meth:`PatchNetwork.unfilled_loops`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from .graph import NetworkGraph

__all__ = ["Dart", "Rotation", "face_walk", "face_loops", "drawing_parts", "DIRECTION_REACH"]

#: How far along a side (in mean edge lengths, at most a third of the side) its direction at a corner is read.
DIRECTION_REACH = 3.0

#: A dart: a side and whether it is walked from its start corner (True) or its end.
Dart = tuple


class Rotation:
    """The darts leaving each corner, counter-clockwise about the normal, worked out per corner on demand.

    One rotation serves every walk over the graph while its corners and
    sides stay as they are (patches may come and go: they are not read).
    """

    def __init__(self, graph: NetworkGraph, surface) -> None:
        self.graph, self.surface = graph, surface
        self.cache: dict[int, list] = {}

    def leaving(self, corner_id: int) -> list:
        order = self.cache.get(corner_id)
        if order is not None:
            return order
        corner = self.graph.corners[corner_id]
        sides = [self.graph.sides[s] for s in sorted(self.graph.corner_sides.get(corner_id, ()))]
        # Kept on the corner while it is in the same triangle of the same surface and its sides are the same
        # curves between the same corners: the loops left unfilled are looked for over the whole network after
        # every stroke.
        kept = corner._rotation
        if kept is not None and kept[0] == corner.triangle and kept[1] is self.surface \
                and len(kept[2]) == len(sides) \
                and all(s.id == k[0] and s.corners == k[1] and s.curve is k[2] and s.length == k[3]
                        for s, k in zip(sides, kept[2])):
            order = kept[3]
        else:
            order = self._order(corner, sides, self.surface.mean_edge_length)
            corner._rotation = (corner.triangle, self.surface, [(s.id, s.corners, s.curve, s.length) for s in sides],
                                order)
        self.cache[corner_id] = order
        return order

    def _order(self, corner, sides: list, edge: float) -> list:
        """The darts of ``sides`` leaving ``corner``, counter-clockwise about its triangle's normal."""
        normal = self.surface.face_normals[corner.triangle]
        darts, directions = [], []
        for side in sides:
            for forward in (True, False):
                if side.corners[0 if forward else 1] != corner.id:
                    continue
                darts.append((side.id, forward))
                directions.append(_side_directions(side, edge)[0 if forward else 1])
        if not darts:
            return []
        directions = np.array(directions)
        axis = directions[0] - (directions[0] @ normal) * normal
        if not np.any(axis):
            axis = np.cross(normal, [1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.cross(normal, [0.0, 1.0, 0.0])
        axis = axis / np.linalg.norm(axis)
        other = np.cross(normal, axis)
        angles = np.arctan2(directions @ other, directions @ axis)
        return [darts[k] for k in np.argsort(angles, kind="stable")]


#: Points of a curve's end searched first for its direction there (more only if it is that dense).
DIRECTION_HEAD = 32


def _side_directions(side, edge: float) -> tuple:
    """The directions a side leaves its start and its end corner in (see :func:`_leaving_direction`), kept on
    the side while its curve is the same array (a stroke's walks and the loops left unfilled read every side
    at every corner again)."""
    kept = side._leaving
    if kept is not None and kept[0] is side.curve and kept[1] == side.length and kept[2] == edge:
        return kept[3]
    directions = (_leaving_direction(side.curve, side.length, edge),
                  _leaving_direction(side.curve[::-1], side.length, edge))
    side._leaving = (side.curve, side.length, edge, directions)
    return directions


def _leaving_direction(curve: np.ndarray, length: float, edge: float) -> np.ndarray:
    """The direction from a curve's first point to its point a little way along.

    Read from the curve's first :data:`DIRECTION_HEAD` points when the reach
    ends among them (running sums of a head are those of the whole curve,
    so the point found is the same), from the whole curve otherwise.
    """
    reach = min(length / 3.0, DIRECTION_REACH * edge)
    for part in (curve[:DIRECTION_HEAD], curve):
        steps = np.linalg.norm(np.diff(part, axis=0), axis=1)
        k = int(np.searchsorted(np.cumsum(steps), reach))
        if k < len(steps) or len(part) == len(curve):
            break
    return curve[min(k + 1, len(curve) - 1)] - curve[0]


def _next(rotation: Rotation, dart: Dart) -> Dart:
    side = rotation.graph.sides[dart[0]]
    at = side.corners[1 if dart[1] else 0]
    around = rotation.leaving(at)
    back = (dart[0], not dart[1])
    return around[(around.index(back) - 1) % len(around)]


def face_walk(graph: NetworkGraph, surface, dart: Dart, limit: int, rotation: Rotation | None = None) -> list | None:
    """The darts of the face on the left of ``dart``, from it, or None if longer than ``limit`` darts."""
    rotation = rotation or Rotation(graph, surface)
    darts, current = [dart], _next(rotation, dart)
    while current != dart:
        if len(darts) >= limit:
            return None
        darts.append(current)
        current = _next(rotation, current)
    return darts


def face_loops(graph: NetworkGraph, surface, darts, limit: int, rotation: Rotation | None = None) -> list[list]:
    """The faces on the left of the given darts (each face once) that are simple loops of at most ``limit`` sides.

    A simple loop uses each side once and passes each corner once.  ``rotation``: one already made for the
    graph as it is (several look-ups with no side changed between them share its corners).

    Returns
    -------
    list of list of Dart
    """
    rotation = rotation or Rotation(graph, surface)
    seen, loops = set(), []
    for dart in darts:
        if dart in seen:
            continue
        walk = face_walk(graph, surface, dart, limit + 1, rotation)
        if walk is None:
            continue
        seen.update(walk)
        sides = [s for s, _ in walk]
        corners = [graph.sides[s].corners[0 if f else 1] for s, f in walk]
        if len(walk) <= limit and len(set(sides)) == len(sides) and len(set(corners)) == len(corners):
            loops.append(walk)
    return loops


def drawing_parts(graph: NetworkGraph) -> dict[int, int]:
    """Side id to a label of the connected part of the drawing it is in (sides joined through corners)."""
    if not graph.sides:
        return {}
    index = {c: k for k, c in enumerate(graph.corners)}
    ends = np.array([[index[c] for c in side.corners] for side in graph.sides.values()])
    joins = scipy.sparse.coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(len(index),) * 2)
    _, labels = scipy.sparse.csgraph.connected_components(joins, directed=False)
    return {s: int(labels[ends[k, 0]]) for k, s in enumerate(graph.sides)}
