"""What the translation left out of the instruction. The model may pass over words it does not
understand: "then return to the bakery" in a world without a bakery can come back as a return
to some other region, and the operator's bakery would be gone without a word.

Every word of the (lifted) instruction must be accounted for: inside an atom the model copied,
a lifted region, a number, or one of the words the training phrasings put around names
(verbs, time words, fillers, units, kinds). A word left over where a phrasing puts a region
("return to the bakery", "avoid bakery") is a region the translation passed over: an error
(with a world, the unknown-region error grounding gives for a copied one). Any other
left-over word is reported (``Translation.unused``).
"""
from __future__ import annotations

import re

from .generator import phrasing_words, slot_leaders
from .grounding import KIND_WORDS
from .lifting import is_placeholder

_WORD = re.compile(r"[A-Za-z][\w\-']*|\d+")
_KIND = {w for ws in KIND_WORDS.values() for p in ws for w in re.findall(r"[a-z]+", p)}
# Phrasing words that can still name a place on their own ('return to base', 'the deck').
_PLACE = _KIND | {"deck", "destination", "objective", "recovery", "launch", "block", "position", "ground",
                  "targets", "waypoints"}
# Pronouns, conjunctions and contractions ("you've", "mustn't") name no place either; the tails count only after an
# apostrophe, so that 'T2' or 'D' stay names.
_FUNCTION = {"you", "we", "they", "he", "she", "it", "me", "us", "them", "my", "your", "our", "don", "doesn", "didn",
             "mustn", "isn", "aren", "won", "can", "let", "since", "because", "although", "though", "unless",
             "whether", "anywhere", "anything", "onto", "lower", "higher", "faster", "slower", "further", "closer",
             "nearer"}
_TAILS = {"ve", "re", "ll", "d", "m", "s", "t"}
_PHRASING = phrasing_words() | _FUNCTION
_KNOWN = _PHRASING | _KIND | {"steps", "step", "timesteps", "timestep", "s", "sec", "secs", "seconds", "second",
                              "minutes", "minute", "mins", "min", "meters", "metres", "m", "zones", "areas",
                              "regions", "no", "fly", "hours", "hour", "hr", "h", "half",
                              "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven",
                              "twelve", "fifteen", "twenty", "thirty", "forty", "fifty", "sixty", "ninety", "hundred",
                              "both", "each", "every", "these", "those", "them", "it", "its", "their"}
# What comes right before a region in some phrasing ('avoid', 'fly to'), less the single words that
# also lead to other things ('route requires', 'to stop by', 'the search').
_LEADERS = {w for w in slot_leaders() if " " in w} | {
    "avoid", "bypass", "circle", "cross", "dodge", "enter", "entering", "fly", "go", "hit", "inspect", "loiter",
    "orbit", "overfly", "photograph", "proceed", "reach", "reaching", "recce", "skirt", "touch", "visit", "visiting"}
_ARTICLES = {"the", "a", "an"}


def phrasing_word(word: str) -> bool:
    """A word the phrasings put around names (a verb, a time word, a unit, a kind), a number or a placeholder."""
    parts = [p for p in word.lower().split("-") if p]
    return is_placeholder(word) or all(p.isdigit() or p in _KNOWN or p.rstrip("s") in _KNOWN or _contraction(p)
                                       for p in parts)


def _contraction(word: str) -> bool:
    base, _, tail = word.partition("'")
    return bool(tail) and tail in _TAILS and base in _KNOWN


def _same_clause(text: str, a: re.Match, b: re.Match) -> bool:
    return not re.search(r"[.,;:!?()]", text[a.end():b.start()])


def slip(atom: str) -> bool:
    """A copied 'region' made only of phrasing words and numbers that cannot name a place: the
    model pointing at the wrong words ('whichever is quicker' -> 'quicker', 'Time limit 30')."""
    words = re.findall(r"([A-Za-z]+)(?:'([A-Za-z]+))?|(\d+)", atom)
    return bool(words) and all(n or (w.lower() in _PHRASING and w.lower() not in _PLACE and (not tail or tail.lower() in _TAILS))
                               for w, tail, n in words)


def left_over(text: str, atoms: list[str]) -> list[tuple[str, bool]]:
    """(word, in a region's place) for each word of ``text`` that no atom covers and no phrasing explains."""
    covered = []
    for a in atoms:
        for m in re.finditer(r"(?<![\w-])" + re.escape(a) + r"(?![\w-])", text):
            covered.append((m.start(), m.end()))
    words = list(_WORD.finditer(text))
    out = []
    for i, m in enumerate(words):
        if any(s <= m.start() < e for s, e in covered) or phrasing_word(m.group()):
            continue
        k = i - 1
        if k >= 0 and words[k].group().lower() in _ARTICLES and _same_clause(text, words[k], m):
            k -= 1
        lead = [w.group().lower() for w in words[max(0, k - 1):k + 1] if _same_clause(text, w, m)]
        placed = bool(lead) and (lead[-1] in _LEADERS or " ".join(lead[-2:]) in _LEADERS)
        listed = _LISTED_BEFORE.match(text, m.end()) or _LISTED_AFTER.search(text, 0, m.start())
        out.append((m.group(), placed or bool(listed)))
    return out


# A word named in one list or sequence with a region ("windsock first then <region>", "the walled garden and
# the <region>", "<region> or the old mill") stands where a region does: a place the world lacks.
_PH = r"[a-z]+_\d+\b"
_LISTED_BEFORE = re.compile(r"\s*(?:first\s+)?,?\s*(?:and|or|then|&)\s+(?:then\s+)?(?:the\s+)?" + _PH, re.IGNORECASE)
_LISTED_AFTER = re.compile(r"(?<![\w-])" + _PH + r"\s*,?\s+(?:and|or|then)\s+(?:then\s+)?(?:the\s+)?$", re.IGNORECASE)
