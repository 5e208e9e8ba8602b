"""``translate(text, world=None) -> Translation``: the station's entry point."""
from __future__ import annotations

import math
import re
import threading
import time
from collections import Counter
from dataclasses import dataclass, field, replace
from functools import partial

import torch

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.spec import Spec, bind
from skyspec.missions.world import World

from . import asides, guard, lexicon, units
from .coverage import left_over, slip
from .decoding import Decoded, decode
from .grounding import (
    SAFETY_ENFORCED,
    ambiguous,
    contradictions,
    ground,
    grounds,
    mentions,
    numbered_lists,
    resolve,
    shared_nouns,
    the_qualified_ones,
)
from .lifting import Lifted, is_placeholder, lift
from .model import Loaded, load

_CACHE: dict[tuple, Loaded] = {}
_LOCK = threading.Lock()


def get_model(path: str | None = None, adapter: str | None = None) -> Loaded:
    """Load once per process (the shipped model by default)."""
    key = (str(path) if path else None, str(adapter) if adapter else None)
    with _LOCK:
        if key not in _CACHE:
            _CACHE[key] = load(path, adapter)
        return _CACHE[key]


@dataclass(frozen=True)
class AtomSource:
    name: str                      # the atom as written in the instruction
    start: int | None              # character span in the instruction (None if rewritten)
    end: int | None
    regions: tuple[str, ...] = ()  # the world regions it grounds to (several for a group phrase)
    kind: str | None = None


@dataclass(frozen=True)
class Translation:
    formula: stl.Formula
    think: str
    atoms: tuple[AtomSource, ...]
    added_safety: tuple[str, ...]
    timings_ms: dict[str, float]
    instruction: str
    spec: Spec | None = None
    raw: stl.Formula | None = None    # before grounding (atoms = mentions)
    notes: tuple[str, ...] = field(default=())
    unused: tuple[str, ...] = field(default=())   # words of the instruction the translation does not account for
    reread: str | None = None     # why the first reading was refused, when a sampled reading was taken

    @property
    def stl(self) -> str:
        return stl.to_dataset(self.formula)

    @property
    def paper(self) -> str:
        return stl.to_paper(self.formula)

    @property
    def canonical(self) -> str:
        return stl.to_dataset(stl.canonical(self.formula))

    def to_dict(self) -> dict:
        return {"stl": self.stl, "paper": self.paper, "canonical": self.canonical, "think": self.think,
                "atoms": [{"name": a.name, "span": [a.start, a.end] if a.start is not None else None,
                           "regions": list(a.regions), "kind": a.kind} for a in self.atoms],
                "added_safety": list(self.added_safety), "notes": list(self.notes), "unused_words": list(self.unused),
                "reread": self.reread,
                "latency_ms": round(self.timings_ms["total"], 1),
                "timings_ms": {k: round(v, 2) for k, v in self.timings_ms.items()}}


def _span(text: str, name: str) -> tuple[int | None, int | None]:
    m = re.search(r"(?<![\w-])" + re.escape(name) + r"(?![\w-])", text) or \
        re.search(re.escape(name), text, re.I)
    return (m.start(), m.end()) if m else (None, None)


# When the greedy reading is a misreading (below), the model's other readings are tried: this many
# samples at this temperature. A reading at least half of them agree on is taken; a reading fewer
# agree on is as likely a misreading too (on our dev set, a corridor read as an avoidance).
SAMPLES = 8
SAMPLE_TEMPERATURE = 0.8


class Misreading(InputError):
    """The model's reading is at fault, not the instruction: it leaves out a region the operator
    named, or it contradicts itself after pointing at words that name no region ('avoid to')."""

    def __init__(self, message: str, reading: stl.Formula, expected: str):
        self.reading = reading       # the first reading, as the model gave it
        super().__init__(message, where="instruction", expected=expected)


class NotKeptIn(Misreading):
    def __init__(self, placeholder: str, mention: str, reading: stl.Formula):
        self.placeholder = placeholder
        super().__init__(f"the translation does not keep the vehicle inside {mention!r}", reading,
                         f"an instruction the translator reads whole; try rephrasing the part about {mention!r}")


class LeftOutError(Misreading):
    def __init__(self, mention: str, reading: stl.Formula):
        self.mention = mention
        super().__init__(f"the translation leaves out {mention!r}", reading,
                         f"an instruction the translator reads whole; try rephrasing the part about {mention!r}")


@dataclass
class _Reading:
    decoded: Decoded
    raw: stl.Formula                 # the model's formula (atoms = mentions / placeholders)
    formula: stl.Formula             # grounded
    left: list[tuple[str, bool]]
    added: list[str] = field(default_factory=list)
    groundings: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Prepared:
    """The instruction as the model reads it, and what the station learnt on the way there."""
    model_text: str                 # numbers as digits, durations in steps, heights in metres, regions lifted
    lifted: Lifted
    floors: dict[int, float]        # heights rounded down to metres: read back conservatively
    metric: units.Metric
    notes: tuple[str, ...]


def prepare(instruction: str, world: World | None) -> Prepared:
    """Everything before the model: spelled-out words, order phrases, numbers, units, lifting. Raises the
    question back (an ambiguous region, a limit with no number) before anything is decoded."""
    spans = lambda text: [(m.start(), m.end()) for name in (mentions(text, world) if world else ())
                          for m in re.finditer(re.escape(name), text)]
    spelt, notes = lexicon.spell_out(instruction)
    spelt, more = lexicon.plain_order(spelt)
    notes += more
    # numbers in words become digits first; a region's name keeps its words ("area twelve")
    digits_text, more = units.spelled_numbers(spelt, spans(spelt))
    notes += more
    digits_text, more = units.bare_times(digits_text, spans(digits_text))
    notes += more
    digits_text, more = lexicon.hold_as_stay(digits_text)
    notes += more
    durations: dict[str, str] = {}
    steps_text, more = units.to_steps(digits_text, world.dt if world else 1.0, keep=spans(digits_text), said=durations)
    notes += more
    metric = units.to_metric(steps_text)
    metric.said.update(durations)
    steps_text, floors = metric.text, metric.floors
    notes += metric.notes
    _ask_for_missing_limits(steps_text, world is not None)
    if world is not None:
        steps_text, more = the_qualified_ones(steps_text, world)
        notes += more
        steps_text, more = numbered_lists(steps_text, world)
        notes += more
        steps_text, more = shared_nouns(steps_text, world)
        notes += more
    lifted = lift(steps_text, world) if world is not None else Lifted(steps_text, {}, {})
    unsure = ambiguous(lifted.text, world) if world is not None else None
    if unsure is not None:
        raise unsure      # "the tower" with two towers: ask which, never pick one
    notes += [f"read {g.mention!r} as {g.typo_of!r}" + (f" ({g.regions[0]})" if g.typo_of != g.regions[0] else "")
              for g in lifted.regions.values() if g.typo_of]
    text, lifted, more = asides.set_aside(lifted.text, lifted, world is not None)    # "skip area 2": cut out
    return Prepared(text, lifted, floors, metric, tuple(notes + more))


def read_given(reading: stl.Formula, p: Prepared, world: World | None) -> stl.Formula:
    """What the station makes of ``reading`` as the model's reading of ``p``: grounded and checked exactly as
    `translate` checks the model's first reading (raises the InputError it would)."""
    given = Decoded(reading, "", [], [], text=p.model_text)
    return _read(lambda **kw: _conservative(given, p.floors), p.model_text, p.lifted, world, p.floors).formula


def translate(text: str, world: World | None = None, model: str | None = None, adapter: str | None = None) -> Translation:
    instruction = guard.check(text)      # refuse bad input before loading anything
    fix = lexicon.CORRECTION.search(instruction)
    if fix:
        raise InputError(f"the instruction corrects itself ({fix.group()!r}): which is meant is not guessed",
                         where=f"instruction:1:{fix.start() + 1}", expected="the instruction said once, as meant")
    loaded = get_model(model, adapter)   # once per process; not part of the translation's latency
    t0 = time.perf_counter()
    p = prepare(instruction, world)
    model_text, lifted, floors, metric, notes = p.model_text, p.lifted, p.floors, p.metric, list(p.notes)
    t1 = time.perf_counter()
    reader = lambda text: lambda **kw: _conservative(decode(loaded.model, loaded.vocab, text, cot=loaded.cot, **kw),
                                                     floors)
    dec = reader(model_text)
    samples, reread = 0, None
    try:
        r = _read(dec, model_text, lifted, world, floors)
    except Misreading as e:
        if isinstance(e, LeftOutError) and e.mention in metric.said:    # name it in the operator's words
            e = LeftOutError(metric.said[e.mention], e.reading)
        inside = e.placeholder if isinstance(e, NotKeptIn) else _kept_in_said(model_text, lifted)
        r = _read_kept_in(reader, model_text, lifted, world, floors, inside) if inside else None
        if r is not None:
            reread = (f"the first reading was refused ({e.message}); the rest was read on its own, inside "
                      f"{lifted.regions[inside].mention!r} for all of it")
        else:
            for read_again, how in _REREADINGS:
                if (r := read_again(reader, model_text, lifted, world, floors)) is not None:
                    reread = f"the first reading was refused ({e.message}); {how}"
                    break
            else:
                r, samples, agree = _resample(dec, model_text, lifted, world, e, floors)
                reread = (f"the first reading was refused ({e.message}); {agree} of {samples} sampled readings agree "
                          "on this one")
    t2 = time.perf_counter()
    raw, formula, spec, groundings = r.raw, r.formula, None, r.groundings
    if world is not None:
        spec = bind(formula, world, source="translation")
        # report the atoms as the operator wrote them, not as placeholders
        back = {ph: g.mention for ph, g in lifted.regions.items()} | lifted.phrases
        raw = stl.rename_atoms(raw, back)
        groundings = {back.get(a, a): g for a, g in groundings.items()}
    atoms = []
    for a in stl.atoms(raw):
        s, e = _span(instruction, a)
        g = groundings.get(a)
        atoms.append(AtomSource(a, s, e, g.regions if g else (), g.kind if g else None))
    think = " ; ".join(notes + ([r.decoded.think] if r.decoded.think else []))
    for ph, g in lifted.regions.items():
        think = re.sub(rf"\b{ph}\b", g.mention, think)
    for phrase, mention in lifted.phrases.items():
        think = think.replace(phrase, mention)
    t3 = time.perf_counter()
    # "read": decoding, grounding and the checks (with any sampled readings); "report": spans and trace
    timings = {"prepare": (t1 - t0) * 1000, "read": (t2 - t1) * 1000, "report": (t3 - t2) * 1000,
               "total": (t3 - t0) * 1000, "forward_calls": float(r.decoded.forward_calls), "samples": float(samples)}
    return Translation(formula, think, tuple(atoms), tuple(r.added), timings, instruction, spec, raw, tuple(notes),
                       tuple(w for w, _ in r.left), reread)


def _read(dec, model_text: str, lifted: Lifted, world: World | None, floors: dict | None = None,
          inside: str | None = None, limits: tuple[stl.Linear, ...] = (), **kw) -> _Reading:
    """Decode and check one reading: grounded, free of contradictions, nothing the operator named
    (a region, a height, a speed) left out. Raises the InputError that explains what is wrong with it.
    ``inside``: a corridor the reading is to stay in for all of its time, the words that said so cut out;
    ``limits``: height and speed bounds kept for all of its time, their words cut out likewise."""
    d = dec(**kw)
    raw = _stay_inside(_as_said(d.formula, model_text), inside, limits)
    if world is None:
        _check_shape(raw)
        _check_whole_deadline(raw, model_text)
        _check_nothing_invented(raw, model_text, floors or {})
        _check_limits_kept(raw, model_text, floors or {})
        _check_hold_kept(raw, model_text)
        _check_hold_said(raw, model_text)
        problems = contradictions(raw)
        if problems:
            raise _contradictory(problems)
        left = left_over(model_text, list(stl.atoms(raw)))
        if any(placed for _, placed in left):
            raise LeftOutError(next(w for w, placed in left if placed), raw)
        return _Reading(d, raw, raw, left)
    misread = None       # the first reading, when it pointed at words that name no region
    try:
        formula, groundings, added = ground(raw, world, lifted.regions)
    except InputError as e:
        # A mention cut short or run long ('sports' for 'sports field') overlaps a region the
        # world has, or a 'region' is made only of the words phrasings put around names
        # ('whichever is quicker' -> 'quicker'): decode again with atoms restricted to the
        # world's mentions in the text. Any other mention (a region the world lacks) stays an error.
        known = mentions(model_text, world)
        bad = [a for a in stl.atoms(raw) if a not in lifted.regions and not grounds(a, world)]
        spans = [_span(model_text, a) for a in bad]
        overlaps = [s is not None and any(s < e2 and s2 < e for s2, e2 in known.values()) for s, e in spans]
        if not (known or lifted.regions) or not all(o or slip(a) for o, a in zip(overlaps, bad)):
            raise e
        misread = raw
        d = dec(**kw, names=set(known) | set(lifted.regions))
        raw = _stay_inside(_as_said(d.formula, model_text), inside, limits)
        formula, groundings, added = ground(raw, world, lifted.regions)
    return _checked(d, raw, formula, groundings, added, model_text, lifted, world, floors, limits, misread)


def _checked(d: Decoded, raw: stl.Formula, formula: stl.Formula, groundings: dict, added: list, model_text: str,
             lifted: Lifted, world: World, floors: dict | None, limits: tuple[stl.Linear, ...] = (),
             misread: stl.Formula | None = None) -> _Reading:
    """The grounded reading checked against the operator's words (see `_read`)."""
    left = left_over(model_text, list(stl.atoms(raw)))
    # a region the world lacks is said before any misreading: rephrasing cannot mend that
    _check_nothing_dropped(formula, raw, left, lifted, world)
    _check_shape(raw)
    _check_whole_deadline(raw, model_text)
    _check_nothing_invented(_without(raw, limits), model_text, floors or {})    # the limits are the operator's
    _check_limits_kept(raw, model_text, floors or {})
    _check_hold_kept(raw, model_text)
    _check_hold_said(raw, model_text)
    _check_visits_said(raw, model_text, lifted)
    problems = contradictions(formula)
    if problems:
        raise _contradictory(problems, misread)
    _check_reachable_inside(formula, world)
    _check_stays_in(formula, raw, model_text, lifted)     # before the next: a corridor read as a keep-out is read apart
    _check_avoids_said(raw, model_text, lifted)
    _check_not_both_ways(raw, lifted)
    _check_deadlines_kept(raw, model_text, lifted)
    _check_kinds(formula, raw, world)
    _check_both(raw, model_text, lifted)
    _check_order_and_choice(raw, model_text, lifted)
    return _Reading(d, raw, formula, left, added, groundings)


def _as_said(f: stl.Formula, text: str) -> stl.Formula:
    """The model's reading with what the words settle put the way they say it (see the five below)."""
    return _order_left_open(_then_as_until(_window_as_said(_arrive_then_hold(_until_restated(f, text), text), text),
                                           text), text)


def _tasks(f: stl.Formula) -> list[stl.Formula]:
    return list(f.children if isinstance(f, stl.And) else (f,))


def _conj(kids: list[stl.Formula]) -> stl.Formula:
    return kids[0] if len(kids) == 1 else stl.And(tuple(kids))


_WINDOW = re.compile(r"\b(?:between\s+(?:the\s+)?|from\s+)?(?P<a>\d+)\s+steps?\s+(?:and|to|until|till)\s+(?P<b>\d+)\s+steps?\b",
                     re.IGNORECASE)


def _window_as_said(f: stl.Formula, text: str) -> stl.Formula:
    """"Back at home between 160 and 220 s": the visit that ends at 220 starts at 160, where the model
    started it at the deadline before it (or at 0). A visit of the same region by the window's start
    that the words do not name a second time is the model's doubling of that one visit, and goes."""
    kids = _tasks(f)
    for m in _WINDOW.finditer(text):
        a, b = int(m.group("a")), int(m.group("b"))
        ending = [i for i, k in enumerate(kids) if isinstance(k, stl.Eventually) and k.b == b]
        if not 0 < a < b or len(ending) != 1:
            continue
        k = kids[ending[0]]
        kids[ending[0]] = stl.Eventually(a, b, k.child)
        if isinstance(k.child, stl.Atom) and len(re.findall(rf"\b{re.escape(k.child.name)}\b", text)) == 1:
            kids = [x for x in kids if x != stl.Eventually(0, a, k.child)]
    return _conj(kids)


_ORDER_SAID = re.compile(r"\b(?:then|after|afterwards|before|first|once|followed|next|later|until|till|when)\b",
                         re.IGNORECASE)
# "A ..., then into B": the words between two places named one after the other that put the second after
_THEN_BETWEEN = re.compile(r"^(?:(?!\b[a-z]+_\d+\b|\bor\b).)*\b(?:then|after\s+that|afterwards|followed\s+by|next)\b"
                           r"(?:(?!\b[a-z]+_\d+\b|\bor\b).)*$", re.IGNORECASE | re.DOTALL)
# "after 50 steps", "not before 50 steps": a time a visit starts at, which the words give like a window's
_STARTS_AT = re.compile(r"\b(?:after|from|not\s+before|no\s+earlier\s+than|no\s+sooner\s+than|starting\s+at|once)\s+"
                        r"(?:the\s+)?(?P<a>\d+)\s+steps?\b", re.IGNORECASE)


def _then_as_until(f: stl.Formula, text: str) -> stl.Formula:
    """"A by 50 s, then B by 110 s": the model (and the reading by parts) may write B's visit as the
    window after A's deadline (F[50:110](B)), the way a return home is written. Every convention the
    operators' missions are labelled by writes a visit that comes after another as the wait for it,
    (~B) U[0:50] (A) & F[0:110](B); a return home (and a window the words give) keeps its window."""
    kids = _tasks(f)
    if not _ORDER_SAID.search(text):
        return f
    windows = {int(m.group("a")) for w in (_WINDOW, _STARTS_AT) for m in w.finditer(text)}
    changed = True
    while changed:
        changed = False
        for i, k in enumerate(kids):
            if not (isinstance(k, stl.Eventually) and k.a > 0 and isinstance(k.child, stl.Atom)
                    and not k.child.name.startswith("home_") and k.a not in windows):
                continue
            before = [j for j, x in enumerate(kids) if isinstance(x, stl.Eventually) and x.a == 0 and x.b == k.a
                      and isinstance(x.child, stl.Atom) and x.child != k.child]
            if len(before) != 1:
                continue
            j = before[0]
            kids[j] = stl.Until(0, k.a, stl.Not(k.child), kids[j].child)
            kids[i] = stl.Eventually(0, k.b, k.child)
            changed = True
            break
    return _conj(_then_said_between(kids, text))


def _then_said_between(kids: list[stl.Formula], text: str) -> list[stl.Formula]:
    """"Stop at A to check in, then into B by 110 s": two visits from the start, A's due no later than B's,
    where the words name A, then B, with 'then' between them and no other place: B waits for A
    ((~B) U[0:ta] (A)), as the ordered missions are labelled. A return home keeps its window."""
    first: dict[str, re.Match] = {}      # each place's first mention
    for m in re.finditer(r"\b[a-z]+_\d+\b", text):
        first.setdefault(m.group(), m)
    for i, x in enumerate(kids):
        for j, y in enumerate(kids):
            if i == j or not all(isinstance(k, stl.Eventually) and k.a == 0 and isinstance(k.child, stl.Atom)
                                 and k.child.name in first and not k.child.name.startswith("home_") for k in (x, y)):
                continue
            a, b = first[x.child.name], first[y.child.name]
            if a.end() <= b.start() and x.b <= y.b and _THEN_BETWEEN.match(text[a.end():b.start()]) and \
                    len(re.findall(rf"\b{y.child.name}\b", text)) == 1:
                kids[i] = stl.Until(0, x.b, stl.Not(y.child), x.child)
    return kids


_WAIT_SAID = re.compile(r"\b(?:before|until|till|after|first|then|only\s+once|clear(?:s|ed|ance)?|permit|check(?:s|ed)?\s+in|"
                        r"report(?:s|ed)?\s+in)\b", re.IGNORECASE)


def _order_left_open(f: stl.Formula, text: str) -> stl.Formula:
    """"Both hangars plus the north fence, order's up to you": a wait of one visit for another that the
    model wrote ((~B) U[0:t] (A), B visited too) where the words leave the order open and say no wait
    of any kind (no 'before', 'first', check-in or permit) is the visit of A by t, as the words say."""
    if not lexicon.any_order(text) or _WAIT_SAID.search(text):
        return f
    kids = _tasks(f)
    goals = {k.child.name for k in kids if isinstance(k, stl.Eventually) and isinstance(k.child, stl.Atom)}
    open_ = lambda ph: not ph.startswith(("checkpoint_", "restricted_", "home_"))
    out = [stl.Eventually(k.a, k.b, k.right) if isinstance(k, stl.Until) and isinstance(k.left, stl.Not)
           and isinstance(k.left.child, stl.Atom) and isinstance(k.right, stl.Atom) and k.left.child.name in goals
           and open_(k.left.child.name) and open_(k.right.name) else k for k in kids]
    return _conj(out)


def _arrive_then_hold(f: stl.Formula, text: str) -> stl.Formula:
    """"Be at A within T and loiter there for h": arrive by T, then hold (F[0:T](G[0:h](A)), the mission
    lasting to T + h), where the model read the hold as over by T. A hold said with its own deadline
    ("hover over A for h, done by T") is not this and stays as read."""
    kids = _tasks(f)
    end = stl.horizon(f)
    changed = False
    for m in lexicon.ARRIVE_THEN_HOLD.finditer(text):
        t, h, r = int(m.group("t")), int(m.group("h")), m.group("r")
        held = stl.Always(0, h, stl.Atom(r))
        for i, k in enumerate(kids):
            if isinstance(k, stl.Eventually) and k.a == 0 and k.b == t - h and k.child == held:
                kids[i], changed = stl.Eventually(0, t, held), True
    if not changed:
        return f
    tasks_end = max((stl.horizon(k) for k in kids if not isinstance(k, stl.Always)), default=end)
    kids = [stl.Always(k.a, tasks_end, k.child) if isinstance(k, stl.Always) and k.b == end and tasks_end > end else k
            for k in kids]
    return kids[0] if len(kids) == 1 else stl.And(tuple(kids))


def _until_restated(f: stl.Formula, text: str) -> stl.Formula:
    """"Don't enter B until you have passed A, and reach B by T": the model writes the wait as
    (~B) U (A) and often the "don't enter B" once more as an avoidance of B for the whole time, which
    then forbids the B it must reach. That avoidance says again what the wait says: it goes. Only
    then: B is waited for in an Until and reached, and the operator's words keep B out (and not the
    region waited for): a model that swapped the two regions keeps its contradiction, and is refused.
    A region avoided and never reached stays avoided."""
    kids = _tasks(f)
    waited = {k.left.child.name for k in kids if isinstance(k, stl.Until) and isinstance(k.left, stl.Not)
              and isinstance(k.left.child, stl.Atom)}
    reached = {k.child.name for k in kids if isinstance(k, stl.Eventually) and isinstance(k.child, stl.Atom)}
    said_out = lexicon.keeps_out(text)
    firsts = {a for k in kids if isinstance(k, stl.Until) for a in stl.atoms(k.right)}
    restated = [k for k in kids if isinstance(k, stl.Always) and isinstance(k.child, stl.Not)
                and isinstance(k.child.child, stl.Atom) and k.child.child.name in waited & reached & said_out
                and not firsts & said_out]
    if not restated:
        return f
    rest = tuple(k for k in kids if k not in restated)
    return rest[0] if len(rest) == 1 else stl.And(rest)


def _stay_inside(f: stl.Formula, corridor: str | None, limits: tuple[stl.Linear, ...] = ()) -> stl.Formula:
    """The reading kept in ``corridor`` and within ``limits`` for all of its time."""
    kept = ([stl.Atom(corridor)] if corridor is not None else []) + list(limits)
    if not kept:
        return f
    end = stl.horizon(f)
    return stl.And((*_tasks(f), *(stl.Always(0, end, k) for k in kept)))


def _without(f: stl.Formula, limits: tuple[stl.Linear, ...]) -> stl.Formula:
    """``f`` less the always-terms of ``limits`` that `_stay_inside` added."""
    if not limits or not isinstance(f, stl.And):
        return f
    kept = tuple(k for k in f.children if not (isinstance(k, stl.Always) and k.child in limits))
    return kept[0] if len(kept) == 1 else stl.And(kept)


def _check_visits_said(raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """No region is visited more often than the operator names it ("sweep A and B, back to launch pt"
    read as a second visit of B): a visit the words do not ask for is the model's, not the mission's."""
    visits = Counter(n.child.name for _, n in stl.walk(raw) if isinstance(n, stl.Eventually) and isinstance(n.child, stl.Atom))
    for name, k in visits.items():
        # "return home, command post": the same region named twice in a row is named once
        said = len(re.findall(rf"\b{re.escape(name)}\b(?![\s,(]+(?:the\s+)?{re.escape(name)}\b)", text))
        if name in lifted.regions and k > said:
            raise Misreading(f"the translation visits {lifted.regions[name].mention!r} {k} times, more often than "
                             "the instruction names it", raw, "an instruction the translator reads whole; try rephrasing it")


def _check_reachable_inside(formula: stl.Formula, world: World) -> None:
    """A place to visit that lies wholly outside the region the vehicle is to stay inside meanwhile ("stay
    inside the pipe rack the whole flight and get out to the jetty head") is a mission no plan can fly: said
    as the contradiction it is, not left for the planner to fail on."""
    kids = _tasks(formula)
    inside = [(k.a, k.b, k.child.name) for k in kids if isinstance(k, stl.Always) and isinstance(k.child, stl.Atom)]
    for k in kids:
        goal = k.child.child if isinstance(k, stl.Eventually) and isinstance(k.child, stl.Always) else k.child \
            if isinstance(k, stl.Eventually) else None
        if not isinstance(goal, stl.Atom):
            continue
        for a, b, c in inside:
            if a <= k.a and k.b <= b and not world.region(c).shape.footprint_meets(world.region(goal.name).shape):
                raise InputError(f"contradictory instruction: {goal.name!r} lies wholly outside {c!r}, which the "
                                 f"vehicle is to stay inside from {a:g} to {b:g} steps", where="instruction",
                                 expected="places to visit that the vehicle can reach from where it is to stay")


def _check_avoids_said(raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """A region the reading keeps the vehicle out of for good, and never visits, is one the operator says
    to keep out of ("before entering area 1, clear area 3; area 1 is the goal" read as never entering area
    1 loses the mission's goal). No-fly zones and obstacles are kept out of anyway."""
    visited = {a for _, n in stl.walk(raw) if isinstance(n, (stl.Eventually, stl.Until)) for a in
               stl.atoms(n.child if isinstance(n, stl.Eventually) else n.right)}
    avoided = {n.child.child.name for _, n in stl.walk(raw) if isinstance(n, stl.Always)
               and isinstance(n.child, stl.Not) and isinstance(n.child.child, stl.Atom)}
    said = lexicon.keeps_out(text)
    for ph in sorted(avoided - visited - said):
        if ph in lifted.regions and lifted.regions[ph].kind not in SAFETY_ENFORCED:
            raise Misreading(f"the translation keeps the vehicle out of {lifted.regions[ph].mention!r}, which the "
                             "instruction does not say to avoid", raw,
                             f"an instruction the translator reads whole; try rephrasing the part about "
                             f"{lifted.regions[ph].mention!r}")


def _check_deadlines_kept(raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """A clause that names one region and one deadline ("intake by 150 s", "backstage by 2 mins") gives
    that region's visit that deadline: a reading that visits it by another time, or never, has moved
    the operator's deadline to another part of the mission or lost it."""
    due: dict[str, set[int]] = {}
    for _, n in stl.walk(raw):
        if isinstance(n, stl.Eventually) and isinstance(n.child, stl.Atom):
            due.setdefault(n.child.name, set()).add(int(n.b))
        if isinstance(n, stl.Eventually) and isinstance(n.child, stl.Always) and isinstance(n.child.child, stl.Atom):
            due.setdefault(n.child.child.name, set()).update({int(n.b), int(n.b + n.child.b)})  # there by, or held by
        if isinstance(n, stl.Until) and isinstance(n.right, stl.Atom):
            due.setdefault(n.right.name, set()).add(int(n.b))
    kept_in = {n.child.name for _, n in stl.walk(raw) if isinstance(n, stl.Always) and isinstance(n.child, stl.Atom)}
    for clause in _CLAUSE_CUT.split(text):
        names = [ph for ph in dict.fromkeys(_PLACEHOLDER.findall(clause)) if ph in lifted.regions]
        times = _DEADLINE.findall(clause)
        if len(names) != 1 or len(times) != 1 or len(_STEP_TIME.findall(clause)) != 1:
            continue
        ph, t = names[0], int(times[0])
        if lifted.regions[ph].kind in SAFETY_ENFORCED or ph in kept_in or t in due.get(ph, set()):
            continue
        raise Misreading(f"the translation does not visit {lifted.regions[ph].mention!r} by {t} steps, the "
                         "deadline the instruction gives it", raw,
                         f"an instruction the translator reads whole; try rephrasing the part about "
                         f"{lifted.regions[ph].mention!r}")


def _check_not_both_ways(raw: stl.Formula, lifted: Lifted) -> None:
    """No region is both visited and kept out of for the whole mission: the reading contradicts itself
    there, and the operator asked for one of the two."""
    tops = _tasks(raw)
    end = stl.horizon(raw)
    shut = {k.child.child.name for k in tops if isinstance(k, stl.Always) and k.a == 0 and k.b >= end
            and isinstance(k.child, stl.Not) and isinstance(k.child.child, stl.Atom)}
    for _, n in stl.walk(raw):
        goal = n.child if isinstance(n, stl.Eventually) else (n.right if isinstance(n, stl.Until) else None)
        for a in (stl.atoms(goal) if goal is not None else ()):
            if a in shut and a in lifted.regions:
                raise Misreading(f"the translation both visits {lifted.regions[a].mention!r} and keeps the vehicle "
                                 "out of it for the whole mission", raw,
                                 f"an instruction the translator reads whole; try rephrasing the part about "
                                 f"{lifted.regions[a].mention!r}")


# A deadline said in a clause: "by 150 steps", "within 90 steps", "no later than 60 steps" (not "before
# 120 steps": "not before the two minute mark" is the opposite).
_DEADLINE = re.compile(r"\b(?:by|within|inside|in|under|no\s+later\s+than)\s+(?:the\s+)?(\d+)\s+steps?\b",
                       re.IGNORECASE)


# A clause of the instruction: what lies between its punctuation or an 'and' (not a range's 'and').
_CLAUSE_CUT = re.compile(r"[,;:.!?]+\s*|\s+-+\s+|\s+(?:and|but|while)\s+(?!\d)", re.IGNORECASE)
_PLACEHOLDER = re.compile(r"\b[a-z]+_\d+\b")


# A height band in a clause of its own: "between 15 and 45 m altitude", "height between 30 m and 61 m".
_M = r"(?:m|metres?|meters?)\b"
_HEIGHT_WORD = re.compile(r"\b(?:altitude|height|agl|alt|high)\b", re.IGNORECASE)   # not "30-50 m from the mast"
_HEIGHT_BAND = re.compile(rf"\bbetween\s+(?P<a>\d+)(?:\s*{_M})?\s+and\s+(?P<b>\d+)\s*{_M}", re.IGNORECASE)


def limit_clauses(text: str, floors: dict[int, float]) -> list[tuple[int, int, tuple[stl.Linear, ...]]]:
    """(start, end, bounds) of each clause that says one height or speed limit and nothing else (no
    region, no time): "stay above 24 m", "max 4 m/s", "at more than 40 m altitude", "between 15 and 45 m
    altitude" (a floor and a ceiling). A floor that `to_metric` rounded down is rounded up again; a speed
    bounds both horizontal axes both ways."""
    out, last = [], 0
    for cut in [*_CLAUSE_CUT.finditer(text), None]:
        s, e = last, (cut.start() if cut else len(text))
        last = cut.end() if cut else len(text)
        clause = text[s:e]
        band = _HEIGHT_BAND.search(clause) if _HEIGHT_WORD.search(clause) else None
        if band and not _PLACEHOLDER.search(clause) and not _STEP_TIME.search(clause) \
                and int(band.group("a")) < int(band.group("b")):   # "fly between 15 and 45 m altitude"
            a, b = int(band.group("a")), int(band.group("b"))
            z = (("z", 1.0),)
            out.append((s, e, (stl.Linear(z, ">=", float(math.ceil(floors.get(a, a)))), stl.Linear(z, "<=", float(b)))))
            continue
        found = [(v, kind) for v, kind, _ in units.measures(clause) if kind is not None]
        if len(found) != 1 or _PLACEHOLDER.search(clause) or re.search(r"\bbetween\b", clause, re.IGNORECASE):
            continue
        value, kind = found[0]
        if kind == "length":
            ways = units.height_limits(clause)
            if len(ways) != 1:
                continue
            z = (("z", 1.0),)
            bounds = ((stl.Linear(z, ">=", float(math.ceil(floors.get(value, value)))),) if ways[0][1] == "floor"
                      else (stl.Linear(z, "<=", float(value)),))
        elif kind == "speed" and (lexicon.SPEED_CAP.search(clause) or lexicon.SPEED_NEGATED.search(clause)) \
                and not lexicon.SPEED_MIN.search(lexicon.SPEED_NEGATED.sub("", clause)):
            v = float(value)
            bounds = tuple(stl.Linear(((axis, 1.0),), op, sign * v) for axis in ("vx", "vy")
                           for op, sign in (("<=", 1), (">=", -1)))
        else:
            continue
        out.append((s, e, bounds))
    return out


def _read_limits_apart(reader, text: str, lifted: Lifted, world: World | None, floors: dict, inside: str | None = None):
    """A reading refused where the instruction also sets height or speed limits in clauses of their own:
    read it again without those clauses, and keep the limits for all of the reading's time (the way
    every convention writes them). None when there are none, or the rest cannot be read either."""
    cut = limit_clauses(text, floors)
    if not cut:
        return None
    pieces, last = [], 0
    for s, e, _ in cut:
        pieces.append(text[last:s].strip(" ,;:.-"))
        last = e
    pieces.append(text[last:].strip(" ,;:.-"))
    rest = ", ".join(p for p in pieces if p)
    limits = tuple(b for _, _, bounds in cut for b in bounds)
    try:
        return _read(reader(rest), rest, lifted, world, floors, inside=inside, limits=limits)
    except InputError:
        return None


# what a cut leaves dangling: an auxiliary before it ("do|n't leave"), a joining word after it
_BEFORE_CUT = re.compile(r"\b(?:do|does|did|must|should|will|please)\s*$", re.IGNORECASE)
_AFTER_CUT = re.compile(r"^[\s,;:.\-]*(?:(?:and|then|but|while|,)\s+)?", re.IGNORECASE)


def _kept_in_said(text: str, lifted: Lifted) -> str | None:
    """The one corridor or geofence the operator says to stay in, if there is one."""
    said = [ph for ph in lexicon.keeps_in(text) if ph in lifted.regions
            and lifted.regions[ph].kind in ("corridor", "geofence")]
    return said[0] if len(said) == 1 else None


def _read_kept_in(reader, text: str, lifted: Lifted, world: World | None, floors: dict, inside: str):
    """The model took "stay on corridor_1, ..." for a visit, or left it out: read the instruction without
    the words that keep the vehicle in the corridor, and keep it in for all of the reading's time (the one
    way the dataset and the operator's words say it). None when the rest cannot be read either."""
    spans = [(s, e) for s, e, ph in lexicon.keeps_in.spans(text) if ph == inside]
    if not spans:
        return None
    pieces, last = [], 0
    for s, e in spans:
        pieces.append(_BEFORE_CUT.sub("", text[last:s]).strip(" ,;:"))
        last = e + _AFTER_CUT.match(text[e:]).end()
    pieces.append(text[last:].strip())
    rest = ", ".join(p for p in pieces if p)
    try:
        return _read(reader(rest), rest, lifted, world, floors, inside=inside)
    except InputError:
        return _read_limits_apart(reader, rest, lifted, world, floors, inside=inside) or \
            _read_by_phases(reader, rest, lifted, world, floors, inside=inside)


_STEP_TIME = re.compile(r"\b\d+ steps?\b")
# "A within 30 steps and B within 90 steps": an 'and' between two parts (not a range's, not 'and then')
_AND_CUT = re.compile(r",?\s+and\s+(?!then\b|after\b|afterwards\b)", re.IGNORECASE)
_IN_RANGE = re.compile(r"\bbetween\s+(?:the\s+)?\d+(?:\s+\w+)?\s*$", re.IGNORECASE)


def _phases(text: str) -> list[tuple[str, bool]]:
    """The parts of ``text`` that each carry a time of their own, and whether each starts after the one
    before ('then', 'after that', a return home). A part with no time belongs to the part after it
    ("area 2, then area 3, then area 1, finished by 150 steps" is one part), unless it only keeps the
    vehicle out, in, or within a limit ("Stay above 25 m.")."""
    cuts = [*lexicon.PHASE_CUT.finditer(text)]
    cuts += [m for m in _AND_CUT.finditer(text) if not _IN_RANGE.search(text, 0, m.start())
             and not any(c.start() < m.end() and m.start() < c.end() for c in cuts)]
    pieces, last, after, joint = [], 0, False, ", "
    for m in [*sorted(cuts, key=lambda c: c.start()), None]:
        piece = text[last:m.start() if m else len(text)].strip(" ,;:.!?-")
        if piece:
            # "..., and have the drone home by 80 s", "Recovery at the launch point by 210 s": a part that names
            # only home, after others, is the return (a return home comes after the tasks before it)
            home_only = bool(pieces) and {n.split("_")[0] for n in re.findall(r"\b[a-z]+_\d+\b", piece)} == {"home"}
            pieces.append((piece, after or bool(lexicon.RETURN.match(piece)) or home_only, joint))
        if m:
            last, after = m.end(), bool(re.search(r"then|after", m.group(), re.IGNORECASE))
            joint = " and " if m.re is _AND_CUT else ", "
    out: list[tuple[str, bool]] = []
    carry: tuple[str, bool] | None = None
    for piece, after, joint in pieces:
        if carry is not None:
            piece, after = carry[0] + (" then " if after else joint) + piece, carry[1]
            carry = None
        if not _STEP_TIME.search(piece) and _constraints(piece) is None:
            carry = (piece, after)
            continue
        out.append((piece, after))
    if carry is not None and out:
        out[-1] = (out[-1][0] + ", " + carry[0], out[-1][1])
    return out


def _constraints(piece: str, floors: dict[int, float] | None = None) -> list[stl.Formula] | None:
    """What a part with no time says for the whole mission, when that is all it says: the regions its
    words keep the vehicle out of or in, its height and speed limits (the bodies of the always-terms)."""
    if _STEP_TIME.search(piece):
        return None
    names = set(_PLACEHOLDER.findall(piece))
    out_, in_ = lexicon.keeps_out(piece), lexicon.keeps_in(piece)
    limits = limit_clauses(piece, floors or {})
    if names - out_ - in_ or (out_ & in_) or not (names or limits):
        return None
    if not names and sum(e - s for s, e, _ in limits) < len(piece) - 2:
        return None
    return [*(stl.Not(stl.Atom(n)) for n in sorted(out_)), *(stl.Atom(n) for n in sorted(in_)),
            *(b for _, _, bounds in limits for b in bounds)]


def _read_by_phases(reader, text: str, lifted: Lifted, world: World | None, floors: dict, inside: str | None = None):
    """A reading refused where the instruction has parts with times of their own ("hover over A for
    15 s, done by 80 s, then back home by 120 s"): each part read on its own, a part said to come after
    the one before starting at that one's deadline, and what the parts keep for the whole mission kept
    until its end (and, with ``inside``, the corridor the words that said so were cut out for). Checked against
    the whole instruction like any reading; None when it cannot be read so."""
    parts = _phases(text)
    if world is None or len(parts) < 2:
        return None
    tasks: list[stl.Formula] = []
    kept: list[stl.Formula] = []
    decoded: list[Decoded] = []
    end = 0
    for piece, after in parts:
        said = _constraints(piece, floors)      # a floor rounded down from feet is rounded up again
        if said is not None:
            kept += said
            continue
        d = reader(piece)()
        decoded.append(d)
        f = _as_said(d.formula, piece)
        start = end
        # "home to the compound" names home twice ('home_3 to the home_3'): one visit, however often read
        for k in dict.fromkeys(_tasks(f)):
            if isinstance(k, stl.Always) and k.a == 0 and isinstance(k.child, (stl.Atom, stl.Not, stl.Linear)):
                kept.append(k.child)
                continue
            if after and tasks:
                if not (isinstance(k, stl.Eventually) and k.a == 0 and k.b > start):
                    return None
                k = stl.Eventually(start, k.b, k.child)
            tasks.append(k)
            end = max(end, stl.horizon(k))
    if not tasks or not decoded:
        return None
    kept = list(dict.fromkeys(kept))
    limits = tuple(k for k in kept if isinstance(k, stl.Linear))
    raw = _stay_inside(_then_as_until(stl.And((*tasks, *(stl.Always(0, end, k) for k in kept))), text), inside)
    d = replace(decoded[0], formula=raw, think=" ; ".join(x.think for x in decoded if x.think),
                forward_calls=sum(x.forward_calls for x in decoded))
    try:
        formula, groundings, added = ground(raw, world, lifted.regions)
        return _checked(d, raw, formula, groundings, added, text, lifted, world, floors, limits)
    except InputError:
        return None


# "A within 80 steps or (failing that) the B within 100 steps": one 'or' between two parts with times of their own
_OR_CUT = re.compile(r"\s*,?\s+or\s+(?!else\b)", re.IGNORECASE)


def _read_choice_by_parts(reader, text: str, lifted: Lifted, world: World | None, floors: dict):
    """A reading refused where the instruction offers two parts, each with a region and a time of its own,
    joined by one 'or' ("the clamp within 80 s or the east saddle within 100 s"): each part read on its
    own, one visit each, and the two offered as a choice; what either keeps for the whole mission (and
    what the rest of the instruction says, read with the first part) kept beside it. Checked against the
    whole instruction like any reading; None when it cannot be read so."""
    cuts = list(_OR_CUT.finditer(text))
    if world is None or len(cuts) != 1:
        return None
    left, right = text[:cuts[0].start()], text[cuts[0].end():]
    right, rest = (right.split(".", 1) + [""])[:2] if "." in right.rstrip(". ") else (right, "")
    offered, kept = [], []
    for piece in (left + (" " + rest if rest.strip() else ""), right):
        if not _STEP_TIME.search(piece) or not re.search(r"\b[a-z]+_\d+\b", piece):
            return None
        f = _as_said(reader(piece)().formula, piece)
        visits = [k for k in _tasks(f) if isinstance(k, (stl.Eventually, stl.Until))]
        if not offered and len(visits) >= 1:
            first = [k for k in visits if set(stl.atoms(k)) & set(re.findall(r"\b[a-z]+_\d+\b", left))]
            if len(first) != 1:
                return None
            offered.append(first[0])
            kept += [k for k in _tasks(f) if k is not first[0]]
        elif len(visits) == 1:
            offered.append(visits[0])
            kept += [k for k in _tasks(f) if k is not visits[0]]
        else:
            return None
    end = max(stl.horizon(k) for k in offered + kept)
    kept = list(dict.fromkeys(stl.Always(0, end, k.child) if isinstance(k, stl.Always) and k.a == 0 else k for k in kept))
    raw = _conj([stl.Or(tuple(offered)), *kept])
    d = replace(reader(left)(), formula=raw)
    try:
        formula, groundings, added = ground(raw, world, lifted.regions)
        return _checked(d, raw, formula, groundings, added, text, lifted, world, floors)
    except InputError:
        return None


_PAIR = r"(?:the\s+)?(?P<r{0}>[a-z]+_\d+)\s+(?:(?:done|finished|visited|reached|checked|needed)\s+)?" \
        r"(?P<d{0}>(?:by|within|inside|in|under|no\s+later\s+than)\s+(?:the\s+)?\d+\s+steps?(?:\s+mark)?)"
_DEADLINES_APART = re.compile(r"(?:^|(?<=[.;:!?]))\s*" + _PAIR.format(1) + r"(?:\s*(?:,\s*(?:and\s+)?|and\s+|;\s*)"
                              + _PAIR.format(2) + r")?(?:\s*(?:,\s*(?:and\s+)?|and\s+|;\s*)" + _PAIR.format(3)
                              + r")?\s*[.!]?\s*$", re.IGNORECASE)


def _deadlines_moved(text: str) -> str | None:
    """The instruction with a last sentence of deadlines put with the regions they are said of (see below)."""
    m = _DEADLINES_APART.search(text)
    if m is None:
        return None
    moved = text[:m.start()]
    for k in (1, 2, 3):
        r, d = m.group(f"r{k}"), m.group(f"d{k}")
        if r is None:
            continue
        said = list(re.finditer(rf"\b{re.escape(r)}\b", moved))
        if len(said) != 1:
            return None
        moved = moved[:said[0].end()] + " " + d + moved[said[0].end():]
    return moved.rstrip()


def _read_deadlines_moved(reader, text: str, lifted: Lifted, world: World | None, floors: dict):
    """A reading refused where the instruction names the regions first and their deadlines apart at the end
    ("the grandstand, after that the chicane. chicane by 240 steps, grandstand by 120 steps"): each
    deadline read where its region is first named, the sentence of deadlines gone. Only where that
    sentence says nothing but deadlines of regions named once before it. None when it cannot be read so."""
    moved = _deadlines_moved(text)
    if world is None or moved is None:
        return None
    try:
        return _read(reader(moved), moved, replace(lifted, text=moved), world, floors)
    except InputError:
        return None


_LIST = (r"(?:the\s+)?(?P<first>[a-z]+_\d+)\b(?P<rest>(?:\s*,\s*(?:the\s+)?[a-z]+_\d+\b)*\s*,?\s+(?:{})\s+(?:the\s+)?"
         r"[a-z]+_\d+\b)")
_AND_LIST = re.compile(_LIST.format(r"and|&|plus|as\s+well\s+as"))
_OR_LIST = re.compile(_LIST.format(r"or"))
_NOT_A_PLAIN_LIST = re.compile(r"\b(?:either|or|between|whichever|one\s+of)\b", re.IGNORECASE)


def _read_list_as_one(reader, text: str, lifted: Lifted, world: World | None, floors: dict, choice: bool = False):
    """A reading refused where the instruction names regions in one list ("hangar 1 and the radar dome
    within 90 s"; with ``choice``, "one of these three: the keep, the east wall or the tilt yard"): the
    list read as its first region, and what the reading says of that region said of each region of the
    list (with ``choice``: one of them, an Or). Only a plain list: no order said ('then', 'first'), and
    for a list of 'and' no choice ('or', 'either'), which a copy would turn into a coverage. Checked
    against the whole instruction like any reading; None when it cannot be read so."""
    lists = list((_OR_LIST if choice else _AND_LIST).finditer(text))
    if world is None or len(lists) != 1 or _ORDER_SAID.search(text) or lexicon.IN_ORDER.search(text) \
            or not choice and _NOT_A_PLAIN_LIST.search(text) or choice and _AND_LIST.search(text):
        return None
    m = lists[0]
    first, others = m.group("first"), re.findall(r"[a-z]+_\d+\b", m.group("rest"))
    if first in others or len(set(others)) != len(others):
        return None
    one = text[:m.start("first")] + first + text[m.end():]
    alone = replace(lifted, text=one, regions={ph: g for ph, g in lifted.regions.items() if ph not in others})
    try:
        r = _read(reader(one), one, alone, world, floors)
    except InputError:
        return None
    if first not in stl.atoms(r.raw):
        return None
    kids = _tasks(r.raw)
    if choice:
        said = [k for k in kids if first in stl.atoms(k)]
        if len(said) != 1 or not isinstance(said[0], (stl.Eventually, stl.Until)):
            return None      # one visit of the first region, nothing else said of it, is what is offered
        offered = stl.Or((said[0], *(stl.rename_atoms(said[0], {first: o}) for o in others)))
        raw = _conj([offered if k is said[0] else k for k in kids])
    else:
        copied = [stl.rename_atoms(k, {first: o}) for o in others for k in kids if first in stl.atoms(k)]
        raw = _conj(list(dict.fromkeys([*kids, *copied])))
    try:
        formula, groundings, added = ground(raw, world, lifted.regions)
        return _checked(r.decoded, raw, formula, groundings, added, text, lifted, world, floors)
    except InputError:
        return None


# A refused first reading is read again by each of these in turn (after the corridor's), the first that reads
# the whole instruction kept; the words say how it was read.
_REREADINGS = (
    (_read_limits_apart, "the rest was read without its height and speed limits, which are kept for all of it"),
    (_read_by_phases, "each part with a time of its own was read on its own, a part that comes after another from "
                      "that one's deadline"),
    (_read_deadlines_moved, "each region's deadline, said apart, was read where the region is first named"),
    (_read_list_as_one, "the regions listed together were read as one, what it says of them kept for each"),
    (partial(_read_list_as_one, choice=True), "the regions offered as a choice were read as one, what it says of them "
                                              "offered for each"),
    (_read_choice_by_parts, "the two parts offered as a choice were read each on its own"),
)


def _check_shape(raw: stl.Formula) -> None:
    """Shapes no operator's mission has (the dataset and every convention the model was taught
    negate only a region, give every window a length, never offer a region as a choice with
    itself, never wait for a region before entering that same region, never visit a region twice
    from the same time): a reading of that shape is the model lost in the sentence, however
    well-formed the formula."""
    def bad(why: str):
        return Misreading(f"the translation {why}", raw, "an instruction the translator reads whole; try rephrasing it")
    for _, n in stl.walk(raw):
        if isinstance(n, stl.Not) and not isinstance(n.child, stl.Atom):
            raise bad("negates a height or speed bound" if isinstance(n.child, stl.Linear) else "negates a whole clause")
        if isinstance(n, (stl.Eventually, stl.Always, stl.Until)) and n.a >= n.b:
            raise bad(f"gives a time window of no length ([{n.a:g}:{n.b:g}])")
        if isinstance(n, (stl.Or, stl.And)) and len(set(n.children)) < len(n.children):
            raise bad("repeats a clause" + (" as a choice with itself" if isinstance(n, stl.Or) else ""))
        if isinstance(n, stl.Or) and len({a for k in n.children for a in stl.atoms(k)}) < \
                sum(len(set(stl.atoms(k))) for k in n.children):
            raise bad("offers a region as a choice with itself")
        if isinstance(n, stl.Until) and set(stl.atoms(n.left)) & set(stl.atoms(n.right)):
            raise bad("waits for a region before entering that same region")
    waits = {(a, b) for _, n in stl.walk(raw) if isinstance(n, stl.Until) and isinstance(n.left, stl.Not)
             for a in stl.atoms(n.left) for b in stl.atoms(n.right)}
    if any((b, a) in waits for a, b in waits):
        raise bad("has two regions each waiting for the other")
    visits = Counter((n.child.name, n.a) for _, n in stl.walk(raw) if isinstance(n, stl.Eventually)
                     and isinstance(n.child, stl.Atom))
    twice = sorted(name for (name, _), k in visits.items() if k > 1)
    if twice:   # "by 60 s" and "by 150 s" from the same start: the later visit adds nothing the operator asked
        raise bad(f"visits {twice[0]} twice from the same time, the later deadline saying nothing")


def _resample(dec, model_text: str, lifted: Lifted, world: World | None, error: Misreading, floors: dict | None = None):
    """The reading that at least half of the sampled readings agree on, among those that pass every
    check and keep every avoidance of the first reading (a resample may add an avoidance, never
    drop one; an 'avoidance' of words that name no region is no avoidance); else the first error."""
    must = {a for a in _negated(error.reading) if not slip(a)}
    votes: Counter = Counter()
    for seed in range(SAMPLES):
        try:
            r = _read(dec, model_text, lifted, world, floors, temperature=SAMPLE_TEMPERATURE,
                      generator=torch.Generator().manual_seed(seed))
            if must <= _negated(r.raw):
                key = stl.to_dataset(stl.canonical(r.formula))
                votes[key] += 1
                if 2 * votes[key] >= SAMPLES:
                    return r, seed + 1, votes[key]
        except InputError:
            pass
        if 2 * (max(votes.values(), default=0) + SAMPLES - seed - 1) < SAMPLES:
            break       # no reading can reach half any more
    raise error


def _conservative(d: Decoded, floors: dict[int, float]) -> Decoded:
    return replace(d, formula=units.conservative(d.formula, floors)) if floors else d


def _times(f: stl.Formula) -> set[float]:
    """The times a formula names: its bounds, and the deadline of each hold (start by b, hold d: b + d)."""
    out: set[float] = set()
    for _, n in stl.walk(f):
        if isinstance(n, (stl.Eventually, stl.Always, stl.Until)):
            out |= {n.a, n.b}
        if isinstance(n, stl.Eventually):
            out |= {n.b + k.b for k in (n.child.children if isinstance(n.child, stl.Or) else (n.child,))
                    if isinstance(k, stl.Always)}
    return out


def _ask_for_missing_limits(text: str, lifted: bool) -> None:
    """A height or speed limit asked for without its number ("keep above the minimum height", "keep it
    slow") is asked back: the station never picks the number. Without a world the words may be part
    of a region's name ('the floor lamp'), so only the unmistakable ones count there."""
    kinds = {kind for _, kind, _ in units.measures(text)}
    for pattern, kind, example in ((lexicon.HEIGHT_LIMIT, "length", "'above 30 m'"),
                                   (lexicon.SPEED_LIMIT, "speed", "'under 4 m/s'")):
        m = pattern.search(text)
        if m and kind not in kinds and (lifted or not re.search(r"\b(?:ceiling|floor|deck)\b", m.group(), re.I)):
            what = "height" if kind == "length" else "speed"
            raise InputError(f"{m.group()!r} asks for a {what} limit but the instruction gives no {what}",
                             where=f"instruction:1:{m.start() + 1}", expected=f"the {what} with its unit, e.g. {example}")


def _check_hold_kept(raw: stl.Formula, text: str) -> None:
    """A hold the operator asks for ("loiter over it", "keep station") is a hold in the reading: one
    left out, or one the operator gave no time for, is a mission without it."""
    m = lexicon.HOLD.search(text)
    held = any(isinstance(n, stl.Always) and set(stl.atoms(n.child)) - _negated(n.child) for _, n in stl.walk(raw))
    if m and not held:
        raise Misreading(f"the translation has no hold where the instruction says {m.group()!r}", raw,
                         f"an instruction the translator reads whole; say how long to {m.group()!r}")


# (a time after a deadline word is a deadline: "be at the pad within 30 s", "be home between 240 and 300")
_HOLD_FOR = (r"\b(?:(?:spend|stay|remain|wait|keep|hold|park|sit|be)\w*\b[^,.;]{0,40}?"
             r"(?<!\bwithin )(?<!\bby )(?<!\bin )(?<!\binside )(?<!\bbefore )(?<!\bafter )(?<!\bbetween )"
             r"(?<!\bunder )(?<!\buntil )(?<!\bthe )|for\s+(?:\w+\s+){0,3})\b%d\s+(?:time[\s-]?)?steps?\b")


def _check_hold_said(raw: stl.Formula, text: str) -> None:
    """A hold in the reading is one the operator asks for ("hover", "loiter", "for 20 steps", "stay there
    20 steps"): a deadline read as a hold ("get there by 150 steps" as holding there 150 steps) is a
    mission the operator did not give."""
    clauses = _CLAUSE_CUT.split(text)
    for _, n in stl.walk(raw):
        held = set(stl.atoms(n.child)) - _negated(n.child) if isinstance(n, stl.Eventually) and \
            isinstance(n.child, stl.Always) else set()
        if held:
            h = n.child.b - n.child.a
            # the hold is said where its region is named, or in the clause after ("reach A by 60 and hover there 20")
            near = [" ".join(clauses[i:i + 2]) for i, c in enumerate(clauses)
                    if any(re.search(rf"\b{re.escape(a)}\b", c) for a in held)] or [text]
            if not any(lexicon.HOLD.search(c) or re.search(_HOLD_FOR % h, c, re.I) for c in near):
                raise Misreading(f"the translation holds for {h:g} steps where the instruction asks for no hold", raw,
                                 "an instruction the translator reads whole; try rephrasing it")


def _check_whole_deadline(raw: stl.Formula, text: str) -> None:
    """Nothing of the reading lasts past a deadline the operator sets for the whole mission ("hold
    for 5 minutes, all done within 3"): a reading that does serves a longer mission than the one asked."""
    for m in lexicon.WHOLE_DEADLINE.finditer(text):
        if any(int(later) > int(m.group("n")) for later in re.findall(r"(\d+) steps?\b", text[m.end():])):
            continue    # "done by 90 s, then home by 150 s": that part is done by 90, not the mission
        end = stl.horizon(raw)
        if end > int(m.group("n")):
            raise Misreading(f"the translation lasts {end:g} steps, past {m.group()!r}", raw,
                             "an instruction whose parts fit in the time it gives for the whole mission")


def _check_nothing_invented(raw: stl.Formula, text: str, floors: dict[int, float]) -> None:
    """Every time, height and speed of the reading is one the operator gave: a time as said, or the
    sum or difference of two said (a hold of h that ends by T starts by T - h, "another 30 s after
    that" is due at T + 30); a height or a speed
    as said (a floor rounded up). A number the model made up is another mission."""
    said = units.measures(text)
    steps = {v for v, kind, _ in said if kind == "steps"}
    times = {0} | steps | {a - b for a in steps for b in steps if a > b} | {a + b for a in steps for b in steps}
    # (a bare number can bound a height or a speed: one end of "altitude band 15 to 100 m")
    bare = {v for v, kind, _ in said if kind is None}
    limits = {"length": {v for v, kind, _ in said if kind == "length"} | {math.ceil(f) for f in floors.values()} | bare,
              "speed": {v for v, kind, _ in said if kind == "speed"} | bare}
    def invented(what: str, value: str):
        return Misreading(f"the translation has a {what} ({value}) the instruction does not give", raw,
                          f"an instruction the translator reads whole; give every {what} with its unit")
    for _, n in stl.walk(raw):
        if isinstance(n, (stl.Eventually, stl.Always, stl.Until)):
            for t in (n.a, n.b):
                if t not in times:
                    raise invented("time", f"{t:g} steps")
        if isinstance(n, stl.Linear) and len(n.terms) == 1:
            kind = "speed" if n.terms[0][0].startswith("v") else "length"
            value = abs(n.rhs / n.terms[0][1])
            if not any(abs(value - v) < 1e-9 for v in limits[kind]):
                raise invented("speed" if kind == "speed" else "height", f"{value:g}")


def _check_limits_kept(raw: stl.Formula, text: str, floors: dict[int, float]) -> None:
    """Every duration, height and speed the operator gave is in the formula (how long a hold lasts as
    a hold's length; a height or a speed bounds the vehicle, a ceiling as a ceiling and a floor as a
    floor): the model cannot drop a time or drop or turn round an envelope limit any more than drop a region."""
    used: dict[str, set[float]] = {"length": set(), "speed": set(), "steps": _times(raw)}
    for _, n in stl.walk(raw):
        if isinstance(n, stl.Linear) and len(n.terms) == 1:
            used["speed" if n.terms[0][0].startswith("v") else "length"].add(abs(n.rhs))
    for value, kind, words in units.measures(text):
        if kind in used and not {value, math.ceil(floors.get(value, value))} & used[kind]:
            raise LeftOutError(words, raw)
    lasting = {n.b - n.a for _, n in stl.walk(raw) if isinstance(n, stl.Always)}
    for value in units.holds(text):      # "hover for 20 steps" lasts 20 steps, not "by 20"
        if value not in lasting:
            raise LeftOutError(f"{value} steps", raw)
    # and bounds it the way the operator's words say: a ceiling read as a floor would let it climb
    heights = {(n.op, n.rhs) for _, n in stl.walk(raw) if isinstance(n, stl.Linear) and n.terms == (("z", 1.0),)}
    for value, way, words in units.height_limits(text):
        want = ("<=", {value}) if way == "ceiling" else (">=", {value, math.ceil(floors.get(value, value))})
        if not any(op == want[0] and rhs in want[1] for op, rhs in heights):
            raise Misreading(f"the translation does not read {words!r} as a {way}", raw,
                             f"an instruction the translator reads whole; try rephrasing {words!r}")


_KEEP_IN_KINDS = ("corridor", "geofence")


def _check_kinds(formula: stl.Formula, raw: stl.Formula, world: World) -> None:
    """What a region is for, by its kind: a corridor or geofence is stayed in, not visited, and
    nothing else is stayed in from the start ('land at the helipad' read as always at the helipad)."""
    kids = _tasks(formula)
    for k in kids:
        if isinstance(k, stl.Always) and isinstance(k.child, stl.Atom):
            r = world.find(k.child.name)
            if r is not None and r.kind not in _KEEP_IN_KINDS:
                raise Misreading(f"the translation keeps the vehicle inside {r.name!r} all along, which is a "
                                 f"{r.kind}, not a corridor", raw, "an instruction the translator reads whole; try rephrasing it")
        if isinstance(k, stl.Eventually) and isinstance(k.child, stl.Atom):
            r = world.find(k.child.name)
            if r is not None and r.kind in _KEEP_IN_KINDS:
                raise Misreading(f"the translation reads the {r.kind} {r.name!r} as a place to visit", raw,
                                 "an instruction the translator reads whole; try rephrasing the part about it")


def _check_stays_in(formula: stl.Formula, raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """A corridor or geofence the operator says to stay in is one the (grounded) reading keeps the
    vehicle in, and a region the operator says to keep out of is one it keeps the vehicle out of
    (for a while at least): read the other way round, either would send the vehicle where it must not go."""
    out = _negated(formula)
    inside = {a for _, n in stl.walk(formula) if isinstance(n, stl.Always) for a in stl.atoms(n.child)} - out
    kept_in, kept_out = lexicon.keeps_in(text), lexicon.keeps_out(text)
    for ph, g in lifted.regions.items():
        told = f"an instruction the translator reads whole; try rephrasing the part about {g.mention!r}"
        if g.kind in ("corridor", "geofence") and not set(g.regions) <= inside and ph in kept_in:
            raise NotKeptIn(ph, g.mention, raw)
        if not set(g.regions) <= out and ph in kept_out:
            raise Misreading(f"the translation does not keep the vehicle out of {g.mention!r}", raw, told)


# two placeholders joined by 'and' (the second one looked at, not taken, so that lists chain)
_JOINED = re.compile(r"\b([a-z]+_\d+)\s*,?\s*(?:and|&|\+)\s+(?:the\s+)?(?=([a-z]+_\d+)\b)")
_BETWEEN = re.compile(r"\bbetween\s+(?:the\s+)?$")


def _check_both(raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """Regions the operator joins with 'and' ("search_1 and search_2, whichever first") are both
    required: a reading that makes a choice between them misses one ('between A and B' is a choice)."""
    choices = [[set(stl.atoms(k)) for k in n.children] for _, n in stl.walk(raw) if isinstance(n, stl.Or)]
    for m in _JOINED.finditer(text):
        a, b = m.group(1), m.group(2)
        if a not in lifted.regions or b not in lifted.regions or _BETWEEN.search(text[:m.start()]):
            continue
        if any(any(a in k for k in c) and any(b in k for k in c) for c in choices):
            ga, gb = lifted.regions[a].mention, lifted.regions[b].mention
            raise Misreading(f"the translation makes a choice between {ga!r} and {gb!r}, which the "
                             "instruction asks for both", raw,
                             f"an instruction the translator reads whole; try rephrasing the part about {ga!r}")


def _check_order_and_choice(raw: stl.Formula, text: str, lifted: Lifted) -> None:
    """The order and the choice the operator's words set: "A then B" is a sequence, "in any order"
    is none, "either A or B" is a choice; a reading that turns one into another serves another
    mission (a weaker or a stronger one)."""
    befores = {(a, b) for _, n in stl.walk(raw) if isinstance(n, stl.Until)
               for a in stl.atoms(n.right) for b in stl.atoms(n.left)}
    choices = [[set(stl.atoms(k)) for k in n.children] for _, n in stl.walk(raw) if isinstance(n, stl.Or)]
    told = "an instruction the translator reads whole; try rephrasing the part about {!r}"
    known = lambda *ph: all(p in lifted.regions and lifted.regions[p].kind not in ("home", "landing") for p in ph)
    open_order = lexicon.any_order(text)
    visited = lambda *ph: all(p in lifted.regions and lifted.regions[p].kind != "home" for p in ph)
    if open_order and any(visited(a, b) for a, b in befores):     # a landing pad among them has no order either
        raise Misreading("the translation sets an order the instruction leaves open", raw, told.format(open_order))
    in_order = lexicon.IN_ORDER.search(text)
    goals = {n.child.name for _, n in stl.walk(raw) if isinstance(n, stl.Eventually) and isinstance(n.child, stl.Atom)
             and visited(n.child.name)}
    if in_order and not open_order and len(goals) >= 2 and not any(visited(a, b) for a, b in befores):
        raise Misreading(f"the translation sets no order where the instruction says {in_order.group()!r}", raw,
                         told.format(in_order.group()))
    for m in lexicon.THEN.finditer(text):
        a, b = m.group("a"), m.group("b")
        if known(a, b) and (a, b) not in befores:
            raise Misreading(f"the translation does not visit {lifted.regions[a].mention!r} before "
                             f"{lifted.regions[b].mention!r}", raw, told.format(lifted.regions[a].mention))
    for m in [*lexicon.EITHER.finditer(text), *lexicon.OR.finditer(text)]:
        a, b = m.group("a"), m.group("b")
        plain = m.re is lexicon.OR      # "A or B" need not be a choice of visits ("keep out of A or B"): both goals
        if plain and not {a, b} <= goals:
            continue
        if known(a, b) and not any(any(a in k for k in c) and any(b in k for k in c) for c in choices):
            raise Misreading(f"the translation does not make a choice between {lifted.regions[a].mention!r} and "
                             f"{lifted.regions[b].mention!r}", raw, told.format(lifted.regions[a].mention))


def _negated(f: stl.Formula) -> set[str]:
    """The atoms under a negation: what the formula keeps the vehicle out of."""
    return {a for _, n in stl.walk(f) if isinstance(n, stl.Not) for a in stl.atoms(n.child)}


def _contradictory(problems: list[str], misread: stl.Formula | None = None) -> InputError:
    """The contradiction error; a Misreading when the model's first reading ``misread`` pointed at
    words that name no region."""
    message, expected = "contradictory instruction: " + "; ".join(problems), "requirements that can hold together"
    if misread is not None:
        return Misreading(message, misread, expected)
    return InputError(message, where="instruction", expected=expected)


def _check_nothing_dropped(formula: stl.Formula, raw: stl.Formula, left: list[tuple[str, bool]], lifted: Lifted,
                           world: World) -> None:
    """Every region the operator named is in the formula, and no left-over word stands where a
    region would that the world lacks (grounding refuses such a word when the model copies it;
    this refuses it when the model passes over it)."""
    used = set(stl.atoms(formula))
    named = [(g.mention, g) for g in lifted.regions.values()]
    # a mention lifting passed over ("the pit" where the world knows "the pit" only as a whole) is named all the same
    named += [(m, resolve(m, world, suggest=False)) for m in mentions(lifted.text, world)
              if not any(is_placeholder(w) for w in m.split())]
    # a left-over word in a region's place: a region the world lacks is an error with close matches
    named += [(word, resolve(word, world, where="instruction")) for word, placed in left if placed]
    for mention, g in named:
        if not set(g.regions) & used:
            raise LeftOutError(mention, raw)

