"""Memory of a large patch: what quadcore.MAX_FACES promises, for thin patches too.

A patch one long side thick has as many border vertices as faces, so its
scratch arrays are as large as its output; a pipeline that builds many such
patches must get its memory back after each.
"""

import gc
import tracemalloc

import pytest

import quadcore


@pytest.mark.parametrize("sides", [[400000, 2, 400000, 2], [400000, 399998, 2]], ids=["rect", "tri"])
def test_a_thin_patch_peaks_within_three_times_its_output_and_leaves_nothing_behind(sides):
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
    assert peak < 3 * output, f"peak {peak / 1e6:.0f} MB for {output / 1e6:.0f} MB of patch"
    # The builder's bounded scratch (row index, ranges, weights) is about 3 MB at most.
    assert kept < 4_000_000, f"{kept / 1e6:.1f} MB still held after the patch is gone"
