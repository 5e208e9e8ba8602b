"""The station's checks of a reading against the operator's own words, on readings given
directly (what the model would have to say to slip past them): shapes no mission has, an order
or a choice turned into another, a unit said once for a range."""
import re
from pathlib import Path

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.world import load_world
from skyspec.translator import lexicon, units
from skyspec.translator.coverage import left_over
from skyspec.translator.grounding import Grounded
from skyspec.translator.lifting import Lifted, lift
from skyspec.translator.station import (
    Misreading,
    _ask_for_missing_limits,
    _check_avoids_said,
    _check_deadlines_kept,
    _check_hold_kept,
    _check_hold_said,
    _check_kinds,
    _check_not_both_ways,
    _check_nothing_invented,
    _check_order_and_choice,
    _check_reachable_inside,
    _check_shape,
    _check_visits_said,
    _check_whole_deadline,
    _deadlines_moved,
    _order_left_open,
    _phases,
    _then_as_until,
    _window_as_said,
)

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


@pytest.mark.parametrize("text, reading", [
    ("loiter over a for 10 steps within 60 steps and avoid c", "F[0:50](G[0:10](a))&G[0:60](~c)"),
    ("reach a within 60 steps and hover there for 10 steps", "F[0:60](G[0:10](a))&G[0:70](~c)"),
    ("reach a within 60 steps, stay above 10 m and under 4 m/s", "F[0:60](a)&G[0:60](z >= 10)&G[0:60](vx <= 4)"),
])
def test_times_and_limits_the_operator_gave_pass(text, reading):
    _check_nothing_invented(stl.parse(reading), text, {})


@pytest.mark.parametrize("text, reading", [
    ("reach a within 60 steps, staying at least 10 m up", "F[0:60](a)&G[0:140](~c)"),          # a time made up
    ("reach a within 60 steps, staying at least 10 m up", "F[0:60](a)&G[0:60](vy <= 10)"),     # a height as a speed
    ("reach a inside 5, back home by 600 steps", "F[0:300](a)&F[300:600](home)"),              # a bare number
])
def test_a_number_the_operator_did_not_give_is_a_misreading(text, reading):
    with pytest.raises(Misreading, match="does not give"):
        _check_nothing_invented(stl.parse(reading), text, {})


def test_a_floor_rounded_up_is_the_floor_the_operator_gave():
    m = units.to_metric("stay above 100 feet and reach a within 60 steps")
    _check_nothing_invented(stl.parse("F[0:60](a)&G[0:60](z >= 31)"), m.text, m.floors)


def test_a_hold_asked_for_is_a_hold_in_the_reading():
    _check_hold_kept(stl.parse("F[0:50](G[0:10](a))"), "loiter over a for 10 steps within 60 steps")
    with pytest.raises(Misreading, match="no hold"):
        _check_hold_kept(stl.parse("F[0:60](a)"), "loiter over a for a bit, wrap up within 60 steps")
    _check_hold_kept(stl.parse("F[0:60](a)"), "reach a within 60 steps")


def test_nothing_lasts_past_the_deadline_for_the_whole_mission():
    _check_whole_deadline(stl.parse("F[0:50](G[0:10](a))"), "hover over a for 10 steps, all done within 60 steps")
    with pytest.raises(Misreading, match="past"):
        _check_whole_deadline(stl.parse("F[0:180](G[0:300](a))"),
                              "hold over a for 300 steps, all done within 180 steps")


@pytest.mark.parametrize("text", ["keep above the minimum height and reach a within 60 steps",
                                  "keep it slow round b, reach a within 60 steps",
                                  "keep the speed down and reach a within 60 steps",
                                  "stay under the ceiling, reach a within 60 steps"])
def test_a_limit_without_its_number_is_asked_back(text):
    with pytest.raises(InputError, match="gives no"):
        _ask_for_missing_limits(text, True)


def test_a_limit_with_its_number_passes():
    _ask_for_missing_limits("keep it slow, under 4 m/s, and reach a within 60 steps", True)
    _ask_for_missing_limits("stay under the ceiling of 30 m, reach a within 60 steps", True)
    _ask_for_missing_limits("spend 20 steps at the floor lamp", False)     # without a world: a region's name


def test_radio_short_forms_are_spelt_out_and_said():
    text, notes = lexicon.spell_out("search area 1 within 5 minutes then RTB by 9 minutes")
    assert text == "search area 1 within 5 minutes then return to base by 9 minutes"
    assert notes == ["read 'RTB' as 'return to base'"]


@pytest.mark.parametrize("text", ["stay on corridor_1 the whole way", "follow corridor_1 to the target",
                                  "fly along corridor_1"])
def test_staying_on_or_following_a_corridor_keeps_the_vehicle_in_it(text):
    assert lexicon.keeps_in(text) == {"corridor_1"}


CAMPUS = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/campus.world.yaml")


@pytest.mark.parametrize("reading", ["F[0:60](east corridor)&F[0:60](water tank)",       # a corridor visited
                                     "G[0:60](water tank)&F[0:60](east corridor)"])     # a target stayed in
def test_a_region_is_used_as_its_kind_says(reading):
    with pytest.raises(Misreading):
        _check_kinds(stl.parse(reading), stl.parse(reading), CAMPUS)
    _check_kinds(stl.parse("F[0:60](water tank)&G[0:60](east corridor)"), stl.parse("x"), CAMPUS)


def test_an_instruction_that_corrects_itself_is_asked_back():
    from skyspec.translator.station import translate
    with pytest.raises(InputError, match="corrects itself"):
        translate("reach R_g within 90 seconds... no, make it two minutes")
    assert lexicon.CORRECTION.search("reach the gate, then the shed") is None


@pytest.mark.parametrize("said,seconds", [("within 1 minute 30 seconds", 90), ("you've got one minute thirty", 90),
                                          ("in 2 mins 15, then home", 135), ("within a minute and 20 seconds", 80)])
def test_minutes_and_seconds_are_one_duration(said, seconds):
    text, _ = units.to_steps(units.spelled_numbers(said)[0], 1.0)
    assert f"{seconds} steps" in text and text.count("steps") == 1


def test_a_bare_number_after_minutes_is_seconds_only_at_the_end_of_a_clause():
    text, _ = units.to_steps("in 2 minutes 30 m above the pad", 1.0)
    assert "120 steps 30 m" in text


def test_rtb_to_a_named_place_is_only_the_verb():
    text, notes = lexicon.spell_out("then RTB to the lodge by 9 minutes, RTB by 10")
    assert text == "then return to the lodge by 9 minutes, return to base by 10" and len(notes) == 2


@pytest.mark.parametrize("said", ["either order", "in either order", "either one first", "whichever order",
                                  "any sequence"])
def test_ways_of_leaving_the_order_open_are_read_as_any_order(said):
    text, notes = lexicon.plain_order(f"visit area 1 and area 2, {said}, within 90 s")
    assert "in any order" in text and "either" not in text and notes


def test_a_deadline_followed_by_a_later_one_is_not_for_the_whole_mission():
    text = "hover over search_1 for 10 steps, done by 50 steps, then home by 80 steps"
    _check_whole_deadline(stl.parse("F[0:40](G[0:10](search_1))&F[50:80](home)"), text)
    with pytest.raises(Misreading):
        _check_whole_deadline(stl.parse("F[0:90](search_1)"), "reach search_1, all done by 50 steps")


def test_a_wait_restated_as_an_avoidance_is_dropped_only_where_the_words_keep_that_region_out():
    from skyspec.translator.station import _until_restated
    reading = stl.parse("(~search_1)U[0:110](search_2)&F[0:110](search_1)&G[0:110](~search_1)")
    kept_out = "don't go into search_1 until you have passed search_2, search_1 within 110 steps"
    assert _until_restated(reading, kept_out) == stl.parse("(~search_1)U[0:110](search_2)&F[0:110](search_1)")
    swapped = "search_2 is forbidden until you have crossed search_1, search_2 within 110 steps"
    assert _until_restated(reading, swapped) == reading       # the model swapped them: keep the contradiction
    plain = stl.parse("F[0:60](search_1)&G[0:60](~search_2)")
    assert _until_restated(plain, "reach search_1, avoid search_2") == plain


def test_limit_clauses_are_the_clauses_that_say_only_a_limit():
    from skyspec.translator.station import limit_clauses
    z, vx = (("z", 1.0),), (("vx", 1.0),)
    got = limit_clauses("loiter over target_1 for 20 steps, done within 90 steps, at more than 24 m altitude",
                        {24: 24.38})
    assert [b for _, _, b in got] == [(stl.Linear(z, ">=", 25.0),)]          # 80 ft: the floor rounded up
    got = limit_clauses("go no faster than 4 m/s, target_1 within 180 steps, stay below 50 m", {})
    assert got[0][2][:2] == (stl.Linear(vx, "<=", 4.0), stl.Linear(vx, ">=", -4.0)) and len(got[0][2]) == 4
    assert got[1][2] == (stl.Linear(z, "<=", 50.0),)
    for text in ("at least 2 m/s on the way to target_1", "keep between 30 and 50 m", "speed 5 m/s",
                 "stay above 30 m over target_1"):
        assert limit_clauses(text, {}) == [], text
    # a height band: the floor (rounded up from feet) and the ceiling
    got = limit_clauses("fly between 30 m and 61 m altitude all the way, target_1 within 90 steps", {30: 30.48})
    assert [b for _, _, b in got] == [(stl.Linear(z, ">=", 31.0), stl.Linear(z, "<=", 61.0))]


def test_a_visit_the_words_do_not_ask_for_is_a_misreading():
    from skyspec.translator.station import _check_visits_said
    lifted = lift("sweep area 2 and area 1 by 100 s, back to launch pt by 160 s", SAR)
    names = sorted(lifted.regions)
    twice = stl.parse(f"F[0:100]({names[0]})&F[0:100]({names[1]})&F[100:160]({names[1]})")
    with pytest.raises(Misreading, match="more often"):
        _check_visits_said(twice, lifted.text, lifted)
    _check_visits_said(stl.parse(f"F[0:100]({names[0]})&F[0:100]({names[1]})"), lifted.text, lifted)


def test_the_parts_of_a_mission_with_times_of_their_own():
    from skyspec.translator.station import _phases
    assert _phases("Loiter over search_1 for 15 steps, done within 80 steps, then come back home_1 by 120 steps.") == [
        ("Loiter over search_1 for 15 steps, done within 80 steps", False), ("come back home_1 by 120 steps", True)]
    # a part with no time of its own belongs to the next; one that only keeps a limit stands alone
    got = _phases("Route: search_2, then search_3, then search_1, finished by 150 steps. Then home_1 by 200 steps. "
                  "Stay above 25 m.")
    assert got == [("Route: search_2 then search_3 then search_1, finished by 150 steps", False),
                   ("home_1 by 200 steps", True), ("Stay above 25 m", False)]
    assert _phases("reach target_1 within 60 steps") == [("reach target_1 within 60 steps", False)]


def test_two_regions_each_waiting_for_the_other_is_a_misreading():
    with pytest.raises(Misreading, match="each waiting"):
        _check_shape(stl.parse("(~a)U[0:90](b)&(~b)U[0:90](a)&F[0:90](b)"))


def test_after_that_sets_an_order_like_then():
    text = "first area 1, after that area 2, both within 120 steps"
    with pytest.raises(Misreading):
        _check(text, "F[0:120](search_1)&F[0:120](search_2)")


def test_arrive_by_a_deadline_then_hold_is_read_as_said():
    from skyspec.translator.station import _arrive_then_hold
    text = "get over the search_1 within 180 steps and loiter there 60 steps, avoid search_2"
    misread = stl.parse("F[0:120](G[0:60](search_1))&G[0:180](~search_2)")
    assert _arrive_then_hold(misread, text) == stl.parse("F[0:180](G[0:60](search_1))&G[0:240](~search_2)")
    own_deadline = "hover over search_1 for 60 steps, done by 180 steps"
    assert _arrive_then_hold(misread, own_deadline) == misread
    held_it = "get over the search_1 within 180 steps and hold it there for 60 steps, avoid search_2"
    assert _arrive_then_hold(misread, held_it) == stl.parse("F[0:180](G[0:60](search_1))&G[0:240](~search_2)")


@pytest.mark.parametrize("said,ms", [("max 5 km per hour", "1 m/s"), ("no faster than 18 km/hr", "5 m/s"),
                                     ("under 10 miles an hour", "4 m/s")])
def test_speeds_in_words_are_converted(said, ms):
    assert ms in units.to_metric(said).text


@pytest.mark.parametrize("said", ["stay within 2 miles of home", "keep 300 yards from the pylon", "max 5 km"])
def test_a_unit_the_station_does_not_read_is_refused_not_taken_for_metres(said):
    with pytest.raises(InputError, match="unit the station does not read"):
        units.to_metric(said)


def test_a_floor_said_in_its_own_part_is_rounded_up_there_too():
    from skyspec.translator.station import _constraints
    assert _constraints("Stay above 24 m", {24: 24.38}) == [stl.Linear((("z", 1.0),), ">=", 25.0)]


@pytest.mark.parametrize("said, steps", [
    ("come back sometime between 60 and 120 seconds", "come back sometime between 60 steps and 120 steps"),
    ("return between 1 and 2 minutes from now", "return between 60 steps and 120 steps from now"),
    ("loiter 5-10 min", "loiter 300 steps to 600 steps"),
    ("pad 4 - 8 minutes tops", "pad 4 - 480 steps tops"),      # a dash with spaces is punctuation
    ("from 2 to 3 minutes", "from 120 steps to 180 steps"),
])
def test_a_time_unit_said_once_belongs_to_both_ends_of_a_range(said, steps):
    assert units.to_steps(said)[0] == steps


def test_a_range_does_not_take_a_region_number():
    text = "go to area 2 to 3 minutes"
    keep = [(text.index("area 2"), text.index("area 2") + 6)]
    assert units.to_steps(text, keep=keep)[0] == "go to area 2 to 180 steps"


@pytest.mark.parametrize("said, read", [
    ("sweep the car park within 5 minutes, then RTB by 9",
     "sweep the car park within 5 minutes, then RTB by 9 minutes"),
    ("ferry ramp inside 5, then come home, back between 8 and 10 minutes",
     "ferry ramp inside 5 minutes, then come home, back between 8 and 10 minutes"),
    ("go to the stockpile within 60 seconds then back to the office by 120",
     "go to the stockpile within 60 seconds then back to the office by 120 seconds"),
    ("finished by 3 and a half minutes", "finished by 3 and a half minutes"),
    ("descend by 10 within 2 minutes", "descend by 10 within 2 minutes"),
    ("stay under 30, reach it by 4 minutes", "stay under 30, reach it by 4 minutes"),
])
def test_a_deadline_without_its_unit_takes_the_one_unit_the_instruction_uses(said, read):
    text, notes = units.bare_times(said)
    assert text == read
    assert len(notes) == (text != said)


@pytest.mark.parametrize("said", ["water tower in 5", "within 30 s and by 2 min, back by 5"])
def test_a_deadline_without_a_unit_to_take_is_asked_back(said):
    with pytest.raises(InputError, match="gives no unit") as e:
        units.bare_times(said)
    assert e.value.where == f"instruction:1:{said.rindex('5') + 1}"


@pytest.mark.parametrize("said", ["divert to buoy 4 or area 1, either one, two minutes limit",
                                  "the south shed, then the north one, in three minutes",
                                  "one of the two towers within five minutes"])
def test_one_as_a_pronoun_is_not_the_number_1(said):
    assert re.search(r"\bone\b", units.spelled_numbers(said)[0])


def test_a_speed_in_words_is_read_as_metres_per_second():
    m = units.to_metric("keep it under 3 metres a second")
    assert m.text == "keep it under 3 m/s" and m.said == {"3 m/s": "3 metres a second"}


def test_a_region_kept_out_of_for_good_is_one_the_operator_says_to_avoid():
    lifted = lift("before entering area 1 clear area 3; getting into area 1 is the goal, 90 s max", SAR)
    a1 = next(ph for ph, g in lifted.regions.items() if g.regions == ("R_s1",))
    a3 = next(ph for ph, g in lifted.regions.items() if g.regions == ("R_s3",))
    with pytest.raises(Misreading, match="does not say to avoid"):
        _check_avoids_said(stl.parse(f"G[0:90](~{a1})&F[0:90]({a3})"), lifted.text, lifted)
    _check_avoids_said(stl.parse(f"(~{a1})U[0:90]({a3})&F[0:90]({a1})"), lifted.text, lifted)
    said = lift("reach area 3 in 90 s and keep out of area 1", SAR)
    b1 = next(ph for ph, g in said.regions.items() if g.regions == ("R_s1",))
    b3 = next(ph for ph, g in said.regions.items() if g.regions == ("R_s3",))
    _check_avoids_said(stl.parse(f"G[0:90](~{b1})&F[0:90]({b3})"), said.text, said)


def test_a_hold_the_operator_does_not_ask_for_is_a_misreading():
    with pytest.raises(Misreading, match="no hold"):
        _check_hold_said(stl.parse("F[0:150](G[0:150](a))"), "a, get there by 150 steps please")
    for said in ("hover over a for 20 steps within 60 steps", "stay at a 20 steps, done by 60 steps"):
        _check_hold_said(stl.parse("F[0:40](G[0:20](a))"), said)
    # a hover said for another region is no hold of this one
    with pytest.raises(Misreading, match="no hold"):
        _check_hold_said(stl.parse("F[0:220](G[0:20](b))&F[0:60](G[0:240](a))"),
                         "hover 20 steps over b, done by 240 steps; and be home a between 240 steps and 300 steps")
    # a time after a deadline word is no hold: "be at the helipad within 30 s", "be home between 4 and 5 min"
    for said, reading in (("be at a within 30 steps but not before the 120 steps mark", "F[0:90](G[0:30](a))"),
                          ("and be home between 240 steps and 300 steps", "F[0:60](G[0:240](a))")):
        with pytest.raises(Misreading, match="no hold"):
            _check_hold_said(stl.parse(reading), said)


def _placeholders(text: str):
    lifted = lift(text, SAR)
    ph = {g.regions[0]: p for p, g in lifted.regions.items()}
    return lifted, ph


def test_a_deadline_said_with_a_region_stays_with_it():
    lifted, ph = _placeholders("clear area 1 inside 60 steps and keep out of area 2 before that; area 2 by 150 steps")
    a, b = ph["R_s1"], ph["R_s2"]
    _check_deadlines_kept(stl.parse(f"(~{b})U[0:60]({a})&F[0:150]({b})"), lifted.text, lifted)
    with pytest.raises(Misreading, match="by 60 steps"):   # the two deadlines swapped
        _check_deadlines_kept(stl.parse(f"(~{b})U[0:150]({a})&F[0:60]({b})"), lifted.text, lifted)
    lifted, ph = _placeholders("check in at area 1 by 90 steps, keep out of area 2 before that, area 2 by 120 steps")
    a, b = ph["R_s1"], ph["R_s2"]
    with pytest.raises(Misreading, match="by 120 steps"):  # the visit lost, only the keep-out read
        _check_deadlines_kept(stl.parse(f"F[0:90]({a})&G[0:120](~{b})"), lifted.text, lifted)
    # a hold's deadline is its arrival's or its end's; two times in one clause say nothing alone
    lifted, ph = _placeholders("reach area 3 within 60 steps, hover over area 1 for 20 steps by 100 steps")
    _check_deadlines_kept(stl.parse(f"F[0:60]({ph['R_s3']})&F[0:80](G[0:20]({ph['R_s1']}))"), lifted.text, lifted)


def test_a_region_visited_and_kept_out_of_throughout_is_a_misreading():
    lifted, ph = _placeholders("park within 300 steps, either on area 1 or at area 2")
    a, b = ph["R_s1"], ph["R_s2"]
    with pytest.raises(Misreading, match="both visits"):
        _check_not_both_ways(stl.parse(f"(F[0:300]({a})|F[0:300]({b}))&G[0:300](~{a})"), lifted)
    _check_not_both_ways(stl.parse(f"(~{a})U[0:100]({b})&F[0:300]({a})"), lifted)


def test_a_region_visited_twice_from_the_same_time_is_a_misreading():
    with pytest.raises(Misreading, match="twice"):
        _check_shape(stl.parse("(~b)U[0:60](a)&F[0:60](b)&F[0:150](b)"))
    _check_shape(stl.parse("F[0:60](b)&F[60:150](b)"))


def test_a_region_named_twice_in_a_row_is_visited_once():
    lifted = lift("return home, launch point, between 60 steps and 120 steps", SAR)
    (home,) = lifted.regions
    with pytest.raises(Misreading, match="2 times"):
        _check_visits_said(stl.parse(f"F[0:60]({home})&F[60:120]({home})"), lifted.text, lifted)
    _check_visits_said(stl.parse(f"F[60:120]({home})"), lifted.text, lifted)


def test_visits_said_to_go_in_order_are_read_in_order():
    lifted = lift("rescue area 1, rescue area 2 in that exact sequence, within 90 steps", SAR)
    a, b = lifted.regions
    with pytest.raises(Misreading, match="no order"):
        _check_order_and_choice(stl.parse(f"F[0:90]({a})&F[0:90]({b})"), lifted.text, lifted)
    _check_order_and_choice(stl.parse(f"(~{b})U[0:90]({a})&F[0:90]({b})"), lifted.text, lifted)


@pytest.mark.parametrize("text, reading, said", [
    # a visit after another is the wait for it; a chain stays a chain
    ("target_1 by 50 steps, after that target_2 by 110 steps", "F[0:50](target_1)&F[50:110](target_2)",
     "(~target_2)U[0:50](target_1)&F[0:110](target_2)"),
    ("search_1 by 30 steps, then search_2 by 150 steps, then search_3 by 240 steps",
     "F[0:30](search_1)&F[30:150](search_2)&F[150:240](search_3)",
     "(~search_2)U[0:30](search_1)&(~search_3)U[0:150](search_2)&F[0:240](search_3)"),
    # a return home, and a window the words give, keep their windows; no order said, nothing changes
    ("target_1 by 60 steps, then back to home_2 by 140 steps", "F[0:60](target_1)&F[60:140](home_2)",
     "F[0:60](target_1)&F[60:140](home_2)"),
    ("target_1 by 60 steps, then target_2 between 60 steps and 140 steps", "F[0:60](target_1)&F[60:140](target_2)",
     "F[0:60](target_1)&F[60:140](target_2)"),
    ("target_1 by 60 steps and target_2 by 140 steps", "F[0:60](target_1)&F[60:140](target_2)",
     "F[0:60](target_1)&F[60:140](target_2)"),
    # the words name A, then B: B waits for A, though the reading has both from the start
    ("Stop at the authorization_1 to check in, then into the restricted_2 by 110 steps, then RTB to home_3 by 180.",
     "F[0:110](authorization_1)&F[0:110](restricted_2)&F[110:180](home_3)",
     "(~restricted_2)U[0:110](authorization_1)&F[0:110](restricted_2)&F[110:180](home_3)"),
    ("target_1 then target_2 then target_3 within 100 steps",
     "F[0:100](target_1)&F[0:100](target_2)&F[0:100](target_3)",
     "(~target_2)U[0:100](target_1)&(~target_3)U[0:100](target_2)&F[0:100](target_3)"),
    ("Do the target_1, and only when that is done go to the target_2; target_1 by 120 steps, target_2 by 180 steps.",
     "F[0:120](target_1)&F[120:180](target_2)", "(~target_2)U[0:120](target_1)&F[0:180](target_2)"),
    ("target_1 and target_2 within 100 steps", "F[0:100](target_1)&F[0:100](target_2)",
     "F[0:100](target_1)&F[0:100](target_2)"),
    ("target_1 within 60 steps, then target_2 after 60 steps and by 140 steps",
     "F[0:60](target_1)&F[60:140](target_2)", "F[0:60](target_1)&F[60:140](target_2)"),
    ("target_1 by 60 steps; not before 60 steps, then target_2 by 140 steps",
     "F[0:60](target_1)&F[60:140](target_2)", "F[0:60](target_1)&F[60:140](target_2)"),
])
def test_a_visit_said_to_come_after_another_waits_for_it(text, reading, said):
    assert _then_as_until(stl.parse(reading), text) == stl.parse(said)


def test_a_window_said_is_the_window_read():
    text = "landing_1 no later than 150 steps, then come home_2. Back between the 300 steps and 360 steps marks."
    assert _window_as_said(stl.parse("F[0:150](landing_1)&F[150:360](home_2)"), text) == \
        stl.parse("F[0:150](landing_1)&F[300:360](home_2)")
    # the model's second visit of the one region named: dropped
    text = "Just be back at the home_1 between 120 steps and 180 steps, nothing else needed."
    assert _window_as_said(stl.parse("F[0:120](home_1)&F[120:180](home_1)"), text) == stl.parse("F[120:180](home_1)")


@pytest.mark.parametrize("said, steps", [
    ("back between the five and six minute marks", "back between the 300 steps and 360 steps marks"),
    ("home between minutes 8 and 10", "home between 480 steps and 600 steps"),
    ("on the pad within a minute and a quarter", "on the pad within 75 steps"),
    ("within two and three quarters minutes", "within 165 steps"),
    ("by the ninety second mark", "by the 90 steps mark"),      # not the 92nd
    ("ten seconds before the fifty second mark", "10 steps before the 50 steps mark"),
    ("pad within 1m30, stay under 30m", "pad within 90 steps, stay under 30m"),     # 30m: a height
    ("tower by 2m15s", "tower by 135 steps"),
])
def test_ranges_and_parts_of_a_minute_said_as_operators_say_them(said, steps):
    spelt, _ = lexicon.spell_out(said)
    assert units.to_steps(units.spelled_numbers(spelt, [])[0])[0] == steps


def test_a_negated_height_or_speed_bound_is_a_misreading():
    with pytest.raises(Misreading, match="height or speed"):
        _check_shape(stl.parse("G[0:80](~(vz <= 2))&F[0:80](a)"))


def test_a_keep_out_list_keeps_out_of_each_region():
    assert lexicon.keeps_out("keep clear of waypoint_1 and the target_2, and reach the goal_3 within 120 steps") == \
        {"waypoint_1", "target_2"}
    assert lexicon.keeps_out("avoid nofly_1 and reach target_2 within 60 steps") == {"nofly_1"}


@pytest.mark.parametrize("text, word", [("windsock first then waypoint_1, all by 90 steps", "windsock"),
                                        ("check the walled garden and the target_1 inside 300 steps", "garden"),
                                        ("target_1 or the mill within 60 steps", "mill")])
def test_a_word_listed_with_a_region_stands_where_a_region_does(text, word):
    assert (word, True) in left_over(text, [])


def test_keep_as_a_verb_is_no_region():
    castle = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/dunmore_castle.world.yaml")
    lifted = lift("north tower by 180 steps, and keep away from the mews", castle)
    assert {g.regions for g in lifted.regions.values()} == {("north_tower",), ("falcon_mews",)}
    assert [g.regions for g in lift("the keep by 120 steps, keep clear of the crane", castle).regions.values()] == \
        [("great_keep",), ("restoration_crane",)]


def test_deadlines_said_apart_go_with_their_regions():
    moved = _deadlines_moved("go to the target_1 and after that the waypoint_2. waypoint_2 by 240 steps, target_1 by "
                             "120 steps")
    assert moved == "go to the target_1 by 120 steps and after that the waypoint_2 by 240 steps."
    # a region named twice before: which mention the deadline is of is not guessed
    assert _deadlines_moved("target_1, then waypoint_2, then target_1 again. target_1 by 120 steps") is None
    assert _deadlines_moved("target_1 then waypoint_2 by 240 steps") is None


def test_two_parts_joined_by_and_each_with_a_time_are_read_apart():
    assert _phases("search_1 within 30 steps and goal_2 within 90 steps") == \
        [("search_1 within 30 steps", False), ("goal_2 within 90 steps", False)]
    back = "back at home_1 between 60 steps and 120 steps"
    assert _phases(back) == [(back, True)]
    listed = "waypoint_1 and the target_2 within 90 steps"
    assert _phases(listed) == [(listed, False)]


def test_a_shared_part_said_after_its_region_is_that_region():
    circuit = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/thornbury_circuit.world.yaml")
    lifted = lift("go to the main grandstand, after that the chicane. grandstand by 120 steps", circuit)
    assert sorted(g.regions for g in lifted.regions.values()) == [("chicane",), ("main_grandstand",)]
    assert lifted.text.count(next(p for p, g in lifted.regions.items() if g.regions == ("main_grandstand",))) == 2
    # said first, or with both named before: asked back by grounding, not guessed here
    assert "grandstand" in lift("check the grandstand within 120 steps", circuit).text
    both = lift("main grandstand and hairpin grandstand, then the grandstand again by 200 steps", circuit)
    assert "the grandstand again" in both.text


@pytest.mark.parametrize("text", ["before you go anywhere near the target_1, check in at the waypoint_2 by 60 steps",
                                  "don't go lower than 20 m, target_1 by 300 steps",
                                  "you don't go onto the target_1 until the waypoint_2, target_1 by 240 steps"])
def test_words_around_a_place_are_no_place(text):
    assert not [w for w, placed in left_over(text, ["target_1", "waypoint_2"]) if placed]


def test_short_forms_of_place_words_are_said_in_full():
    assert lexicon.spell_out("muster pt in 2 min")[0] == "muster point in 2 min"


@pytest.mark.parametrize("said, plain", [
    ("clamp_1 within 80 s or, failing that, the saddle_2 within 100 s",
     "clamp_1 within 80 s or the saddle_2 within 100 s"),
    ("pad_1 by 60 s; if not, pad_2 by 90 s", "pad_1 by 60 s or pad_2 by 90 s"),
])
def test_a_fallback_is_said_as_a_choice(said, plain):
    assert lexicon.spell_out(said)[0] == plain


def test_two_places_joined_by_or_are_a_choice_of_visits():
    lifted = Lifted("target_1 or target_2 inside 150 steps", {
        "target_1": Grounded("radar", ("radar_dome",), "target", False),
        "target_2": Grounded("localizer", ("ils_localizer",), "target", False)}, {})
    with pytest.raises(Misreading, match="choice"):
        _check_order_and_choice(stl.parse("F[0:150](target_1)&F[0:150](target_2)"), lifted.text, lifted)
    _check_order_and_choice(stl.parse("F[0:150](target_1)|F[0:150](target_2)"), lifted.text, lifted)
    # keeping out of 'A or B' is no choice
    _check_order_and_choice(stl.parse("G[0:150](~target_1)&G[0:150](~target_2)"), "keep out of target_1 or target_2",
                            lifted)


@pytest.mark.parametrize("said, plain", [
    ("loiter on station above the tanks_1 for 2 minutes", "loiter above the tanks_1 for 2 minutes"),
    ("7 mph speed limit on site, stick to it", "7 mph speed limit, stick to it"),
    ("jetty_1, any time within the hour.", "jetty_1, any time within 1 hour."),
    ("grandstand_1 by min 5", "grandstand_1 by 5 minutes"),
    ("pad_1 within 90 s, or if it's occupied, pad_2 within 60 s", "pad_1 within 90 s, or pad_2 within 60 s"),
])
def test_operators_shorthand_is_said_plainly(said, plain):
    assert lexicon.spell_out(said)[0] == plain


def test_a_speed_with_a_half_is_a_decimal():
    said = units.spelled_numbers("top speed four and a half metres per second", [])[0]
    assert said == "top speed 4.5 metres per second"


def test_a_place_wholly_outside_the_corridor_to_stay_in_is_a_contradiction():
    campus = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/campus.world.yaml")
    with pytest.raises(InputError, match="wholly outside 'east corridor'"):
        _check_reachable_inside(stl.parse("F[0:120](north tower)&G[0:120](east corridor)"), campus)
    _check_reachable_inside(stl.parse("F[0:120](parking lot B)&G[0:120](east corridor)"), campus)     # it meets
    _check_reachable_inside(stl.parse("F[120:240](north tower)&G[0:120](east corridor)"), campus)     # after it


def test_a_wait_the_words_leave_open_is_a_visit():
    reading = stl.parse("(~target_2)U[0:180](target_1)&F[0:180](target_2)&F[0:180](target_3)")
    assert _order_left_open(reading, "target_1, target_2 plus the target_3, order's up to you, 180 steps") == \
        stl.parse("F[0:180](target_1)&F[0:180](target_2)&F[0:180](target_3)")
    # a check-in, or an order said beside it, keeps the wait
    said = "check in at checkpoint_1 before restricted_2, target_3 in any order, 180 steps"
    gated = stl.parse("(~restricted_2)U[0:180](checkpoint_1)&F[0:180](restricted_2)&F[0:180](target_3)")
    assert _order_left_open(gated, said) == gated


def test_within_the_hour_is_a_time_to_the_guard():
    from skyspec.translator import guard
    assert guard.check("Jetty head, any time within the hour.")


@pytest.mark.parametrize("said, plain", [("hold between 10 and 45 metres", "stay between 10 and 45 metres"),
                                         ("hold above 80 feet throughout", "stay above 80 feet throughout"),
                                         ("hold over pad_1 for 20 s", "hold over pad_1 for 20 s"),
                                         ("Hold altitude between 25 and 50 m.", "Hold altitude between 25 and 50 m.")])
def test_hold_said_of_a_height_is_stay(said, plain):
    assert lexicon.hold_as_stay(said)[0] == plain


@pytest.mark.parametrize("text", ["Orbit over the target_1 for 20 steps, wrapping up by 100 steps, and have the drone "
                                  "home_2 by 160 steps.",
                                  "search_1, search_2 and search_3, deadline 150 steps. Recovery at the home_4 by 210 "
                                  "steps."])
def test_a_part_that_names_only_home_after_others_is_the_return(text):
    assert _phases(text)[-1][1] is True
