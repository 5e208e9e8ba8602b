"""The station's checks of a reading against the operator's own words, on readings given
directly (what the model would have to say to slip past them): shapes no mission has, an order
or a choice turned into another, a unit said once for a range."""
from pathlib import Path

import pytest

from missions import stl
from missions.world import load_world
from translator import units
from translator.lifting import lift
from translator.station import Misreading, _check_order_and_choice, _check_shape

SAR = load_world(Path(__file__).resolve().parents[1] / "missions/examples/sar.world.yaml")


@pytest.mark.parametrize("reading", ["~(F[0:60](a)|F[0:60](b))", "F[60:60](a)", "F[0:60](a)|F[0:60](a)",
                                     "(~a)U[0:60](a)&F[0:60](a)", "F[0:0](G[0:90](a))"])
def test_shapes_no_mission_has_are_misreadings(reading):
    with pytest.raises(Misreading):
        _check_shape(stl.parse(reading))


@pytest.mark.parametrize("reading", ["(~b)U[0:60](a)&F[0:60](b)", "F[0:60](a)|F[0:60](b)|F[0:60](c)",
                                     "F[0:60](G[0:10](a))&G[0:60](~c)", "F[60:90](home)&G[0:90](z <= 30)"])
def test_the_missions_own_shapes_pass(reading):
    _check_shape(stl.parse(reading))


def _check(text: str, reading: str):
    lifted = lift(text, SAR)
    _check_order_and_choice(stl.parse(reading), lifted.text, lifted)


def test_a_sequence_is_kept_a_sequence():
    text = "fly to area 3 then area 1 within 120 steps"
    _check(text, "(~search_2)U[0:120](search_1)&F[0:120](search_2)")
    with pytest.raises(Misreading, match="before"):
        _check(text, "F[0:120](search_1)&F[0:120](search_2)")


def test_any_order_is_no_sequence():
    text = "hit area 1 and area 2, order up to you, within 60 steps"
    _check(text, "F[0:60](search_1)&F[0:60](search_2)")
    with pytest.raises(Misreading, match="order"):
        _check(text, "(~search_2)U[0:60](search_1)&F[0:60](search_2)")


def test_either_is_a_choice():
    text = "either area 1 or area 2 within 60 steps"
    _check(text, "F[0:60](search_1)|F[0:60](search_2)")
    with pytest.raises(Misreading, match="choice"):
        _check(text, "F[0:60](search_1)&F[0:60](search_2)")


def test_a_unit_said_once_belongs_to_both_ends_of_a_range():
    m = units.to_metric("altitude between 100 and 200 feet")
    assert m.text == "altitude between 30 m and 60 m" and m.floors[30] == pytest.approx(30.48)
    assert units.to_metric("between 30 and 100 m").text == "between 30 and 100 m"   # metres: as the model learnt
    assert units.to_steps("circle it for a full minute")[0] == "circle it for 60 steps"
