"""What the instruction says beside the mission: skips cut out, leave into a no-fly zone and conditions refused."""
from pathlib import Path

import pytest

from skyspec.missions.errors import InputError
from skyspec.missions.world import load_world
from skyspec.translator import lexicon
from skyspec.translator.asides import set_aside
from skyspec.translator.lifting import lift

SAR = load_world(Path(__file__).resolve().parents[1] / "missions/examples/sar.world.yaml")


def aside(text: str, world=SAR):
    lifted = lift(text, world)
    return set_aside(lifted.text, lifted, True)


@pytest.mark.parametrize("said, left, gone", [
    ("Skip R_s2 this time; cover R_s1 and R_s3 in 100 steps.", "cover search_2 and search_3 in 100 steps.", "search_1"),
    ("Don't bother with R_s2, just hit R_s1 and R_s3 within 120 steps",
     "just hit search_2 and search_3 within 120 steps", "search_1"),
    ("Cover R_s1 and R_s3 within 100 steps and skip R_s2", "Cover search_1 and search_2 within 100 steps", "search_3"),
    ("R_s2 has been searched. R_s1 by 90 steps", "search_2 by 90 steps", "search_1"),
])
def test_a_region_said_to_be_skipped_is_cut_out_with_its_clause(said, left, gone):
    text, lifted, notes = aside(said)
    assert text == left
    assert gone not in lifted.regions and len(notes) == 1 and "out of the mission" in notes[0]


@pytest.mark.parametrize("said", ["Skip R_s2 until R_s1 is done, R_s1 by 60 steps",      # an order, not a skip
                                  "Skip R_s2 after 50 steps; R_s1 by 90 steps",
                                  "Skip R_s2; then R_s2 and R_s1 by 90 steps"])          # named again
def test_a_skip_that_says_more_is_refused(said):
    with pytest.raises(InputError, match="skip"):
        aside(said)


def test_a_skip_said_the_other_way_round_is_a_visit():
    text, lifted, notes = aside("Don't forget about R_s3, R_s1 and R_s3 by 90 steps")
    assert text.startswith("visit search_1,") and "search_1" in lifted.regions and "as a visit" in notes[0]


@pytest.mark.parametrize("said", ["You may cross no-fly zone 2; reach R_s3 within 80 steps",
                                  "R_nf1 is inactive today, R_s1 by 60 steps"])
def test_leave_to_enter_a_no_fly_zone_is_refused(said):
    with pytest.raises(InputError, match="never plans into"):
        aside(said)


@pytest.mark.parametrize("said", ["Visit R_s2 within 90 steps unless it is blocked",
                                  "If the weather holds, R_s1 by 60 steps",
                                  "R_s1 by 60 steps in case the wind picks up"])
def test_a_condition_the_station_cannot_check_is_refused(said):
    with pytest.raises(InputError, match="condition"):
        aside(said)


@pytest.mark.parametrize("said", ["R_s1 within 70 steps, or if you can't, R_s3 within 50 steps",    # a choice
                                  "do not enter R_s2 unless you have been to R_s1, R_s2 by 90 steps"])  # an order
def test_a_choice_or_an_order_said_with_if_or_unless_is_read(said):
    text, _, notes = aside(said)
    assert not notes and "search_" in text


@pytest.mark.parametrize("said", ["Visit R_s1 twice within 120 steps", "R_s2 3 times by 300 steps"])
def test_a_count_of_visits_is_refused(said):
    with pytest.raises(InputError, match="counts the visits"):
        aside(said)


def test_two_orders_of_the_same_visits_are_a_contradiction():
    with pytest.raises(InputError, match="contradictory"):
        aside("R_s1 before R_s2 and R_s2 before R_s1, 120 steps")


@pytest.mark.parametrize("said", ["R_s1 within 60 steps, then swing by R_s2 at some point.",
                                  "R_s2 whenever you can, R_s1 by 90 steps"])
def test_a_visit_with_no_time_is_refused(said):
    with pytest.raises(InputError, match="no time"):
        aside(said)


def test_eventually_is_no_visit_without_a_time():
    said = "Within 110 steps, the UAV must avoid R_nf1, eventually reach R_s1, and hold position in R_s2 for 10 steps."
    assert aside(said)[0] == lift(said, SAR).text


def test_a_check_in_at_a_place_the_world_lacks_is_refused():
    with pytest.raises(InputError, match="'ops', where the instruction says to check in"):
        aside("Check in at ops before entering R_s2. R_s2 within 120 steps.")


@pytest.mark.parametrize("said, plain", [("check in at ops first", "check in at the ops first"),
                                         ("report in at the 60 steps mark", "report in at the 60 steps mark"),
                                         ("check in with the gate_1", "check in with the gate_1")])
def test_a_check_in_names_its_place_with_the_article(said, plain):
    assert lexicon.spell_out(said)[0] == plain
