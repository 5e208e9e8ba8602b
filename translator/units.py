"""Durations in the operator's words -> integer steps of the world's dt, before the model
sees the sentence, so that the model reasons over steps only. Each conversion is recorded
for the reasoning trace."""
from __future__ import annotations

import re

from missions.errors import InputError

_WORDS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
          "eight": 8, "nine": 9, "ten": 10, "fifteen": 15, "twenty": 20, "thirty": 30, "forty": 40,
          "fifty": 50, "sixty": 60, "ninety": 90, "half a": 0.5, "half an": 0.5}
_SCALE = {"s": 1, "sec": 1, "secs": 1, "second": 1, "seconds": 1,
          "min": 60, "mins": 60, "minute": 60, "minutes": 60, "h": 3600, "hr": 3600, "hour": 3600, "hours": 3600}
_UNIT = r"(?P<u>" + "|".join(sorted(_SCALE, key=len, reverse=True)) + ")"
# A number word needs a space and a unit word: "as" and "an h" are not durations, "a minute" is.
_WORD_UNIT = r"(?P<wu>" + "|".join(sorted((u for u in _SCALE if len(u) > 1), key=len, reverse=True)) + ")"
_QTY = (r"(?:(?P<q>\d+(?:\.\d+)?)[\s-]?" + _UNIT + "|(?P<w>" +
        "|".join(sorted(map(re.escape, _WORDS), key=len, reverse=True)) + r")[\s-]+" + _WORD_UNIT + ")")
_RE = re.compile(r"(?<![\w.])" + _QTY + r"(?![\w/])", re.IGNORECASE)
# A number the operator wrote, not a digit of a name ("R_s1", "T2", "goal_2"); "10m" and "area 2" count.
NUMBER = re.compile(r"(?<![A-Za-z_])\d+")
_STEPS = re.compile(r"(?<![\w.])(?P<q>\d+)[\s-]?(?:time[\s-]?steps?|steps?)\b", re.IGNORECASE)


# The unit after a number says what it measures: a speed or a height never bounds time, and a
# step count never bounds a speed or a height.
_MEASURE = re.compile(r"(?<![A-Za-z_])(?P<n>\d+)\s*(?:(?P<speed>m/s|mps|m/sec|(?:meters?|metres?) per second)"
                      r"|(?P<length>m|meters?|metres?)\b|(?P<steps>(?:time[\s-]?)?steps?)\b)?", re.IGNORECASE)


def measures(text: str) -> list[tuple[int, str | None]]:
    """Each number the operator wrote, with what its unit measures: 'speed', 'length', 'steps' or None."""
    return [(int(m.group("n")), next((k for k in ("speed", "length", "steps") if m.group(k)), None))
            for m in _MEASURE.finditer(text)]


def to_steps(text: str, dt: float = 1.0) -> tuple[str, list[str]]:
    """Rewrite '2 minutes' as '120 steps' (dt = 1 s); returns the text and the notes."""
    notes: list[str] = []

    def sub(m: re.Match) -> str:
        qty = float(m.group("q")) if m.group("q") else _WORDS[m.group("w").lower()]
        seconds = qty * _SCALE[(m.group("u") or m.group("wu")).lower()]
        k = seconds / dt
        if abs(k - round(k)) > 1e-9:
            raise InputError(f"{m.group(0)!r} is not a whole number of steps of dt = {dt:g} s",
                             where=f"instruction:1:{m.start() + 1}", expected=f"a multiple of {dt:g} s")
        k = int(round(k))
        notes.append(f"{m.group(0)} = {seconds:g} s = {k} steps")
        return f"{k} steps"

    return _RE.sub(sub, text), notes


def has_duration(text: str) -> bool:
    return bool(_RE.search(text) or _STEPS.search(text))
