"""The one builder: realise a coarse layout as a fine quad mesh, for any counts.

A :class:`~quadcore.layout.CoarseLayout` describes a pattern. Its topology
(blocks, boundary, chords) is the same for every input that uses the same
pattern with the same padding strips; only the chord counts differ. A
:class:`FillPlan` is compiled once per topology and then realises it for any
chord counts with a fixed number of numpy operations, whatever the number of
quads and almost whatever the number of blocks:

* **Runs.** Consecutive blocks of a chord share a coarse edge and have the
  same count across the chord, so a chain of them is one regular grid, a
  *run*. Every block is put in one run. The chords that carry runs are a
  minimum vertex cover of the graph whose nodes are chords and whose edges are
  blocks (a block joins its two chords); the one with the fewest runs is
  taken (a padded rect-4 of 18 blocks becomes 5 runs), and then single blocks
  move to their other chord while that lowers an estimate of the work.
* **Vertex ids.** Coarse vertices keep their ids; then come the inner
  vertices of every coarse edge on a run's border (contiguous per edge, from
  its lower to its higher end); then the inner vertices of every run,
  row-major. The coarse edges inside a run are rows of that run.
* **Faces.** Inside a run the id of vertex ``(i, j)`` is affine in ``i`` and
  ``j``, so corner ``k`` of face ``f`` in face row ``r`` is ``E[k] - r + f``
  with ``E`` one integer per run and corner: two repeats (runs to rows, rows
  to faces) and one add write the faces of every run at once, and one
  scatter then puts the ids of each run's border vertices into the faces
  along its border. (numpy pays for every inner loop of an operation, so one
  long repeat beats one short add per row.)
* **Sizes and offsets.** Every integer a call needs (run sizes, id and face
  offsets, where each border piece goes) is an affine or quadratic function
  of the chord counts, compiled into one integer matrix over the monomials
  ``c_i c_j``: one product of gathered counts and one matrix product over
  the distinct outputs, then one gather, give all of them.
* **Layout.** Coarse vertices on the boundary sit at the fraction of their
  side's edges before them; inner ones solve the weighted convex-combination
  (Tutte) system of the coarse graph, each coarse edge weighted by the inverse
  of its count (a chain of ``n`` unit springs is one spring of stiffness
  ``1/n``). Every block is then filled by the bilinear map of its corners: a
  row of a run is a blend between its two end points, written for a whole run
  by one matrix product.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.linalg import lapack

from .layout import CoarseLayout, Edge

__all__ = ["FillPlan", "FineMesh"]


@dataclass(frozen=True)
class FineMesh:
    """The quad mesh a plan realises, vertex ids as in :mod:`quadcore.fill`."""

    faces: np.ndarray
    uv: np.ndarray
    boundary: np.ndarray


def _key(a: int, b: int) -> Edge:
    return (a, b) if a < b else (b, a)


class _Aranges:
    """Views of one stored ``arange``: for a small patch a fresh one costs more than its use.

    The stored one grows to a bounded size only; a longer range is made for its
    call, where the allocation is small beside the work, so that one huge thin
    patch does not leave hundreds of megabytes behind.
    """

    _LIMIT = 1 << 16

    def __init__(self, dtype) -> None:
        self.dtype = dtype
        self.values = np.arange(1 << 12, dtype=dtype)

    def __call__(self, n: int) -> np.ndarray:
        if n > self.values.size:
            if n > self._LIMIT:
                return np.arange(n, dtype=self.dtype)
            self.values = np.arange(min(max(n, 2 * self.values.size), self._LIMIT), dtype=self.dtype)
        return self.values[:n]


_int_range = _Aranges(np.int64)
_float_range = _Aranges(np.float64)


class _RowIndex:
    """Adds each row's index to a ``(n, 4)`` integer array, in place.

    numpy pays for every inner loop of a broadcast, so ``out += arange(n)[:, None]``
    runs ``n`` loops of four entries; adding a stored ``(n, 4)`` copy of the
    index instead is one long loop. The copy is kept to a bounded size and
    longer arrays are done in slices of it.
    """

    _LIMIT = 1 << 16

    def __init__(self) -> None:
        self.values = np.zeros((0, 4), dtype=np.int64)

    def rows(self, n: int) -> np.ndarray:
        """The stored index, ``(n, 4)``, for ``n`` up to the size limit."""
        if n > self.values.shape[0]:
            size = min(max(n, 2 * self.values.shape[0], 1 << 10), self._LIMIT)
            self.values = np.repeat(np.arange(size, dtype=np.int64), 4).reshape(size, 4)
        return self.values[:n]

    def add_to(self, out: np.ndarray, operation: np.ufunc = np.add) -> None:
        """``out[i] = operation(out[i], i)`` for every row ``i``; ``operation`` is ``np.add`` or ``np.subtract``."""
        for first in range(0, out.shape[0], self._LIMIT):
            part = out[first : first + self._LIMIT]
            operation(part, self.rows(part.shape[0]), out=part)
            if first:
                operation(part, first, out=part)


_row_index = _RowIndex()


def _column_weights(nv: int) -> np.ndarray:
    """``(4, 2 n)``, ``n >= nv``: columns ``2 .. 2 nv`` map a row's (lower x, lower y,
    rise x, rise y) to its inner points ``lower + j rise``, ``j = 1 .. nv - 1``,
    interleaved x, y. (Sliced by the caller: a call per run costs more than its product.)"""
    global _weights
    if 2 * nv > _weights.shape[1]:
        j = np.arange(2 * nv, dtype=np.float64)
        _weights = np.zeros((4, 2 * nv, 2))
        _weights[0, :, 0] = _weights[1, :, 1] = 1.0
        _weights[2, :, 0] = _weights[3, :, 1] = j
        _weights = _weights.reshape(4, -1)
    return _weights


_weights = np.zeros((4, 0))
#: Widest run row (in floats, two per point) done in one product; wider ones go in bands, so
#: the weight table stays at a quarter of a megabyte however wide a patch is.
_WIDEST_PRODUCT = 1 << 13


def _as_slice(ids: np.ndarray) -> slice | np.ndarray:
    """``ids`` as a slice if they are consecutive: writing to a slice needs no gather."""
    if ids.size and np.array_equal(ids, np.arange(ids[0], ids[0] + ids.size)):
        return slice(int(ids[0]), int(ids[0]) + ids.size)
    return ids


# ---------------------------------------------------------------------------
# Affine-quadratic functions of the chord counts, compiled into matrices.
class _Expr:
    """``linear · (counts, 1) + sum of coefficient × product of two linear forms``."""

    __slots__ = ("linear", "products")

    def __init__(self, linear: np.ndarray, products: dict | None = None) -> None:
        self.linear = linear
        self.products = products or {}

    def _lift(self, other) -> "_Expr":
        if isinstance(other, _Expr):
            return other
        constant = np.zeros_like(self.linear)
        constant[-1] = other
        return _Expr(constant)

    def __add__(self, other) -> "_Expr":
        other = self._lift(other)
        products = dict(self.products)
        for pair, c in other.products.items():
            products[pair] = products.get(pair, 0) + c
        return _Expr(self.linear + other.linear, products)

    __radd__ = __add__

    def __neg__(self) -> "_Expr":
        return self * -1

    def __sub__(self, other) -> "_Expr":
        return self + (-self._lift(other))

    def __rsub__(self, other) -> "_Expr":
        return self._lift(other) - self

    def __mul__(self, other) -> "_Expr":
        if isinstance(other, _Expr):
            if self.products or other.products:
                raise ValueError("only products of two linear forms are compiled")
            return _Expr(np.zeros_like(self.linear), {(tuple(self.linear), tuple(other.linear)): 1})
        return _Expr(self.linear * other, {pair: c * other for pair, c in self.products.items()})

    __rmul__ = __mul__


class _Program:
    """Outputs registered in order, evaluated together by two matrix products."""

    def __init__(self, n_chords: int) -> None:
        self.n = n_chords
        self.outputs: list[_Expr] = []

    def count(self, chord: int) -> _Expr:
        v = np.zeros(self.n + 1, dtype=np.int64)
        v[chord] = 1
        return _Expr(v)

    def constant(self, value: int) -> _Expr:
        v = np.zeros(self.n + 1, dtype=np.int64)
        v[-1] = value
        return _Expr(v)

    def emit(self, exprs: Sequence) -> slice:
        start = len(self.outputs)
        self.outputs.extend(e if isinstance(e, _Expr) else self.constant(e) for e in exprs)
        return slice(start, len(self.outputs))

    def compile(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``((i, j), matrix, outputs)``: all outputs are
        ``(matrix @ (c[i] * c[j]))[outputs]``, c = (counts, 1).

        Every output is written over the monomials ``c_i c_j`` (a linear term
        is ``c_i · 1``), and only the monomials some output uses are kept, so
        the matrix stays a few dozen columns wide whatever the number of
        outputs. The matrix is integer, and has one row per distinct output:
        most outputs are repeats (a line's length is in several tables) or
        small constants, and the product costs its matrix's size.
        """
        m = self.n + 1
        full = np.zeros((len(self.outputs), m, m), dtype=np.int64)
        for row, e in enumerate(self.outputs):
            full[row, :, self.n] += e.linear  # c_i * c_n, and c_n = 1
            for (a, b), c in e.products.items():
                full[row] += c * np.outer(a, b)
        # c_i c_j is c_j c_i: fold onto i <= j, which halves the matrix's width.
        full = np.triu(full + np.swapaxes(np.tril(full, -1), 1, 2)).reshape(len(self.outputs), -1)
        used = np.flatnonzero(np.any(full != 0, axis=0))
        distinct, outputs = np.unique(full[:, used], axis=0, return_inverse=True)
        return np.stack(np.divmod(used, m)), distinct, outputs.reshape(-1)


# ---------------------------------------------------------------------------
# Runs: chains of blocks along a chord.
def _rotations(block: tuple[int, int, int, int]):
    for r in range(4):
        yield block[r:] + block[:r]


def _chains(blocks, chord_of, assigned, cache: dict | None = None) -> list[tuple[int, list[tuple[int, int, int, int]]]]:
    """Chains of the blocks assigned to each chord, each block oriented so the
    chord crosses it from its edge ``(d, a)`` to its edge ``(b, c)``.

    ``cache`` keeps each chord's chains by its set of blocks, for a search
    that tries many assignments differing in a few blocks.
    """
    runs = []
    for chord in sorted(set(assigned)):
        members = [k for k, c in enumerate(assigned) if c == chord]
        key = (chord, tuple(members))
        if cache is not None and key in cache:
            runs.extend(cache[key])
            continue
        start = len(runs)
        crossing = {}
        for k in members:
            a, b, c, d = blocks[k]
            pair = [_key(b, c), _key(d, a)] if chord_of[_key(b, c)] == chord else [_key(a, b), _key(c, d)]
            crossing[k] = pair
        sharing: dict[Edge, list[int]] = {}
        for k, pair in crossing.items():
            for e in pair:
                sharing.setdefault(e, []).append(k)
        links = {k: [e for e in crossing[k] if len(sharing[e]) == 2] for k in members}
        left = set(members)
        while left:
            ends = [k for k in members if k in left and len(links[k]) < 2]
            first = ends[0] if ends else min(left)
            exit_edge = links[first][0] if links[first] else crossing[first][0]
            oriented = next(r for r in _rotations(blocks[first]) if _key(r[1], r[2]) == exit_edge)
            chain = [oriented]
            left.discard(first)
            while True:
                _, b, c, _ = chain[-1]
                following = [k for k in sharing[_key(b, c)] if k in left]
                if not following:
                    break
                k = following[0]
                turned = [r for r in _rotations(blocks[k]) if r[0] == b and r[3] == c]
                if not turned:
                    raise ValueError(f"blocks {chain[-1]} and {blocks[k]} are not oriented alike: a pattern bug")
                chain.append(turned[0])
                left.discard(k)
            runs.append((chord, chain))
        if cache is not None:
            cache[key] = runs[start:]
    return runs


#: Cost of one more run, in entries of the ragged arrays (a run's few numpy calls).
_RUN_COST = 200
#: Block assignments tried per minimum cover before the moves (more than any 3- or 4-sided pattern has).
_MAX_ASSIGNMENTS = 400


def _volume(runs, blocks, chord_of, sizes) -> int:
    """Estimated work of a decomposition: per run, its rows and border entries, and its calls."""
    total = 0
    for chord, chain in runs:
        nu = sum(sizes[chord_of[_key(a, b)]] for a, b, _, _ in chain)
        total += 3 * nu + 2 * sizes[chord] + _RUN_COST
    return total


def _runs(blocks, chord_of, n_chords, sizes):
    """The decomposition into runs with the least estimated work at chord counts ``sizes``.

    Starts from the fewest runs over the minimum vertex covers of the chord
    graph, then moves single blocks to their other chord while that lowers
    the estimate: a thin padding strip is better added to the runs that
    cross it than made a long run of its own.
    """
    pairs = [(chord_of[_key(a, b)], chord_of[_key(b, c)]) for a, b, c, _ in blocks]
    cache: dict = {}
    best = None
    for size in range(1, n_chords + 1):
        for cover in itertools.combinations(range(n_chords), size):
            chosen = set(cover)
            if not all(u in chosen or v in chosen for u, v in pairs):
                continue
            options = [[c for c in (v, u) if c in chosen] for u, v in pairs]
            # Capped: the moves below improve on any start, and a many-block core has thousands.
            for assigned in itertools.islice(itertools.product(*options), _MAX_ASSIGNMENTS):
                runs = _chains(blocks, chord_of, assigned, cache)
                if best is None or len(runs) < len(best[1]):
                    best = (list(assigned), runs)
        if best is not None:
            break
    if best is None:
        raise ValueError("a coarse layout without blocks has no runs")
    assigned, runs = best
    cost = _volume(runs, blocks, chord_of, sizes)
    improved = True
    while improved:
        improved = False
        # Moves: one block, or all blocks of one chord, to their other chord.
        moves = [[k] for k in range(len(blocks))]
        moves += [[k for k, c in enumerate(assigned) if c == chord] for chord in sorted(set(assigned))]
        for move in moves:
            trial = list(assigned)
            for k in move:
                u, v = pairs[k]
                trial[k] = u if assigned[k] == v else v
            trial_runs = _chains(blocks, chord_of, trial, cache)
            trial_cost = _volume(trial_runs, blocks, chord_of, sizes)
            if trial_cost < cost:
                assigned, runs, cost, improved = trial, trial_runs, trial_cost, True
                break
    return runs


# ---------------------------------------------------------------------------
class FillPlan:
    """A coarse layout's topology compiled for fast realisation.

    Parameters
    ----------
    layout : CoarseLayout
        Any instance of the topology (its counts are not used).
    chords : list of list of (int, int)
        The coarse edges of each chord; chord ``k`` gets ``counts[k]`` in
        :meth:`realize`.
    sizes : sequence of int, optional
        Typical count of each chord, to choose the runs (any choice builds
        the same patch; this one only decides how fast).
    """

    def __init__(self, layout: CoarseLayout, chords: list[list[Edge]], sizes: Sequence[int] | None = None) -> None:
        self.n_sides = layout.n_sides
        self.n_chords = len(chords)
        self.n_coarse = layout.n_vertices
        self.corners = np.array(layout.corners, dtype=np.int64)
        self.irregular = layout.irregular()
        chord_of = {e: k for k, members in enumerate(chords) for e in members}
        self.blocks = [tuple(f) for f in layout.faces]
        corner_ids = np.array(self.blocks, dtype=np.int64).reshape(-1, 4)
        #: every block corner, the corner after it and the one before it, as three flat gathers
        self._block_corners = (corner_ids.ravel(), corner_ids[:, (1, 2, 3, 0)].ravel(), corner_ids[:, (3, 0, 1, 2)].ravel())
        on_side = [v for v, valence, location in self.irregular if location != "interior"]
        #: (flat side vertices, irregular vertices on the boundary): what a quality-first choice minimises
        self.boundary_key = (
            sum(1 for _, valence, location in self.irregular if location == "side" and valence == 2),
            len(on_side),
        )
        #: chord of each block's first edge and of its second
        self.block_chords = [(chord_of[_key(a, b)], chord_of[_key(b, c)]) for a, b, c, _ in self.blocks]
        runs = _runs(self.blocks, chord_of, self.n_chords, sizes or [1] * self.n_chords)
        self.n_runs = len(runs)
        junctions = {_key(ch[k][0], ch[k][3]) for _, ch in runs for k in range(1, len(ch))}
        all_edges = sorted(chord_of)
        self.edges = np.array(all_edges, dtype=np.int64).reshape(-1, 2)
        self.edge_chords = np.array([chord_of[e] for e in all_edges], dtype=np.int64)
        line_edges = [e for e in all_edges if e not in junctions]
        line_index = {e: k for k, e in enumerate(line_edges)}

        prog = _Program(self.n_chords)
        count = prog.count
        n_c = self.n_coarse

        # Inner vertices of the line edges.
        line_len = [count(chord_of[e]) for e in line_edges]
        edge_start, at = [], 0
        for length in line_len:
            edge_start.append(n_c + at)
            at = length - 1 + at
        n_edge_inner = at
        # Runs: sizes, then face and vertex offsets.
        nu_of = [[count(chord_of[_key(b[0], b[1])]) for b in chain] for _, chain in runs]
        nus = [sum(nu[1:], nu[0]) for nu in nu_of]
        nvs = [count(chord) for chord, _ in runs]
        face_start, vertex_start, row_start = [], [], []
        f_at, v_at, r_at = 0, n_c + n_edge_inner, 0
        for nu, nv in zip(nus, nvs):
            face_start.append(f_at)
            vertex_start.append(v_at)
            row_start.append(r_at)
            f_at = nu * nv + f_at
            v_at = (nu - 1) * (nv - 1) + v_at
            r_at = nu + r_at
        # Rows of all runs, run after run (row 0 of each is its lower border): the inner
        # rows of run s are rows row_start[s] + 1 .. + nu - 1; its inner vertices are
        # float entries 2 vertex_start[s] onwards of uv, nu - 1 rows of 2 (nv - 1).
        self._run_table = prog.emit(
            x
            for nu, nv, v0, r0 in zip(nus, nvs, vertex_start, row_start)
            for x in (r0 + 1, r0 + nu, 2 * nv - 2, 2 * v0, (nu - 1) * (2 * nv - 2) + 2 * v0)
        )
        self._totals = prog.emit([v_at, n_edge_inner])

        # Border pieces of every run (for the scatter), then the patch boundary. The
        # runs' sides along their chains come first, all left sides and then all right
        # sides, so the ends of every row of every run are two slices of the pieces.
        pieces = []  # (directed edge, face base, face stride, slot a, slot b)
        for right in (False, True):
            for s, (_, chain) in enumerate(runs):
                nv, offset = nvs[s], face_start[s]
                for (a, b, c, d), nu in zip(chain, nu_of[s]):
                    if right:
                        pieces.append(((d, c), offset + nv - 1, nv, 3, 2))
                    else:
                        pieces.append(((a, b), offset, nv, 0, 1))
                    offset = nu * nv + offset
        for s, (_, chain) in enumerate(runs):
            pieces.append(((chain[0][0], chain[0][3]), face_start[s], 1, 0, 3))
            pieces.append(((chain[-1][1], chain[-1][2]), face_start[s] + (nus[s] - 1) * nvs[s], 1, 1, 2))
        loop = layout.boundary
        boundary_pieces = [((a, b), 0, 0, 0, 0) for a, b in zip(loop, loop[1:] + loop[:1])]
        self._fix_pieces = len(pieces)
        rows, starts, at = [], [], 0
        mirror = (0, 3, 2, 1)
        mirrored = []  # what mirroring (slot k -> mirror[k]) adds to a piece's row
        for (x, y), base, stride, sa, sb in pieces + boundary_pieces:
            e = _key(x, y)
            length, e0 = line_len[line_index[e]], edge_start[line_index[e]]
            if x < y:
                value, step = e0 - 1 - at, 1
            else:
                value, step = e0 + length - 1 + at, -1
            rows += [value, step, 4 * base + sa - 4 * stride * at, 4 * stride]
            mirrored.append((0, 0, mirror[sa] - sa, 0))
            starts.append(at)
            at = length + at
        self._piece_table = prog.emit(rows)
        self._piece_mirror = np.array(mirrored, dtype=np.int64)
        # Slot b - slot a of the face pieces, as built and mirrored. Not a fifth column of
        # the table: numpy repeats rows of 32 bytes several times faster than rows of 40.
        self._piece_deltas = tuple(
            np.array([m[sb] - m[sa] for *_, sa, sb in pieces], dtype=np.int64) for m in ((0, 1, 2, 3), mirror)
        )
        self._piece_starts = prog.emit(starts + [at])
        self._piece_ends = np.array([x for (x, _), *_ in pieces + boundary_pieces], dtype=np.int64)
        # Last entry of every piece but the boundary's, and the vertex its b is.
        self._piece_lasts = prog.emit(next_start - 1 for next_start in starts[1 : len(pieces) + 1])
        self._piece_tails = np.array([y for (_, y), *_ in pieces], dtype=np.int64)
        self._piece_lengths = prog.emit(line_len[line_index[_key(x, y)]] for (x, y), *_ in pieces + boundary_pieces)
        self._boundary_start = {v: k for k, v in enumerate(loop)}

        # Inner vertices of a line edge lo-hi of count n are evenly spaced: vertex t is at
        # lo + (t / n)(hi - lo), which is offset + id * step for its id e0 - 1 + t.
        self._line_ends = np.array(line_edges, dtype=np.int64).reshape(-1, 2)
        self._line_lengths = prog.emit(line_len)
        self._line_inner = prog.emit(length - 1 for length in line_len)
        self._line_shifts = prog.emit(1 - e0 for e0 in edge_start)
        # Faces of all runs: corner k of face f, in row r of a run, is E[run, k] - r + f, since
        # vertex (i, j) of a run has id v0 + (i - 1)(nv - 1) + (j - 1) and its face rows have nv faces.
        corner_steps = [(0, nv - 1, nv, 1) for nv in nvs]
        face_table, at = [], 0
        for nu, nv, v0, f0, steps in zip(nus, nvs, vertex_start, face_start, corner_steps):
            face_table += [v0 - nv + at - f0 + step for step in steps]
            at = nu + at
        table = prog.emit(face_table)
        ids = np.arange(table.start, table.stop).reshape(-1, 4)
        # Clockwise faces: corners 1 and 3 swap.
        self._face_table, self._face_table_reversed = ids, ids[:, (0, 3, 2, 1)]
        self._run_rows = prog.emit(nus)
        self._run_columns = prog.emit(nvs)

        # Coarse positions: boundary vertices by the fraction of their side, in the order
        # of their ids (then they are one slice of the coarse vertices, the free ones another).
        fixed, side_len = [], [None] * self.n_sides  # fixed: (vertex, side, edges before it)
        for side in range(self.n_sides):
            w = layout.side_vertices(side)
            done = prog.constant(0)
            for a, b in zip(w, w[1:]):
                done = done + count(chord_of[_key(a, b)])
                fixed.append((b, side, done))
            side_len[side] = done
        fixed.sort(key=lambda f: f[0])
        self._fixed = np.array([v for v, _, _ in fixed], dtype=np.int64)
        self._fixed_side = np.array([side for _, side, _ in fixed], dtype=np.int64)
        side_of = dict(zip(self._fixed.tolist(), self._fixed_side.tolist()))
        #: sides with a flat vertex (valence 2): on a straight side its quad has a straight angle
        self.flat_sides = frozenset(
            side_of[v] for v, valence, location in self.irregular if location == "side" and valence == 2
        )
        self._fixed_table = prog.emit([done for *_, done in fixed] + [side_len[side] for _, side, _ in fixed])
        self._frames: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        free = sorted(set(range(n_c)) - set(self._fixed.tolist()))
        self._free = np.array(free, dtype=np.int64)
        self._fixed_at, self._free_at = _as_slice(self._fixed), _as_slice(self._free)
        if free:
            # The Tutte system is sum over chords k of (1 / counts[k]) (L_k, P_k), with L_k the
            # Laplacian of chord k's coarse edges on the free vertices and P_k their pull by the
            # fixed ones: one product with the inverse counts assembles it.
            incidence = np.zeros((len(all_edges), n_c))
            rows = np.arange(len(all_edges))
            incidence[rows, self.edges[:, 0]] = 1.0
            incidence[rows, self.edges[:, 1]] = -1.0
            on_free, on_fixed = incidence[:, self._free], -incidence[:, self._fixed]
            laplacians = np.zeros((self.n_chords, len(free), len(free)))
            pulls = np.zeros((self.n_chords, len(free), self._fixed.size))
            for e, chord in enumerate(self.edge_chords):
                laplacians[chord] += np.outer(on_free[e], on_free[e])
                pulls[chord] += np.outer(on_free[e], on_fixed[e])
            self._chord_systems = np.concatenate(
                (laplacians.reshape(self.n_chords, -1), pulls.reshape(self.n_chords, -1)), axis=1
            )

        self._monomials, self._exact_matrix, self._outputs = prog.compile()
        self._matrix = self._exact_matrix.astype(np.float64)
        # Every term of an output is at most (its coefficient) x (largest count)**2, so
        # float64 sums are exact (below 2**53) for counts up to this; above, int64.
        weight = int(np.abs(self._exact_matrix).sum(axis=1).max(initial=1))
        self._float_exact_up_to = int(np.sqrt(2.0**53 / weight))

    # ---------------------------------------------------------------- values
    def _evaluate(self, counts: Sequence[int]) -> np.ndarray:
        if max(counts) <= self._float_exact_up_to:
            c = np.array([*counts, 1.0])
            distinct = (self._matrix @ (c[self._monomials[0]] * c[self._monomials[1]])).astype(np.int64)
        else:
            c = np.array([*counts, 1], dtype=np.int64)
            distinct = self._exact_matrix @ (c[self._monomials[0]] * c[self._monomials[1]])
        return distinct[self._outputs]

    def n_faces(self, counts: Sequence[int]) -> int:
        """Number of quads the plan makes for these chord counts."""
        return sum([counts[u] * counts[v] for u, v in self.block_chords])

    # -------------------------------------------------------------- geometry
    def coarse_positions(
        self, counts: Sequence[int], polygon: np.ndarray, values: np.ndarray | None = None,
        out: np.ndarray | None = None, arcs: np.ndarray | None = None,
    ) -> np.ndarray:
        """Positions of the coarse vertices, the boundary on ``polygon`` (written to ``out`` if given).

        ``polygon`` gives the position of each pattern corner; any affine
        image of the reference polygon gives the same affine image of the
        layout (both the side fractions and the Tutte system are affine
        invariant). ``arcs``, if given, bends each side into a circular arc
        that leaves the straight line between its corners at that angle
        (radians; positive to the right of the side's direction, as outwards
        on a counter-clockwise outline): a boundary vertex then sits on the
        arc at the fraction of its side's edges before it (of the angle the
        arc turns through), and the boundary between coarse vertices is
        straight.
        """
        if values is None:
            values = self._evaluate(counts)
        fractions = values[self._fixed_table]
        t = fractions[: self._fixed.size] / fractions[self._fixed.size :]
        key = polygon.tobytes() if arcs is None else polygon.tobytes() + arcs.tobytes()
        frame = self._frames.get(key)
        if frame is None:
            frame = self._frame(polygon, arcs)
            if len(self._frames) < 2 * self.n_sides:
                self._frames[key] = frame
        pos = np.empty((self.n_coarse, 2)) if out is None else out
        if len(frame) == 2:
            fixed = frame[0] + t[:, None] * frame[1]
        else:
            centre, spoke, turn = frame
            # A straight side (turn 0) is the lerp centre + t spoke, its start and its run.
            points = centre + spoke * np.where(turn == 0.0, t, np.exp(1j * turn * t))
            fixed = np.column_stack((points.real, points.imag))
        pos[self._fixed_at] = fixed
        if self._free.size:
            n_free = self._free.size
            system = (1.0 / np.array(counts, dtype=np.float64)) @ self._chord_systems
            laplacian = system[: n_free * n_free].reshape(n_free, n_free)
            _, _, solution, info = lapack.dgesv(laplacian, system[n_free * n_free :].reshape(n_free, -1) @ fixed)
            if info:
                raise ValueError(f"singular coarse Tutte system (lapack info {info}): a pattern bug")
            pos[self._free_at] = solution
        return pos

    def _frame(self, polygon: np.ndarray, arcs: np.ndarray | None) -> tuple:
        """Per orientation of the pattern: where each boundary vertex's side starts and how it runs.

        Straight sides: start and run. Arcs: per vertex the arc's centre, the
        spoke from the centre to the side's start and the angle the arc turns
        through, as complex numbers.
        """
        side = self._fixed_side
        start, end = polygon[side], polygon[(side + 1) % self.n_sides]
        if arcs is None or not np.any(arcs):
            return start, end - start
        a, b = start[:, 0] + 1j * start[:, 1], end[:, 0] + 1j * end[:, 1]
        bend = arcs[side]
        straight = bend == 0.0
        # The centre is left of the run (1j * run) by half the run over tan(bend).
        half_cot = np.where(straight, 0.0, 0.5 / np.tan(np.where(straight, 1.0, bend)))
        centre = np.where(straight, a, (a + b) / 2 + 1j * (b - a) * half_cot)
        spoke = np.where(straight, b - a, a - centre)
        return centre, spoke, 2.0 * bend

    def layout_quality(self, counts: Sequence[int], polygon: np.ndarray, arcs: np.ndarray | None = None) -> float:
        """Smallest scaled Jacobian of the quads :meth:`realize` lays out, from the coarse layout alone.

        Each block is filled by the bilinear map of its corners, and at a
        grid point ``(s, t)`` the two edges of a fine quad are the map's
        derivatives there, one a blend of the block's two sides along ``s``
        and the other of its two sides along ``t``. The angle between two
        such blends is extreme when both are at an end, so the smallest
        scaled Jacobian of the fine quads is the smallest at the blocks'
        corners: a few numpy calls, whatever the counts.
        """
        points = self.coarse_positions(counts, polygon, arcs=arcs).view(np.complex128).reshape(-1)
        corner, after, before = self._block_corners
        ahead = points[after] - points[corner]
        behind = points[before] - points[corner]
        # Im(conj(ahead) behind) is the cross product of the two edges.
        return float(((ahead.conj() * behind).imag / (np.abs(ahead) * np.abs(behind))).min())

    def layout_qualities(self, counts: np.ndarray, polygon: np.ndarray, arcs: np.ndarray | None = None) -> np.ndarray:
        """:meth:`layout_quality` for each row of ``counts`` (``(O, n_chords)``), all in one pass.

        A selection scores several fills that share a plan: their sizes,
        boundary positions, Tutte systems (one batched solve) and block
        corners are each one numpy call for all of them.
        """
        counts = np.asarray(counts, dtype=np.float64).reshape(-1, self.n_chords)
        c = np.hstack((counts, np.ones((counts.shape[0], 1))))
        distinct = (c[:, self._monomials[0]] * c[:, self._monomials[1]]) @ self._matrix.T
        fractions = distinct[:, self._outputs[self._fixed_table]]
        n_fixed = self._fixed.size
        t = fractions[:, :n_fixed] / fractions[:, n_fixed:]
        frame = self._frame(polygon, arcs)
        if len(frame) == 2:
            fixed = frame[0][..., 0] + 1j * frame[0][..., 1] + t * (frame[1][..., 0] + 1j * frame[1][..., 1])
        else:
            centre, spoke, turn = frame
            fixed = centre + spoke * np.where(turn == 0.0, t, np.exp(1j * turn * t))
        points = np.empty((counts.shape[0], self.n_coarse), dtype=np.complex128)
        points[:, self._fixed_at] = fixed
        if self._free.size:
            n_free = self._free.size
            system = (1.0 / counts) @ self._chord_systems
            laplacian = system[:, : n_free * n_free].reshape(-1, n_free, n_free)
            pull = system[:, n_free * n_free :].reshape(-1, n_free, n_fixed)
            right = pull @ np.stack((fixed.real, fixed.imag), axis=-1)
            solution = np.linalg.solve(laplacian, right)
            points[:, self._free_at] = solution[..., 0] + 1j * solution[..., 1]
        corner, after, before = self._block_corners
        ahead = points[:, after] - points[:, corner]
        behind = points[:, before] - points[:, corner]
        return ((ahead.conj() * behind).imag / (np.abs(ahead) * np.abs(behind))).min(axis=1)

    def realize(
        self, counts: Sequence[int], polygon: np.ndarray, start: int, reverse: bool = False,
        arcs: np.ndarray | None = None,
    ) -> FineMesh:
        """Build the fine mesh and its planar layout.

        Parameters
        ----------
        counts : sequence of int
            Count of every chord, each at least 1.
        polygon : numpy.ndarray
            ``(n_sides, 2)`` position of each pattern corner.
        start : int
            Coarse boundary vertex the fine boundary loop starts at.
        reverse : bool
            Emit every face (and the boundary) clockwise in the pattern's
            frame: what a mirrored placement needs to be counter-clockwise.
        arcs : numpy.ndarray, optional
            Bend the sides into arcs (see :meth:`coarse_positions`).
        """
        values = self._evaluate(counts)
        n_vertices, n_edge_inner = values[self._totals].tolist()
        n_c = self.n_coarse
        uv = np.empty((n_vertices, 2))
        self.coarse_positions(counts, polygon, values, out=uv[:n_c], arcs=arcs)

        # Pieces: each run's border, then the patch boundary, as directed coarse edges laid
        # end to end; entry k of this ragged array is affine in k within its piece.
        table = values[self._piece_table].reshape(-1, 4)
        if reverse:
            table = table + self._piece_mirror
        lengths = values[self._piece_lengths]
        starts = values[self._piece_starts]
        n_fix = int(starts[self._fix_pieces])
        fixed = self._fix_pieces

        def per_entry(column: int, pieces: int | None = None) -> np.ndarray:
            # One column of the table per entry at a time: for a thin patch there are about as
            # many entries as faces, and all four columns at once were the build's peak.
            return np.repeat(table[:pieces, column], lengths[:pieces])

        # Entry t of a piece is its line's vertex t (a) and t + 1 (b): inner vertices
        # are affine in t, the line's two end vertices are put in after.
        vertex_a = per_entry(1)
        k = _int_range(vertex_a.shape[0])
        vertex_a *= k
        vertex_a += per_entry(0)
        vertex_b = per_entry(1, fixed)
        vertex_b += vertex_a[:n_fix]
        vertex_a[starts[:-1]] = self._piece_ends
        vertex_b[values[self._piece_lasts]] = self._piece_tails
        # Face slots of the run-border entries, made before the faces: k is as large as they are.
        slots = per_entry(3, fixed)
        slots *= k[:n_fix]
        slots += per_entry(2, fixed)
        del k

        # Runs: affine ids inside (two ragged repeats, runs to rows to faces), then the
        # border ids scattered in.
        run_rows = values[self._run_rows]
        row_table = np.repeat(values[self._face_table_reversed if reverse else self._face_table], run_rows, axis=0)
        _row_index.add_to(row_table, np.subtract)
        row_columns = np.repeat(values[self._run_columns], run_rows)
        faces = np.repeat(row_table, row_columns, axis=0)
        del row_table
        _row_index.add_to(faces)
        flat = faces.reshape(-1)
        flat[slots] = vertex_a[:n_fix]
        slots += np.repeat(self._piece_deltas[1 if reverse else 0], lengths[: self._fix_pieces])
        flat[slots] = vertex_b
        # Gone before the layout is made, which needs as much again for a thin patch.
        del slots, vertex_b

        # uv, one complex number per vertex so that every numpy loop runs over vertices.
        # Line edges first: evenly spaced between their coarse ends.
        points = uv.view(np.complex128).reshape(-1)
        ends = points[self._line_ends]
        line_table = np.empty(ends.shape, dtype=np.complex128)  # offset, step
        step = np.subtract(ends[:, 1], ends[:, 0], out=line_table[:, 1])
        step /= values[self._line_lengths]
        np.multiply(values[self._line_shifts], step, out=line_table[:, 0])
        line_table[:, 0] += ends[:, 0]
        inner_counts = values[self._line_inner]
        inner = points[n_c : n_c + n_edge_inner]
        # Step, then offset, per vertex: one repeated column at a time (a thin patch's edges
        # hold about as many vertices as its faces).
        np.multiply(_float_range(n_c + n_edge_inner)[n_c:], np.repeat(line_table[:, 1], inner_counts), out=inner)
        inner += np.repeat(line_table[:, 0], inner_counts)
        # Then every inner row of a run: the bilinear map of a block is linear along a
        # row, so row i runs evenly from its left end to its right end (entry i of the
        # left and right pieces), lower + j * rise with rise = (right - lower) / nv. The
        # runs' border rows come along: two slices beat a gather of the inner ones.
        n_rows = row_columns.size
        rows = points.take(vertex_a[: 2 * n_rows].reshape(2, n_rows).T)  # lower, right (C-ordered)
        np.subtract(rows[:, 1], rows[:, 0], out=rows[:, 1])
        rows[:, 1] /= row_columns
        rows_blend = rows.view(np.float64)  # lower x, y, rise x, y
        # Runs with inner vertices; the weight table is sized by the widest of them, up to a bound.
        runs = [run for run in values[self._run_table].reshape(-1, 5).tolist() if run[0] < run[1] and run[2]]
        if runs:
            widest = max(width for _, _, width, _, _ in runs)
            weights = _column_weights(min(widest, _WIDEST_PRODUCT) // 2 + 1)
            flat_uv = uv.reshape(-1)
            for first, last, width, begin, end in runs:
                # uv(i, j) = lower_i + j rise_i for a whole run: one (rows x 4) @ (4 x columns) product.
                out = flat_uv[begin:end].reshape(last - first, width)
                if width <= _WIDEST_PRODUCT:
                    np.matmul(rows_blend[first:last], weights[:, 2 : width + 2], out=out)
                    continue
                # A very wide run, in bands of columns: lower_i + j rise_i is
                # (lower_i + j0 rise_i) + (j - j0) rise_i from a band's first column j0 + 1 on.
                for left in range(0, width, _WIDEST_PRODUCT):
                    right = min(width, left + _WIDEST_PRODUCT)
                    band = rows_blend[first:last].copy()
                    band[:, :2] += (left // 2) * band[:, 2:]
                    np.matmul(band, weights[:, 2 : right - left + 2], out=out[:, left:right])

        boundary = vertex_a[n_fix:]
        at = int(starts[self._fix_pieces + self._boundary_start[start]]) - n_fix
        if reverse:
            boundary = np.concatenate((boundary[:1], boundary[:0:-1]))
            at = -at % boundary.size
        return FineMesh(faces=faces, uv=uv, boundary=np.concatenate((boundary[at:], boundary[:at])))
