"""The free-form dev set: the shipped file is what devset.build() writes, labels parse and are
grounded, every mention resolves in its world, durations convert, safety is always enforced."""
import json
from collections import Counter

import pytest

from skyspec.missions import stl
from skyspec.missions.world import load_world
from skyspec.translator import devset
from skyspec.translator.grounding import SAFETY_ENFORCED, resolve
from skyspec.translator.units import to_steps


@pytest.fixture(scope="module")
def rows():
    return devset.build()


@pytest.fixture(scope="module")
def worlds():
    return {p: load_world(devset.DATA / p) for p in devset.WORLDS}


def test_file_is_what_build_writes(rows):
    lines = devset.OUT.read_text().splitlines()
    assert [json.loads(x) for x in lines] == [r.record() for r in rows]
    assert len(rows) >= 320
    fams = Counter(r.family for r in rows)
    assert set(fams) == {"reach", "coverage", "ordered", "hold", "return", "authorization", "corridor", "either"}


def test_worlds_load_and_harbor_has_every_kind(worlds):
    harbor = worlds["worlds/harbor.world.yaml"]
    assert harbor.dt == 1.0 and not harbor.planar
    kinds = Counter(r.kind for r in harbor.regions)
    assert kinds["no_fly"] == 2 and kinds["obstacle"] == 1 and kinds["home"] == 1
    assert {"target", "search", "authorization", "restricted", "corridor"} <= set(kinds)


def test_labels_parse_and_name_world_regions(rows, worlds):
    for r in rows:
        f = stl.parse(r.stl)
        assert stl.to_dataset(f) == r.stl
        world = worlds[r.world]
        for a in stl.atoms(f):
            assert world.region(a).name == a, (r.sentence, a)


def test_mentions_ground_to_their_regions(rows, worlds):
    for r in rows:
        assert r.mentions
        for words, regions in r.mentions:
            assert words.lower() in r.sentence.lower(), (r.sentence, words)
            assert resolve(words, worlds[r.world]).regions == regions, (r.sentence, words)


def test_durations_convert_with_the_world_dt(rows, worlds):
    for r in rows:
        _, notes = to_steps(r.sentence, worlds[r.world].dt)
        assert len(notes) == r.durations, (r.sentence, notes)


def test_labels_enforce_all_safety(rows, worlds):
    for r in rows:
        f = stl.parse(r.stl)
        h = stl.horizon(f)
        kids = f.children if isinstance(f, stl.And) else (f,)
        assert len(set(kids)) == len(kids), r.sentence
        for region in worlds[r.world].of_kind(*SAFETY_ENFORCED):
            assert stl.Always(0, h, stl.Not(stl.Atom(region.name))) in kids, (r.sentence, region.name)


def test_deterministic():
    assert [r.record() for r in devset.build()] == [r.record() for r in devset.build()]
