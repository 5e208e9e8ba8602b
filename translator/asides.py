"""What an instruction says beside the mission the model reads, settled before the model sees it: a region
said to be skipped ("skip area 2 this time;") is cut out with its clause, so that no reading visits it or
keeps out of it; leave to enter a no-fly zone or an obstacle ("you may cross no-fly zone 2") and a condition
the station cannot check in flight ("unless it is blocked") are refused with the words that say them. A
mission that serves the wrong goal is worse than a question back, so anything here that is not clean is
refused rather than guessed."""
from __future__ import annotations

import re
from dataclasses import replace

from skyspec.missions.errors import InputError

from . import lexicon
from .grounding import SAFETY_ENFORCED
from .lifting import Lifted

# Words that leave a region out of this mission: neither a visit nor a keep-out ("skip area 2"). These lists
# are the station's alone, not the lexicon's: the generator never says them, and coverage.left_over (whose
# phrasing words are the lexicon's) still reports a skip said some other way as words left over.
SKIP_VERBS = ["skip {a}", "don't bother with {a}", "do not bother with {a}", "don't worry about {a}",
              "do not worry about {a}", "leave {a} out", "leave out {a}", "leave {a} for now", "leave {a} for later",
              "forget {a}", "forget about {a}", "ignore {a}", "no need to visit {a}",
              "no need to check {a}", "no need to go to {a}", "no need to search {a}", "no need to cover {a}",
              "no need for {a}"]
SKIP_STATEMENTS = ["{a} can wait", "{a} is not needed", "{a} isn't needed", "{a} is not required", "{a} isn't required",
                   "{a} is already done", "{a} is done already", "{a} has been searched", "{a} is already searched",
                   "{a} was searched already", "{a} is already cleared", "{a} has been cleared"]
skips = lexicon.Recogniser(SKIP_VERBS + SKIP_STATEMENTS, "a", lists=True)
# Leave to enter a region ("you may cross no-fly zone 2"): never given for a no-fly zone or an obstacle.
ALLOWS_IN = ["you may cross {a}", "you can cross {a}", "you may enter {a}", "you can enter {a}", "you may fly over {a}",
             "you can fly over {a}", "you may fly through {a}", "you can fly through {a}", "you may overfly {a}",
             "you can overfly {a}", "ok to cross {a}", "okay to cross {a}", "fine to cross {a}", "free to cross {a}",
             "ok to fly over {a}", "okay to fly over {a}", "ok to enter {a}", "okay to enter {a}", "{a} is open",
             "{a} is fine to cross", "{a} is ok to cross", "{a} is okay to cross", "{a} is not active",
             "{a} isn't active", "{a} is inactive", "{a} is lifted", "ignore the restriction on {a}"]
allows_in = lexicon.Recogniser(ALLOWS_IN, "a", lists=True)
# A condition the station cannot check in flight ("unless it is blocked", "if the weather holds", "in case
# the wind picks up"); 'or if' offers a choice ("A within 70 s, or if you can't, B within 50"), which is read.
CONDITION = re.compile(r"(?<![\w-])(?<!\bor\s)(?<!\bor,\s)(?P<w>unless|in\s+case|depending\s+on|if)\b(?P<rest>[^,.;:!?]*)",
                       re.IGNORECASE)
# A count of visits ("lot B twice", "3 times round the field"): no reading the station checks says how often.
REPEATS = re.compile(r"\b(?:twice|thrice|(?:two|three|four|five|\d+)\s+times\b(?!\s+(?:as|faster|slower|more|less|higher|"
                     r"lower|the))|repeatedly|again\s+and\s+again|over\s+and\s+over)\b", re.IGNORECASE)
# "hangar 1 before hangar 2 and hangar 2 before hangar 1"
_BEFORE = re.compile(r"\b(?P<a>[a-z]+_\d+)\s+(?:before|ahead\s+of|prior\s+to)\s+(?:the\s+)?(?P<b>[a-z]+_\d+)\b", re.IGNORECASE)
# "swing by the jetty at some point": a visit with no time, which no reading may give one
# ('eventually' and 'sometime' are not among them: "within 110 s ..., eventually reach B" gives B that time)
_NO_TIME = re.compile(r"\b(?:at\s+some\s+point|whenever\s+you\s+"
                      r"(?:can|like|want|get\s+(?:a|the)\s+chance)|in\s+your\s+own\s+time|when\s+you\s+get\s+(?:a|the)\s+"
                      r"chance|no\s+time\s+limit)\b", re.IGNORECASE)
_STEP_TIME = re.compile(r"\b\d+\s+steps?\b")

_PLACEHOLDER = re.compile(r"\b[a-z]+_\d+\b")
# "don't skip area 2", "never forget about area 2": the opposite of a skip
_NEGATED = re.compile(r"(?:\b(?:don't|dont|do\s+not|never|not|mustn't|must\s+not|shouldn't|without)\s+(?:\w+\s+)?)$",
                      re.IGNORECASE)
# what a skip's clause may say beside it: nothing of times, order or other regions
_MORE_THAN_A_SKIP = re.compile(r"\d|\b(?:until|till|after|before|then|first|last|later|end|while|when|unless|if|but)\b",
                               re.IGNORECASE)
_CLAUSE_END = re.compile(r"[,.;:!?]|\s(?:and|but)\s|$")
_CLAUSE_START = re.compile(r".*(?:[,.;:!?]|\s(?:and|but)\s|^)\s*", re.DOTALL)
_DANGLING = re.compile(r"[\s,;:]*(?:\b(?:and|but)\b)?[\s,;:]*$", re.IGNORECASE)
# A condition that names a place of the world ("unless you have checked in at gate_1") is an order, read as one;
# without a world no place is lifted, and only a condition on one of these is refused.
_NO_WORLD_CONDITION = re.compile(r"\s*(?:it|it's|there|the\s+weather|weather|visibility|the\s+wind|wind|battery|"
                                 r"the\s+battery|time|possible|needed|necessary|required|safe|you\s+can)\b", re.IGNORECASE)


def _said(text: str, lifted: Lifted) -> str:
    for ph, g in lifted.regions.items():
        text = re.sub(rf"\b{ph}\b", g.mention, text)
    return text.strip()


def set_aside(text: str, lifted: Lifted, with_world: bool) -> tuple[str, Lifted, list[str]]:
    """The lifted instruction without its skipped regions' clauses, the lifting without those regions, and
    a note for each; raises InputError for an uncheckable condition, a count of visits, a visit with no time,
    a check-in at no region, two orders of the same visits, or leave to enter a safety zone."""
    for m in CONDITION.finditer(text):
        rest = m.group("rest")
        if _PLACEHOLDER.search(rest) or not with_world and not _NO_WORLD_CONDITION.match(rest):
            continue
        raise InputError(f"the mission depends on a condition the station cannot check in flight "
                         f"({_said(m.group(), lifted)!r})", where="instruction",
                         expected="the mission as it is to be flown (a choice of places: 'A by 60 s, or B by 90 s')")
    if (m := REPEATS.search(text)) is not None:
        raise InputError(f"the instruction counts the visits ({m.group()!r}), which the translator does not read",
                         where="instruction", expected="each visit said apart, with a time of its own")
    for m in _NO_TIME.finditer(text):
        clause = re.split(r"[,.;!?]|\bthen\b", text[:m.start()])[-1] + re.split(r"[,.;!?]|\bthen\b", text[m.start():])[0]
        if not _STEP_TIME.search(clause):
            raise InputError(f"the instruction gives a visit no time ({m.group()!r}): the translator does not make "
                             "one up", where="instruction", expected="a deadline for every visit, e.g. 'within 90 s'")
    for m in lexicon.CHECK_IN_AT.finditer(text):
        if with_world and not _PLACEHOLDER.match(text, m.end()):
            word = re.match(r"[\w'-]+", text[m.end():]).group()
            raise InputError(f"{word!r}, where the instruction says to check in, names no region of the world",
                             where="instruction", expected="the check-in point by its name or alias in the world")
    pairs = {(m.group("a"), m.group("b")) for m in _BEFORE.finditer(text)}
    if (both := next(((a, b) for a, b in sorted(pairs) if (b, a) in pairs), None)) is not None:
        a, b = (lifted.regions[p].mention if p in lifted.regions else p for p in both)
        raise InputError(f"contradictory instruction: {a!r} before {b!r} and {b!r} before {a!r}", where="instruction",
                         expected="one order of the visits")
    for s, _, ph in allows_in.spans(text):
        g = lifted.regions.get(ph)
        if g is not None and g.kind in SAFETY_ENFORCED:
            raise InputError(f"the instruction gives leave to enter {g.mention!r}, a {g.kind.replace('_', '-')} "
                             "zone of the world: the station never plans into one", where="instruction",
                             expected=f"the mission without entering {g.mention!r} (or a world where it is open)")
    notes: list[str] = []
    skipped: set[str] = set()
    for s, e, _ in sorted(skips.spans(text), reverse=True):
        more = skips.lists.match(text, e)          # "skip area 2 and area 3"
        e = more.end() if more else e
        listed = set(_PLACEHOLDER.findall(text, s, e))
        if (neg := _NEGATED.search(text, 0, s)) is not None:
            if _PLACEHOLDER.match(text, s):
                continue      # "area 2 can't wait" is no skip phrase; left to the model
            # "don't forget about area 2", "don't skip area 2": a visit said the other way round
            first = _PLACEHOLDER.search(text, s, e)
            notes.append(f"read {_said(text[neg.start():first.start()], lifted)!r} as a visit")
            text = text[:neg.start()] + "visit " + text[first.start():]
            continue
        start = _CLAUSE_START.match(text, 0, s).end()
        end = _CLAUSE_END.search(text, e)
        clause, left, right = text[start:end.start()], text[:start], text[end.end():]
        if set(_PLACEHOLDER.findall(clause)) - listed or _MORE_THAN_A_SKIP.search(text[start:s] + text[e:end.start()]) \
                or any(re.search(rf"\b{n}\b", left + " " + right) for n in listed):
            raise InputError(f"the instruction says to skip {_said(text[s:e], lifted)!r} in a clause that says more "
                             f"({_said(clause, lifted)!r}), or names it again", where="instruction",
                             expected="the places to fly, and the ones to skip said in a clause of their own")
        if not right.strip():
            left = _DANGLING.sub("", left)
        text = (left.rstrip() + " " + right.lstrip()).strip()
        skipped |= listed
        notes += [f"left {lifted.regions[n].mention!r} out of the mission, as said ({_said(clause, lifted)!r})"
                  for n in sorted(listed) if n in lifted.regions]
    if not skipped:
        return text, lifted, notes
    return text, replace(lifted, text=text, regions={ph: g for ph, g in lifted.regions.items() if ph not in skipped}), \
        notes
