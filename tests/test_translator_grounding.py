"""Grounding mentions in a world, group phrases, enforced safety zones, contradictions, bad input."""
from pathlib import Path

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError, UnknownRegionError
from skyspec.missions.world import load_world
from skyspec.translator import guard
from skyspec.translator.grounding import (
    contradictions,
    ground,
    numbered_lists,
    resolve,
    shared_nouns,
    the_qualified_ones,
)

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sar():
    return load_world(ROOT / "missions/examples/sar.world.yaml")


@pytest.fixture(scope="module")
def campus():
    return load_world(ROOT / "translator/data/worlds/campus.world.yaml")


@pytest.mark.parametrize("mention,region", [("R_s2", "R_s2"), ("rescue area 2", "R_s2"), ("Rescue Area 2", "R_s2"),
                                            ("r-s2", "R_s2"), ("the launch point", "H"), ("home", "H")])
def test_names_aliases_case(sar, mention, region):
    assert resolve(mention, sar).regions == (region,)


def test_group_phrases_expand_to_every_region_of_the_kind(sar, campus):
    g = resolve("no-fly zones", sar)
    assert g.group and g.regions == ("R_nf1", "R_nf2", "R_nf3", "R_nf4", "R_nf5")
    assert resolve("all rescue areas", sar).regions == ("R_s1", "R_s2", "R_s3")
    assert resolve("obstacles", campus).regions == ("crane",)
    assert resolve("the corridor", campus).regions == ("east corridor",)   # the only one of its kind


def test_plural_of_a_region_name_and_kind_prefix(campus):
    assert resolve("water tanks", campus).regions == ("water tank",)
    assert resolve("no-fly zone NFZ2", campus).regions == ("NFZ2",)
    assert resolve("the target water tank", campus).regions == ("water tank",)


def test_unknown_region_lists_close_matches(sar):
    with pytest.raises(UnknownRegionError) as e:
        resolve("rescue area 7", sar)
    assert e.value.candidates and "rescue area" in e.value.candidates[0]
    with pytest.raises(InputError, match="no region of kind"):
        resolve("all obstacles", sar)


def test_ground_expands_groups_and_adds_forgotten_safety(sar):
    f = stl.parse("F[0:60](rescue area 1)&G[0:60](~no-fly zone 2)")
    g, found, added = ground(f, sar)
    assert found["rescue area 1"].regions == ("R_s1",)
    assert sorted(added) == sorted(f"G[0:60](~{r})" for r in ("R_nf1", "R_nf3", "R_nf4", "R_nf5"))
    kids = {stl.to_dataset(k) for k in g.children}
    assert {"F[0:60](R_s1)", "G[0:60](~R_nf2)"} <= kids and len(kids) == 6
    g2, _, added2 = ground(stl.parse("F[0:60](R_s1)&G[0:60](~no-fly zones)"), sar)
    assert added2 == [] and len(g2.children) == 6


def test_a_weaker_avoidance_does_not_count_as_enforced(sar):
    g, _, added = ground(stl.parse("F[0:90](R_s1)&G[0:30](~R_nf1)&G[10:90](~R_nf2)"), sar)
    assert "G[0:90](~R_nf1)" in added and "G[0:90](~R_nf2)" in added
    kids = {stl.to_dataset(k) for k in g.children}
    # the weaker avoidances are implied by the enforced ones, which replace them
    assert "G[0:30](~R_nf1)" not in kids and "G[10:90](~R_nf2)" not in kids and "G[0:90](~R_nf1)" in kids
    assert len(kids) == 6


def test_contradictions():
    assert contradictions(stl.parse("F[0:50](a)&G[0:50](~a)"))
    assert contradictions(stl.parse("F[0:50](a)&G[0:50](z >= 30)&G[0:50](z <= 10)"))
    assert not contradictions(stl.parse("F[0:50](a)&G[0:50](~b)&G[0:50](z >= 10)&G[0:50](z <= 30)"))
    assert contradictions(stl.parse("F[0:50](a)&G[0:50](c)&G[40:90](~c)"))        # stay in and avoid c at 40-50
    assert not contradictions(stl.parse("F[0:50](a)&G[0:20](c)&G[30:90](~c)"))    # one after the other
    assert contradictions(stl.parse("F[0:100](G[0:20](a))&G[0:120](~a)"))           # a hold over an avoided region
    assert contradictions(stl.parse("(~b)U[0:60](a)&F[0:60](b)&G[0:60](~b)"))      # the second stop of a sequence
    assert not contradictions(stl.parse("F[0:100](G[0:20](a))&G[0:50](~a)"))       # the hold may come later
    assert not contradictions(stl.parse("(~b)U[0:60](a)&F[0:60](b)"))               # not b until a is no avoidance


@pytest.mark.parametrize("text,msg", [("", "empty"), ("   \n", "empty"), ("reach A within 10 s " * 600, "longer than"),
                                      ("飞到救援区域二，六十秒内", "English"),
                                      ("Vuela hasta la zona dos dentro de sesenta segundos", "English"),
                                      ("what's the weather like today?", "mission"),
                                      ("reach the tower and avoid the pond", "time limit")])
def test_guard_refuses_bad_input(text, msg):
    with pytest.raises(InputError, match=msg) as e:
        guard.check(text)
    assert e.value.exit_code == 2


def test_guard_accepts_missions():
    assert guard.check("  Reach the tower\nwithin 2 minutes ") == "Reach the tower within 2 minutes"
    assert guard.check("Within ninety seconds, get into the terminal")   # a duration in words is a time limit


def test_a_one_letter_slip_in_a_region_name_is_read_as_that_region_and_said():
    from skyspec.translator.grounding import one_slip, resolve
    campus = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/campus.world.yaml")
    g = resolve("librray", campus)
    assert g.regions == ("library roof",) and g.typo_of == "library"
    assert one_slip("sprots field", "sports field") and one_slip("helipd", "helipad")
    # never a digit (area 1 / area 2 are two regions), never a plural, never a short word
    assert not one_slip("area 1", "area 2") and not one_slip("areas 2", "area 2") and not one_slip("bass", "base")
    with pytest.raises(InputError):
        resolve("labrery", campus)       # two letters off: a question back, not a guess


def test_numbers_in_words_are_read_as_digits_but_region_names_keep_theirs():
    from skyspec.translator.units import spelled_numbers
    text = "hold seventy-five seconds over area twelve, back in a hundred and twenty seconds"
    got, notes = spelled_numbers(text, [(text.index("area"), text.index("area") + len("area twelve"))])
    assert got == "hold 75 seconds over area twelve, back in 120 seconds" and len(notes) == 2


_TOWN = """name: town
origin: {lat: 51.5, lon: -0.1, alt: 10.0}
dt: 1.0
workspace: {x: [0, 300], y: [0, 300], z: [0, 100]}
start: {position: [5, 5, 10]}
vehicle: m300_sim
regions:
  - {name: war_memorial, kind: target, box: {x: [10, 20], y: [10, 20]}}
  - {name: north_tower, kind: target, box: {x: [30, 40], y: [10, 20]}}
  - {name: south_tower, kind: target, box: {x: [50, 60], y: [10, 20]}}
  - {name: north_car_park, kind: search, box: {x: [70, 90], y: [10, 30]}}
  - {name: south_car_park, kind: search, box: {x: [100, 120], y: [10, 30]}}
  - {name: st_marys_church, kind: waypoint, box: {x: [130, 140], y: [10, 20]}}
  - {name: quarry_pit, kind: search, aliases: [the pit], box: {x: [150, 170], y: [10, 30]}}
  - {name: south_levee_breach, kind: search, box: {x: [150, 170], y: [40, 60]}}
  - {name: landing_deck, kind: landing, box: {x: [180, 190], y: [10, 20]}}
  - {name: pylon, kind: obstacle, box: {x: [200, 210], y: [100, 110]}}
"""


@pytest.fixture(scope="module")
def town(tmp_path_factory):
    f = tmp_path_factory.mktemp("town") / "town.world.yaml"
    f.write_text(_TOWN)
    return load_world(f)


def test_a_part_of_one_regions_name_is_that_region_and_said(town):
    from skyspec.translator.grounding import resolve
    g = resolve("memorial", town)
    assert g.regions == ("war_memorial",) and g.typo_of == "war_memorial"
    assert resolve("St Mary's", town).regions == ("st_marys_church",)     # first words, an apostrophe
    assert resolve("the south breach", town).regions == ("south_levee_breach",)   # first and last
    assert resolve("both car parks", town).regions == ("north_car_park", "south_car_park")
    with pytest.raises(InputError):
        resolve("deck", town)          # a word the phrasings use ('hard deck') is no part of a name on its own
    assert resolve("the deck", town).regions == ("landing_deck",)
    with pytest.raises(InputError):
        resolve("north", town)         # a word that tells regions apart names none


def test_a_part_that_several_regions_share_is_asked_back(town):
    from skyspec.translator.grounding import AmbiguousRegionError, ambiguous, resolve
    with pytest.raises(AmbiguousRegionError, match="north_tower, south_tower"):
        resolve("the tower", town)
    assert ambiguous("fly to the tower within 60 steps", town).regions == ["north_tower", "south_tower"]
    assert ambiguous("fly to the north tower within 60 steps", town) is None


def test_an_alias_with_its_article_is_lifted(town):
    from skyspec.translator.lifting import lift
    lifted = lift("check the pit first, then the memorial", town)
    assert lifted.text == "check the search_1 first, then the target_2"
    assert [g.regions for g in lifted.regions.values()] == [("quarry_pit",), ("war_memorial",)]


def test_a_region_said_by_its_initials_in_capitals_is_that_region():
    from skyspec.translator.grounding import resolve
    world = load_world(ROOT / "translator/data/worlds/ember_ridge_fire.world.yaml")
    g = resolve("the ICP", world)
    assert g.regions == ("incident_command_post",) and g.typo_of
    with pytest.raises(InputError):
        resolve("icp", world)            # lower case: a word, not initials


def test_either_before_a_part_two_regions_share_offers_the_choice():
    from skyspec.translator.grounding import AmbiguousRegionError, resolve
    world = load_world(ROOT / "translator/data/worlds/ember_ridge_fire.world.yaml")
    g = resolve("either lookout tower", world)
    assert set(g.regions) == {"north_lookout_tower", "south_lookout_tower"} and g.group
    with pytest.raises(AmbiguousRegionError):
        resolve("the lookout tower", world)


SKI = load_world(ROOT / "translator/data/worlds/glen_corrie_ski.world.yaml")


@pytest.mark.parametrize("said, read", [
    ("check the south snowcat shed, after that the north one",
     "check the south snowcat shed, after that the north snowcat shed"),
    ("check the south snowcat shed, then the other one", "check the south snowcat shed, then the north snowcat shed"),
    ("check the main piste, then the other one", "check the main piste, then the other one"),       # no other piste
    # not named before
    ("the north one first, then the south snowcat shed", "the north one first, then the south snowcat shed"),
    ("check the south snowcat shed, then the next one", "check the south snowcat shed, then the next one"),
])
def test_the_qualified_one_is_the_region_named_before_with_that_word(said, read):
    assert the_qualified_ones(said, SKI)[0] == read


HARBOUR = load_world(ROOT / "translator/data/worlds/saltmarsh_harbour.world.yaml")


@pytest.mark.parametrize("said, read", [
    ("either berth, 3 or 7, you choose", "either berth 3 or berth 7, you choose"),
    ("check berths 3 and 7 in any order", "check berth 3 and berth 7 in any order"),
    ("check berth 3 and 9 by 60 steps", "check berth 3 and 9 by 60 steps"),        # no berth 9: left for grounding
    ("berth 3 within 30 and 60 steps", "berth 3 within 30 and 60 steps"),          # times, not berths
])
def test_a_name_said_once_for_a_list_of_numbered_regions_is_said_at_each(said, read):
    assert numbered_lists(said, HARBOUR)[0] == read


@pytest.mark.parametrize("said, region", [("the fish quay", "fishing_quay"),
                                          ("customs bonded area", "customs_bonded_zone")])
def test_a_name_said_in_other_forms_of_its_words_is_that_region(said, region):
    g = resolve(said, HARBOUR)
    assert g.regions == (region,) and g.typo_of     # said back to the operator as read


def test_a_word_of_the_worlds_own_name_is_the_site_not_a_region():
    yard = load_world(ROOT / "translator/data/worlds/ashford_rail_yard.world.yaml")
    for site in ("yard", "the yard"):       # "take it down the yard": not its yard office
        with pytest.raises(UnknownRegionError):
            resolve(site, yard, suggest=False)
    assert resolve("yard office", yard, suggest=False).regions == ("yard_office",)


def test_a_noun_said_once_for_a_list_of_regions_is_said_at_each():
    airfield = load_world(Path(__file__).resolve().parents[1] / "translator/data/worlds/fenwick_airfield.world.yaml")
    text, notes = shared_nouns("Patrol the north, south and east fences - any order, 360 steps.", airfield)
    assert text == "Patrol the north fence, south fence and east fence - any order, 360 steps." and notes
    # words that do not each name a region with the noun are left as said
    assert shared_nouns("Check the big and small hangars by 60 steps", airfield)[0] == \
        "Check the big and small hangars by 60 steps"
