"""Benchmark of quadcore.quadrangulate: ``python bench/bench_quadrangulate.py [--quick]``.

Each figure is the best of several runs. The baseline is plain numpy
building the face array of a regular grid with the same number of faces,
timed in the same run, so the ratio says what our topology *and* layout
cost on top of the cheapest possible face array.

``quadcore`` is the whole public call (checks, pattern selection, controls,
coarse layout, build) with the paper's selection; ``quality`` the same call
with ``selection="quality"`` (every fill scored, then the best built);
``build`` is the compiled builder alone
(:meth:`quadcore.fill.FillPlan.realize`, which includes the coarse layout's
solve). Nothing is memoised per input: the only caches are one compiled
plan per pattern topology, so repeating one input measures a cold build.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import quadcore


def grid_faces(rows: int, columns: int) -> np.ndarray:
    """The baseline: face array of a rows x columns grid of quads."""
    ids = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    return np.stack((ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]), axis=-1).reshape(-1, 4)


def best_times(functions, budget: float = 0.5, repeats: int = 7) -> list[float]:
    """Best time per call of each function, their batches interleaved.

    This machine's speed drifts by up to 2x within seconds (shared cores), and
    small numpy calls drift more than memory-bound ones, so the functions
    compared are timed in alternating batches: a slow spell hits all of them.
    """
    numbers = []
    for function in functions:
        function()
        start = time.perf_counter()
        function()
        once = time.perf_counter() - start
        numbers.append(max(1, int(budget / len(functions) / repeats / max(once, 1e-7))))
    best = [float("inf")] * len(functions)
    for _ in range(repeats):
        for k, (function, number) in enumerate(zip(functions, numbers)):
            start = time.perf_counter()
            for _ in range(number):
                function()
            best[k] = min(best[k], (time.perf_counter() - start) / number)
    return best


CASES = [
    [4, 4, 4, 4],
    [10, 2, 2, 2],
    [13, 4, 4, 3],
    [10, 5, 3],
    # the slowest quality choices: 24 edges, the most for which every control choice is scored
    [5, 7, 12],
    [11, 13],
    # about 10k quads: one of each pattern family
    [100, 100, 100, 100],
    [115, 105, 100, 90],
    [160, 112, 90, 60],
    [1000, 20, 10, 20],
    [330, 60, 30, 10],
    [150, 120, 100],
    [300, 60, 60],
    [220, 100, 60],
    # about 20k and 40k quads, the same families: where the fixed cost per call stops mattering
    [141, 141, 141, 141],
    [162, 149, 141, 128],
    [226, 158, 127, 85],
    [1550, 20, 10, 20],
    [467, 85, 42, 14],
    [212, 170, 142],
    [380, 76, 76],
    [311, 141, 86],
    [200, 200, 200, 200],
    [230, 210, 200, 180],
    [320, 224, 180, 120],
    [3100, 20, 10, 20],
    [660, 120, 60, 20],
    [300, 240, 200],
    [530, 110, 110],
    [440, 200, 120],
    [316, 316, 316, 316],
    [400, 300, 250, 150],
    [1000, 300, 200, 100],
    [600, 400, 300],
    [1000, 1000, 1000, 1000],
    [1800, 900, 500, 300],
    [2000, 900, 700],
    # about 10k quads, one of each two-, five- and six-sided pattern (digon-1, the default only for
    # [2, 2], forced)
    [70, 292],
    ([100, 100], "digon-1"),
    [129, 11, 137, 104, 109],
    [44, 163, 128, 19, 88],
    [69, 23, 89, 109, 94],
    [32, 72, 145, 119, 58],
    [75, 149, 8, 44, 113, 111],
    [133, 76, 53, 37, 16, 137],
    [125, 145, 26, 37, 11, 122],
    [74, 10, 55, 33, 178, 56],
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    budget = 0.45 if args.quick else 1.8
    print(f"{'sides':>28} {'pattern':>7} {'faces':>9} {'quadcore':>11} {'build':>11} {'numpy grid':>11} "
          f"{'ratio':>6} {'build':>6} {'ns/face':>8} {'quality':>11} {'choice':>7}")
    for case in CASES:
        sides, forced = case if isinstance(case, tuple) else (case, {})
        forced = {"pattern": forced} if forced else {}
        patch = quadcore.quadrangulate(sides, **forced)
        chosen = quadcore.quadrangulate(sides, selection="quality", **forced)
        faces = patch.n_faces
        rows = max(1, int(round(np.sqrt(faces))))
        columns = max(1, faces // rows)
        ours, built, base, quality = best_times(
            [lambda: quadcore.quadrangulate(sides, **forced), _builder(patch), lambda: grid_faces(rows, columns),
             lambda: quadcore.quadrangulate(sides, selection="quality", **forced)], budget
        )
        print(
            f"{str(sides):>28} {patch.pattern:>7} {faces:>9} {ours * 1e3:>9.3f}ms {built * 1e3:>9.3f}ms "
            f"{base * 1e3:>9.3f}ms {ours / base:>6.2f} {built / base:>6.2f} {ours / faces * 1e9:>8.1f} "
            f"{quality * 1e3:>9.3f}ms {chosen.pattern:>7}"
        )


def _builder(patch):
    """The build step of ``patch`` alone, as :func:`quadcore.quadrangulate` runs it."""
    from quadcore.patterns import PATTERNS
    from quadcore.shapes import SHAPES

    plan, counts = PATTERNS[patch.pattern].plan(patch.pattern_sides, patch.controls)
    shape = SHAPES[patch.n_sides]
    polygon = shape.caller_polygon(patch.rotation, patch.mirrored)
    arcs = shape.caller_arcs(patch.rotation, patch.mirrored)
    start = int(plan.corners[shape.corner_source(patch.rotation, patch.mirrored)[0]])
    return lambda: plan.realize(counts, polygon, start=start, reverse=patch.mirrored, arcs=arcs)


if __name__ == "__main__":
    main()
