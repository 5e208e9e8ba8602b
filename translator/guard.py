"""Refusing what is not a mission before the model sees it: empty or huge text, another
language, chit-chat, missions without a time limit."""
from __future__ import annotations

import re

from skyspec.missions.errors import InputError

from .lexicon import spell_out
from .units import NUMBER, has_duration, spelled_numbers

MAX_CHARS = 1000
VERBS = ("reach", "visit", "go", "fly", "avoid", "stay", "head", "get", "arrive", "navigate", "search", "survey",
         "cover", "inspect", "loiter", "hover", "hold", "orbit", "remain", "keep", "return", "come", "land",
         "patrol", "check", "move", "travel", "proceed", "steer", "never", "enter", "circle", "scan", "pass",
         "sweep", "make", "route", "bypass", "wait", "stop", "drop", "deliver", "climb", "descend", "transit",
         "approach", "tour", "explore", "monitor", "overfly", "pick", "leave", "dodge", "skirt", "bypassing")
# Common English words (and the mission's own: units, "uav"); a mission's words are in VERBS too.
ENGLISH = ("the", "to", "and", "of", "within", "in", "at", "for", "then", "before", "after", "by", "must",
           "should", "a", "an", "while", "or", "all", "every", "from", "into", "over", "uav", "drone", "steps",
           "seconds", "minutes", "s", "timesteps", "first", "finally", "no", "not", "any", "each", "it", "is",
           "i", "we", "you", "my", "our", "your", "it's", "don", "doesn", "can", "need", "want", "be", "are",
           "inside", "under", "below", "above", "up", "down", "on", "off", "out", "with", "back", "both",
           "either", "than", "more", "less", "least", "max", "until", "till", "once", "now", "there", "this",
           "that", "when", "if", "so", "but", "as", "through", "near", "around", "along", "between", "min",
           "mins", "sec", "secs", "ft", "feet", "metres", "meters", "order", "only", "too", "way", "time")
_WORD = re.compile(r"[^\W\d_]+", re.U)


def check(text) -> str:
    """The instruction, stripped, or an InputError that says what was expected."""
    if not isinstance(text, str) or not text.strip():
        raise InputError("empty instruction", where="instruction", expected="a mission in English, e.g. "
                         "'reach the helipad within 60 s and avoid all no-fly zones'")
    text = " ".join(text.split())
    if len(text) > MAX_CHARS:
        raise InputError(f"instruction of {len(text)} characters is longer than {MAX_CHARS}", where="instruction",
                         expected="one mission in a few sentences")
    words = [w.lower() for w in _WORD.findall(text)]
    letters = [c for c in text if c.isalpha()]
    if letters and sum(c.isascii() for c in letters) / len(letters) < 0.9 or \
            (len(words) >= 3 and not any(w in ENGLISH or w in VERBS for w in words)):
        raise InputError("the instruction does not look like English", where="instruction",
                         expected="an English mission instruction")
    has_task = any(w in VERBS or w.rstrip("s") in VERBS or w.removesuffix("ing") in VERBS for w in words)
    has_time = NUMBER.search(text) or has_duration(spelled_numbers(spell_out(text)[0])[0])   # "by minute four"
    if not has_time and not has_task:
        raise InputError("this does not look like a mission: no task for the vehicle (reach, visit, avoid, "
                         "loiter, return ...) and no time limit", where="instruction", expected="a mission instruction")
    if not has_time:
        raise InputError("the mission has no time limit", where="instruction",
                         expected="a deadline such as 'within 60 s' or 'in 2 minutes'")
    return text
