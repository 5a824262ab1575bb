"""Default edge counts: from a side's length and the target edge length, even, and matched along quad strips.

A side whose count the user never set gets a *default* count, so that a
network sketched without touching a count needs no parity fix:

* even: ``2 * round(length / (2 * target))``, at least 2, so every patch of
  default sides has an even total (Proposition 1) whatever its shape;
* matched along quad strips (:mod:`quadcore.network.strips`): opposite sides
  of a 4-sided patch get the same count, so a grid of sketched patches is a
  grid (rect-0) rather than padded patterns that differ by two edges.  The
  sides of a strip that may be recounted share one count: the count of the
  strip's other sides when they agree (a user's choice, or the count the
  strip has already, spreads along it), otherwise the even count of the
  recounted sides' mean length.  A common count that would make an even
  patch odd (a user's odd count reaching a patch of another shape at the
  strip's end) is not taken; the even count of the mean length is.

Which sides may be recounted depends on the edit: every default side when
the target edge length changes (:meth:`PatchNetwork.set_target_edge_length`);
only the default sides of a new patch that border no other patch when a
patch is added (:meth:`PatchNetwork.add_patch`, and the patches a stroke
closes), so adding a patch never changes a count its neighbours see and
undoing it has only its own sides to put back.  The rule only reads the
graph and proposes counts; the facade applies them.
"""

from __future__ import annotations

import math
from typing import Iterable

from .graph import MAX_SIDE_COUNT, NetworkGraph
from .strips import quad_strip

__all__ = ["even_count", "strip_defaults"]


def even_count(length: float, target: float) -> int:
    """The even edge count whose edges come closest to ``target`` along ``length`` (2 to MAX_SIDE_COUNT)."""
    pairs = length / (2.0 * target)
    whole = MAX_SIDE_COUNT // 2 if not math.isfinite(pairs) or pairs >= MAX_SIDE_COUNT // 2 else round(pairs)
    return 2 * min(MAX_SIDE_COUNT // 2, max(1, whole))


def _parity_kept(graph: NetworkGraph, proposal: dict[int, int]) -> bool:
    """Whether giving these sides these counts leaves every even patch they border even."""
    flips: dict[int, int] = {}
    for s, count in proposal.items():
        if (count - graph.sides[s].count) % 2:
            for p in graph.side_patches.get(s, ()):
                flips[p] = flips.get(p, 0) ^ 1
    for p, flipped in flips.items():
        if flipped and sum(graph.sides[s].count for s in graph.patches[p].sides) % 2 == 0:
            return False
    return True


def strip_defaults(graph: NetworkGraph, side_ids: Iterable[int], target: float) -> dict[int, int]:
    """The default counts of some sides, matched along their strips: side id to the count the rule gives it.

    Parameters
    ----------
    graph : NetworkGraph
    side_ids : iterable of int
        The sides that may be recounted (those whose count is not a default
        are left out); the other sides of their strips keep their counts.
    target : float
        The target edge length.

    Returns
    -------
    dict
        Only the sides whose count the rule changes.
    """
    changeable = {s for s in side_ids if graph.sides[s].count_is_default}
    done: set[int] = set()
    changes: dict[int, int] = {}
    for s in sorted(changeable):
        if s in done:
            continue
        strip = quad_strip(graph, s)
        done.update(strip)
        defaults = sorted(t for t in strip if t in changeable)
        chosen = {graph.sides[t].count for t in strip if t not in changeable}
        measured = even_count(math.fsum(graph.sides[t].length for t in defaults) / len(defaults), target)
        options = ([chosen.pop()] if len(chosen) == 1 else []) + [measured]
        for count in options:
            proposal = {t: count for t in defaults if graph.sides[t].count != count}
            if _parity_kept(graph, proposal):
                changes.update(proposal)
                break
    return changes
