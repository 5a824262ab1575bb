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


@pytest.mark.parametrize(
    "sides",
    [
        [10**400, 10**400],
        [np.uint64(2**63)] * 2,
        [2**63, 1, 1, 1, 1, 2**63 + 2],
        [10**16] * 4 + [10**16 + 2],  # was a singular Tutte system: the layout was scored before the size
        [10**400] * 4,
        [10**5000, 10**5000],  # longer than Python prints
        # Above side_system.UNBOUNDED (2**40) no solution was found, and the message said to add edges.
        [1099511627779, 1099511627779, 1, 1, 1, 1],
        [10**13, 10**13, 1, 1, 1, 1],
        [40_000_002, 2],  # just above: no fill has fewer quads than a quarter of its boundary edges
    ],
    ids=lambda sides: f"{len(sides)} sides of {int(max(sides)).bit_length()} bits",
)
@pytest.mark.parametrize("selection", ["paper", "quality"])
def test_huge_sides_are_refused_by_the_face_limit_for_every_shape(sides, selection):
    with pytest.raises(InvalidSides, match=r"at least a quarter as many quads as boundary edges .*MAX_FACES") as error:
        quadcore.quadrangulate(sides, selection=selection)
    assert "add edges" not in str(error.value)
    with pytest.raises(InvalidSides, match="MAX_FACES"):
        list(quadcore.alternatives(sides))


@pytest.mark.parametrize(
    "sides, controls, words",
    [
        ([12, 8], {"y": 10**23}, ["digon-0: y=a 24-digit number", "out of range", "1..7 in steps of 2"]),
        ([9, 3, 2, 5, 7, 4], {"x": 2**63}, ["hex-0: x=a 19-digit number", "out of range"]),
        ([10, 8, 6, 7, 9], {"pattern": "pent-1", "q4": 10**20}, ["pent-1: q4=a 21-digit number", "0..3"]),
        ([10, 8, 6, 7, 9], {"pattern": "pent-1", "q4": 10**5000, "x": 10**5000}, ["a 5001-digit number"]),
        ([12, 8], {"y": -(10**5000)}, ["y=a negative 5001-digit number", "at least 0"]),
        ([10, 2, 2, 2], {"pX_left": 10**5000}, ["pX_left=a 5001-digit number", "0..1"]),
        ([10, 5, 3], {"alpha": 10**400}, ["alpha=a 401-digit number", "1..3"]),
    ],
)
@pytest.mark.parametrize("selection", ["paper", "quality"])
def test_huge_controls_are_out_of_range_not_a_crash(sides, controls, words, selection):
    with pytest.raises(InvalidSides) as error:
        quadcore.quadrangulate(sides, selection=selection, **controls)
    for word in words:
        assert word in str(error.value)


def test_the_largest_boundary_within_the_limit_still_gets_its_own_message():
    # 4 * MAX_FACES edges pass the boundary bound; the fill's own size is what is refused.
    for selection in ("paper", "quality"):
        with pytest.raises(InvalidSides, match="would make 39,999,997 quads"):
            quadcore.quadrangulate([39_999_996, 1, 1, 1, 1], selection=selection)


@pytest.mark.parametrize("sides", [[1] * 6, [12, 8], [10, 8, 6, 7, 9], [4, 4, 2, 2], [10, 5, 3]],
                         ids=["six", "two", "five", "four", "three"])
@pytest.mark.parametrize("selection", ["paper", "quality"])
@pytest.mark.parametrize(
    "forced, words",
    [
        ({"rotation": 1.0}, "rotation must be a whole number"),
        ({"rotation": True}, "rotation must be a whole number"),
        ({"mirrored": 1}, "mirrored must be True or False"),
        ({"mirrored": 0.0}, "mirrored must be True or False"),
        ({"pattern": "rect-9"}, "unknown pattern 'rect-9'"),
    ],
)
def test_a_forced_orientation_is_checked_alike_for_every_shape_and_selection(sides, selection, forced, words):
    # The 2-, 5- and 6-sided default took rotation=1.0 or mirrored=1 as 1 and True.
    with pytest.raises(InvalidSides, match=words):
        quadcore.quadrangulate(sides, selection=selection, **forced)


@pytest.mark.parametrize("value", ["no", 1, None, 0.0])
def test_all_controls_must_be_a_bool(value):
    with pytest.raises(InvalidSides, match="all_controls must be True or False"):
        list(quadcore.alternatives([12, 8], all_controls=value))
