"""Grounding a translated formula in a world: region mentions -> region names, group phrases
("all no-fly zones") -> every region of that kind, and the world's obstacles and no-fly zones
always enforced as G[0,H] ~R even when the instruction forgets them."""
from __future__ import annotations

import re
from dataclasses import dataclass

from skyspec.missions import stl
from skyspec.missions.errors import InputError, UnknownRegionError
from skyspec.missions.world import World, name_key

# Phrases (singular) that name a kind of region.
KIND_WORDS = {
    "no_fly": ["no-fly zone", "no fly zone", "nfz", "no-fly area", "no fly area", "restricted airspace zone",
               "restricted airspace", "no-fly region", "no fly region"],
    "obstacle": ["obstacle", "obstruction"],
    "search": ["search area", "rescue area", "search zone", "rescue zone", "search region", "search and rescue area"],
    "target": ["target"],
    "waypoint": ["waypoint"],
    "landing": ["landing zone", "landing pad", "landing site"],
    "corridor": ["corridor"],
    "home": ["home", "home base", "launch point", "base"],
    "goal": ["goal"],
    "authorization": ["checkpoint", "authorization point"],
    "restricted": ["restricted area", "restricted zone"],
    "geofence": ["geofence"],
}
SAFETY_ENFORCED = ("obstacle", "no_fly")
_EVERY = re.compile(r"^(?:every|each|any)\s+", re.I)
LEAD = re.compile(r"^(?:the|all|all of the|every|each|any|any of the|both|either)\s+", re.I)


def singular(s: str) -> str | None:
    if s.endswith("ies"):
        return s[:-3] + "y"
    if s.endswith("es") and s[:-2].endswith(("s", "x", "ch", "sh")):
        return s[:-2]
    if s.endswith("s") and not s.endswith("ss"):
        return s[:-1]
    return None


def group_kind(mention: str) -> str | None:
    """The kind a plural kind phrase names ("all no-fly zones" -> no_fly), else None."""
    sing = singular(LEAD.sub("", mention))
    return _kind_of(sing) if sing else None


def _kind_of(phrase: str) -> str | None:
    k = name_key(phrase)
    for kind, words in KIND_WORDS.items():
        if k in {name_key(w) for w in words}:
            return kind
    return None


@dataclass(frozen=True)
class Grounded:
    mention: str
    regions: tuple[str, ...]
    kind: str
    group: bool
    typo_of: str | None = None     # the name or alias a one-letter slip or a part of a name was read as


class AmbiguousRegionError(InputError):
    """A part of a name that several regions share ('the tower' with a north and a south tower):
    the station asks which one rather than guess."""

    def __init__(self, mention: str, regions: list[str], where: str | None = None):
        self.mention, self.regions = mention, regions
        super().__init__(f"{mention!r} could be any of {', '.join(regions)}", where=where,
                         expected="one of them by its name")


MIN_TYPO_LEN = 5   # shorter names are too close to ordinary words ("base" / "case") to correct


def one_slip(a: str, b: str) -> bool:
    """``a`` and ``b`` differ by one letter inserted, deleted, replaced or two letters swapped;
    never a digit (area 1 / area 2 are two regions, not a slip)."""
    if a == b or abs(len(a) - len(b)) > 1 or min(len(a), len(b)) < MIN_TYPO_LEN:
        return False
    i = 0
    while i < min(len(a), len(b)) and a[i] == b[i]:
        i += 1
    ra, rb = a[i:], b[i:]
    if len(a) == len(b):
        if ra[1:] == rb[1:]:
            changed = ra[:1] + rb[:1]
        elif len(ra) >= 2 and ra[0] == rb[1] and ra[1] == rb[0] and ra[2:] == rb[2:]:
            changed = ra[:2]
        else:
            return False
    else:
        long, short = (ra, rb) if len(a) > len(b) else (rb, ra)
        changed = long[:1] if long[1:] == short else None
        # a plural 's' is no slip: "areas 2 and 3" is a group phrase, not a misspelt "area 2"
        if changed == "s" and (len(long) == 1 or not long[1].isalpha()):
            return False
    return changed is not None and not any(c.isdigit() for c in changed)


def _slip(mention: str, world: World):
    """The one region whose name or an alias is one slip away from ``mention`` (None if none or several)."""
    key = name_key(mention)
    hits = {}
    for r in world.regions:
        for n in (r.name, *r.aliases):
            if one_slip(key, name_key(n)):
                hits.setdefault(r.name, (r, n))
    return next(iter(hits.values())) if len(hits) == 1 else None


# Words that tell regions apart or say what sort of place they are, but name none on their own.
_QUALIFIERS = {"north", "south", "east", "west", "northern", "southern", "eastern", "western", "upper", "lower",
               "left", "right", "main", "old", "new", "big", "small", "outer", "inner", "central", "centre", "center",
               "first", "second", "third", "near", "far", "front", "back", "rear", "top", "bottom", "area", "zone",
               "region", "point", "site", "spot", "the", "of", "and", "no", "fly"}


def _partial(bare: str, world: World, article: bool) -> list[tuple]:
    """(region, its name or alias) for each region whose name or an alias begins or ends with the
    words of ``bare`` ('memorial' for war memorial, 'the library' for library roof terrace), or keeps
    its first and last ('south breach' for south levee breach). Without an article, a word the mission
    phrasings use ('pad', 'deck') is not taken for a part of a name on its own ('drop zone' is one);
    nor, with or without, a word of the world's own name."""
    words = name_key(bare).split()
    if not any(len(w) >= 3 and not w.isdigit() and w not in _QUALIFIERS for w in words):
        return []
    if not article and len(words) == 1:
        from .coverage import phrasing_word  # (coverage reads the generator's phrasings, which need grounding)
        if phrasing_word(words[0]):
            return []
    if len(words) == 1 and words[0] in name_key(world.name).split():
        return []      # "down the yard" in the rail yard is the site, not its yard office
    hits: dict[str, tuple] = {}
    for r in world.regions:
        for n in (r.name, *r.aliases):
            nw = name_key(n).split()
            if len(nw) > len(words) and (nw[-len(words):] == words or nw[:len(words)] == words
                                         or _skips_middle(words, nw)):
                hits.setdefault(r.name, (r, n))
    return list(hits.values())


_CHOOSE = re.compile(r"^(?:either|one\s+of\s+the)\s+", re.I)


def _acronym(bare: str, world: World) -> tuple | None:
    """(region, its name or alias) of the one region whose name's words begin with the letters of
    ``bare`` ('ICP' for incident command post, written in capitals), else None."""
    hits = {r.name: (r, n) for r in world.regions for n in (r.name, *r.aliases)
            if len(name_key(n).split()) == len(bare) and "".join(w[0] for w in name_key(n).split()) == bare.lower()}
    return next(iter(hits.values())) if len(hits) == 1 else None


_PLACE_NOUNS = {"area", "zone", "region", "sector"}


def _same_word(a: str, b: str) -> bool:
    """Words that name the same thing in a region's name: equal, the generic place nouns, or one the
    first letters of the other ('fish' for fishing, 'evac' for evacuation)."""
    short, long = sorted((a, b), key=len)
    return a == b or {a, b} <= _PLACE_NOUNS or (len(short) >= 4 and long.startswith(short) and not short.isdigit()
                                                and long[len(short):] not in ("s", "es"))   # a plural is a group


def _variant(bare: str, world: World) -> tuple | None:
    """(region, its name or alias) of the one region whose name or an alias says ``bare`` word for word
    in other forms of the same words, one of them at least as written; else None."""
    words = name_key(bare).split()
    if len(words) < 2:
        return None
    hits = {r.name: (r, n) for r in world.regions for n in (r.name, *r.aliases)
            if len(nw := name_key(n).split()) == len(words) and all(map(_same_word, words, nw))
            and any(w == v and w not in _QUALIFIERS for w, v in zip(words, nw))}
    return next(iter(hits.values())) if len(hits) == 1 else None


def _skips_middle(words: list[str], name: list[str]) -> bool:
    """'south breach' for south levee breach: the name's first and last words, with some between left out."""
    if len(words) < 2 or words[0] != name[0] or words[-1] != name[-1]:
        return False
    rest = iter(name[1:-1])
    return all(w in rest for w in words[1:-1])


def resolve(mention: str, world: World, where: str | None = None, suggest: bool = True) -> Grounded:
    """One mention -> its region(s): names and aliases (case, '_'/'-'/' '), plurals, group phrases.
    ``suggest``: an unknown mention's error lists close matches (slow; lifting tries every word run)."""
    tries = [mention, LEAD.sub("", mention)]
    for m in tries:
        r = world.find(m)
        if r is not None:
            return Grounded(mention, (r.name,), r.kind, False)
    bare = tries[-1]
    sing = singular(bare)
    for phrase, plural in ((sing, True), (bare, False)):
        if phrase is None:
            continue
        kind = _kind_of(phrase)
        if kind is not None:
            members = [r.name for r in world.of_kind(kind)]
            if not members:
                raise InputError(f"the instruction mentions {mention!r} but world {world.name!r} has no region "
                                 f"of kind {kind}", where=where, expected="regions the world defines")
            every = bool(_EVERY.match(mention))     # "every no-fly zone" is all of them
            if not plural and not every and len(members) > 1:
                raise InputError(f"{mention!r} is ambiguous in world {world.name!r}: {', '.join(members)}",
                                 where=where, expected="one region name")
            return Grounded(mention, tuple(members), kind, plural or every)
    r = world.find(sing) if sing is not None else None
    if r is not None:
        return Grounded(mention, (r.name,), r.kind, False)
    for words in KIND_WORDS.values():     # "target T2", "no-fly zone NFZ3": a kind word before the name
        for w in words:
            if name_key(bare).startswith(name_key(w) + " "):
                r = world.find(" ".join(bare.split()[len(w.split()):]))
                if r is not None:
                    return Grounded(mention, (r.name,), r.kind, False)
    near = _slip(bare, world)
    if near is not None:
        return Grounded(mention, (near[0].name,), near[0].kind, False, typo_of=near[1])
    article = bare != mention
    part = _partial(bare, world, article)
    if len(part) == 1:
        return Grounded(mention, (part[0][0].name,), part[0][0].kind, False, typo_of=part[0][1])
    if part and _CHOOSE.match(mention) and len({r.kind for r, _ in part}) == 1:
        # "either lookout tower" with a north and a south one: the operator offers the choice
        return Grounded(mention, tuple(r.name for r, _ in part), part[0][0].kind, True)
    if part:
        raise AmbiguousRegionError(mention, [r.name for r, _ in part], where=where)
    acronym = _acronym(bare, world) if bare.isalpha() and bare.isupper() and 2 <= len(bare) <= 5 else None
    if acronym is not None:     # "the ICP" for incident_command_post
        return Grounded(mention, (acronym[0].name,), acronym[0].kind, False, typo_of=acronym[1])
    variant = _variant(bare, world)
    if variant is not None:     # "the fish quay" for fishing quay, "bonded area" for bonded zone
        return Grounded(mention, (variant[0].name,), variant[0].kind, False, typo_of=variant[1])
    part = _partial(sing, world, article) if sing else []
    if part:      # "both car parks": the regions whose names end so
        return Grounded(mention, tuple(r.name for r, _ in part), part[0][0].kind, len(part) > 1,
                        typo_of=part[0][1] if len(part) == 1 else None)
    if not suggest:
        raise UnknownRegionError(mention, [], where=where)
    world.region(bare, where=where)  # raises UnknownRegionError with close matches
    raise AssertionError("unreachable")


def grounds(mention: str, world: World) -> bool:
    """Whether ``mention`` resolves to a region or a group of the world."""
    try:
        resolve(mention, world, suggest=False)
        return True
    except InputError:
        return False


def ground(f: stl.Formula, world: World, known: dict[str, Grounded] | None = None
           ) -> tuple[stl.Formula, dict[str, Grounded], list[str]]:
    """(grounded formula, mention -> grounding, added safety conjuncts in dataset notation);
    ``known`` holds atoms already grounded (the placeholders of a lifted instruction)."""
    known = known or {}
    found = {a: known[a] if a in known else resolve(a, world, where=f"instruction: {a!r}") for a in stl.atoms(f)}
    kids = list(f.children) if isinstance(f, stl.And) else [f]
    out: list[stl.Formula] = []
    for k in kids:
        expanded = [k]
        for a in stl.atoms(k):
            g = found[a]
            expanded = [stl.rename_atoms(e, {a: r}) for e in expanded for r in g.regions]
        out.extend(e for e in expanded if e not in out)   # 'R_s1 and all rescue areas': A & A is A
    grounded = out[0] if len(out) == 1 else stl.And(tuple(out))
    h = max(stl.horizon(grounded), 1)
    added = []
    for r in world.of_kind(*SAFETY_ENFORCED):
        if not any(_avoids(k, r.name, h) for k in out):
            g = stl.Always(0, h, stl.Not(stl.Atom(r.name)))
            # an avoidance over part of [0, H] is implied by the enforced one: keep only the stronger
            out = [k for k in out if not _avoids_within(k, r.name, h)] + [g]
            added.append(stl.to_dataset(g))
    grounded = out[0] if len(out) == 1 else stl.And(tuple(out))
    return grounded, found, added


def _avoids_within(k: stl.Formula, name: str, h: int) -> bool:
    return (isinstance(k, stl.Always) and 0 <= k.a and k.b <= h and isinstance(k.child, stl.Not)
            and k.child.child == stl.Atom(name))


def _avoids(k: stl.Formula, name: str, h: int) -> bool:
    return (isinstance(k, stl.Always) and k.a == 0 and k.b >= h and isinstance(k.child, stl.Not)
            and k.child.child == stl.Atom(name))


def _required(f: stl.Formula) -> list[tuple[str, int, int]]:
    """(region, earliest, latest): regions ``f`` needs the vehicle in at some time in that window."""
    if isinstance(f, stl.Atom):
        return [(f.name, 0, 0)]
    if isinstance(f, stl.And):
        return [r for c in f.children for r in _required(c)]
    if isinstance(f, (stl.Eventually, stl.Until)):
        child = f.child if isinstance(f, stl.Eventually) else f.right
        return [(n, lo + f.a, hi + f.b) for n, lo, hi in _required(child)]
    if isinstance(f, stl.Always):
        return [(n, lo + f.a, hi + f.a) for n, lo, hi in _required(f.child)]
    return []


def contradictions(f: stl.Formula) -> list[str]:
    """Top-level requirements that cannot hold together: a region to be reached (or held, or
    visited in a sequence) only at times a top-level avoidance of it covers, stay in and avoid
    one region at a common time, altitude/speed bounds with an empty range."""
    kids = f.children if isinstance(f, stl.And) else (f,)
    stay: dict[str, list[tuple[int, int]]] = {}
    avoid: dict[str, list[tuple[int, int]]] = {}
    lo: dict[str, float] = {}
    hi: dict[str, float] = {}
    for k in kids:
        if isinstance(k, stl.Always) and isinstance(k.child, stl.Atom):
            stay.setdefault(k.child.name, []).append((k.a, k.b))
        if isinstance(k, stl.Always) and isinstance(k.child, stl.Not) and isinstance(k.child.child, stl.Atom):
            avoid.setdefault(k.child.child.name, []).append((k.a, k.b))
        if isinstance(k, stl.Always) and isinstance(k.child, stl.Linear) and len(k.child.terms) == 1:
            (var, c), p = k.child.terms[0], k.child
            bound = p.rhs / c
            if (p.op == ">=") == (c > 0):
                lo[var] = max(lo.get(var, -1e18), bound)
            else:
                hi[var] = min(hi.get(var, 1e18), bound)
    out = []
    reached = [r for k in kids if not isinstance(k, stl.Always) for r in _required(k)]
    for name in dict.fromkeys(n for n, _, _ in reached):
        if any(a2 <= a and b <= b2 for n, a, b in reached if n == name for a2, b2 in avoid.get(name, [])):
            out.append(f"{name!r} must be reached and avoided over the same time")
    for name, windows in stay.items():
        if any(a <= b2 and a2 <= b for a, b in windows for a2, b2 in avoid.get(name, [])):
            out.append(f"{name!r} must be stayed in and avoided at the same time")
    for var in lo:
        if var in hi and lo[var] > hi[var]:
            out.append(f"{var} must be at least {lo[var]:g} and at most {hi[var]:g}")
    return out


_WORDS = re.compile(r"[\w][\w\-'./#]*")


def ambiguous(text: str, world: World, max_words: int = 5) -> AmbiguousRegionError | None:
    """The first run of words of ``text`` that several regions' names share ('the tower', but not
    inside 'the north tower'), else None."""
    words = [(m.group().rstrip("./"), m.start()) for m in _WORDS.finditer(text)]
    named = mentions(text, world, max_words)
    for i in range(len(words)):
        for j in range(i + 1, min(len(words), i + max_words) + 1):
            s, e = words[i][1], words[j - 1][1] + len(words[j - 1][0])
            try:
                resolve(" ".join(w for w, _ in words[i:j]), world, where="instruction", suggest=False)
            except AmbiguousRegionError as err:
                if not any(s2 <= s and e <= e2 for s2, e2 in named.values()):
                    return err
            except InputError:
                pass
    return None


# A one-word name that is also a verb of the mission language, used as that verb.
VERB_USE = re.compile(r"(?:keep|hold|stay|stand|hover|climb|return|watch)\s+(?:well\s+)?(?:away|clear|out|off|to|inside|"
                       r"within|below|above|under|over|in|on|at|low|high|slow|back|an\s+eye|it|your|the\s+speed|"
                       r"the\s+height|the\s+altitude|altitude|height|speed|there|position|steady)\b", re.IGNORECASE)


def mentions(text: str, world: World, max_words: int = 5) -> dict[str, tuple[int, int]]:
    """Every run of words of ``text`` that grounds in ``world`` -> its character span."""
    words = [(m.group().rstrip("./"), m.start()) for m in _WORDS.finditer(text)]
    out: dict[str, tuple[int, int]] = {}
    for i in range(len(words)):
        for j in range(i + 1, min(len(words), i + max_words) + 1):
            name = " ".join(w for w, _ in words[i:j])
            if j == i + 1 and VERB_USE.match(text, words[i][1]):
                continue
            try:
                resolve(name, world, suggest=False)
            except InputError:
                continue
            out.setdefault(name, (words[i][1], words[j - 1][1] + len(words[j - 1][0])))
    return out


# "the south snowcat shed, after that the north one": a qualifier in place of a word of a region
# named before. Words that pick by order or by position say nothing of the name: left alone.
_ONE = re.compile(r"\bthe\s+(?P<q>[A-Za-z]+)\s+one\b", re.IGNORECASE)
_NOT_A_NAME_WORD = {"same", "next", "last", "first", "second", "third", "final", "right", "wrong", "closest",
                    "nearest", "farthest", "furthest", "near", "far", "big", "bigger", "small", "smaller", "new", "old"}


def the_qualified_ones(text: str, world: World) -> tuple[str, list[str]]:
    """Say "the north one" as the region it names: the one region whose name is a region named
    before with that word in place of its first or last word ("the other one": any word there).
    Several such regions, or none: left as said (the grounding then asks about it)."""
    notes: list[str] = []
    for m in reversed(list(_ONE.finditer(text))):
        q = m.group("q")
        if q.lower() in _NOT_A_NAME_WORD:
            continue
        named: set[str] = set()
        for name, (s, e) in mentions(text[:m.start()], world).items():
            g = resolve(name, world, suggest=False)
            if len(g.regions) != 1:
                continue
            r = world.region(g.regions[0])
            for n in (r.name, *r.aliases):
                words = n.replace("_", " ").split()
                if len(words) < 2:
                    continue
                if q.lower() == "other":
                    alts = [" ".join(o.name.replace("_", " ").split()) for o in world.regions if o.name != r.name
                            and _one_word_apart(words, o.name.replace("_", " ").split())]
                else:
                    alts = [" ".join([q, *words[1:]]), " ".join([*words[:-1], q])]
                for alt in alts:
                    try:
                        other = resolve(alt, world, suggest=False)
                    except InputError:
                        continue
                    if len(other.regions) == 1 and other.regions != g.regions:
                        named.add(alt)
        regions = {resolve(a, world, suggest=False).regions for a in named}
        if len(regions) == 1:
            alt = min(named, key=len)
            text = text[:m.start("q")] + alt + text[m.end():]
            notes.append(f"read {m.group()!r} as 'the {alt}'")
    return text, notes


def _one_word_apart(a: list[str], b: list[str]) -> bool:
    """Same name but for its first or its last word ("south snowcat shed", "north snowcat shed")."""
    return len(a) == len(b) and (a[1:] == b[1:] or a[:-1] == b[:-1]) and a != b


# "berths 3 and 7", "berth, 3 or 7", "pier 1, 2 and 4": one name said once for a list of numbered regions.
_NUMBER_LIST = re.compile(r"(?P<nums>\d+(?:\s*,\s*\d+)*\s*,?\s+(?:and|or|&)\s+\d+)\b(?![\s-]*(?:time[\s-]?)?steps?\b|\s*m\b|\s*m/s)")


def numbered_lists(text: str, world: World) -> tuple[str, list[str]]:
    """Say the name at each number of the list when every number with it names a region of its own
    ("berths 3 and 7": "berth 3 and berth 7"); any other list is left as said."""
    notes: list[str] = []
    for m in reversed(list(_NUMBER_LIST.finditer(text))):
        before = text[:m.start()]
        words = list(re.finditer(r"[A-Za-z][\w'-]*", before))
        for k in (1, 2, 3):      # the fewest words that name every one (not 'either berth')
            if len(words) < k or re.search(r"[^\s,]", before[words[-1].end():]):
                continue
            noun_words = [w.group() for w in words[-k:]]
            noun_words[-1] = singular(noun_words[-1]) or noun_words[-1]
            noun = " ".join(noun_words)
            nums = re.findall(r"\d+", m.group("nums"))
            try:
                found = [resolve(f"{noun} {n}", world, suggest=False) for n in nums]
            except InputError:
                continue
            if all(len(g.regions) == 1 for g in found) and len({g.regions for g in found}) == len(found):
                said = re.sub(r"\d+", lambda d: f"{noun} {d.group()}", m.group("nums"))
                start = words[-k].start()
                notes.append(f"read {text[start:m.end()]!r} as {said!r}")
                text = text[:start] + said + text[m.end():]
                break
    return text, notes


# "the north, south and east fences", "both the north and south towers": words said once for a list of regions
_WORD_LIST = re.compile(r"(?P<words>[A-Za-z][\w'-]*(?:\s*,\s*[A-Za-z][\w'-]*)*\s*,?\s+(?:and|or|&)\s+[A-Za-z][\w'-]*)\s+"
                        r"(?P<noun>[A-Za-z][\w'-]*s)\b")


def shared_nouns(text: str, world: World) -> tuple[str, list[str]]:
    """Say the noun at each word of the list when every word with it names a region of its own, and the
    word alone names none ("the north, south and east fences": "the north fence, the south fence and the
    east fence"); any other list is left as said."""
    notes: list[str] = []
    for m in reversed(list(_WORD_LIST.finditer(text))):
        noun = singular(m.group("noun"))
        words = re.findall(r"[A-Za-z][\w'-]*", re.sub(r"\b(?:and|or)\b", " ", m.group("words")))
        if noun is None or len(words) < 2:
            continue
        try:
            found = [resolve(f"{w} {noun}", world, suggest=False) for w in words]
        except InputError:
            continue
        if all(not grounds(w, world) for w in words) and all(len(g.regions) == 1 and not g.typo_of for g in found) and len({g.regions for g in found}) == len(found):
            said = re.sub(r"[A-Za-z][\w'-]*", lambda w: w.group() if w.group() in ("and", "or") else f"{w.group()} {noun}",
                          m.group("words"))
            notes.append(f"read {m.group()!r} as {said!r}")
            text = text[:m.start()] + said + text[m.end():]
    return text, notes
