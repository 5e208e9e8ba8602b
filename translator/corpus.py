"""Training, dev and test examples: the dataset split by canonical formula plus generated pairs
(generated pairs whose canonical formula falls in dev/test are dropped, so no formula leaks)."""
from __future__ import annotations

import random
import re
from dataclasses import dataclass

from skyspec.missions import stl

from . import data, generator
from .lifting import lift_pair
from .units import to_steps


@dataclass(frozen=True)
class Example:
    text: str            # the sentence as the model sees it (durations in steps)
    formula: stl.Formula
    family: str
    source: str


def _ex(p: data.Pair) -> Example:
    return Example(to_steps(p.sentence)[0], p.formula, p.family, p.source)


# Shares of training pairs that also appear lifted (atoms as kind placeholders, as the station
# feeds the model when it has a world): most generated missions, some dataset-style sentences.
LIFT_SHARE = {"generator": 0.7, "template": 0.3, "dataset": 0.3}


def _lifted(examples: list[Example], seed: int) -> list[Example]:
    rng = random.Random(seed)
    out = []
    for e in examples:
        if rng.random() < LIFT_SHARE.get(e.source, 0.0):
            got = lift_pair(e.text, e.formula, e.family, rng)
            if got is not None:
                out.append(Example(got[0], got[1], e.family, e.source + "+lifted"))
    return out


# Share of training pairs that also appear as speech recognition returns them: no punctuation and,
# where every atom survives it, lowercase.
SPOKEN_SHARE = 0.2
_PUNCT = re.compile(r"[.,;:!?\"()]+(?=\s|$)")


def spoken(text: str, f: stl.Formula) -> str | None:
    """``text`` as a recogniser would write it, or None when that would break an atom's span."""
    bare = " ".join(_PUNCT.sub("", text).split())
    low = bare.lower()
    names = stl.atoms(f)
    for t in (low, bare):
        if t != text and all(re.search(r"(?<![\w-])" + re.escape(a) + r"(?![\w-])", t) for a in names):
            return t
    return None


def _spoken(examples: list[Example], seed: int) -> list[Example]:
    rng = random.Random(seed + 1)
    out = []
    for e in examples:
        if rng.random() < SPOKEN_SHARE:
            t = spoken(e.text, e.formula)
            if t is not None:
                out.append(Example(t, e.formula, e.family, e.source + "+spoken"))
    return out


def build(n_template: int = 4000, n_extended: int = 8000, seed: int = 0) -> dict[str, list[Example]]:
    sp = data.splits(data.load_dataset())
    pool = sorted({a for p in sp["train"] for a in stl.atoms(p.formula)})
    gen = generator.generate(generator.templates_of(sp["train"]), pool, n_template, n_extended, seed)
    gen = [p for p in gen if data.split_of(p.formula) == "train"]
    train = [_ex(p) for p in sp["train"] + gen]
    train = train + _lifted(train, seed)
    return {"train": train + _spoken(train, seed), "dev": [_ex(p) for p in sp["dev"]],
            "test": [_ex(p) for p in sp["test"]]}
