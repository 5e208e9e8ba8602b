"""Nothing the operator said is passed over in silence: a region the translation leaves out, or a
word where a region would be that the world lacks, is an error; other left-over words are reported."""
from pathlib import Path

import pytest

from missions import stl
from missions.errors import InputError, UnknownRegionError
from missions.world import load_world
from translator.coverage import left_over, slip
from translator.lifting import lift
from translator.station import _check_nothing_dropped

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


def test_slips_are_phrasing_words_that_cannot_name_a_place():
    assert slip("quicker") and slip("Time limit 30") and slip("RTB")
    for name in ("home", "base", "launch pad", "the deck", "bakery", "rescue area 9", "water tower"):
        assert not slip(name), name


def test_a_region_left_out_is_an_error(sar):
    lifted = lift("Reach R_s1 within 60 steps, then R_s2 by 90 steps.", sar)
    safety = [stl.Always(0, 90, stl.Not(stl.Atom(f"R_nf{i}"))) for i in range(1, 6)]
    both = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), stl.Eventually(60, 90, stl.Atom("R_s2")), *safety))
    _check_nothing_dropped(both, [], lifted, sar)
    one = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), *safety))
    with pytest.raises(InputError, match="leaves out 'R_s2'"):
        _check_nothing_dropped(one, [], lifted, sar)


def test_a_region_the_world_lacks_is_an_error_even_when_not_copied(sar):
    lifted = lift("Reach R_s1 within 60 steps, then return to the bakery by 90 steps.", sar)
    f = stl.And((stl.Eventually(0, 60, stl.Atom("R_s1")), stl.Eventually(60, 90, stl.Atom("R_s1"))))
    with pytest.raises(UnknownRegionError, match="bakery"):
        _check_nothing_dropped(f, left_over(lifted.text, ["search_1"]), lifted, sar)
