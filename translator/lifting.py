"""Lifted translation: with a world, every region mention in the instruction is replaced by a
placeholder that names the region's kind ("the library" -> "the target_1") before the model
sees it, and the placeholders in the answer are mapped back to the regions afterwards.

A tiny model trained from scratch cannot know a world's names, and their boundaries ("the
north tower", "lot B") were its commonest error. Lifted, the model only has to learn the
mission's structure, and the kind is a hint a name never gives ("give nofly_2 a wide berth").
Mentions that match no region stay as written, so grounding still refuses them by name. Group
phrases of what the world always keeps the vehicle out of stay phrases (grounding expands them to
every region of the kind), written the one way training writes them ("all NFZs" -> "all no-fly
zones"); any other group phrase becomes the list of its regions' placeholders ("all three rescue
areas" -> "search_1, search_2 and search_3").

Training lifts a share of its pairs the same way (``lift_pair``), the kind of each atom taken
from its role in the formula, sometimes at random so that the words still matter.
"""
from __future__ import annotations

import random
import re
from dataclasses import dataclass

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.world import World, name_key

from .grounding import LEAD, VERB_USE, AmbiguousRegionError, Grounded, grounds, group_kind, resolve, singular

TAG = {"no_fly": "nofly", "obstacle": "obstacle", "search": "search", "target": "target", "waypoint": "waypoint",
       "landing": "landing", "corridor": "corridor", "home": "home", "goal": "goal",
       "authorization": "checkpoint", "restricted": "restricted", "geofence": "geofence"}
_PLACEHOLDER = re.compile(r"^(" + "|".join(sorted(set(TAG.values()), key=len, reverse=True)) + r")_(\d+)$")
_WORD = re.compile(r"[\w][\w\-'#]*")


def _runs_on(text: str, words: list[tuple[str, int]], j: int, said: int, g: Grounded) -> bool:
    """Whether a mention of ``said`` words that is only part of a region's name ('fish' for fish pass)
    runs straight on into words no mission phrasing uses ('fish farm cages'): then it is part of another
    name."""
    if not g.typo_of or len(name_key(g.typo_of).split()) <= said or j >= len(words):
        return False
    from .coverage import phrasing_word  # (coverage reads the generator's phrasings, which need grounding)
    nxt, at = words[j]
    between = text[words[j - 1][1] + len(words[j - 1][0]):at]
    return not between.strip() and not nxt[0].isdigit() and not phrasing_word(nxt)


def is_placeholder(name: str) -> bool:
    return bool(_PLACEHOLDER.match(name))


# Group phrases are written the one way training writes them ("all NFZs" -> "all no-fly zones").
GROUP_PHRASE = {"no_fly": "no-fly zones", "obstacle": "obstacles"}


@dataclass(frozen=True)
class Lifted:
    text: str
    regions: dict[str, Grounded]     # placeholder -> the mention it replaced and its region
    phrases: dict[str, str]          # group phrase as the model reads it -> as the operator wrote it


def lift(text: str, world: World, max_words: int = 5) -> Lifted:
    """Replace each single-region mention (longest first, never overlapping) by its kind's placeholder."""
    words = [(m.group().rstrip("."), m.start()) for m in _WORD.finditer(text)]
    found: list[tuple[int, int, Grounded]] = []
    shared: list[tuple[int, int, list[str]]] = []       # a part of several regions' names, where it is said
    for i in range(len(words)):
        lead = bool(LEAD.match(words[i][0] + " "))
        for j in range(min(len(words), i + max_words), i, -1):
            name = " ".join(w for w, _ in words[i:j])
            if lead and j == i + 1:
                continue
            try:
                g = resolve(name, world, suggest=False)
            except AmbiguousRegionError as e:
                shared.append((words[i + lead][1], words[j - 1][1] + len(words[j - 1][0]), e.regions))
                continue
            except InputError:
                continue
            if lead and g.group and grounds(" ".join(w for w, _ in words[i + 1:j]), world):
                continue      # "all the rescue areas": the group phrase is read from the words after
            if _runs_on(text, words, j, j - i - lead, g):
                continue      # "the fish farm cages": a part of "fish pass" that runs on names something else
            if j == i + 1 and VERB_USE.match(text, words[i][1]):
                continue      # "keep away from the mews" in a world with a keep: the verb, not the region
            # "the library": the article stays in the text (also where the world's alias has it, "the pit")
            s, e = words[i + lead][1], words[j - 1][1] + len(words[j - 1][0])
            found.append((s, e, Grounded(text[s:e], g.regions, g.kind, g.group, g.typo_of)))
            break
    # "the east anchor block ...; anchor block inside 80 s": a shared part said after one of its regions
    # was named in full, and no other of them, is that region said again
    for s, e, regions in shared:
        before = {r for s2, e2, g in found if e2 <= s and not g.group for r in g.regions} & set(regions)
        if len(before) == 1 and not any(s2 <= s and e <= e2 for s2, e2, _ in found):
            (r,) = before
            found.append((s, e, Grounded(text[s:e], (r,), world.region(r).kind, False)))
    chosen: list[tuple[int, int, Grounded]] = []
    for s, e, g in sorted(found, key=lambda t: (t[0] - t[1], t[0])):
        if all(e <= s2 or e2 <= s for s2, e2, _ in chosen):
            chosen.append((s, e, g))
    chosen.sort()
    merged: list[tuple[int, int, Grounded]] = []
    for s, e, g in chosen:     # "the obstacle region R_o": two mentions of one region, one placeholder
        if merged and merged[-1][2].regions == g.regions and not text[merged[-1][1]:s].strip():
            s0, _, g0 = merged.pop()
            s, g = s0, Grounded(text[s0:e], g0.regions, g0.kind, False, g0.typo_of or g.typo_of)
        merged.append((s, e, g))
    by_region: dict[str, str] = {}
    regions: dict[str, Grounded] = {}
    out, last = [], 0
    phrases: dict[str, str] = {}
    for k, (s, e, g) in enumerate(merged):
        if s < last:
            continue          # a number of a numbered list below
        numbered = _numbered(text, e, g, world) if g.group else None
        if numbered is not None:
            # "search areas 2 and 3" names two of the kind by number, not the whole kind
            last_, listed = numbered
            out += [text[last:s], _and_list([_placeholder(m, by_region, regions) for m in listed])]
            last = last_
            continue
        if g.group and _apposition(text, merged, k):
            # "the three rescue areas R_s1, R_s2 and R_s3" names them twice: the list says it
            s = _DETERMINERS.search(text[:s]).start()
            out.append(text[last:s])
            last = len(text) - len(text[e:].lstrip(" ,:"))
            continue
        if g.group and g.kind not in GROUP_PHRASE:
            # "all three rescue areas" -> "search_1, search_2 and search_3": a list the model was
            # trained on, and each region of it must then be in the answer; "any of the rescue
            # areas" -> "either search_1, search_2 or search_3"
            choice = _CHOICE.search(text[:s])
            s = choice.start() if choice else _DETERMINERS.search(text[:s]).start()
            names = [_placeholder(Grounded(r, (r,), world.region(r).kind, False), by_region, regions) for r in g.regions]
            out += [text[last:s], _and_list(names, "or" if choice else "and")]
            last = _qualifiers_end(text, e, g)
            continue
        if g.group:
            phrase = GROUP_PHRASE[g.kind]
            phrases.setdefault(phrase, g.mention)
            det = _DETERMINERS.search(text[:s])
            if re.search(r"\b(?:every|each|any)\b", det.group(), re.I):    # "every no-fly zone"
                s, phrase = det.start(), "all " + phrase
            out += [text[last:s], phrase]
            last = e
            continue
        out += [text[last:s], _placeholder(g, by_region, regions)]
        last = e
    out.append(text[last:])
    return Lifted("".join(out), regions, phrases)


def _qualifiers_end(text: str, end: int, g: Grounded) -> int:
    """Where the words that tell a group's regions apart end, when they follow it at once ("both
    snowcat sheds, north and south,": the north and the south snowcat shed), else ``end``."""
    key = set(name_key(singular(g.mention) or g.mention).split())
    own = [[w for w in name_key(r).split() if w not in key] for r in g.regions]
    common = set.intersection(*map(set, own)) if own else set()      # "levee" of north and south levee breach
    own = [[w for w in ws if w not in common] for ws in own]
    if not all(len(w) == 1 for w in own) or len({w[0] for w in own}) != len(own):
        return end
    words = "|".join(re.escape(w[0]) for w in own)
    m = re.match(rf"\s*[,(-]?\s*(?:the\s+)?(?:{words})(?:\s*(?:,|and|&|or)\s*(?:the\s+)?(?:{words}))+\b\)?",
                 text[end:], re.IGNORECASE)
    if m is None or {w.lower() for w in re.findall(r"\w+", m.group())} - {"the", "and", "or"} != {w[0] for w in own}:
        return end
    return end + m.end()


def _and_list(names: list[str], conjunction: str = "and") -> str:
    if len(names) == 1:
        return names[0]
    return ("either " if conjunction == "or" else "") + ", ".join(names[:-1]) + f" {conjunction} " + names[-1]


_CHOICE = re.compile(r"\b(?:any|one|either)(?:\s+of)?(?:\s+the)?(?:\s+(?:two|three|four|\d+))?\s+$", re.I)


# a list of numbers, not a duration or a height ("the rescue areas 60 steps" names no area 60)
_NUMBERS = re.compile(r"\s+(\d+(?:\s*(?:,\s*and|,|and|&)\s*\d+)*)\b(?![\s-]*(?:time[\s-]?)?steps?\b|\s*m\b|\s*m/s)")


def _numbered(text: str, end: int, g: Grounded, world: World) -> tuple[int, list[Grounded]] | None:
    """The regions a group phrase ending at ``end`` names by number ("search areas 2 and 3"), and
    where the numbers end; None without numbers. A number that names no region is an error."""
    m = _NUMBERS.match(text, end)
    one = singular(g.mention)
    if m is None or one is None:
        return None
    listed = []
    for n in re.findall(r"\d+", m.group(1)):
        r = resolve(f"{one} {n}", world, where="instruction")
        if r.group:
            return None
        listed.append(Grounded(f"{one} {n}", r.regions, r.kind, False))
    return m.end(), listed


def _placeholder(g: Grounded, by_region: dict[str, str], regions: dict[str, Grounded]) -> str:
    """The placeholder of the one region ``g`` names (the same one each time the region is named)."""
    region = g.regions[0]
    if region not in by_region:
        ph = f"{TAG[g.kind]}_{len(by_region) + 1}"
        by_region[region] = ph
        regions[ph] = g
    return by_region[region]


_DETERMINERS = re.compile(r"(?:\b(?:the|all|both|these|those|each|every|two|three|four|five|six|\d+)\s+)*$", re.I)


def _apposition(text: str, merged: list[tuple[int, int, Grounded]], k: int) -> bool:
    """A group phrase followed at once by a region of its kind, as in 'the rescue areas R_s1, R_s2'."""
    if k + 1 >= len(merged):
        return False
    _, e, g = merged[k]
    s2, _, nxt = merged[k + 1]
    return not nxt.group and nxt.kind == g.kind and not text[e:s2].strip(" ,:")


# --------------------------------------------------------------------------- training

_ROLE_KINDS = {"avoid": ("no_fly", "no_fly", "obstacle", "restricted"), "home": ("home",),
               "gate": ("authorization",), "restricted": ("restricted",), "corridor": ("corridor",),
               "visit": ("target", "target", "search", "search", "landing", "waypoint", "goal")}


def roles(f: stl.Formula, family: str) -> dict[str, str]:
    """Each atom's role in a mission: avoid, home, gate, restricted (entered after the gate), corridor, visit."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    out: dict[str, str] = {}
    for k in kids:
        if isinstance(k, stl.Always) and isinstance(k.child, stl.Not) and isinstance(k.child.child, stl.Atom):
            out.setdefault(k.child.child.name, "avoid")
        elif isinstance(k, stl.Always) and isinstance(k.child, stl.Atom):
            out.setdefault(k.child.name, "corridor")
        elif isinstance(k, stl.Eventually) and k.a > 0 and isinstance(k.child, stl.Atom):
            out.setdefault(k.child.name, "home")
        elif family == "authorization" and isinstance(k, stl.Until) and isinstance(k.left, stl.Not) \
                and isinstance(k.left.child, stl.Atom) and isinstance(k.right, stl.Atom):
            out.setdefault(k.left.child.name, "restricted")   # an ordered chain has the same shape: family tells
            out.setdefault(k.right.name, "gate")
    for a in stl.atoms(f):
        out.setdefault(a, "visit")
    return out


def lift_pair(sentence: str, f: stl.Formula, family: str, rng: random.Random,
              shuffle: float = 0.2) -> tuple[str, stl.Formula] | None:
    """The pair with its atoms replaced by placeholders (None if an atom is not in the sentence)."""
    rl = roles(f, family)
    names = [a for a in stl.atoms(f) if group_kind(a) is None]
    pats = {a: re.compile(r"(?<![\w-])" + re.escape(a) + r"(?![\w-])") for a in names}
    first = {}
    for a, p in pats.items():
        m = p.search(sentence)
        if m is None:
            return None
        first[a] = m.start()
    mapping: dict[str, str] = {}
    for k, a in enumerate(sorted(names, key=first.get), start=1):
        kinds = _ROLE_KINDS[rl[a]] if rng.random() >= shuffle else tuple(TAG)
        mapping[a] = f"{TAG[rng.choice(kinds)]}_{k}"
    text = sentence
    for a in sorted(names, key=len, reverse=True):
        text = pats[a].sub(mapping[a], text)
    return text, stl.rename_atoms(f, mapping)
