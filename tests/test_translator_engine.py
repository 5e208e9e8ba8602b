"""Data engine: reasoning traces, bound arithmetic, template re-filling, units, splits, and
that the constrained decoder can emit every training target (it never rules out a right answer)."""
import random

import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.translator import data, engine, generator, units
from skyspec.translator.decoding import Stepper, _Answer
from skyspec.translator.vocab import ANSWER, END_ANSWER, Vocab, build_tokenizer


def test_hold_arithmetic_in_trace():
    s = "Avoid the pond, reach the gate within 90 timesteps and stay at the tower or the shed for 10 timesteps."
    f = stl.parse("F[0:80](G[0:10](tower)|G[0:10](shed))&F[0:90](gate)&G[0:90](~pond)")
    t = engine.think_text(s, f)
    assert "hold tower or shed for 10 : start 90 - 10 = 80" in t
    assert "reach gate by 90" in t and "avoid pond by 90" in t


def test_trace_of_until_and_windows():
    f = stl.parse("(~goal)U[0:50](wp)&F[0:50](goal)&F[50:70](home)")
    t = engine.think_text("visit wp before goal within 50 then home by 70", f)
    assert t == "wp before goal by 50 ; reach goal by 50 ; reach home from 50 to 70"


def test_template_refill_recomputes_deadline_minus_hold():
    p = data.Pair("The UAV must avoid the red box, reach the blue door within 120 timesteps and stay at "
                  "green mat or white cup for 20 timesteps.",
                  stl.parse("F[0:100](G[0:20](green mat)|G[0:20](white cup))&F[0:120](blue door)&G[0:120](~red box)"),
                  "hold")
    t = data.make_template(p)
    q = data.fill(t, ["N1", "N2", "N3", "N4"][: len(stl.atoms(t.formula))], [60, 15])
    assert "within 60 timesteps" in q.sentence and "for 15 timesteps" in q.sentence
    assert stl.to_dataset(q.formula).startswith("F[0:45](G[0:15](")


def test_units_use_the_world_dt():
    assert units.to_steps("within 2 minutes", 1.0)[0] == "within 120 steps"
    assert units.to_steps("within 90 s, hover 10 seconds", 0.5)[0] == "within 180 steps, hover 20 steps"
    assert units.to_steps("climb at 3 m/s to 10 m in 100 timesteps")[0] == "climb at 3 m/s to 10 m in 100 timesteps"
    with pytest.raises(InputError):
        units.to_steps("within 3 s", 2.0)


def test_number_words_need_a_unit_word():
    assert units.to_steps("as soon as you can, within half a minute")[0] == "as soon as you can, within 30 steps"
    assert units.to_steps("an h, one s, a minute")[0] == "an h, one s, 60 steps"
    assert units.to_steps("within a minute and a half, then two and a half minutes")[0] == \
        "within 90 steps, then 150 steps"


def test_split_by_canonical_formula_is_disjoint():
    pairs = data.load_dataset()
    assert len(pairs) == 2171
    sp = data.splits(pairs)
    keys = {k: {stl.to_dataset(stl.canonical(p.formula)) for p in v} for k, v in sp.items()}
    assert not keys["train"] & keys["test"] and not keys["train"] & keys["dev"] and not keys["dev"] & keys["test"]
    assert {p.family for p in sp["test"]} == set(data.FAMILIES)


@pytest.fixture(scope="module")
def vocab_and_pairs():
    sp = data.splits(data.load_dataset())
    pool = sorted({a for p in sp["train"] for a in stl.atoms(p.formula)})
    gen = generator.generate(generator.templates_of(sp["train"][:300]), pool, 150, 250, seed=3)
    pairs = sp["train"][:150] + gen
    texts = [units.to_steps(p.sentence)[0] for p in pairs]
    tok = build_tokenizer(texts + [engine.think_text(t, p.formula) for t, p in zip(texts, pairs)], vocab_size=600)
    return Vocab(tok), list(zip(texts, pairs))


class _Oracle(Stepper):
    """Chooses the reference token, and fails if the grammar does not allow it."""

    def __init__(self, target):
        super().__init__(None, [])
        self.target = target

    def choose(self, allowed):
        t = self.target[len(self.out)]
        assert t in list(allowed)
        self.feed(t)
        return t


def test_every_generated_target_is_reachable_under_the_grammar(vocab_and_pairs):
    v, pairs = vocab_and_pairs
    families = set()
    for text, p in pairs:
        _, comp = engine.target_ids(v, text, p.formula, cot=False)
        _, sent, _ = v.prompt(text)
        st = _Oracle(comp)
        st.feed(v.id[ANSWER])
        f = _Answer(st, v, sent, text).expr({v.id[END_ANSWER]}, 0)
        assert stl.canonical(f) == stl.canonical(p.formula), text
        families.add(p.family)
    assert {"coverage", "ordered", "hold", "authorization", "return"} <= families


def test_generator_labels_are_consistent():
    rng = random.Random(7)
    for _ in range(200):
        p = generator.extended(rng, ["red box", "blue door"])
        text = units.to_steps(p.sentence)[0]
        nums = set(engine.numbers_in(text))
        for _, node in stl.walk(p.formula):
            if isinstance(node, stl.Temporal):
                assert node.b in nums or any(node.b == a - b for a in nums for b in nums), (p.sentence, node)
        for a in stl.atoms(p.formula):
            assert a in p.sentence


class _Longest(Stepper):
    """Copies as far as the grammar lets it: always continues a name when it may."""

    def __init__(self, cont):
        super().__init__(None, [])
        self.cont = cont

    def choose(self, allowed):
        allowed = list(allowed)
        go_on = [t for t in allowed if t not in self.cont]
        t = go_on[0] if go_on else allowed[0]
        self.feed(t)
        return t


def test_where_a_copied_name_may_end(vocab_and_pairs):
    v, _ = vocab_and_pairs
    # the longest copy stops before a full stop that ends a word, goes through one inside a word, and
    # never runs on from a lifted region
    for text, name, longest in (("Steer clear of nofly_1. Then reach R_s2 in 30 steps.", "nofly_1", "nofly_1"),
                                # one lifted region
                                ("Visit target_2 and target_3 in 30 steps", "target_2", "target_2"),
                                ("Go to St.John within 5 steps", "St.John", "St.John within 5 steps")):
        _, sent, _ = v.prompt(text)
        cont = {v.id[END_ANSWER], v.id["@&"]}
        ans = _Answer(_Longest(cont), v, sent, text)
        start = next(p for p in ans.starts if v.tok.decode(sent[p:]).strip().startswith(name))
        ans.starts = [start]
        assert ans.atom(sent[start], cont) == stl.Atom(longest)


def test_a_number_of_a_region_name_is_no_duration():
    said = {}
    text = "search area 2 second, all within 2 minutes"
    assert units.to_steps(text, 1.0, keep=[(0, 13)], said=said)[0] == "search area 2 second, all within 120 steps"
    assert said == {"120 steps": "2 minutes"}
