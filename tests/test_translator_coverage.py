"""Nothing the operator said is passed over in silence: a region the translation leaves out, or a
word where a region would be that the world lacks, is an error; other left-over words are reported."""
from pathlib import Path

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError, UnknownRegionError
from skyspec.missions.world import load_world
from skyspec.translator import station, units
from skyspec.translator.coverage import left_over, slip
from skyspec.translator.decoding import Decoded
from skyspec.translator.lifting import lift
from skyspec.translator.station import LeftOutError, _check_nothing_dropped

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sar():
    return load_world(ROOT / "missions/examples/sar.world.yaml")


def test_left_over_words_and_their_place():
    assert left_over("Reach target_1 within 60 steps, then return to the bakery by 90 steps.", ["target_1"]) == \
        [("bakery", True)]
    assert left_over("Search target_1 within 60 steps, please hurry.", ["target_1"]) == [("hurry", False)]
    # a leader in the previous clause does not place the word ('..., over. Mind all no-fly zones')
    assert left_over("Reach target_1 in 60 steps, over. Mind all no-fly zones.", ["target_1", "all no-fly zones"]) == \
        [("Mind", False)]
    assert left_over("Search the three rescue areas within 60 steps.", ["three rescue areas"]) == []
    assert left_over("Stay out of R_s3 until you've passed R_s2.", ["R_s3", "R_s2"]) == []


def test_slips_are_phrasing_words_that_cannot_name_a_place():
    assert slip("quicker") and slip("Time limit 30") and slip("RTB") and slip("you've") and slip("mustn't")
    for name in ("home", "base", "launch pad", "the deck", "bakery", "rescue area 9", "water tower", "T2", "D"):
        assert not slip(name), name


def test_a_region_left_out_is_an_error(sar):
    lifted = lift("Reach R_s1 within 60 steps, then R_s2 by 90 steps.", sar)
    safety = [stl.Always(0, 90, stl.Not(stl.Atom(f"R_nf{i}"))) for i in range(1, 6)]
    both = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), stl.Eventually(60, 90, stl.Atom("R_s2")), *safety))
    _check_nothing_dropped(both, both, [], lifted, sar)
    one = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), *safety))
    with pytest.raises(InputError, match="leaves out 'R_s2'"):
        _check_nothing_dropped(one, one, [], lifted, sar)


def test_a_region_the_world_lacks_is_an_error_even_when_not_copied(sar):
    lifted = lift("Reach R_s1 within 60 steps, then return to the bakery by 90 steps.", sar)
    f = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), stl.Eventually(60, 90, stl.Atom("R_s1"))))
    with pytest.raises(UnknownRegionError, match="bakery"):
        _check_nothing_dropped(f, f, left_over(lifted.text, ["search_1"]), lifted, sar)


def _scripted(*readings):
    """A decoder that gives these formulas in turn (sampled readings are what is under test here,
    and no real model can be made to give chosen ones)."""
    it = iter(readings)
    return lambda **kw: Decoded(stl.parse(next(it)), "", [], [])


TEXT = "Avoid R_o and reach R_g within 30 steps."


def _resample(*readings):
    greedy = stl.parse("G[0:30](~R_o)")
    return station._resample(_scripted(*readings), TEXT, station.Lifted(TEXT, {}, {}),
                             None, LeftOutError("R_g", greedy))


def test_a_left_out_region_is_read_again_and_half_the_samples_must_agree():
    good = "G[0:30](~R_o)&F[0:30](R_g)"
    r, n, agree = _resample(good, "G[0:30](~R_o)", good, good, good)
    assert r.formula == stl.parse(good) and (n, agree) == (5, 4)
    # three of eight is not enough: the greedy reading's error stands
    with pytest.raises(LeftOutError, match="R_g"):
        _resample(good, good, good, *["G[0:30](~R_o)"] * 5)


def test_a_resample_never_drops_an_avoidance_of_the_first_reading():
    dropped = "F[0:30](R_g)&F[0:30](R_o)"      # accounts for both regions, but no longer avoids R_o
    with pytest.raises(LeftOutError):
        _resample(*[dropped] * 8)


def test_a_reading_that_points_at_no_region_and_then_contradicts_itself_is_read_again(sar):
    text = lift("Get to R_s3 and orbit for 20 steps. Whole thing done in 120 steps.", sar)
    hold = "F[0:100](G[0:20](search_1))"
    # 'avoid to' names no region; restricted to the world's names it becomes 'avoid R_s3', which
    # contradicts the hold: the model's misreading, not the operator's contradiction
    first = _scripted(f"{hold}&G[0:120](~to)", f"{hold}&G[0:120](~search_1)")
    with pytest.raises(station.Misreading, match="contradictory"):
        station._read(first, text.text, text, sar)
    r, _, agree = station._resample(_scripted(*[hold] * 4), text.text, text, sar,
                                    station.Misreading("", stl.parse(f"{hold}&G[0:120](~to)"), ""))
    assert stl.Eventually(0, 100, stl.Always(0, 20, stl.Atom("R_s3"))) in r.formula.children and agree == 4


def test_an_instruction_that_contradicts_itself_is_not_read_again(sar):
    text = lift("Reach R_s3 within 60 steps and never enter R_s3.", sar)
    both = _scripted("F[0:60](search_1)&G[0:60](~search_1)")
    with pytest.raises(InputError, match="contradictory") as e:
        station._read(both, text.text, text, sar)
    assert not isinstance(e.value, station.Misreading)


def test_a_height_or_speed_left_out_is_read_again_and_then_an_error():
    text = "Reach R_g within 30 steps, stay below 121 m and under 5 m/s."
    lifted = station.Lifted(text, {}, {})
    speed = "&".join(f"G[0:30]({v} {op} {s}5)" for v in ("vx", "vy") for op, s in (("<=", ""), (">=", "-")))
    whole = f"F[0:30](R_g)&G[0:30](z <= 121)&{speed}"
    assert station._read(_scripted(whole), text, lifted, None).formula == stl.parse(whole)
    for dropped, words in [(f"F[0:30](R_g)&{speed}", "121 m"), ("F[0:30](R_g)&G[0:30](z <= 121)", "5 m/s")]:
        with pytest.raises(LeftOutError, match=words):
            station._read(_scripted(dropped), text, lifted, None)


def test_feet_and_knots_become_whole_metres_and_m_s_never_looser():
    m = units.to_metric("Stay below 400 ft, above 40 ft, at most 10 knots or 20 km/h, floor 12.5 m, 50 m, 3 m/s.")
    assert m.text == "Stay below 121 m, above 12 m, at most 5 m/s or 5 m/s, floor 12 m, 50 m, 3 m/s."
    assert m.said["121 m"] == "400 ft" and m.floors == {121: pytest.approx(121.92), 12: pytest.approx(12.5)}
    # a ceiling keeps the rounded-down value; a floor is rounded up
    f = stl.parse("G[0:9](z <= 121)&G[0:9](z >= 12)&G[0:9](vx >= -5)")
    assert stl.to_dataset(units.conservative(f, m.floors)) == "G[0:9](z <= 121)&G[0:9](z >= 13)&G[0:9](vx >= -5)"


def test_a_unit_written_against_its_number_is_spaced_as_training_writes_it():
    m = units.to_metric("under 40m, speed max 3m/s, 25-m floor, 50 m")
    assert m.text == "under 40 m, speed max 3 m/s, 25 m floor, 50 m"
    assert m.said["3 m/s"] == "3m/s" and not m.notes and not m.floors


@pytest.mark.parametrize("words, want", [
    ("flying above 30 m.", [(30, "floor")]), ("remaining below 20 m", [(20, "ceiling")]),
    ("at more than 40 m altitude", [(40, "floor")]), ("Max altitude 120 m", [(120, "ceiling")]),
    ("altitude 30 m AGL or below", [(30, "ceiling")]), ("don't go above 50 m", [(50, "ceiling")]),
    ("without exceeding 40 m", [(40, "ceiling")]), ("never below 20 m", [(20, "floor")]),
    ("no lower than 30 meters and no higher than 80 meters", [(30, "floor"), (80, "ceiling")]),
    # no words that say which way: no limit is read from them
    ("operate between 5 and 50 meters", []), ("loiter over target_1 at 30 m", []), ("climb to 40 m", []),
])
def test_the_words_around_a_height_say_which_way_it_bounds(words, want):
    assert [(n, way) for n, way, _ in units.height_limits(words)] == want


def test_a_ceiling_read_as_a_floor_is_a_misreading():
    text = "Reach R_g within 30 steps, staying under 25 m."
    lifted = station.Lifted(text, {}, {})
    assert station._read(_scripted("F[0:30](R_g)&G[0:30](z <= 25)"), text, lifted, None).formula == \
        stl.parse("F[0:30](R_g)&G[0:30](z <= 25)")
    with pytest.raises(station.Misreading, match="'under 25 m' as a ceiling"):
        station._read(_scripted("F[0:30](R_g)&G[0:30](z >= 25)"), text, lifted, None)


def test_a_corridor_the_operator_says_to_keep_to_is_never_read_as_an_avoidance():
    harbor = load_world(ROOT / "translator/data/worlds/harbor.world.yaml")
    safety = "&".join(f"G[0:60](~{r})" for r in ("naval berth", "gas berth", "gantry crane"))
    for words in ("Keep to the channel lane the whole way, reach pier 1 within 60 steps.",
                  "Channel lane only; reach pier 1 within 60 steps.",
                  "Don't leave the channel lane; pier 1 within 60 steps."):
        text = lift(words, harbor)
        inside = station._read(_scripted("G[0:60](corridor_1)&F[0:60](target_2)"), text.text, text, harbor)
        assert inside.formula == stl.parse(f"G[0:60](channel lane)&F[0:60](pier 1)&{safety}")
        with pytest.raises(station.Misreading, match="inside"):
            station._read(_scripted("G[0:60](~corridor_1)&F[0:60](target_2)"), text.text, text, harbor)
    # told to keep out of it, the operator is taken at their word
    text = lift("Avoid the channel lane; reach pier 1 within 60 steps.", harbor)
    assert station._read(_scripted("G[0:60](~corridor_1)&F[0:60](target_2)"), text.text, text, harbor)


def test_a_duration_left_out_is_a_misreading():
    text = "Hover over R_g for 10 steps, done within 90 steps."
    lifted = station.Lifted(text, {}, {})
    assert station._read(_scripted("F[0:80](G[0:10](R_g))"), text, lifted, None)   # 90 = 80 + 10
    with pytest.raises(LeftOutError, match="10 steps"):
        station._read(_scripted("F[0:90](R_g)"), text, lifted, None)
    # "a hold of 30 steps" read as "by 30": the number is there, the hold is not
    text = "Need a hold of 30 steps on R_g, complete inside 240 steps."
    assert station._read(_scripted("F[0:210](G[0:30](R_g))"), text, station.Lifted(text, {}, {}), None)
    with pytest.raises(LeftOutError, match="30 steps"):
        station._read(_scripted("F[0:30](R_g)&G[0:240](R_g)"), text, station.Lifted(text, {}, {}), None)


def test_a_region_the_operator_says_to_keep_out_of_is_never_read_as_a_visit(sar):
    text = lift("Stay out of rescue area 2 and reach rescue area 3 within 60 steps.", sar)
    assert text.text == "Stay out of search_1 and reach search_2 within 60 steps."
    assert station._read(_scripted("G[0:60](~search_1)&F[0:60](search_2)"), text.text, text, sar)
    with pytest.raises(station.Misreading, match="out of 'rescue area 2'"):
        station._read(_scripted("F[0:60](search_1)&F[0:60](search_2)"), text.text, text, sar)
    # an obstacle the world always keeps the vehicle out of passes, said or not
    campus = load_world(ROOT / "translator/data/worlds/campus.world.yaml")
    crane = lift("Stay out of the crane and reach the library roof within 60 steps.", campus)
    assert station._read(_scripted("F[0:60](target_2)"), crane.text, crane, campus)


def test_regions_joined_with_and_are_never_read_as_a_choice(sar):
    text = lift("Survey rescue area 2 and rescue area 1 in 45 steps, whichever first.", sar)
    assert text.text == "Survey search_1 and search_2 in 45 steps, whichever first."
    assert station._read(_scripted("F[0:45](search_1)&F[0:45](search_2)"), text.text, text, sar)
    with pytest.raises(station.Misreading, match="choice between 'rescue area 2' and 'rescue area 1'"):
        station._read(_scripted("F[0:45](search_1)|F[0:45](search_2)"), text.text, text, sar)
    # "between A and B" is a choice
    text = lift("Choose between rescue area 2 and rescue area 1, within 45 steps.", sar)
    assert station._read(_scripted("F[0:45](search_1)|F[0:45](search_2)"), text.text, text, sar)


def test_a_corridor_read_as_a_visit_is_read_apart_and_kept_for_the_whole_reading():
    # "keep inside C, drop by G": the model's sequence C-before-G is refused; the rest is read
    # without the words that keep the vehicle in C, and C is kept for all of that reading's time (parking lot B
    # meets the corridor: a place wholly outside it would be refused as a contradiction)
    world = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/campus.world.yaml")
    text = lift("keep inside the east corridor, drop by parking lot B within 90 steps", world)
    assert text.text == "keep inside the corridor_1, drop by search_2 within 90 steps"
    heard = []

    def reader(rest):
        heard.append(rest)
        return _scripted("F[0:90](search_2)")
    with pytest.raises(station.NotKeptIn) as e:
        station._read(_scripted("(~search_2)U[0:90](corridor_1)&F[0:90](search_2)"), text.text, text, world)
    r = station._read_kept_in(reader, text.text, text, world, {}, e.value.placeholder)
    assert heard == ["drop by search_2 within 90 steps"]
    assert stl.canonical(r.raw) == stl.canonical(stl.parse("F[0:90](search_2)&G[0:90](corridor_1)"))
