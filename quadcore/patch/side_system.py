"""Whole, non-negative solutions of a pattern's side equations, without a general solver.

A pattern of the SGP 2014 follow-up (two, five and six sides) fixes its side
counts as ``l = base + S P + B X``: ``P`` is one padding per side (a strip
along side ``i`` adds one edge to each neighbour of ``i``, so ``S`` is the
polygon's neighbour matrix) and ``X`` the free edge loops (``B`` counts each
loop's ends on each side). For two, five and six sides ``S`` is invertible
and ``D = 2 S^-1`` is integral, so the loops fix the paddings,
``P = (D r - E X) / 2`` with ``r = l - base`` and ``E = D B``. What is left
is a handful of loop counts (at most four) with

* ``E X <= D r - 2 lower`` (every padding at least its lower bound),
* ``lower_x <= X <= upper_x`` (loops the caller holds, or just ``X >= 0``),
* ``E X = D r (mod 2)`` (whole paddings).

The parity condition is a lattice: ``X = X0 + L T`` for every integer ``T``,
``L`` a basis of ``{X : E X = 0 (mod 2)}`` and ``X0`` in ``{0, 1}^k`` looked
up by the parity of ``D r``. The inequalities are then a small polytope in
``T``. It is projected onto ``T1``, ``(T1, T2)``, ... once per pattern by
Fourier-Motzkin elimination, each projected bound kept as a combination of
the right-hand sides, so that a solution is found by choosing ``T1`` in its
range, then ``T2`` in what is left, and so on: two small matrix products per
choice, whatever the counts. The projections are exact over the reals; over
the integers a choice can leave no room further down, and the search then
tries the next value, so the answer is exact (the tests check it against
brute force on every small input).
"""

from __future__ import annotations

import itertools
import math
from typing import Iterator, Sequence

import numpy as np

__all__ = ["SideSystem", "UNBOUNDED"]

#: Stands for "no upper bound" on a loop: far above any count a patch within MAX_FACES has, and
#: small enough that the integer combinations of bounds stay exact in int64.
UNBOUNDED = 1 << 40


def neighbour_matrix(n_sides: int) -> np.ndarray:
    """``S[i, j]``: edges a padding strip along side ``j`` adds to side ``i`` (2 for a two-sided patch)."""
    s = np.zeros((n_sides, n_sides), dtype=np.int64)
    for j in range(n_sides):
        s[(j - 1) % n_sides, j] += 1
        s[(j + 1) % n_sides, j] += 1
    return s


def _parity_lattice(e: np.ndarray) -> tuple[np.ndarray, dict[tuple[int, ...], np.ndarray]]:
    """A basis of ``{X : E X = 0 (mod 2)}`` and one ``X0`` in ``{0, 1}^k`` per reachable parity of ``E X``.

    Row-reduced over GF(2), every free column ``f`` gives a kernel vector with
    a 1 at ``f`` and 0 at the other free columns; with ``2 e_p`` for each
    pivot column ``p`` they span the lattice.
    """
    k = e.shape[1]
    m = (e % 2).astype(np.int64)
    pivots, row = [], 0
    for col in range(k):
        hit = next((i for i in range(row, m.shape[0]) if m[i, col]), None)
        if hit is None:
            continue
        m[[row, hit]] = m[[hit, row]]
        for i in range(m.shape[0]):
            if i != row and m[i, col]:
                m[i] = (m[i] + m[row]) % 2
        pivots.append(col)
        row += 1
    basis = []
    for col in range(k):
        if col in pivots:
            vector = np.zeros(k, dtype=np.int64)
            vector[col] = 2
        else:
            vector = np.zeros(k, dtype=np.int64)
            vector[col] = 1
            for r, p in enumerate(pivots):
                vector[p] = m[r, col]
        basis.append(vector)
    lattice = np.array(basis, dtype=np.int64).T.reshape(k, k)
    residues: dict[tuple[int, ...], np.ndarray] = {}
    for x0 in itertools.product((0, 1), repeat=k):
        x0 = np.array(x0, dtype=np.int64)
        residues.setdefault(tuple((e @ x0) % 2), x0)
    return lattice, residues


def _eliminate(a: np.ndarray, combos: np.ndarray, supports: list[frozenset], eliminated: int):
    """One Fourier-Motzkin step: drop the last variable of ``a T <= combos h``."""
    last = a[:, -1]
    keep = [i for i in range(a.shape[0]) if last[i] == 0]
    rows = [(a[i, :-1], combos[i], supports[i]) for i in keep]
    for p in np.flatnonzero(last > 0):
        for q in np.flatnonzero(last < 0):
            support = supports[p] | supports[q]
            if len(support) > eliminated + 1:  # Chernikov: such a combination is implied by others
                continue
            row = -last[q] * a[p] + last[p] * a[q]
            combo = -last[q] * combos[p] + last[p] * combos[q]
            divisor = math.gcd(*map(int, row), *map(int, combo)) or 1
            rows.append((row[:-1] // divisor, combo // divisor, support))
    unique: dict[bytes, tuple] = {}
    for row, combo, support in rows:
        unique.setdefault(row.tobytes() + combo.tobytes(), (row, combo, support))
    rows = list(unique.values())
    width = a.shape[1] - 1
    return (
        np.array([r for r, _, _ in rows], dtype=np.int64).reshape(len(rows), width),
        np.array([c for _, c, _ in rows], dtype=np.int64).reshape(len(rows), combos.shape[1]),
        [s for _, _, s in rows],
    )


class _Level:
    """The projection onto ``T1..Tj``: rows that bound ``Tj`` from above and from below."""

    def __init__(self, a: np.ndarray, combos: np.ndarray) -> None:
        last = a[:, -1] if a.shape[1] else np.zeros(a.shape[0], dtype=np.int64)
        up, down = last > 0, last < 0
        self.up_earlier, self.up_combo, self.up_coef = a[up, :-1], combos[up], last[up]
        self.down_earlier, self.down_combo, self.down_coef = a[down, :-1], combos[down], -last[down]

    def bounds(self, h: np.ndarray, chosen: np.ndarray) -> tuple[int, int]:
        """Whole range of ``Tj`` left by the right-hand sides ``h`` and ``T1..T(j-1) = chosen``."""
        # a_j T_j <= c h - a_<j T_<j: an upper bound where a_j > 0; where a_j = -b < 0,
        # T_j >= -(c h - a_<j T_<j) / b.
        upper = (self.up_combo @ h - self.up_earlier @ chosen) // self.up_coef
        lower = -((self.down_combo @ h - self.down_earlier @ chosen) // self.down_coef)
        return int(lower.max(initial=-UNBOUNDED)), int(upper.min(initial=UNBOUNDED))


def _outwards(lo: int, hi: int) -> Iterator[int]:
    """``lo..hi`` from the middle outwards (nothing if ``lo > hi``)."""
    if lo > hi:
        return
    middle = (lo + hi) // 2
    yield middle
    for distance in range(1, max(middle - lo, hi - middle) + 1):
        if middle + distance <= hi:
            yield middle + distance
        if middle - distance >= lo:
            yield middle - distance


class SideSystem:
    """The side equations ``l = base + S P + B X`` of one pattern, ready to be solved for many ``l``.

    Parameters
    ----------
    base : sequence of int
        The core's side counts.
    loop_ends : array_like
        ``(n_sides, k)``: how many ends each free loop has on each side.
    """

    def __init__(self, base: Sequence[int], loop_ends) -> None:
        self.n_sides = len(base)
        self.base = np.array(base, dtype=np.int64)
        ends = np.array(loop_ends, dtype=np.int64).reshape(self.n_sides, -1)
        self.n_loops = ends.shape[1]
        s = neighbour_matrix(self.n_sides)
        d = np.rint(2.0 * np.linalg.inv(s)).astype(np.int64)
        if not np.array_equal(s @ d, 2 * np.eye(self.n_sides, dtype=np.int64)):
            raise ValueError(f"2 S^-1 is not integral for {self.n_sides} sides")
        self._d, self._e = d, d @ ends
        self._lattice, self._residues = _parity_lattice(self._e)
        k = self.n_loops
        # Rows of G T <= h: paddings at least their lower bounds, loops at least and at most theirs.
        g = np.vstack((self._e @ self._lattice, -self._lattice, self._lattice))
        a, combos = g, np.eye(g.shape[0], dtype=np.int64)
        supports = [frozenset({i}) for i in range(g.shape[0])]
        levels = [_Level(a, combos)]
        for eliminated in range(1, k + 1):
            a, combos, supports = _eliminate(a, combos, supports, eliminated)
            levels.append(_Level(a, combos))
        self._levels = levels[::-1]  # _levels[j] bounds T_j (1-based); _levels[0]: no variable left
        self._feasible_combos = combos[np.all(a == 0, axis=1)] if a.size or combos.size else combos

    # ------------------------------------------------------------------ helpers
    def paddings(self, sides: Sequence[int], loops: np.ndarray) -> np.ndarray:
        """The paddings ``P`` these loops give (whole when the loops are a solution)."""
        r = np.asarray(sides, dtype=np.int64) - self.base
        return (self._d @ r - self._e @ loops) // 2

    def right_hand_sides(self, sides, lower_p=None, lower_x=None, upper_x=None) -> tuple[np.ndarray, np.ndarray]:
        """For each row of ``sides`` (``(O, n_sides)``), the right-hand sides ``h`` and the loops ``X0``.

        A row whose parity no loops can make whole gets ``h`` of -1 everywhere
        (no solution) and ``X0`` of 0.
        """
        sides = np.asarray(sides, dtype=np.int64).reshape(-1, self.n_sides)
        k = self.n_loops
        lower_p = np.zeros(self.n_sides, dtype=np.int64) if lower_p is None else np.asarray(lower_p, dtype=np.int64)
        lower_x = np.zeros(k, dtype=np.int64) if lower_x is None else np.asarray(lower_x, dtype=np.int64)
        upper_x = np.full(k, UNBOUNDED, dtype=np.int64) if upper_x is None else np.asarray(upper_x, dtype=np.int64)
        dr = (sides - self.base) @ self._d.T
        x0 = np.zeros((sides.shape[0], k), dtype=np.int64)
        whole = np.ones(sides.shape[0], dtype=bool)
        for o, parity in enumerate((dr % 2).tolist()):
            found = self._residues.get(tuple(parity))
            if found is None:
                whole[o] = False
            else:
                x0[o] = found
        h = np.hstack((dr - 2 * lower_p - x0 @ self._e.T, x0 - lower_x, upper_x - x0))
        h[~whole] = -1
        return h, x0

    def real_feasible(self, h: np.ndarray, asked: np.ndarray) -> np.ndarray:
        """``(O, S)``: whether rows ``h`` with each padding raised by ``asked[s]`` (``(S, n_sides)``)
        have a real solution (a whole one nearly always, and :meth:`complete` says which)."""
        f = self._feasible_combos
        base = h @ f.T  # (O, F)
        raised = 2 * asked @ f[:, : self.n_sides].T  # (S, F)
        ok = np.all(base[:, None, :] >= raised[None, :, :], axis=2)
        ok[(h < 0).all(axis=1)] = False
        return ok

    def complete(self, h: np.ndarray, x0: np.ndarray) -> np.ndarray | None:
        """Loops ``X`` for one row of right-hand sides, each choice in the middle of what is left."""
        if (h < 0).all() or (self._feasible_combos.size and (self._feasible_combos @ h < 0).any()):
            return None
        t = self._first(h, [])
        return None if t is None else x0 + self._lattice @ np.array(t, dtype=np.int64)

    def complete_all(self, h: np.ndarray, x0: np.ndarray) -> list[np.ndarray | None]:
        """:meth:`complete` for every row of ``h`` (``(O, m)``), level by level for all rows at once."""
        rows = h.shape[0]
        feasible = ~(h < 0).all(axis=1)
        if self._feasible_combos.size:
            feasible &= (h @ self._feasible_combos.T >= 0).all(axis=1)
        t = np.zeros((rows, self.n_loops), dtype=np.int64)
        stuck = ~feasible
        for j in range(1, self.n_loops + 1):
            level = self._levels[j]
            upper = (h @ level.up_combo.T - t[:, : j - 1] @ level.up_earlier.T) // level.up_coef
            lower = -((h @ level.down_combo.T - t[:, : j - 1] @ level.down_earlier.T) // level.down_coef)
            lo = lower.max(axis=1, initial=-UNBOUNDED)
            hi = upper.min(axis=1, initial=UNBOUNDED)
            stuck |= lo > hi
            t[:, j - 1] = (lo + hi) // 2
        loops = x0 + t @ self._lattice.T
        # A row whose middle choices leave no room further down searches on its own.
        return [
            None if not feasible[o] else self.complete(h[o], x0[o]) if stuck[o] else loops[o]
            for o in range(rows)
        ]

    def solve(self, sides: Sequence[int], lower_p=None, lower_x=None, upper_x=None) -> np.ndarray | None:
        """Loops ``X`` for these sides, each choice in the middle of what is left, or ``None``.

        Parameters
        ----------
        sides : sequence of int
            Side counts ``l``.
        lower_p : array_like, optional
            Least padding per side (default 0).
        lower_x, upper_x : array_like, optional
            Least and most of each loop (default 0 and unbounded).
        """
        h, x0 = self.right_hand_sides(sides, lower_p, lower_x, upper_x)
        return self.complete(h[0], x0[0])

    def _first(self, h: np.ndarray, chosen: list[int]) -> list[int] | None:
        j = len(chosen)
        if j == self.n_loops:
            return chosen
        lo, hi = self._levels[j + 1].bounds(h, np.array(chosen, dtype=np.int64))
        # The middle first, then outwards: over the reals every value in range completes, and
        # over the integers nearly every one.
        for value in _outwards(lo, hi):
            found = self._first(h, chosen + [value])
            if found is not None:
                return found
        return None

    def solutions(self, sides: Sequence[int], lower_p=None, lower_x=None, upper_x=None) -> Iterator[np.ndarray]:
        """Every loop vector ``X`` for these sides, lexicographically in ``T`` (a generator)."""
        h, x0 = self.right_hand_sides(sides, lower_p, lower_x, upper_x)
        h, x0 = h[0], x0[0]
        if (h < 0).all() or (self._feasible_combos.size and (self._feasible_combos @ h < 0).any()):
            return
        stack = [np.zeros(0, dtype=np.int64)]
        while stack:
            chosen = stack.pop()
            if chosen.size == self.n_loops:
                yield x0 + self._lattice @ chosen
                continue
            lo, hi = self._levels[chosen.size + 1].bounds(h, chosen)
            stack.extend(np.append(chosen, value) for value in range(hi, lo - 1, -1))

    def loop_range(self, sides: Sequence[int], loops: np.ndarray, which: int, lower_p) -> tuple[int, int, int]:
        """``(lo, hi, step)`` of loop ``which`` with the other loops held: the values that keep every
        padding at least ``lower_p`` and whole, ``lo, lo + step, ..., hi``."""
        r = np.asarray(sides, dtype=np.int64) - self.base
        column = self._e[:, which]
        others = loops.copy()
        others[which] = 0
        room = self._d @ r - 2 * np.asarray(lower_p, dtype=np.int64) - self._e @ others  # column * x <= room
        up, down = column > 0, column < 0
        hi = int((room[up] // column[up]).min(initial=UNBOUNDED))
        lo = max(0, int((-(room[down] // -column[down])).max(initial=0)))
        step = 1 if not (column % 2).any() else 2
        offset = int(loops[which]) % step
        lo += (offset - lo) % step
        hi -= (hi - offset) % step
        return lo, hi, step
