"""One lexicon: every phrase the data generator writes for a keep-out, a keep-in corridor or a
height limit is recognised by the station's checks, the right way round."""
import pytest

from skyspec.translator import lexicon, units

SENTENCE = "Reach search_1 within 40 steps and {p}."


@pytest.mark.parametrize("the", ["", "the "])
def test_every_keep_out_phrase_is_recognised(the):
    for t in lexicon.KEEP_OUT_VERBS + lexicon.KEEP_OUT_STATEMENTS:
        text = SENTENCE.format(p=t.format(a=the + "nofly_1"))
        assert lexicon.keeps_out(text) == {"nofly_1"}, text
        assert "nofly_1" not in lexicon.keeps_in(text), text


@pytest.mark.parametrize("the", ["", "the "])
def test_every_keep_in_phrase_is_recognised(the):
    for t in lexicon.STAY_IN_VERBS + lexicon.STAY_IN_STATEMENTS:
        text = SENTENCE.format(p=t.format(c=the + "corridor_1"))
        assert "corridor_1" in lexicon.keeps_in(text), text
        assert "corridor_1" not in lexicon.keeps_out(text), text


def test_a_visit_is_neither():
    text = "Fly to search_1, then search_2 in 40 steps and land at home_1."
    assert not lexicon.keeps_out(text) and not lexicon.keeps_in(text)


@pytest.mark.parametrize("unit", ["m", "meters", "m AGL"])
def test_every_height_phrase_is_read_the_way_it_bounds(unit):
    for way, templates in (("floor", lexicon.FLOOR_VERBS + lexicon.FLOOR_STATEMENTS),
                           ("ceiling", lexicon.CEILING_VERBS + lexicon.CEILING_STATEMENTS)):
        for t in templates:
            text = SENTENCE.format(p=t.format(v=35, m=unit))
            assert [(v, w) for v, w, _ in units.height_limits(text)] == [(35, way)], text


def test_short_forms_typed_in_a_hurry_are_spelt_out_but_a_capital_u_stays_a_name():
    text, notes = lexicon.spell_out("dont go in area 1 till u passed area 2, w/o stopping, then tower U b4 60 s")
    assert text == "don't go in area 1 until you passed area 2, without stopping, then tower U before 60 s"
    assert len(notes) == 5


def test_an_arrow_between_places_is_their_order_and_a_bound_stays_a_bound():
    assert lexicon.spell_out("inspect water tank > lot B -> library roof")[0] == \
        "inspect water tank, then lot B, then library roof"
    assert lexicon.spell_out("keep alt > 30 m")[0] == "keep alt > 30 m"


@pytest.mark.parametrize("said", ["any sequence", "sequence at your discretion", "whichever order"])
def test_more_words_that_leave_the_order_open(said):
    assert lexicon.any_order(f"check a and b by 60 steps, {said}")


@pytest.mark.parametrize("call, rest", [("Harbour drone, ", "proceed to berth 7, ETA under 3 mins"),
                                        ("Air 1: ", "check in at the crew check point"),
                                        ("Control to drone one: ", "proceed to the sandbag depot")])
def test_who_a_radio_call_is_for_is_not_part_of_the_mission(call, rest):
    text, notes = lexicon.spell_out(call + rest)
    assert text == rest and notes == [f"read {call.strip()!r} as who the call is for"]
    assert lexicon.spell_out("the drone must reach A, then B")[0] == "the drone must reach A, then B"


@pytest.mark.parametrize("said", ["without overflying the restricted_1", "dont go over the restricted_1",
                                  "don't cross the restricted_1", "without ever flying over the restricted_1"])
def test_more_ways_to_say_keep_out(said):
    assert lexicon.keeps_out(f"reach target_1 within 60 steps {said}") == {"restricted_1"}


def test_spoken_choice_and_minute_forms_are_read_plainly():
    text, notes = lexicon.spell_out("north shore or the intake tower, one of the two, inside 150 seconds")
    assert text == "north shore or the intake tower, inside 150 seconds" and notes
    said = "get to one of the two lookout towers within two minutes"     # the choice itself: kept
    assert lexicon.spell_out(said)[0] == said
    text, _ = lexicon.spell_out("home between minute three and minute 4")
    assert text == "home between three minutes and 4 minutes"
    for said in ("pit within a minute thirty", "valve house, any order, one minute thirty"):   # 90 s, not 30 min
        assert lexicon.spell_out(said)[0] == said


def test_a_length_a_second_is_a_speed_not_a_time():
    text, _ = units.to_steps("keep it under 3 metres a second, shed within 80 s")
    assert text == "keep it under 3 metres a second, shed within 80 steps"
    assert units.to_metric(text).text.startswith("keep it under 3 m/s")
    assert units.to_steps("hold for a minute")[0] == "hold for 60 steps"
