"""The UAV-NL2STL validation split: loading, task families, splits by canonical formula,
and slot templates that re-fill the dataset's own sentences with new names and numbers."""
from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

from skyspec.missions import stl

# The project's shared folder: $SKYSPEC_SHARED, else beside the checkout, else the workplace's.
_SPLIT = Path("data") / "uav-nl2stl" / "validation.jsonl"
DATASET_CANDIDATES = tuple(p / _SPLIT for p in (
    *([Path(os.environ["SKYSPEC_SHARED"])] if os.environ.get("SKYSPEC_SHARED") else []),
    Path(__file__).resolve().parents[2] / "shared",
    Path("/work/shared"),
))

FAMILIES = ("either_or", "hold", "ordered", "avoid_two", "avoid_one")


@dataclass(frozen=True)
class Pair:
    sentence: str
    formula: stl.Formula
    family: str
    source: str = "dataset"      # dataset | template | generator


def dataset_path() -> Path:
    for p in DATASET_CANDIDATES:
        if p.exists():
            return p.resolve()
    raise FileNotFoundError("UAV-NL2STL validation split not found at any of "
                            + ", ".join(str(p) for p in DATASET_CANDIDATES) + " (set SKYSPEC_SHARED)")


def load_dataset(path: Path | None = None) -> list[Pair]:
    out = []
    with open(path or dataset_path()) as fh:
        for line in fh:
            row = json.loads(line)
            f = stl.parse(row["stl"])
            out.append(Pair(row["sentence"], f, family_of(f)))
    return out


def family_of(f: stl.Formula) -> str:
    """The dataset's five families by the shape of the formula (extended families otherwise)."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    kinds = [type(k).__name__ for k in kids]
    if "Until" in kinds:
        return "ordered"
    if any(isinstance(k, stl.Eventually) and isinstance(k.child, stl.Or) for k in kids):
        return "hold"
    if "Or" in kinds:
        return "either_or"
    n_avoid = sum(isinstance(k, stl.Always) and isinstance(k.child, stl.Not) for k in kids)
    if len(kids) == 3 and n_avoid == 2:
        return "avoid_two"
    if len(kids) == 2 and n_avoid == 1:
        return "avoid_one"
    return "other"


def split_of(f: stl.Formula, dev: float = 0.1, test: float = 0.1) -> str:
    """Deterministic split by a hash of the canonical formula: no formula is in two splits."""
    key = stl.to_dataset(stl.canonical(f)).encode()
    u = int(hashlib.sha256(key).hexdigest()[:8], 16) / 0xFFFFFFFF
    return "test" if u < test else "dev" if u < test + dev else "train"


def splits(pairs: list[Pair]) -> dict[str, list[Pair]]:
    out: dict[str, list[Pair]] = {"train": [], "dev": [], "test": []}
    for p in pairs:
        out[split_of(p.formula)].append(p)
    return out


# --------------------------------------------------------------------------- slot templates

_NUM = re.compile(r"\d+")


@dataclass(frozen=True)
class Template:
    """A dataset sentence with its atoms replaced by {A0}, {A1}... and numbers by {N0}...;
    the formula keeps slot atoms and bounds written as numbers' names or differences."""
    text: str
    formula: stl.Formula          # atoms named "A0"...; bounds encoded by `bounds`
    bounds: dict[int, str]        # bound value in the source -> expression over N-slots
    numbers: tuple[int, ...]      # the source numbers (N0, N1, ...)
    family: str


def make_template(p: Pair) -> Template | None:
    names = sorted(stl.atoms(p.formula), key=len, reverse=True)
    text = p.sentence
    slot = {}
    for i, n in enumerate(names):
        pat = re.compile(r"(?<![\w-])" + re.escape(n) + r"(?![\w-])")
        if not pat.search(text):
            return None
        slot[n] = f"A{i}"
        text = pat.sub(chr(0xE000 + i), text)  # a digit-free placeholder until numbers are slotted
    nums = [int(m.group()) for m in _NUM.finditer(text)]
    k = iter(range(len(nums)))
    text = _NUM.sub(lambda m: "{N%d}" % next(k), text)
    text = re.sub("[\ue000-\ue0ff]", lambda m: "{A%d}" % (ord(m.group()) - 0xE000), text)
    exprs: dict[int, str] = {0: "0"}
    for i, a in enumerate(nums):
        exprs.setdefault(a, f"N{i}")
    for i, a in enumerate(nums):
        for j, b in enumerate(nums):
            if a > b:
                exprs.setdefault(a - b, f"N{i}-N{j}")
    bounds = {}
    for _, node in stl.walk(p.formula):
        if isinstance(node, stl.Temporal):
            for v in (node.a, node.b):
                if v not in exprs:
                    return None
                bounds[v] = exprs[v]
    return Template(text, stl.rename_atoms(p.formula, slot), bounds, tuple(nums), p.family)


def fill(t: Template, names: list[str], numbers: list[int]) -> Pair | None:
    """The template with new names and numbers; bounds are recomputed (e.g. deadline - hold)."""
    env = {f"N{i}": v for i, v in enumerate(numbers)}

    def value(b: int) -> int:
        e = t.bounds[b]
        if "-" in e:
            x, y = e.split("-")
            return env[x] - env[y]
        return 0 if e == "0" else env[e]

    def rec(f: stl.Formula) -> stl.Formula:
        if isinstance(f, stl.Atom):
            return stl.Atom(names[int(f.name[1:])])
        kids = [rec(c) for c in stl.children(f)]
        if isinstance(f, stl.Always):
            return stl.Always(value(f.a), value(f.b), kids[0])
        if isinstance(f, stl.Eventually):
            return stl.Eventually(value(f.a), value(f.b), kids[0])
        if isinstance(f, stl.Until):
            return stl.Until(value(f.a), value(f.b), kids[0], kids[1])
        return stl.rebuild(f, kids)

    try:
        f = rec(t.formula)
    except (KeyError, IndexError):
        return None
    for _, node in stl.walk(f):
        if isinstance(node, stl.Temporal) and not 0 <= node.a <= node.b:
            return None
    text = re.sub(r"\{([AN])(\d+)\}", lambda m: names[int(m.group(2))] if m.group(1) == "A"
                  else str(numbers[int(m.group(2))]), t.text)
    return Pair(text, f, t.family, "template")




def write_jsonl(pairs: list[Pair], path: Path) -> None:
    """{"sentence", "stl", "family"} lines, the input of `skyspec translate eval`."""
    path.write_text("".join(json.dumps({"sentence": p.sentence, "stl": stl.to_dataset(p.formula), "family": p.family}) + "\n"
                            for p in pairs))
