"""Quad strips: the sides a strip of quads crosses, across 4-sided patches from side to opposite side.

In a 4-sided patch filled as a grid, every quad row runs from one side to
the opposite one, so the counts of two opposite sides go together: adding an
edge to one and not the other changes the patch's pattern, and its parity.
A *strip* is the chain of sides met by walking from a side into a 4-sided
patch on it, out through the opposite side, into the next patch there, and
so on, both ways, until the walk reaches a patch of another shape, the
border of the network (a side with no further patch) or the side it started
from (a closed strip, round a cylinder).  Changing every count of a strip by
the same amount keeps every 4-sided patch along it as even as it was
(Sketch Retopo's edge loop insertion); a patch of another shape where the
strip ends gets one side changed.

The walk only reads the graph (:class:`~quadcore.network.graph.NetworkGraph`):
each side borders at most two patches, so the sides and 4-sided patches form
paths and cycles, and a strip costs what it holds.
"""

from __future__ import annotations

import numpy as np

from .graph import MAX_SIDE_COUNT, NetworkError, NetworkGraph, shown

__all__ = ["quad_strip", "stepped_counts", "STRIP_SIDES"]

#: The shape whose opposite sides a strip runs through.
STRIP_SIDES = 4


def _walk(graph: NetworkGraph, start: int, through: int) -> tuple[list[int], bool]:
    """The sides after ``start`` walking into patch ``through``; and whether the walk came back to ``start``."""
    sides, side, patch = [], start, through
    while True:
        loop = graph.patches[patch].sides
        if len(loop) != STRIP_SIDES:
            return sides, False
        side = loop[(loop.index(side) + 2) % STRIP_SIDES]
        if side == start:
            return sides, True
        sides.append(side)
        beyond = [p for p in graph.side_patches.get(side, ()) if p != patch]
        if not beyond:
            return sides, False
        patch = beyond[0]


def quad_strip(graph: NetworkGraph, side_id: int) -> list[int]:
    """The sides of the quad strip through a side, in order along the strip.

    Parameters
    ----------
    graph : NetworkGraph
    side_id : int
        An existing side.

    Returns
    -------
    list of int
        Every side of the strip once, in walking order: from one end of the
        strip to the other, ``side_id`` among them; for a closed strip,
        ``side_id`` first.  A side with no 4-sided patch on it is a strip of
        its own (``[side_id]``).
    """
    patches = list(graph.side_patches.get(side_id, ()))
    if not patches:
        return [side_id]
    ahead, closed = _walk(graph, side_id, patches[0])
    if closed or len(patches) == 1:
        return [side_id] + ahead
    behind, _ = _walk(graph, side_id, patches[1])
    return behind[::-1] + [side_id] + ahead


def stepped_counts(graph: NetworkGraph, strip: list[int], delta) -> dict[int, int]:
    """Every side of ``strip`` with its count moved by ``delta``, or NetworkError if one would leave 1..MAX_SIDE_COUNT.

    Parameters
    ----------
    graph : NetworkGraph
    strip : list of int
        Side ids (:func:`quad_strip`).
    delta : int
        Edges to add to every side (negative: to take away).
    """
    if isinstance(delta, np.integer):
        delta = int(delta)
    if isinstance(delta, bool) or not isinstance(delta, int):
        raise NetworkError(f"a strip step is a whole number of edges (such as 1 or -1), got {shown(delta)}")
    counts = {s: graph.sides[s].count + delta for s in strip}
    low = min(strip, key=lambda s: counts[s])
    if counts[low] < 1:
        raise NetworkError(
            f"stepping the strip by {delta} would leave side {low} with {counts[low]} edges (it has "
            f"{graph.sides[low].count}; a side has at least 1): step by at least {1 - graph.sides[low].count}, "
            "or change that side's count on its own")
    high = max(strip, key=lambda s: counts[s])
    if counts[high] > MAX_SIDE_COUNT:
        raise NetworkError(
            f"stepping the strip by {delta} would give side {high} {counts[high]:,} edges, more than "
            f"{MAX_SIDE_COUNT:,} (quadcore.network.MAX_SIDE_COUNT): step by at most "
            f"{MAX_SIDE_COUNT - graph.sides[high].count:,}")
    return counts
