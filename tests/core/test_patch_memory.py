"""Memory of a large patch: what quadcore.MAX_FACES promises, for thin patches too.

A patch one long side thick has as many border vertices as faces, so its
scratch arrays are as large as its output; a pipeline that builds many such
patches must get its memory back after each.
"""

import gc
import tracemalloc

import pytest

import quadcore


@pytest.mark.parametrize(
    "sides, times",
    [
        ([400000, 2, 400000, 2], 1.75),  # was 2.13 times
        ([400000, 399998, 2], 1.75),  # 2.13
        ([800001, 1], 2.75),  # digon-0: 3.50
        ([399998, 1, 1, 1, 1], 2.75),  # pent-2: 3.88
        ([266665, 1, 1, 1, 1, 1], 2.75),  # hex-2: 4.05
        ([400000, 1, 1], 2.75),  # tri-2: 3.19
    ],
    ids=["rect", "tri", "digon", "pent", "hex", "tri-2"],
)
def test_a_thin_patch_peaks_within_a_small_multiple_of_its_output_and_leaves_nothing_behind(sides, times):
    # A patch one or two quads thick has as many border entries as faces; the builder's
    # tables of them are made one column at a time and dropped before the layout is made.
    quadcore.quadrangulate([10, 2, 2, 2])  # compiled plans and small caches are not what is measured
    gc.collect()
    tracemalloc.start()
    try:
        patch = quadcore.quadrangulate(sides)
        output = patch.faces.nbytes + patch.uv.nbytes + patch.boundary.nbytes
        _, peak = tracemalloc.get_traced_memory()
        del patch
        gc.collect()
        kept, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < times * output, f"peak {peak / 1e6:.0f} MB for {output / 1e6:.0f} MB of patch"
    # The builder's bounded scratch (row index, ranges, weights) is about 3 MB at most.
    assert kept < 4_000_000, f"{kept / 1e6:.1f} MB still held after the patch is gone"
