"""The registry of patch shapes: one place for everything that depends on the number of sides."""

import numpy as np
import pytest

import quadcore
from quadcore.patterns import PATTERNS
from quadcore.shapes import MAX_SIDES, MIN_SIDES, SHAPES


def test_every_pattern_belongs_to_the_family_of_its_shape_in_order():
    assert (MIN_SIDES, MAX_SIDES) == (2, 6) and sorted(SHAPES) == [2, 3, 4, 5, 6]
    for n, shape in SHAPES.items():
        assert [p.name for p in PATTERNS.values() if p.n_sides == n] == list(shape.family)
        # Fewest irregular vertices first: the order the follow-up's selection tries them in.
        counts = [PATTERNS[name].n_irregular for name in shape.family]
        assert counts == sorted(counts), (n, counts)
        assert len(shape.side_names) == len(shape.side_colours) == n


def test_every_control_has_a_label_naming_a_real_side():
    for name, pattern in PATTERNS.items():
        labels = SHAPES[pattern.n_sides].control_labels
        for control in pattern.control_names:
            assert control in labels, (name, control)
            label = labels[control]
            assert label.label and len(label.tip.split()) > 4, (name, control)
            assert label.pads_side is None or 0 <= label.pads_side < pattern.n_sides
    # An inner padding names the side whose padding it moves inside.
    assert SHAPES[5].control_labels["q4"].pads_side == 4
    assert SHAPES[4].control_labels["pX_left"].pads_side == 3  # L, as the inspector has it


@pytest.mark.parametrize("n", sorted(SHAPES))
def test_orientations_map_pattern_sides_to_the_callers(n):
    shape = SHAPES[n]
    sides = tuple(range(10, 10 + n))
    assert len(shape.orientations) == 2 * n
    for rotation, mirrored, to_pattern_frame in shape.orientations:
        frame = to_pattern_frame(sides)
        for j in range(n):
            assert frame[j] == sides[shape.caller_side(rotation, mirrored, j)]
        # Corners follow: pattern corner k is where the caller's corner source[...] maps.
        polygon = shape.caller_polygon(rotation, mirrored)
        assert np.allclose(polygon[shape.corner_source(rotation, mirrored)], shape.corners)


def test_quadpatch_caller_side_reads_the_registry_for_every_shape():
    for sides in ([12, 8], [9, 3, 2, 5, 7], [9, 3, 2, 5, 7, 4], [3, 5, 12]):
        patch = quadcore.quadrangulate(sides)
        for j, count in enumerate(patch.pattern_sides):
            assert sides[patch.caller_side(j)] == count
