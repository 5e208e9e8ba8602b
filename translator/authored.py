"""Training pairs from sets that operators' authors wrote (sentence, world, labelled STL).

The model never reads an author's sentence as written: the station first prepares it (numbers,
units, regions lifted to placeholders) and grounds the model's reading afterwards (placeholders
back to regions, a group phrase to every region of its kind, the world's enforced keep-outs
added). So a label is mapped back onto what the model should write for the prepared text, and
the pair is kept only when the station, fed exactly that reading, gives the label: a pair the
station would not turn into the operator's mission teaches nothing right."""
from __future__ import annotations

import json
from pathlib import Path

from skyspec.missions import stl
from skyspec.missions.errors import SkyspecError
from skyspec.missions.world import World, load_world

from . import guard
from .corpus import Example
from .grounding import SAFETY_ENFORCED, resolve
from .station import Prepared, _span, prepare, read_given


def _conjuncts(f: stl.Formula) -> list[stl.Formula]:
    return list(f.children) if isinstance(f, stl.And) else [f]


def _enforced_keepout(k: stl.Formula, enforced: set[str]) -> bool:
    return (isinstance(k, stl.Always) and isinstance(k.child, stl.Not) and isinstance(k.child.child, stl.Atom)
            and k.child.child.name in enforced)


def model_reading(label: stl.Formula, p: Prepared, world: World | None) -> stl.Formula | None:
    """The reading the model should give for ``p`` so that the station returns ``label``, or None."""
    if world is None:
        return label
    named = [(ph, g.regions) for ph, g in p.lifted.regions.items()]
    for phrase in p.lifted.phrases:          # "all no-fly zones": the model writes the phrase itself
        g = resolve(phrase, world)
        if g.group:
            named.append((phrase, g.regions))
    to_ph: dict[str, str] = {}
    # a region named on its own wins over a group phrase that also covers it
    for ph, regions in sorted(named, key=lambda n: len(n[1]), reverse=True):
        for r in regions:
            to_ph[r] = ph
    enforced = {r.name for r in world.of_kind(*SAFETY_ENFORCED)} - set(to_ph)
    kids: list[stl.Formula] = []
    for k in _conjuncts(label):
        if _enforced_keepout(k, enforced):
            continue        # the station adds it itself
        k = stl.rename_atoms(k, to_ph)
        if k not in kids:
            kids.append(k)
    reading = kids[0] if len(kids) == 1 else stl.And(tuple(kids)) if kids else None
    # the model copies every atom from the text it reads: a region the text does not name cannot be written
    if reading is None or any(a not in p.lifted.regions and _span(p.model_text, a)[0] is None
                              for a in stl.atoms(reading)):
        return None
    return reading


def _station_gives(reading: stl.Formula, p: Prepared, world: World | None) -> stl.Formula | None:
    try:
        return stl.canonical(read_given(reading, p, world))
    except SkyspecError:
        return None


def pairs(path: Path) -> tuple[list[Example], int]:
    """(the kept training pairs of one labelled set, how many answerable rows it has)."""
    worlds: dict[str, World] = {}
    out: list[Example] = []
    answerable = 0
    for line in path.read_text().splitlines():
        if not line.strip():
            continue
        row = json.loads(line)
        if row.get("stl") is None:
            continue
        answerable += 1
        world = None
        if row.get("world"):
            wp = str((path.parent / row["world"]).resolve())
            world = worlds.setdefault(wp, load_world(wp))
        label = stl.canonical(stl.parse(row["stl"]))
        try:
            p = prepare(guard.check(row["sentence"]), world)
        except SkyspecError:
            continue
        reading = model_reading(label, p, world)
        if reading is not None and _station_gives(reading, p, world) == label:
            out.append(Example(p.model_text, reading, row.get("family", "authored"), "authored"))
    return out, answerable
