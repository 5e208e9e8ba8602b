"""``translate(text, world=None) -> Translation``: the station's entry point."""
from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass, field

from missions import stl
from missions.errors import InputError
from missions.spec import Spec, bind
from missions.world import World

from . import guard, units
from .coverage import left_over, slip
from .decoding import decode
from .grounding import contradictions, ground, mentions, resolve
from .lifting import Lifted, lift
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
                "latency_ms": round(self.timings_ms["total"], 1),
                "timings_ms": {k: round(v, 2) for k, v in self.timings_ms.items()}}


def _span(text: str, name: str) -> tuple[int | None, int | None]:
    m = re.search(r"(?<![\w-])" + re.escape(name) + r"(?![\w-])", text) or \
        re.search(re.escape(name), text, re.I)
    return (m.start(), m.end()) if m else (None, None)


def translate(text: str, world: World | None = None, model: str | None = None, adapter: str | None = None) -> Translation:
    instruction = guard.check(text)      # refuse bad input before loading anything
    loaded = get_model(model, adapter)   # once per process; not part of the translation's latency
    t0 = time.perf_counter()
    steps_text, notes = units.to_steps(instruction, world.dt if world else 1.0)
    lifted = lift(steps_text, world) if world is not None else Lifted(steps_text, {}, {})
    model_text = lifted.text
    t1 = time.perf_counter()
    d = decode(loaded.model, loaded.vocab, model_text, cot=loaded.cot)
    t2 = time.perf_counter()
    raw = d.formula
    problems = contradictions(raw) if world is None else []   # with a world, checked once grounded
    if problems:
        raise InputError("contradictory instruction: " + "; ".join(problems), where="instruction",
                         expected="requirements that can hold together")
    formula, added, spec, groundings = raw, [], None, {}
    left = left_over(model_text, list(stl.atoms(raw)))
    if world is None and any(placed for _, placed in left):   # with a world, checked once grounded
        raise _left_out(next(w for w, placed in left if placed))
    if world is not None:
        try:
            formula, groundings, added = ground(raw, world, lifted.regions)
        except InputError as e:
            # A mention cut short or run long ('sports' for 'sports field') overlaps a region the
            # world has, or a 'region' is made only of the words phrasings put around names
            # ('whichever is quicker' -> 'quicker'): decode again with atoms restricted to the
            # world's mentions in the text. Any other mention (a region the world lacks) stays an error.
            known = mentions(model_text, world)
            bad = [a for a in stl.atoms(raw) if a not in lifted.regions and not _grounds(a, world)]
            spans = [_span(model_text, a) for a in bad]
            overlaps = [s is not None and any(s < e2 and s2 < e for s2, e2 in known.values()) for s, e in spans]
            if not (known or lifted.regions) or not all(o or slip(a) for o, a in zip(overlaps, bad)):
                raise e
            d = decode(loaded.model, loaded.vocab, model_text, cot=loaded.cot, names=set(known) | set(lifted.regions))
            raw = d.formula
            formula, groundings, added = ground(raw, world, lifted.regions)
            left = left_over(model_text, list(stl.atoms(raw)))
        problems = contradictions(formula)
        if problems:
            raise InputError("contradictory instruction: " + "; ".join(problems), where="instruction",
                             expected="requirements that can hold together")
        _check_nothing_dropped(formula, left, lifted, world)
        spec = bind(formula, world, source="translation")
        # report the atoms as the operator wrote them, not as placeholders
        back = {ph: g.mention for ph, g in lifted.regions.items()} | lifted.phrases
        raw = stl.rename_atoms(raw, back)
        groundings = {back.get(a, a): g for a, g in groundings.items()}
    t3 = time.perf_counter()
    atoms = []
    for a in stl.atoms(raw):
        s, e = _span(instruction, a)
        g = groundings.get(a)
        atoms.append(AtomSource(a, s, e, g.regions if g else (), g.kind if g else None))
    think = " ; ".join(notes + ([d.think] if d.think else []))
    for ph, g in lifted.regions.items():
        think = re.sub(rf"\b{ph}\b", g.mention, think)
    for phrase, mention in lifted.phrases.items():
        think = think.replace(phrase, mention)
    timings = {"prepare": (t1 - t0) * 1000, "decode": (t2 - t1) * 1000, "ground": (t3 - t2) * 1000,
               "total": (t3 - t0) * 1000, "forward_calls": float(d.forward_calls)}
    return Translation(formula, think, tuple(atoms), tuple(added), timings, instruction, spec, raw, tuple(notes),
                       tuple(w for w, _ in left))


def _left_out(mention: str) -> InputError:
    return InputError(f"the translation leaves out {mention!r}", where="instruction",
                      expected=f"an instruction the translator reads whole; try rephrasing the part about {mention!r}")


def _check_nothing_dropped(formula: stl.Formula, left: list[tuple[str, bool]], lifted: Lifted, world: World) -> None:
    """Every region the operator named is in the formula, and no left-over word stands where a
    region would that the world lacks (grounding refuses such a word when the model copies it;
    this refuses it when the model passes over it)."""
    used = set(stl.atoms(formula))
    named = [(g.mention, g) for g in lifted.regions.values()]
    # a left-over word in a region's place: a region the world lacks is an error with close matches
    named += [(word, resolve(word, world, where="instruction")) for word, placed in left if placed]
    for mention, g in named:
        if not set(g.regions) & used:
            raise _left_out(mention)


def _grounds(mention: str, world: World) -> bool:
    try:
        resolve(mention, world, suggest=False)
        return True
    except InputError:
        return False
