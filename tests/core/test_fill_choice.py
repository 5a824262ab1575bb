"""A fill choice is one frozen value: how a patch is filled, given to quadrangulate or stored on a network patch."""

import pickle

import pytest

import quadcore
from quadcore import FillChoice, InvalidSides


def test_a_fill_choice_is_the_same_as_its_keywords():
    sides = [10, 5, 3]
    choice = FillChoice(pattern="tri-3", rotation=0, mirrored=True, controls={"alpha": 1, "pL_inner": 0})
    by_fill = quadcore.quadrangulate(sides, fill=choice)
    by_keywords = quadcore.quadrangulate(sides, pattern="tri-3", rotation=0, mirrored=True, alpha=1, pL_inner=0)
    assert (by_fill.uv.tolist(), by_fill.faces.tolist()) == (by_keywords.uv.tolist(), by_keywords.faces.tolist())
    assert choice.build(sides).faces.tolist() == by_fill.faces.tolist()


def test_every_alternative_round_trips_through_its_choice():
    for alternative in quadcore.alternatives([8, 4, 6, 2]):
        choice = alternative.choice
        assert choice == FillChoice.from_alternative(alternative)
        assert choice.build(alternative.sides).faces.tolist() == alternative.build().faces.tolist()


def test_a_fill_choice_is_frozen_hashable_and_picklable():
    choice = FillChoice(pattern="rect-3", controls={"pX_left": 1})
    assert choice == FillChoice(pattern="rect-3", controls={"pX_left": 1})
    assert len({choice, FillChoice(pattern="rect-3", controls={"pX_left": 1}), FillChoice()}) == 2
    with pytest.raises(AttributeError):
        choice.pattern = "rect-0"
    with pytest.raises(TypeError):
        choice.controls["pX_left"] = 2
    assert pickle.loads(pickle.dumps(choice)) == choice


@pytest.mark.parametrize("fields, message", [
    (dict(pattern=3), "a pattern is named by text"),
    (dict(rotation="1"), "a rotation is a whole number"),
    (dict(mirrored=1), "mirrored is true or false"),
    (dict(controls=[("pX_left", 1)]), "a dict of control names"),
    (dict(controls={1: 2}), "control names are text"),
    (dict(controls={"pattern": 2}), "'pattern' is not a pattern control"),
    (dict(controls={"pX_left": 1.5}), "'pX_left' is a whole number"),
])
def test_a_malformed_fill_choice_is_refused_with_what_to_change(fields, message):
    with pytest.raises(InvalidSides, match=message):
        FillChoice(**fields)


def test_fill_and_keywords_are_not_mixed():
    with pytest.raises(InvalidSides, match="not both"):
        quadcore.quadrangulate([4, 4, 4, 4], fill=FillChoice(), pattern="rect-0")
    with pytest.raises(InvalidSides, match="fill is a quadcore.FillChoice"):
        quadcore.quadrangulate([4, 4, 4, 4], fill={"pattern": "rect-0"})
