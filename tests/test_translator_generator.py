"""The training generator's pairs: labels follow the translator's conventions, atoms are copied
verbatim into the sentence, and every duration is one ``units.to_steps`` converts."""
import random
import re

import pytest

from skyspec.missions import stl
from skyspec.translator import generator as g
from skyspec.translator.units import to_steps

POOL = ["red mailbox", "R_s3", "blue sofa", "T2"]
SEEDS = range(40)
STEPS = re.compile(r"(?<![\w.])(\d+)[\s-]?(?:time[\s-]?steps?|steps?)\b")
UNCONVERTED = re.compile(r"(?<![\w.])\d+\s*(?:seconds?|secs?|minutes?|mins?|hours?)\b|half a minute|\bsec\b", re.I)


def said(text):
    """The step counts a sentence states once its durations are converted."""
    return [int(x) for x in STEPS.findall(to_steps(text)[0])]


def pairs(n=60):
    for seed in SEEDS:
        rng = random.Random(seed)
        for _ in range(n):
            yield g.extended(rng, POOL)


def bounds(f):
    """Every number a sentence may state for f: interval ends, plus T = (T - h) + h for a hold."""
    out = set()
    for _, node in stl.walk(f):
        if isinstance(node, (stl.Eventually, stl.Always, stl.Until)):
            out |= {node.a, node.b}
            if isinstance(node, stl.Eventually) and isinstance(node.child, stl.Always):
                out.add(node.b + node.child.b)
    return out


def task_deadline(f):
    """The latest deadline of the task part (everything but the G[0:H] safety/envelope clauses)."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    ends = []
    for k in kids:
        if isinstance(k, stl.Always) and (isinstance(k.child, (stl.Linear, stl.Not)) or k.a == 0 and
                                          isinstance(k.child, stl.Atom) and "corridor" in k.child.name):
            continue
        ends.append(max(b + (n.child.b if isinstance(n, stl.Eventually) and isinstance(n.child, stl.Always) else 0)
                        for _, n in stl.walk(k) if isinstance(n, (stl.Eventually, stl.Until, stl.Always))
                        for b in [n.b]))
    return max(ends)


def test_formula_round_trips_and_atoms_are_verbatim():
    for p in pairs():
        text, _ = to_steps(p.sentence)
        assert stl.canonical(stl.parse(stl.to_dataset(p.formula))) == stl.canonical(p.formula), p.sentence
        for a in stl.atoms(p.formula):
            assert a in text, (a, text)


def test_every_duration_converts_to_a_bound():
    for p in pairs():
        text, _ = to_steps(p.sentence)
        assert not UNCONVERTED.search(text), text
        nums = set(said(p.sentence))
        assert nums, text                     # every mission states its deadline
        assert nums <= bounds(p.formula), (text, stl.to_dataset(p.formula))


@pytest.mark.parametrize("steps", [3, 5, 10, 30, 45, 60, 90, 120, 150, 180, 300])
def test_dur_forms_convert_exactly(steps):
    rng = random.Random(steps)
    for _ in range(200):
        d = g._dur(rng, steps)
        out = to_steps(f"reach A within {d}.")[0]
        m = re.fullmatch(r"reach A within " + STEPS.pattern + r"\.", out)
        assert m and int(m.group(1)) == steps, (d, out)


def test_bounds_are_consistent():
    seen = set()
    for p in pairs():
        f, seen = p.formula, seen | {p.family}
        kids = f.children if isinstance(f, stl.And) else (f,)
        H = task_deadline(f)
        for _, n in stl.walk(f):
            if isinstance(n, (stl.Eventually, stl.Always, stl.Until)):
                assert 0 <= n.a < n.b, stl.to_dataset(f)
        for k in kids:
            if isinstance(k, stl.Always) and isinstance(k.child, (stl.Linear, stl.Not)):
                assert (k.a, k.b) == (0, H), stl.to_dataset(f)      # safety spans the latest deadline
            if isinstance(k, stl.Eventually) and isinstance(k.child, stl.Always):
                assert k.a == 0 and k.b + k.child.b <= H          # hold start T - h >= 0
        if p.family == "return":
            home = [k for k in kids if isinstance(k, stl.Eventually) and k.a > 0]
            assert len(home) == 1 and home[0].a < home[0].b == H, stl.to_dataset(f)
    assert seen == {"coverage", "ordered", "hold", "reach", "authorization", "either", "return", "corridor"}


def test_phrasings_are_varied():
    """Far more distinct sentence shapes than the old 3-9 phrasings per clause."""
    shapes = {re.sub(r"\d+", "N", to_steps(p.sentence)[0]) for p in pairs(20)}
    assert len(shapes) > 700


def _one(builder, *args, seed=0, n=300):
    rng = random.Random(seed)
    return [builder(rng, *args) for _ in range(n)]


def test_reach_examples():
    for c in _one(g.reach, "red mailbox", 90):
        assert stl.to_dataset(c.formula[0]) == "F[0:90](red mailbox)"
        assert "red mailbox" in c.text and said(c.text) == [90], c.text


def test_ordered_examples():
    for c in _one(g.ordered, ["T2", "blue sofa", "R_s3"], 120):
        f = stl.to_dataset(stl.And(tuple(c.formula)))
        assert f == "(~blue sofa)U[0:120](T2)&(~R_s3)U[0:120](blue sofa)&F[0:120](R_s3)", f
        t = c.text
        assert t.index("T2") < t.index("blue sofa") < t.index("R_s3"), t     # stated in visiting order
    for c in _one(g.ordered, ["T2", "R_s3"], 60):
        assert stl.to_dataset(stl.And(tuple(c.formula))) == "(~R_s3)U[0:60](T2)&F[0:60](R_s3)"
        if re.search(r"only after (?!that)|not before|after you have", c.text):   # "B only after A"
            assert c.text.index("R_s3") < c.text.index("T2"), c.text
        else:
            assert c.text.index("T2") < c.text.index("R_s3"), c.text


def test_hold_examples():
    for c in _one(g.hold, "red mailbox", 10, 60):
        assert stl.to_dataset(c.formula[0]) == "F[0:50](G[0:10](red mailbox))"
        assert sorted(said(c.text)) == [10, 60], c.text
        # a terse deadline right after the hold duration would read as a cap on the hold
        assert not re.search(r"10 \w*steps\W*(?:max|tops|or less)", to_steps(c.text)[0]), c.text


def test_coverage_either_authorization_examples():
    for c in _one(g.coverage, ["T2", "R_s3", "blue sofa"], 30):
        assert stl.to_dataset(stl.And(tuple(c.formula))) == "F[0:30](T2)&F[0:30](R_s3)&F[0:30](blue sofa)"
    for c in _one(g.either, "T2", "R_s3", 30):
        assert stl.to_dataset(c.formula[0]) == "F[0:30](T2)|F[0:30](R_s3)"
    for c in _one(g.authorization, "red mailbox", "T2", 45):
        assert stl.to_dataset(stl.And(tuple(c.formula))) == "(~red mailbox)U[0:45](T2)&F[0:45](red mailbox)"


def test_safety_and_envelope_examples():
    for c in _one(g.avoid, "T2", 80):
        assert stl.to_dataset(c.formula[0]) == "G[0:80](~T2)"
    for c in _one(g.avoid_group, "no-fly zones", 80):
        assert stl.to_dataset(c.formula[0]) == "G[0:80](~no-fly zones)" and "no-fly zones" in c.text
    for c in _one(g.back_home, "home", 60, 90):
        assert stl.to_dataset(c.formula[0]) == "F[60:90](home)" and said(c.text) == [90]
    for c in _one(g.speed, 80):
        v = re.search(r"(\d+) (?:m/s|mps|met)", c.text).group(1)
        want = ([f"G[0:80](vz <= {v})"] if len(c.formula) == 1 else
                [f"G[0:80](vx <= {v})", f"G[0:80](vx >= -{v})", f"G[0:80](vy <= {v})", f"G[0:80](vy >= -{v})"])
        assert [stl.to_dataset(f) for f in c.formula] == want, c.text
    for c in _one(g.altitude, 80):
        nums = [int(x) for x in re.findall(r"\d+", c.text)]
        got = [stl.to_dataset(f) for f in c.formula]
        if len(got) == 2:
            assert got == [f"G[0:80](z >= {nums[0]})", f"G[0:80](z <= {nums[1]})"], c.text
        else:
            assert got[0].endswith(f" {nums[0]})"), c.text


def test_seq_states_every_name_in_visiting_order():
    rng = random.Random(3)
    for _ in range(2000):
        ns = ["T2", "blue sofa", "R_s3"][: rng.randint(2, 3)]
        t = g._seq(rng, ns)
        assert [t.index(n) for n in ns] == sorted(t.index(n) for n in ns), t


@pytest.mark.parametrize("names", [["T2", "blue sofa", "R_s3"], ["T2", "R_s3"]])
def test_ordered_new_forms_are_drawn_with_the_chain_label(names):
    """Order markers over a plain list, verbless sequences after a deadline sentence, 'A to B to C'
    routes, 'A and only after that B' and ordinals: all labelled as the same Until chain."""
    want = "&".join([f"(~{names[i + 1]})U[0:240]({names[i]})" for i in range(len(names) - 1)]
                    + [f"F[0:240]({names[-1]})"])
    texts = []
    for c in _one(g.ordered, names, 240, n=3000):
        assert stl.to_dataset(stl.And(tuple(c.formula))) == want, c.text
        assert said(c.text) == [240], c.text
        texts.append(c.text)
    low = [t.lower() for t in texts]
    for marker in ["in order: ", "sequence is ", "for the whole run. ", " to ".join(names), "only after that",
                   "second", "start with "]:
        assert any(marker.lower() in t for t in low), marker
    # a standalone statement never takes "Please " / "I need you to " in front
    for c in _one(g.ordered, names, 240, n=3000):
        if c.verb:
            assert re.match(r"[a-z]", c.text) and not re.match(r"(?:the )?(?:T2|blue sofa|R_s3|\d)", c.text), c.text


def test_ordered_statements_lift_with_their_chain():
    from skyspec.translator.lifting import lift_pair
    rng = random.Random(5)
    n = 0
    for c in _one(g.ordered, ["T2", "blue sofa", "R_s3"], 90, n=500):
        text = to_steps(c.text)[0]
        got = lift_pair(text, stl.And(tuple(c.formula)), "ordered", rng)
        assert got is not None, text
        lt, lf = got
        assert not re.search(r"\b(?:T2|blue sofa|R_s3)\b", lt), lt
        kids = lf.children
        assert [type(k).__name__ for k in kids] == ["Until", "Until", "Eventually"], stl.to_dataset(lf)
        # the chain follows the placeholders' order of mention, which is the visiting order
        order = [kids[0].right.name, kids[1].right.name, kids[2].child.name]
        assert [lt.index(p) for p in order] == sorted(lt.index(p) for p in order), (lt, stl.to_dataset(lf))
        n += 1
    assert n == 500


def test_back_home_new_forms():
    seen = set()
    for c in _one(g.back_home, "launch point", 120, 300, n=2000):
        assert stl.to_dataset(c.formula[0]) == "F[120:300](launch point)", c.text
        assert said(c.text) == [300], c.text
        assert "launch point" in c.text
        if re.match(r"(?:then|and) (?:RTB|RTL|RTH|come back|head back|return)\W", c.text) and \
                "launch point" not in c.text.split(".")[0].split(";")[0].split(" - ")[0]:
            seen.add("split")             # "then RTB. Need you at H by T2": the place in a second sentence
            assert not c.verb
        if c.text.lower().startswith("by "):
            seen.add("by-lead")
        if re.search(r"\bRT[LH]\b", c.text):
            seen.add("rtl")
        if ", done by" in c.text:
            seen.add("done-by")
    assert seen == {"split", "by-lead", "rtl", "done-by"}, seen


def test_long_missions_and_late_returns_are_drawn():
    """A world with dt = 0.5 s doubles every step count: deadlines past 300 steps and returns
    long after the task must be in the data, with their durations converting exactly."""
    long_task = late_return = 0
    for p in pairs(40):
        f = p.formula
        H = task_deadline(f)
        long_task += H > 400
        if p.family == "return":
            kids = f.children
            home = [k for k in kids if isinstance(k, stl.Eventually) and k.a > 0][0]
            late_return += home.b - home.a >= 120
    assert long_task > 50 and late_return > 20, (long_task, late_return)


def test_unordered_sequence_words_and_long_holds_keep_their_labels():
    """'any sequence' / 'whichever first' stay coverage, 'whichever is quicker' stays a choice, and
    holds of 45-120 steps state exactly their hold and deadline."""
    seq = 0
    for c in _one(g.coverage, ["T2", "R_s3"], 60, n=2000):
        assert stl.to_dataset(stl.And(tuple(c.formula))) == "F[0:60](T2)&F[0:60](R_s3)", c.text
        seq += bool(re.search(r"sequence|whichever first", c.text))
    assert seq > 20
    quick = 0
    for c in _one(g.either, "T2", "R_s3", 60, n=2000):
        assert stl.to_dataset(c.formula[0]) == "F[0:60](T2)|F[0:60](R_s3)", c.text
        quick += "whichever is quicker" in c.text
    assert quick > 5
    for h, T in [(45, 90), (60, 240), (120, 300)]:
        for c in _one(g.hold, "T2", h, T, n=200):
            assert stl.to_dataset(c.formula[0]) == f"F[0:{T - h}](G[0:{h}](T2))", c.text
            assert sorted(said(c.text)) == sorted([h, T]), c.text
