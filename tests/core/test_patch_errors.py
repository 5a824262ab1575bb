"""Bad input raises InvalidSides with a message that says what is wrong and how to fix it."""

import numpy as np
import pytest

import quadcore
from quadcore import InvalidSides


@pytest.mark.parametrize(
    "sides, words",
    [
        ([10, 2, 2, 1], ["15", "odd", "Proposition 1", "add or remove one edge"]),
        ([3, 1, 1], ["5", "odd"]),
        ([4, 0, 2, 2], ["side 1", "0 edges", "at least 1"]),
        ([4, -2, 2, 2], ["side 1", "-2 edges"]),
        ([2, 2.0, 2, 2], ["side 1", "2.0", "whole numbers"]),
        ([2, True, 1], ["side 1", "True", "whole numbers"]),
        ([2, "2", 2, 2], ["side 1", "'2'", "whole numbers"]),
        ([2], ["2 to 6 sides", "got 1", "add a corner"]),
        ([2] * 7, ["2 to 6 sides", "got 7", "split it"]),
        ([], ["2 to 6 sides", "got 0"]),
        ([1, 1], ["no quad mesh fills sides [1, 1]", "add edges", "[3, 1]", "[2, 2]"]),
        ("2222", ["list of 2 to 6 edge counts"]),
        (7, ["list of 2 to 6 edge counts"]),
        (np.array(4), ["list of 2 to 6 edge counts", "array of shape ()"]),
        (np.full((2, 2), 2), ["list of 2 to 6 edge counts", "array of shape (2, 2)"]),
        ({0: 2, 1: 2, 2: 2, 3: 2}, ["list of 2 to 6 edge counts"]),  # its len() and iteration are its keys
        ({2, 4, 6}, ["list of 2 to 6 edge counts"]),  # no order to read sides in
    ],
)
def test_bad_sides(sides, words):
    with pytest.raises(InvalidSides) as error:
        quadcore.quadrangulate(sides)
    for word in words:
        assert word in str(error.value)


def test_invalid_sides_is_a_value_error():
    assert issubclass(InvalidSides, ValueError)


def test_numpy_integers_are_accepted():
    patch = quadcore.quadrangulate(np.array([4, 4, 2, 2]))
    assert patch.sides == (4, 4, 2, 2) and all(type(v) is int for v in patch.sides)


def test_patch_above_the_face_limit_is_refused_before_building():
    side = int(np.sqrt(quadcore.MAX_FACES)) + 2
    with pytest.raises(InvalidSides, match="more than the limit") as error:
        quadcore.quadrangulate([side] * 4)
    assert "MAX_FACES" in str(error.value)


@pytest.mark.parametrize(
    "sides, controls, words",
    [
        ([12, 3, 4, 3], {"pX_left": 9}, ["pX_left=9", "out of range", "0..3"]),
        ([12, 3, 4, 3], {"pX_middle": -1}, ["pX_middle=-1", "0..3"]),
        ([12, 3, 4, 3], {"pY_bottom": 3}, ["pY_bottom=3", "0..2"]),
        ([10, 4, 4], {"alpha": 7}, ["alpha=7", "0..3"]),
        ([10, 2, 2, 2], {"alpha": 1}, ["no control 'alpha'", "pX_left, pX_middle, pY_bottom"]),
        ([4, 4, 4, 4], {"pX_left": 1}, ["rect-0 has no control", "none"]),
        ([10, 4, 4], {"alpha": 1.0}, ["whole number", "1.0"]),
        ([10, 4, 4], {"alpha": True}, ["whole number", "True"]),
    ],
)
def test_bad_controls(sides, controls, words):
    with pytest.raises(InvalidSides) as error:
        quadcore.quadrangulate(sides, **controls)
    for word in words:
        assert word in str(error.value)


def test_a_control_range_depends_on_the_others():
    # pX = 3 shared by pX_left and pX_middle: with 2 in the middle only 0..1 is left.
    with pytest.raises(InvalidSides, match="0..1"):
        quadcore.quadrangulate([12, 3, 4, 3], pX_middle=2, pX_left=2)
    patch = quadcore.quadrangulate([12, 3, 4, 3], pX_middle=2)
    assert patch.control_ranges["pX_left"] == (0, 1)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"pattern": "rect-9"}, ["unknown pattern 'rect-9'", "rect-0, rect-1"]),
        ({"pattern": "tri-1"}, ["unknown pattern 'tri-1' for 4 sides"]),
        ({"pattern": "rect-1"}, ["rect-1 cannot fill sides [10, 2, 2, 2]", "ways that can: rect-3 (rotation=0"]),
        ({"pattern": ["rect-3"]}, ["unknown pattern ['rect-3']"]),
        ({"rotation": 1}, ["no pattern can fill sides [10, 2, 2, 2] with rotation=1", "rect-3 (rotation=0"]),
        ({"rotation": 4}, ["rotation must be a whole number in 0..3"]),
        ({"mirrored": "yes"}, ["mirrored must be True or False"]),
    ],
)
def test_bad_forced_choices(kwargs, words):
    with pytest.raises(InvalidSides) as error:
        quadcore.quadrangulate([10, 2, 2, 2], **kwargs)
    for word in words:
        assert word in str(error.value)


def test_a_forced_orientation_on_sides_above_the_face_limit_still_says_it_cannot_fill():
    with pytest.raises(InvalidSides, match="no pattern can fill .* with rotation=1; ways that can: none within"):
        quadcore.quadrangulate([10**7, 2, 2, 2], rotation=1)
