"""Lifting region mentions to kind placeholders (station side) and atoms to placeholders (training side)."""
import random
from pathlib import Path

import pytest

from skyspec.missions import stl
from skyspec.missions.world import load_world
from skyspec.translator.lifting import is_placeholder, lift, lift_pair, roles

CAMPUS = Path(__file__).resolve().parents[1] / "translator" / "data" / "worlds" / "campus.world.yaml"


@pytest.fixture(scope="module")
def campus():
    return load_world(CAMPUS)


def test_mentions_become_kind_placeholders_and_keep_their_article(campus):
    got = lift("Sweep the sports field, landing pad 2 and lot B within 600 steps", campus)
    assert got.text == "Sweep the search_1, landing_2 and search_3 within 600 steps"
    assert {ph: g.regions for ph, g in got.regions.items()} == {
        "search_1": ("sports field",), "landing_2": ("landing pad 2",), "search_3": ("parking lot B",)}
    assert got.regions["search_3"].mention == "lot B"


def test_longest_mention_wins_and_one_region_keeps_one_placeholder(campus):
    got = lift("Fly to parking lot B, leave lot B and go to the library roof, then the library.", campus)
    assert got.text == "Fly to search_1, leave search_1 and go to the target_2, then the target_2."
    assert got.regions["search_1"].mention == "parking lot B"


def test_unknown_regions_stay_as_written_and_group_phrases_are_normalised(campus):
    got = lift("Avoid all NFZs and the obstructions; reach the hospital and gate alpha in 60 steps", campus)
    assert got.text == "Avoid all no-fly zones and the obstacles; reach the hospital and checkpoint_1 in 60 steps"
    assert set(got.regions) == {"checkpoint_1"}
    assert got.phrases == {"no-fly zones": "NFZs", "obstacles": "obstructions"}


def test_a_kind_word_and_a_name_of_one_region_are_one_mention():
    from skyspec.missions.world import load_mission
    task3 = load_mission(Path(__file__).resolve().parents[1] / "missions" / "examples" / "task3.mission.yaml")
    got = lift(task3.instruction, task3.world)
    assert got.text == "The UAV must always avoid the obstacle_1 and reach the goal_2 within 20 s."
    assert got.regions["obstacle_1"].mention == "obstacle region R_o"


def test_placeholder_names():
    from skyspec.missions.regions import KINDS
    from skyspec.translator.lifting import TAG
    assert set(TAG) == set(KINDS)          # every region kind has its placeholder
    assert is_placeholder("nofly_3") and is_placeholder("target_12")
    assert not is_placeholder("target 1") and not is_placeholder("R_s1") and not is_placeholder("nofly_")


def test_roles_follow_the_mission_shape():
    f = stl.parse("(~lab)U[0:90](gate)&F[0:90](lab)&G[0:120](~nfz)&G[0:120](lane)&F[90:120](home)")
    assert roles(f, "authorization") == {"lab": "restricted", "gate": "gate", "nfz": "avoid", "lane": "corridor",
                                         "home": "home"}
    chain = stl.parse("(~b)U[0:90](a)&F[0:90](b)")   # an ordered visit has the authorization's shape
    assert roles(chain, "ordered") == {"a": "visit", "b": "visit"}


def test_lift_pair_renames_sentence_and_formula_together():
    f = stl.parse("F[0:60](red tower)&F[0:60](tower 2)&G[0:60](~no-fly zones)&G[0:60](~crane)")
    text, g = lift_pair("Avoid the crane and all no-fly zones; visit red tower and tower 2 within 60 steps",
                        f, "coverage", random.Random(0), shuffle=0.0)
    assert text.startswith("Avoid the ")
    names = sorted(stl.atoms(g))
    assert "no-fly zones" in names and len(names) == 4
    lifted = [n for n in names if n != "no-fly zones"]
    assert all(is_placeholder(n) and n in text for n in lifted)
    crane = next(n for n in lifted if text.index(n) < text.index("all"))
    assert crane.split("_")[0] in ("nofly", "obstacle", "restricted")    # its role is avoid
    assert stl.canonical(stl.rename_atoms(g, {n: "x" for n in lifted})) == \
        stl.canonical(stl.rename_atoms(f, {"red tower": "x", "tower 2": "x", "crane": "x"}))


def test_lift_pair_refuses_atoms_not_in_the_sentence():
    assert lift_pair("reach it in 5 steps", stl.parse("F[0:5](goal)"), "reach", random.Random(0)) is None


def test_a_group_phrase_that_lists_its_regions_reads_as_the_list():
    from skyspec.missions.world import load_mission
    sar = load_mission(Path(__file__).resolve().parents[1] / "missions" / "examples" / "sar.mission.yaml")
    got = lift(sar.instruction, sar.world)
    assert got.text == "Search search_1, search_2, and search_3 within 60 seconds, while avoiding all no-fly zones."
    # a group phrase alone is the list too, and each of its regions is one the answer must hold
    got = lift("Search all three rescue areas within 60 s, then the rescue area R_s2 again", sar.world)
    assert got.text == "Search search_1, search_2 and search_3 within 60 s, then the search_2 again"
    assert {ph: g.regions for ph, g in got.regions.items()} == {
        "search_1": ("R_s1",), "search_2": ("R_s2",), "search_3": ("R_s3",)}
    assert lift("Reach any of the rescue areas within 60 s", sar.world).text == \
        "Reach either search_1, search_2 or search_3 within 60 s"
    # what the world always keeps the vehicle out of stays one phrase: grounding expands it
    assert lift("avoid all no-fly zones", sar.world).text == "avoid all no-fly zones"


def test_a_group_phrase_with_numbers_names_those_regions_only():
    from skyspec.missions.errors import InputError
    sar = load_world(Path(__file__).resolve().parents[1] / "missions" / "examples" / "sar.world.yaml")
    got = lift("Search areas 2 and 3 have to be checked by 120 steps", sar)
    assert got.text == "search_1 and search_2 have to be checked by 120 steps"
    assert [g.regions for g in got.regions.values()] == [("R_s2",), ("R_s3",)]
    assert lift("avoid no-fly zones 1 and 2", sar).text == "avoid nofly_1 and nofly_2"
    # a duration after the phrase is no list of numbers
    assert lift("search the rescue areas 60 steps max", sar).text == \
        "search search_1, search_2 and search_3 60 steps max"
    with pytest.raises(InputError, match="rescue area 9"):
        lift("rescue areas 2 & 9 by 60 steps", sar)


def test_every_one_of_a_kind_said_in_the_singular_is_the_group():
    from skyspec.missions.world import load_world
    sar = load_world(Path(__file__).resolve().parents[1] / "missions/examples/sar.world.yaml")
    assert lift("Dodge every no-fly zone.", sar).text == "Dodge all no-fly zones."
    assert lift("visit any rescue area within 60 steps", sar).text == \
        "visit either search_1, search_2 or search_3 within 60 steps"


def test_the_words_that_tell_a_groups_regions_apart_are_read_with_it():
    from skyspec.missions.world import load_world
    ski = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/glen_corrie_ski.world.yaml")
    for said in ("both snowcat sheds, north and south, within 240 steps",
                 "both snowcat sheds (north, south) within 240 steps"):
        lifted = lift(said, ski)
        assert "north" not in lifted.text and "south" not in lifted.text and len(lifted.regions) == 2, lifted.text
    assert "north" in lift("both snowcat sheds, then north lookout, within 240 steps", ski).text
    # a word all the group's names share ("levee") is not one that tells them apart
    flood = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/ouse_flood.world.yaml")
    lifted = lift("search both breaches, north and south, any order", flood)
    assert "north" not in lifted.text and len(lifted.regions) == 2, lifted.text


def test_part_of_a_name_running_on_into_other_words_is_not_lifted():
    dam = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/kelderwater_dam.world.yaml")
    assert lift("check the fish farm cages within 180 steps", dam).text == "check the fish farm cages within 180 steps"
    assert lift("check the fish within 180 steps", dam).text == "check the search_1 within 180 steps"   # fish pass
    assert lift("the fish pass, then the intake", dam).text.startswith("the search_1, then the ")
