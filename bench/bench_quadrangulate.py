"""Benchmark of quadcore.quadrangulate: ``python bench/bench_quadrangulate.py [--quick]``.

Each figure is the best of several runs. The baseline is plain numpy
building the face array of a regular grid with the same number of faces,
timed in the same run, so the ratio says what our topology *and* layout
cost on top of the cheapest possible face array.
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


def best_time(function, budget: float = 0.5, repeats: int = 5) -> float:
    function()
    start = time.perf_counter()
    function()
    once = time.perf_counter() - start
    number = max(1, int(budget / repeats / max(once, 1e-7)))
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            function()
        runs.append((time.perf_counter() - start) / number)
    return min(runs)


CASES = [
    [4, 4, 4, 4],
    [10, 2, 2, 2],
    [13, 4, 4, 3],
    [10, 5, 3],
    [100, 100, 100, 100],
    [130, 90, 70, 50],
    [300, 60, 30, 10],
    [200, 100, 60],
    [316, 316, 316, 316],
    [400, 300, 250, 150],
    [1000, 300, 200, 100],
    [600, 400, 300],
    [1000, 1000, 1000, 1000],
    [1800, 900, 500, 300],
    [2000, 900, 700],
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    budget = 0.15 if args.quick else 0.6
    print(f"{'sides':>26} {'pattern':>7} {'faces':>9} {'quadcore':>11} {'numpy grid':>11} {'ratio':>6} {'ns/face':>8}")
    for sides in CASES:
        patch = quadcore.quadrangulate(sides)
        faces = patch.n_faces
        rows = max(1, int(round(np.sqrt(faces))))
        columns = max(1, faces // rows)
        ours = best_time(lambda: quadcore.quadrangulate(sides), budget)
        base = best_time(lambda: grid_faces(rows, columns), budget)
        print(
            f"{str(sides):>26} {patch.pattern:>7} {faces:>9} {ours * 1e3:>9.3f}ms {base * 1e3:>9.3f}ms "
            f"{ours / base:>6.2f} {ours / faces * 1e9:>8.1f}"
        )


if __name__ == "__main__":
    main()
