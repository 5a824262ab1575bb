"""A spatial index of the sides' bounding boxes, so a stroke looks only at the sides near it.

A stroke (:mod:`quadcore.network.strokes`) needs the sides its walk may
cross and the side nearest each end.  Scanning every side costs some 15-20 µs
a side (and locates every side's curve on the mesh the first time), so the
graph keeps every side's box in arrays, updated per side as sides are
inserted, deleted or re-curved (:meth:`SideBoxes.mark`), and a query is one
vectorised comparison: its cost does not grow with the sides in Python.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SideBoxes"]


class SideBoxes:
    """Axis-aligned boxes of the sides, by id, with lazy per-side updates.

    Parameters
    ----------
    sides : dict of int to Side
        The graph's side table (read when a marked side's box is needed).
    """

    def __init__(self, sides: dict) -> None:
        self._sides = sides
        self._row: dict[int, int] = {}  # side id -> row
        self._ids = np.full(16, -1, dtype=np.int64)
        self._lows = np.full((16, 3), np.inf)
        self._highs = np.full((16, 3), -np.inf)
        self._free: list[int] = []
        self._used = 0
        self._marked: set[int] = set()

    def mark(self, side_id: int) -> None:
        """A side was inserted, deleted or given a new curve: its box is worked out again when next asked."""
        self._marked.add(side_id)

    def _refresh(self) -> None:
        for s in self._marked:
            side = self._sides.get(s)
            row = self._row.get(s)
            if side is None or side.curve is None or not len(side.curve):
                if row is not None:
                    del self._row[s]
                    self._ids[row], self._lows[row], self._highs[row] = -1, np.inf, -np.inf
                    self._free.append(row)
                continue
            if row is None:
                row = self._free.pop() if self._free else self._grow()
                self._row[s] = row
            self._ids[row] = s
            self._lows[row] = side.curve.min(axis=0)
            self._highs[row] = side.curve.max(axis=0)
        self._marked.clear()

    def _grow(self) -> int:
        if self._used == len(self._ids):
            extra = len(self._ids)
            self._ids = np.r_[self._ids, np.full(extra, -1, dtype=np.int64)]
            self._lows = np.vstack([self._lows, np.full((extra, 3), np.inf)])
            self._highs = np.vstack([self._highs, np.full((extra, 3), -np.inf)])
        self._used += 1
        return self._used - 1

    def meeting(self, low, high) -> list[int]:
        """Ids of the sides whose boxes meet the box from ``low`` to ``high``, in increasing order."""
        if self._marked:
            self._refresh()
        used = slice(0, self._used)
        hit = (self._lows[used] <= np.asarray(high)).all(axis=1) & (self._highs[used] >= np.asarray(low)).all(axis=1)
        return sorted(int(s) for s in self._ids[used][hit])
