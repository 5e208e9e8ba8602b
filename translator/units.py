"""Durations in the operator's words -> integer steps of the world's dt, before the model
sees the sentence, so that the model reasons over steps only. Each conversion is recorded
for the reasoning trace."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from skyspec.missions import stl
from skyspec.missions.errors import InputError

from . import lexicon

_WORDS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
          "eight": 8, "nine": 9, "ten": 10, "fifteen": 15, "twenty": 20, "thirty": 30, "forty": 40,
          "fifty": 50, "sixty": 60, "ninety": 90, "half a": 0.5, "half an": 0.5}
_SCALE = {"s": 1, "sec": 1, "secs": 1, "second": 1, "seconds": 1,
          "min": 60, "mins": 60, "minute": 60, "minutes": 60, "h": 3600, "hr": 3600, "hour": 3600, "hours": 3600}
_UNIT = r"(?P<u>" + "|".join(sorted(_SCALE, key=len, reverse=True)) + ")"
# A number word needs a space and a unit word: "as" and "an h" are not durations, "a minute" is.
_UNIT_WORDS = "|".join(sorted((u for u in _SCALE if len(u) > 1), key=len, reverse=True))
_WORD_UNIT = r"(?P<wu>" + _UNIT_WORDS + ")"
_QTY = (r"(?:(?P<q>\d+(?:\.\d+)?)[\s-]?" + _UNIT + "|(?P<w>" +
        "|".join(sorted(map(re.escape, _WORDS), key=len, reverse=True)) + r")[\s-]+(?:(?:full|whole|good|solid)\s+)?"
        + _WORD_UNIT + ")")
# "a minute and a half", "two and a half minutes", "a minute and a quarter": the whole count plus the part.
_COUNT = r"\d+|" + "|".join(sorted((re.escape(w) for w, v in _WORDS.items() if v >= 1), key=len, reverse=True))
_PARTS = {"a half": 0.5, "a quarter": 0.25, "three quarters": 0.75, "3 quarters": 0.75}
_PART = "(?P<{}>" + "|".join(p.replace(" ", r"\s+") for p in _PARTS) + ")"
_HALF = (r"(?:(?P<hn>" + _COUNT + r")\s+and\s+" + _PART.format("hp") + r"\s+(?P<hu>" + _UNIT_WORDS + r")|(?P<hn2>"
         + _COUNT + r")\s+(?P<hu2>" + _UNIT_WORDS + r")\s+and\s+" + _PART.format("hp2") + ")")
# A clock time in minutes ("by minute 8", "between minute 6 and minute 9"): that many minutes from the start.
_CLOCK = r"minute\s+(?P<cn>\d+(?:\.\d+)?)(?![\s-]*(?:s|secs?|seconds?|mins?|minutes?|h|hrs?|hours?)\b)"
# "1 minute 30 seconds", "one minute thirty" (a bare count only at the end of a clause): one duration.
_COMPOUND = (r"(?P<mn>" + _COUNT + r")[\s-]+(?:mins?|minutes?)\s+(?:and\s+)?(?P<sn>\d+)"
             r"(?:[\s-]*(?:s|secs?|seconds?)\b|(?=\s*(?:[,.;:!?)]|$)))")
# "1m30", "2m15s": minutes and seconds written short (never metres: no length is written so)
_COMPACT = r"(?P<km>\d+)m(?P<ks>[0-5]?\d)(?:s|secs?)?"
_RE = re.compile(r"(?<![\w.])(?:" + _COMPOUND + "|" + _COMPACT + "|" + _HALF + "|" + _QTY + "|" + _CLOCK + r")(?![\w/])",
                 re.IGNORECASE)
# A number the operator wrote, not a digit of a name ("R_s1", "T2", "goal_2"); "10m" and "area 2" count.
NUMBER = re.compile(r"(?<![A-Za-z_])\d+")
_STEP_WORDS = r"(?:time[\s-]?)?steps?"
_STEPS = re.compile(r"(?<![\w.])(?P<q>\d+)[\s-]?" + _STEP_WORDS + r"\b", re.IGNORECASE)

# Heights and speeds in other units, or with decimals, are written as whole metres and m/s, the only
# constants the grammar has. Rounded down: a ceiling or a speed limit only tightens; a floor is
# rounded up again once the reading shows it is a floor (`conservative`).
_TO_SI = {"ft": 0.3048, "feet": 0.3048, "foot": 0.3048, "m": 1.0, "meters": 1.0, "metres": 1.0, "meter": 1.0,
          "metre": 1.0}
_TO_MS = {"km/h": 1 / 3.6, "kph": 1 / 3.6, "kmh": 1 / 3.6, "knots": 1852 / 3600, "knot": 1852 / 3600,
          "kts": 1852 / 3600, "kt": 1852 / 3600, "mph": 0.44704, "km per hour": 1 / 3.6, "km an hour": 1 / 3.6, "km/hr": 1 / 3.6, "km/hour": 1 / 3.6, "kmph": 1 / 3.6,
          "kilometres per hour": 1 / 3.6, "kilometers per hour": 1 / 3.6, "kilometres an hour": 1 / 3.6,
          "kilometers an hour": 1 / 3.6, "miles per hour": 0.44704, "miles an hour": 0.44704, "m/s": 1.0, "mps": 1.0, "m/sec": 1.0,
          "meters per second": 1.0, "metres per second": 1.0, "meter per second": 1.0, "metre per second": 1.0,
          "metres a second": 1.0, "meters a second": 1.0, "metre a second": 1.0, "meter a second": 1.0,
          "m a second": 1.0, "m per second": 1.0, "m per sec": 1.0, "metres per sec": 1.0, "meters per sec": 1.0}


def _alternatives(words) -> str:
    return "|".join(sorted(map(re.escape, words), key=len, reverse=True))


# The unit after a number says what it measures: a speed or a height never bounds time, and a
# step count never bounds a speed or a height.
_MEASURE = re.compile(r"(?<![A-Za-z_])(?P<n>\d+)\s*(?:(?P<speed>" + _alternatives(_TO_MS) + r")(?![\w/])|(?P<length>"
                      + _alternatives(_TO_SI) + r")(?![\w/])|(?P<steps>" + _STEP_WORDS + r")\b)?", re.IGNORECASE)


_HOLD = re.compile(r"(?:\bfor(?:\s+(?:a\s+full|a\s+whole|a\s+good|full|a|the|another|at\s+least))?|\bhold\s+of|\bhold)\s+(?P<n>\d+)\s+"
                   + _STEP_WORDS + r"\b", re.IGNORECASE)


def holds(text: str) -> list[int]:
    """The step counts said as how long something lasts ("for 20 steps", "a hold of 20 steps")."""
    return [int(m.group("n")) for m in _HOLD.finditer(text)]


def measures(text: str) -> list[tuple[int, str | None, str]]:
    """Each number the operator wrote, with what its unit measures ('speed', 'length', 'steps' or
    None) and the words that say it."""
    return [(int(m.group("n")), next((k for k in ("speed", "length", "steps") if m.group(k)), None), m.group().strip())
            for m in _MEASURE.finditer(text)]


# Which way a height limit goes, from the words right before its number ("below 20 m", "no lower
# than 30 m", "max altitude 120 m") or right after it ("30 m max", "40 m or above"). A negation
# before the word turns it round ("don't go above 50 m", "without exceeding 40 m").
_CEILING, _FLOOR, _AFTER = lexicon.CEILING_CUES, lexicon.FLOOR_CUES, lexicon.AFTER_CUES
_NEGATION = r"\b(?:no|not|never|without|nor|dont|\w+n't)\b(?:\s+\w+)?\s+"
_FILLER = r"(?:\s+(?:an?|the|of|at|to|altitude|height|alt|agl))*"
_BEFORE_RE = re.compile(r"(?P<neg>" + _NEGATION + r")?\b(?P<cue>" + _alternatives((*_CEILING, *_FLOOR)) + ")"
                        + _FILLER + r"\s+$", re.IGNORECASE)
_AFTER_RE = re.compile(r"^(?:\s+agl)?\s+(?P<cue>" + _alternatives(_AFTER) + r")\b", re.IGNORECASE)


def height_limits(text: str) -> list[tuple[int, str, str]]:
    """(metres, 'ceiling' or 'floor', the words that say so) for each height whose words say
    unmistakably which way it bounds the vehicle; a height with no such words, or with both, is left out."""
    out = []
    for m in _MEASURE.finditer(text):
        if not m.group("length"):
            continue
        ways = set()
        before = _BEFORE_RE.search(text[max(0, m.start() - 40):m.start()])
        if before:
            way = "ceiling" if before.group("cue").lower() in _CEILING else "floor"
            ways.add(way if not before.group("neg") else {"ceiling": "floor", "floor": "ceiling"}[way])
        after = _AFTER_RE.match(text[m.end():m.end() + 20])
        if after:
            ways.add(_AFTER[after.group("cue").lower()])
        if len(ways) == 1:
            said = ((before.group().strip() + " ") if before else "") + m.group().strip() + \
                ((" " + after.group().strip()) if after else "")
            out.append((int(m.group("n")), ways.pop(), said))
    return out


_SI_RE = re.compile(r"(?<![\w.])(?P<q>\d+(?:\.\d+)?)[\s-]?(?P<u>" + _alternatives([*_TO_SI, *_TO_MS]) + r")(?![\w/])",
                    re.IGNORECASE)


@dataclass
class Metric:
    text: str
    notes: list[str]
    floors: dict[int, float]      # a height rounded down -> its exact value
    said: dict[str, str]          # rewritten words -> the operator's ("121 m" -> "400 ft")


# "between 100 and 200 feet": the unit said once belongs to both numbers of the range
_RANGE_RE = re.compile(r"(?<![\w.])(?P<a>\d+(?:\.\d+)?)(?P<conn>\s*-\s*|\s+(?:and|to)\s+)(?P<b>\d+(?:\.\d+)?)\s*(?P<u>"
                       + _alternatives([u for u, f in (*_TO_SI.items(), *_TO_MS.items()) if f != 1.0]) + r")(?![\w/])",
                       re.IGNORECASE)


def _ranges(text: str) -> str:
    return _RANGE_RE.sub(lambda m: f"{m.group('a')} {m.group('u')}"
                         f"{' to ' if '-' in m.group('conn') else m.group('conn')}{m.group('b')} {m.group('u')}", text)


def to_metric(text: str) -> Metric:
    """Rewrite '400 ft' as '121 m' and '10 knots' as '5 m/s'."""
    text = _ranges(text)
    out = Metric(text, [], {}, {})

    def sub(m: re.Match) -> str:
        u = m.group("u").lower()
        per, si = (_TO_MS[u], "m/s") if u in _TO_MS else (_TO_SI[u], "m")
        if per == 1.0 and "." not in m.group("q"):
            # "40m" -> "40 m": the model was trained on the number and the unit apart; a speed in words as m/s
            spaced = f"{m.group('q')} {'m/s' if si == 'm/s' else m.group('u')}"
            if spaced != m.group():
                out.said[spaced] = m.group()
            return spaced
        v = float(m.group("q")) * per
        k = math.floor(v + 1e-9)
        floor = si == "m" and abs(v - k) > 1e-9
        if floor:
            out.floors[k] = max(v, out.floors.get(k, v))
        out.notes.append(f"{m.group()} = {v:.4g} {si}, read as {k} {si}" + (f" ({k + 1} m as a floor)" if floor else ""))
        out.said[f"{k} {si}"] = m.group()
        return f"{k} {si}"

    out.text = _SI_RE.sub(sub, text)
    odd = _UNREAD_UNIT.search(out.text)
    if odd:       # "5 km/hr", "within 2 miles": never read as metres or m/s
        raise InputError(f"{odd.group()!r} is in a unit the station does not read", where=f"instruction:1:{odd.start() + 1}",
                         expected="heights in m or ft, speeds in m/s, km/h, knots or mph")
    return out


_UNREAD_UNIT = re.compile(r"(?<![\w.])\d+(?:\.\d+)?\s*(?:km|kms|kilomet(?:re|er)s?|miles?|mi|yards?|yds?|nmi|"
                          r"nautical\s+miles?|furlongs?|inch(?:es)?|cm|mm)\b", re.IGNORECASE)


def conservative(f: stl.Formula, floors: dict[int, float]) -> stl.Formula:
    """A height floor whose value `to_metric` rounded down, rounded up instead."""
    if isinstance(f, stl.Linear):
        if f.terms == (("z", 1.0),) and f.op == ">=" and int(f.rhs) in floors:
            return stl.Linear(f.terms, f.op, float(math.ceil(floors[int(f.rhs)])))
        return f
    kids = stl.children(f)
    return stl.rebuild(f, [conservative(c, floors) for c in kids]) if kids else f


_A_HUNDRED = re.compile(r"\ban?\s+(?=(?:hundred|thousand)\b)", re.IGNORECASE)


# "either one", "the north one", "one of them": a pronoun, not the number 1 (text2num turns it into 1 when
# other numbers are written in words nearby).
_ONE_NOT_A_COUNT = re.compile(r"\b(?:(?:either|any|only|each|which|this|that|no|every|other|the\s+[A-Za-z]+)\s+one\b"
                              r"|one\s+(?:of|by\s+one|another|or\s+the\s+other)\b)", re.IGNORECASE)


# "the ninety second mark" is ninety seconds, not the 92nd: text2num reads a tens word and "second" as an
# ordinal, which no mission says.
_SECOND_UNIT = re.compile(r"\b(?P<n>(?:twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety|hundred|thousand))"
                          r"[\s-]+second\b", re.IGNORECASE)


# "four and a half metres per second": a height or speed with a half (times have their own: _HALF)
_AND_A_HALF = re.compile(r"\b(?P<n>\d+)\s+and\s+a\s+half\s+(?=(?:metres|meters|metre|meter|m|feet|foot|ft|knots?|kts?|mph|"
                         r"km|kilometres|kilometers|miles)\b)", re.IGNORECASE)


def spelled_numbers(text: str, keep: list[tuple[int, int]] = ()) -> tuple[str, list[str]]:
    """Numbers written in words as digits ("seventy-five seconds" -> "75 seconds", "a hundred and
    twenty" -> "120"), outside the ``keep`` spans (region names: "area twelve" stays a name).
    text2num leaves a lone small number word alone ("area one", "one of them"), which the
    duration rules read where it is a count ("one minute")."""
    from text_to_num import alpha2digit

    notes: list[str] = []
    out, last = [], 0
    keep = [*keep, *((m.start(), m.end()) for m in _ONE_NOT_A_COUNT.finditer(text))]
    for s, e in sorted(keep) + [(len(text), len(text))]:
        if s < last:
            continue
        gap = text[last:s]
        if re.search(r"[A-Za-z]", gap):
            new = alpha2digit(_SECOND_UNIT.sub(r"\g<n> seconds", _A_HUNDRED.sub("one ", gap)), "en")
            new = _AND_A_HALF.sub(r"\g<n>.5 ", new)
            notes += [f"read {m.group()} for the number in words" for m in re.finditer(r"\d+", new)
                      if m.group() not in gap]
            gap = new
        out.append(gap)
        out.append(text[s:e])
        last = e
    return "".join(out), notes


# A time with no unit ("RTB by 9", "water tower in 5"), said where a deadline goes and ending its clause.
_ANY_UNIT = _alternatives([*_SCALE, "steps", "step", *_TO_SI, *_TO_MS, "percent", "am", "pm", "o'clock"])
_BARE_TIME = re.compile(r"\b(?P<cue>by|within|inside(?:\s+of)?|in(?:\s+under|\s+less\s+than)?|before|no\s+later\s+than)\s+"
                        r"(?P<n>\d+(?:\.\d+)?)(?![\w/%:-])(?!\.\d)(?!\s*(?:and\s+(?:a\s+half|a\s+quarter|(?:three|3)\s+quarters)|(?:" + _ANY_UNIT + r")(?![\w/])))"
                        r"(?=\s*(?:[,;:!?)]|\.(?!\d)|$|\s(?:then|and|after|while|with|max|maximum|tops|latest|at\s+the\s+latest|"
                        r"over|out|please|or|so)\b))", re.IGNORECASE)


_CHANGE_BY = re.compile(r"\b(?:climb|descend|drop|lower|raise|rise|increase|decrease|reduce|slow|speed)\w*(?:\s+(?:it|up|down))?\s*$",
                        re.IGNORECASE)      # "descend by 10": an amount, not a deadline


def bare_times(text: str, keep: list[tuple[int, int]] = ()) -> tuple[str, list[str]]:
    """A deadline said without its unit takes the one time unit the instruction uses elsewhere
    ("within 5 minutes, then RTB by 9": 9 minutes), noted for the operator to see; with no unit said
    anywhere, or seconds and minutes both, it is asked back, never guessed."""
    bare = [m for m in _BARE_TIME.finditer(text) if not any(s <= m.start("n") < e for s, e in keep)
            and not _CHANGE_BY.search(text[max(0, m.start() - 20):m.start()])]
    if not bare:
        return text, []
    units = set()
    for m in _RE.finditer(text):
        if any(s <= m.start() < e for s, e in keep):
            continue
        unit = m.group("u") or m.group("wu") or m.group("hu") or m.group("hu2")
        units.add("minutes" if m.group("cn") else "mixed" if m.group("mn") else
                  {1: "seconds", 60: "minutes", 3600: "hours"}[_SCALE[unit.lower()]])
    m = bare[0]
    if len(units) != 1 or "mixed" in units:
        said = ("says " + " and ".join(sorted(units - {"mixed"})) if units - {"mixed"} else "gives none") + " elsewhere"
        raise InputError(f"{m.group()!r} gives no unit, and the instruction {said}: which is meant is not guessed", where=f"instruction:1:{m.start('n') + 1}",
                         expected=f"the unit with the time, e.g. '{m.group()} seconds' or '{m.group()} minutes'")
    unit = units.pop()
    for m in reversed(bare):
        text = text[:m.end("n")] + " " + unit + text[m.end("n"):]
    return text, [f"read {m.group()!r} as {m.group('n')} {unit}, the unit the instruction gives its other times in"
                  for m in bare]


# "between 60 and 120 seconds", "5-10 min", "from 2 to 3 minutes": the unit said once belongs to both ends
# ("between 1 and 2 minutes" must not leave a bare 1 for the model to read as one step); a dash with spaces
# round it is punctuation ("pad 4 - 8 minutes tops").
_TIME_RANGE = re.compile(r"(?<![\w.])(?:(?P<between>between\s+(?:the\s+)?)(?P<a1>\d+(?:\.\d+)?)\s+and\s+|(?P<a2>\d+(?:\.\d+)?)"
                         r"(?P<conn>-|\s+to\s+))(?P<b>\d+(?:\.\d+)?)\s*(?P<u>" + _UNIT_WORDS + r"|s|h)(?![\w/])",
                         re.IGNORECASE)


# "back between minutes 8 and 10": the unit said before both ends
_UNIT_FIRST_RANGE = re.compile(r"\bbetween\s+(?:the\s+)?(?P<u>" + _UNIT_WORDS + r")\s+(?P<a>\d+(?:\.\d+)?)\s+(?P<conn>and|to)\s+"
                               r"(?P<b>\d+(?:\.\d+)?)\b(?!\s*(?:" + _UNIT_WORDS + r"|s|h)(?![\w/]))", re.IGNORECASE)


def _time_ranges(text: str, keep: list[tuple[int, int]]) -> tuple[str, list[tuple[int, int]]]:
    """Say the unit at both ends of each time range ("5-10 min": "5 min to 10 min"); ``keep`` spans
    (region names) are moved along."""
    edits = []         # (start, end, new words) in the text as given
    for m in _UNIT_FIRST_RANGE.finditer(text):
        if not any(s <= m.start() < e for s, e in keep):
            edits.append((m.start("u"), m.end(), f"{m.group('a')} {m.group('u')} {m.group('conn')} {m.group('b')} "
                          f"{m.group('u')}"))
    for m in _TIME_RANGE.finditer(text):
        if any(s < m.end() and m.start() < e for s, e, _ in edits):
            continue
        a = "a1" if m.group("a1") else "a2"
        if any(s <= m.start(a) < e for s, e in keep):
            continue
        dash = a == "a2" and "-" in m.group("conn")
        edits.append((m.end(a), m.end("conn") if dash else m.end(a), " " + m.group("u") + (" to " if dash else "")))
    for start, end, new in sorted(edits, reverse=True):
        text = text[:start] + new + text[end:]
    moved = lambda i: i + sum(len(new) - (end - start) for start, end, new in edits if end <= i)
    return text, [(moved(s), moved(e)) for s, e in keep]


def to_steps(text: str, dt: float = 1.0, keep: list[tuple[int, int]] = (),
             said: dict[str, str] | None = None) -> tuple[str, list[str]]:
    """Rewrite '2 minutes' as '120 steps' (dt = 1 s); returns the text and the notes, and records
    the operator's words of each rewrite in ``said`` ("120 steps" -> "2 minutes"). A number inside
    a ``keep`` span is a region's ("search area 2 second" names area 2, then says it comes second)."""
    notes: list[str] = []
    said = {} if said is None else said
    text, keep = _time_ranges(text, list(keep))
    _refuse_negative(text)

    def sub(m: re.Match) -> str:
        if any(s <= m.start() < e for s, e in keep):
            return m.group()
        if (m.group("w") or "").lower() in ("a", "an") and _PER.search(text, 0, m.start()):
            return m.group()      # "3 metres a second", "40 km an hour": a speed, not a time
        half = m.group("hn") or m.group("hn2")
        if m.group("mn"):
            whole = m.group("mn")
            qty, unit = (float(whole) if whole.isdigit() else _WORDS[whole.lower()]) * 60 + float(m.group("sn")), "s"
        elif m.group("km"):
            qty, unit = float(m.group("km")) * 60 + float(m.group("ks")), "s"
        elif m.group("cn"):
            qty, unit = float(m.group("cn")), "minutes"
        elif half:
            part = " ".join((m.group("hp") or m.group("hp2")).lower().split())
            qty = (float(half) if half.isdigit() else _WORDS[half.lower()]) + _PARTS[part]
            unit = m.group("hu") or m.group("hu2")
        else:
            qty = float(m.group("q")) if m.group("q") else _WORDS[m.group("w").lower()]
            unit = m.group("u") or m.group("wu")
        seconds = qty * _SCALE[unit.lower()]
        k = seconds / dt
        if abs(k - round(k)) > 1e-9:
            raise InputError(f"{m.group(0)!r} is not a whole number of steps of dt = {dt:g} s",
                             where=f"instruction:1:{m.start() + 1}", expected=f"a multiple of {dt:g} s")
        k = int(round(k))
        notes.append(f"{m.group(0)} = {seconds:g} s = {k} steps")
        said[f"{k} steps"] = m.group(0)
        return f"{k} steps"

    return _RE.sub(sub, text), notes


# A length unit right before "a second" / "an hour" (a speed unit of _TO_MS): the duration is the speed's "per".
_PER = re.compile(r"\b(?:" + _alternatives({re.split(r"\s+an?\s+", u)[0] for u in _TO_MS if re.search(r"\san?\s", u)})
                  + r")\s+$", re.IGNORECASE)

# A sign or word right before a duration makes it negative ("within -5 seconds", "minus 3 steps");
# a dash after a number is a range ("5-10 s"), a dash before a space punctuation ("the goal - 130 s").
_NEGATIVE = re.compile(r"(?:(?<![\w.])[-\u2212]|\b(?:minus|negative)\s+)$", re.IGNORECASE)


def _refuse_negative(text: str) -> None:
    for m in (*_RE.finditer(text), *_STEPS.finditer(text)):
        if _NEGATIVE.search(text[max(0, m.start() - 12):m.start()]):
            raise InputError(f"negative duration {text[max(0, m.start() - 12):m.end()].split(None, 1)[-1]!r}",
                             where=f"instruction:1:{m.start() + 1}", expected="a duration of zero or more")


def has_duration(text: str) -> bool:
    return bool(_RE.search(text) or _STEPS.search(text))
