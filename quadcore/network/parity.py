"""Parity of a patch network and its minimal fix.

A patch whose side counts have an odd total cannot be filled with quads
(Proposition 1 of the paper).  Changing one side's count by one flips the
parity of the patches on both sides of it, or of its only patch if it lies on
the border of the network.  The fewest sides to change so that every patch is
even is therefore a minimum *T-join* on the dual graph:

* one node per patch and one "outside" node standing for the border of the
  network (border sides join their patch to it; it has no parity of its own,
  so it joins T exactly when the number of odd patches is odd);
* one edge per side, of weight one;
* T = the odd patches (plus the outside node as above).

A minimum T-join for non-negative weights is the union (symmetric
difference) of the shortest paths paired by a minimum-weight perfect matching
of T under shortest-path distance (Edmonds and Johnson).  Shortest paths come
from :func:`scipy.sparse.csgraph.shortest_path`.  The matching is solved
exactly by dynamic programming over subsets for up to
:data:`MAX_MATCHING_DP` nodes of T; above that the T-join is solved exactly as
a small integer program with :func:`scipy.optimize.milp` (HiGHS).  Both are
exact; neither is a heuristic.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse
from scipy.sparse.csgraph import shortest_path

from ..errors import QuadcoreError

__all__ = ["ParityError", "odd_patches", "minimal_parity_fix", "MAX_MATCHING_DP"]

#: Largest T (odd patches, plus the outside node) matched by exact subset DP.
MAX_MATCHING_DP = 16


class ParityError(QuadcoreError):
    """The odd patches of a network cannot all be made even."""


def odd_patches(patch_sides: Mapping[int, Sequence[int]], counts: Mapping[int, int]) -> list[int]:
    """Patches whose side counts add up to an odd number.

    Parameters
    ----------
    patch_sides : mapping of patch id to its side ids
    counts : mapping of side id to edge count

    Returns
    -------
    list of int
        Sorted patch ids.
    """
    return sorted(p for p, sides in patch_sides.items() if sum(counts[s] for s in sides) % 2)


def _dual_graph(patch_sides: Mapping[int, Sequence[int]]):
    """Nodes, node index, and for every node pair the sides joining them."""
    patches = sorted(patch_sides)
    index = {p: i for i, p in enumerate(patches)}
    outside = len(patches)
    users: dict[int, list[int]] = {}
    for p in patches:
        for s in patch_sides[p]:
            users.setdefault(s, []).append(index[p])
    edges: dict[tuple[int, int], list[int]] = {}
    for s, nodes in users.items():
        if len(nodes) > 2:
            raise ParityError(f"side {s} borders {len(nodes)} patches; a side borders at most two")
        a, b = (nodes[0], outside) if len(nodes) == 1 else sorted(nodes)
        if a == b:
            raise ParityError(f"side {s} appears twice in one patch")
        edges.setdefault((a, b), []).append(s)
    return patches, index, outside, edges, users


def _min_perfect_matching(distance: np.ndarray) -> list[tuple[int, int]]:
    """Exact minimum-weight perfect matching of a small complete graph."""
    n = len(distance)

    @lru_cache(maxsize=None)
    def best(mask: int) -> tuple[float, tuple]:
        if mask == 0:
            return 0.0, ()
        first = (mask & -mask).bit_length() - 1
        rest = mask & ~(1 << first)
        choice = (np.inf, ())
        other_mask = rest
        while other_mask:
            bit = other_mask & -other_mask
            other = bit.bit_length() - 1
            other_mask &= ~bit
            cost = distance[first, other]
            if not np.isfinite(cost):
                continue
            tail_cost, tail = best(rest & ~bit)
            if cost + tail_cost < choice[0]:
                choice = (cost + tail_cost, ((first, other),) + tail)
        return choice

    cost, pairs = best((1 << n) - 1)
    if not np.isfinite(cost):
        raise ParityError("some odd patches are in a part of the network that no side change can make even")
    return list(pairs)


def _t_join_milp(patches, outside, edges, odd_nodes, weight) -> list[int]:
    """Exact minimum T-join as an integer program (for large T)."""
    from scipy.optimize import LinearConstraint, milp

    edge_list = [(a, b, min(sides, key=weight)) for (a, b), sides in sorted(edges.items())]
    n_edges, n_nodes = len(edge_list), len(patches)
    # Variables: one binary per dual edge, then one integer slack per patch:
    # sum of chosen edges at a patch minus twice its slack equals its parity.
    rows, cols, values = [], [], []
    for e, (a, b, _) in enumerate(edge_list):
        for node in (a, b):
            if node != outside:
                rows.append(node)
                cols.append(e)
                values.append(1.0)
    for v in range(n_nodes):
        rows.append(v)
        cols.append(n_edges + v)
        values.append(-2.0)
    matrix = scipy.sparse.csr_matrix((values, (rows, cols)), shape=(n_nodes, n_edges + n_nodes))
    parity = np.zeros(n_nodes)
    parity[[v for v in odd_nodes if v != outside]] = 1.0
    cost = np.concatenate([[float(weight(side)) for _, _, side in edge_list], np.zeros(n_nodes)])
    upper = np.concatenate([np.ones(n_edges), np.full(n_nodes, np.inf)])
    result = milp(cost, constraints=LinearConstraint(matrix, parity, parity),
                  integrality=np.ones(n_edges + n_nodes), bounds=(np.zeros(n_edges + n_nodes), upper))
    if not result.success:
        raise ParityError("some odd patches are in a part of the network that no side change can make even")
    chosen = np.flatnonzero(np.round(result.x[:n_edges]) == 1)
    return sorted(edge_list[e][2] for e in chosen)


def minimal_parity_fix(patch_sides: Mapping[int, Sequence[int]], counts: Mapping[int, int],
                       weights: Mapping[int, float] | None = None) -> list[int]:
    """The fewest sides whose counts must change by one to make every patch even.

    Parameters
    ----------
    patch_sides : mapping of patch id to its side ids
    counts : mapping of side id to edge count
    weights : mapping of side id to a positive weight, optional
        What changing each side costs (1 each by default: the fewest sides);
        a symmetric network weighs a pair of mirror sides, changed together, 2.

    Returns
    -------
    list of int
        Sorted side ids; each must change by exactly one (up or down).  Empty
        when every patch is already even.  Where several fixes are minimal,
        one of them.

    Raises
    ------
    ParityError
        If no set of changes makes every patch even, or a side borders more
        than two patches.
    """
    patches, index, outside, edges, _ = _dual_graph(patch_sides)
    odd = [index[p] for p in odd_patches(patch_sides, counts)]
    if not odd:
        return []
    terminals = odd + ([outside] if len(odd) % 2 else [])
    def weight(side: int) -> float:
        return 1.0 if weights is None else float(weights[side])

    if len(terminals) > MAX_MATCHING_DP:
        return _t_join_milp(patches, outside, edges, terminals, weight)
    n_nodes = outside + 1
    pairs = np.array(list(edges), dtype=np.int64).reshape(-1, 2)
    # Of several sides joining two nodes, the cheapest stands for them.
    cheapest = {pair: min(sides, key=weight) for pair, sides in edges.items()}
    graph = scipy.sparse.coo_matrix(([weight(cheapest[tuple(p)]) for p in pairs.tolist()], (pairs[:, 0], pairs[:, 1])),
                                    shape=(n_nodes, n_nodes)).tocsr()
    distances, predecessors = shortest_path(graph, directed=False, unweighted=weights is None,
                                            indices=terminals, return_predecessors=True)
    matching = _min_perfect_matching(distances[:, terminals])
    chosen: set[int] = set()
    for i, j in matching:
        node, source = terminals[j], terminals[i]
        while node != source:
            previous = predecessors[i, node]
            side = cheapest[(min(node, previous), max(node, previous))]
            # Paths that share a side cancel there: a symmetric difference.
            chosen ^= {side}
            node = previous
    return sorted(chosen)
