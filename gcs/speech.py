"""Spoken missions -> text, offline: pocketsphinx biased to the mission language and the world.

    recognizer(world, mode="lm") -> Recognizer        (built once per world and cached on disk)
    Recognizer.transcribe(samples) -> Transcript      (16 kHz mono float samples)
    load_audio(path) -> samples                       (any rate or channel count; refuses silence)
    transcribe_file(path, world) -> Transcript

The recognizer only knows the words of the mission language: a class trigram model (or a JSGF grammar,
``mode="grammar"``) built from the translator's sentences with every region mention one ``<region>``
class, written out for the open world's own region names. Each spoken form of a region (its name
spelled or expanded, its aliases) is one vocabulary entry, so its confidence is the region's
confidence. pocketsphinx stays in this module; nothing here knows Qt.
"""
from __future__ import annotations

import difflib
import hashlib
import json
import os
import random
import re
import shutil
import threading
import time
from collections import Counter
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Literal

import numpy as np

from skyspec.missions.errors import InputError
from skyspec.missions.world import World

SAMPLE_RATE = 16000
FRAME_S = 0.01                 # pocketsphinx's frame rate is 100 per second
CONFIDENCE = 0.6               # below this posterior a region name or a number is asked back
CONNECTIVES = frozenset("or either not never don't without except unless until before after".split())
# Between two places to visit these words decide list, sequence or choice ("area 2 and area 3" / "area 2 then
# area 3" / "area 2 or area 3")
SEQUENCE = frozenset("then before after next finally followed afterwards".split())
JOINS = SEQUENCE | {"and", "or"}
SILENCE_DBFS = -45.0           # the loudest 30 ms of a recording of no speech stays below this
PAUSE_S = 0.25                 # a pause this long between words reads as a comma
NBEST = 10                     # the recognizer's next readings that must name the same regions
VERSION = 3                    # bump when the way models are built changes: cached models are rebuilt
Mode = Literal["lm", "grammar"]
# The LM's region words: one <region> class expanded per world ("token": its spoken forms alike; "region": its
# regions alike), or "off": each sentence's slot filled with one region's form drawn at random
Classes = Literal["off", "token", "region"]
CLASSES: Classes = "region"          # tuning missions: WER 16.9% -> 15.1% (docs/benchmarks.md, Spoken missions)
# Spoken numbers: "words", each number word a word of the n-gram; or "class", each number said one <number> class of
# the n-gram whose members are the numbers said as one token ("one_hundred_eighty", weighted by how often the
# corpus says them) and the number words alone (any other number is heard word by word, never a nearby one instead)
Numbers = Literal["words", "class"]
NUMBERS: Numbers = "words"
# batch: whole recordings; the rest measured on tuning missions (docs/benchmarks.md, Spoken missions):
# dither (seeded: the same recording reads the same) for synthetic silence, 16 Gaussians a frame, fewer inserted words;
# the language weight of the passes that make the transcript (pocketsphinx's defaults 8.5 and 9.5) raised: 40 tuning
# missions, WER 13.6% -> 12.5%, region names 83.5% -> 85.9%, flown as typed 15.0% -> 22.5%, none silently wrong
DECODER = {"cmn": "batch", "lw": 7.5, "dither": True, "seed": 1, "topn": 16, "wip": 0.2, "fwdflatlw": 10.5,
           "bestpathlw": 11.5}

_DATA = Path(__file__).resolve().parent.parent / "translator" / "data"
CORPUS_FILES = ("freeform_dev.jsonl", "freeform_dev2.jsonl")    # training sentences, never the test files
GENERATED = 3000               # sentences from the translator's generator added to the corpus
GRAMMAR_MIN_COUNT = 20         # a clause joins the grammar when the corpus has it this often

# --------------------------------------------------------------------------- words and numbers

_ONES = ("zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen "
         "sixteen seventeen eighteen nineteen").split()
_TENS = {w: 10 * i for i, w in enumerate("_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()) if i > 1}
_NUMBER_WORDS = frozenset(_ONES) | frozenset(_TENS) | {"hundred", "thousand", "point"}

# Letter names in the acoustic model's phone set: a name or a word the dictionary lacks is spelled.
_LETTERS = {"a": "EY", "b": "B IY", "c": "S IY", "d": "D IY", "e": "IY", "f": "EH F", "g": "JH IY", "h": "EY CH",
            "i": "AY", "j": "JH EY", "k": "K EY", "l": "EH L", "m": "EH M", "n": "EH N", "o": "OW", "p": "P IY",
            "q": "K Y UW", "r": "AA R", "s": "EH S", "t": "T IY", "u": "Y UW", "v": "V IY", "w": "D AH B AH L Y UW",
            "x": "EH K S", "y": "W AY", "z": "Z IY"}

# How operators say the codes in region names: R_nf1 "no fly zone one", T2 "target two".
_CODES = {"nf": "no fly zone", "nfz": "no fly zone", "t": "target", "s": "search area", "wp": "waypoint",
          "o": "obstacle", "g": "goal"}

# Units written after a number, as said; spoken units the translator does not read are written back.
_UNITS = {"m/s": "meters per second", "mps": "meters per second", "km/h": "kilometers per hour",
          "kph": "kilometers per hour", "mph": "miles per hour", "kts": "knots", "kt": "knots", "ft": "feet",
          "m": "meters", "s": "seconds", "sec": "seconds", "secs": "seconds", "min": "minutes", "mins": "minutes",
          "h": "hours", "hr": "hours", "hrs": "hours", "timesteps": "time steps"}
_WRITTEN_UNITS = {"meters per second": "m/s", "kilometers per hour": "km/h", "miles per hour": "mph"}
_UNIT_RE = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?)\s*(" + "|".join(sorted(map(re.escape, _UNITS), key=len, reverse=True))
                      + r")(?![\w/])", re.IGNORECASE)
_SYMBOLS = {"&": " and ", "%": " percent ", "+": " plus "}
# Written shorthand, as it is said.
_SHORTHAND = {"secs": "seconds", "sec": "seconds", "mins": "minutes", "min": "minutes", "hrs": "hours",
              "pls": "please", "plz": "please", "thx": "thanks", "dont": "don't", "nfzs": "no fly zones"}


def number_words(text: str) -> list[str]:
    """'120' -> one hundred twenty; '2.5' -> two point five."""
    whole, _, frac = text.partition(".")
    n = int(whole)
    if n >= 10000:
        words = [_ONES[int(d)] for d in whole]
    else:
        words = _below_10000(n)
    return words + (["point"] + [_ONES[int(d)] for d in frac] if frac else [])


def _below_10000(n: int) -> list[str]:
    if n < 20:
        return [_ONES[n]]
    if n < 100:
        tens = next(w for w, v in _TENS.items() if v == n // 10 * 10)
        return [tens] + ([_ONES[n % 10]] if n % 10 else [])
    big, word = (1000, "thousand") if n >= 1000 else (100, "hundred")
    return _below_10000(n // big) + [word] + (_below_10000(n % big) if n % big else [])


def _read_number(words: list[str], i: int) -> tuple[str, int]:
    """The longest number said from words[i] on: (its digits, the index after it); (_, i) if none."""
    total, part, last, j = 0, None, None, i
    while j < len(words):
        w = words[j]
        if w in _ONES[:10] and (part is None or last in ("tens", "hundred", "thousand")) and last != "ones":
            part, last = (part or 0) + _ONES.index(w), "ones"
        elif w in _ONES[10:] and (part is None or last in ("hundred", "thousand")):
            part, last = (part or 0) + _ONES.index(w), "teen"
        elif w in _TENS and (part is None or last in ("hundred", "thousand")):
            part, last = (part or 0) + _TENS[w], "tens"
        elif w == "hundred" and last in ("ones", "teen") and part is not None and part % 100 < 20 and part < 100:
            part, last = part * 100, "hundred"
        elif w == "thousand" and part is not None and last not in ("thousand",) and total == 0:
            total, part, last = part * 1000, 0, "thousand"
        elif w == "and" and last == "hundred" and j + 1 < len(words) and words[j + 1] in _NUMBER_WORDS - {"point"}:
            pass
        else:
            break
        j += 1
    if part is None:
        return "", i
    digits = str(total + part)
    if j + 1 < len(words) and words[j] == "point" and words[j + 1] in _ONES[:10]:
        frac = []
        j += 1
        while j < len(words) and words[j] in _ONES[:10]:
            frac.append(str(_ONES.index(words[j])))
            j += 1
        digits += "." + "".join(frac)
    return digits, j


def plain_words(text: str) -> list[str]:
    """Written text -> the words as said: lower case, numbers and units spelled out, no punctuation."""
    text = _UNIT_RE.sub(lambda m: f" {m.group(1)} {_unit(m.group(1), m.group(2))} ", text)
    for sym, said in _SYMBOLS.items():
        text = text.replace(sym, said)
    out: list[str] = []
    for tok in re.findall(r"\d+(?:\.\d+)?|[a-z]+(?:'[a-z]+)?", text.lower()):
        out.extend(number_words(tok) if tok[0].isdigit() else _SHORTHAND.get(tok, tok).split())
    return out


def _unit(number: str, unit: str) -> str:
    said = _UNITS[unit.lower()]
    return said[:-1] if number == "1" and said in ("seconds", "minutes", "hours", "meters", "knots") else said


# --------------------------------------------------------------------------- pronunciations

@lru_cache(maxsize=1)
def _cmudict() -> dict[str, list[str]]:
    """The en-us dictionary shipped in the pocketsphinx wheel: word -> its pronunciations."""
    from pocketsphinx import get_model_path
    prons: dict[str, list[str]] = {}
    with open(get_model_path("en-us/cmudict-en-us.dict"), encoding="utf-8") as f:
        for line in f:
            word, _, phones = line.strip().partition(" ")
            prons.setdefault(re.sub(r"\(\d+\)$", "", word), []).append(phones.strip())
    return prons


@dataclass(frozen=True)
class Pronunciation:
    """A word's phones (one or more alternatives), and whether they came from the dictionary, a compound or spelling."""
    phones: tuple[str, ...]          # one or more alternatives
    how: Literal["dictionary", "compound", "spelled"]


def pronounce(word: str) -> Pronunciation:
    """From the dictionary; a compound of dictionary words ('geofence' = geo + fence); else spelled.
    Never nothing: a word the recognizer cannot say would be silently dropped."""
    d = _cmudict()
    if word in d:
        return Pronunciation(tuple(d[word]), "dictionary")
    for suffix, phones in _SUFFIXES:       # loitered = loiter + D
        stem = word[: -len(suffix)]
        if word.endswith(suffix) and len(stem) >= 3 and stem in d:
            return Pronunciation((f"{d[stem][0]} {phones}",), "compound")
    parts = _compound(word, d)
    if parts:
        return Pronunciation((" ".join(d[p][0] for p in parts),), "compound")
    return Pronunciation((" ".join(_LETTERS[c] if c in _LETTERS else _spell_digit(c) for c in word if c.isalnum()),),
                         "spelled")


# espeak-ng's phoneme names (``espeak-ng -x``, en-us) in the acoustic model's phone set.
_ESPEAK = {"@": "AH", "@2": "AH", "@5": "AH", "@L": "AH L", "3": "ER", "3:": "ER", "a": "AE", "a#": "AE", "aa": "AA",
           "A:": "AA", "A": "AA", "A@": "AA R", "aI": "AY", "aI@": "AY ER", "aI3": "AY ER", "aU": "AW", "aU@": "AW ER",
           "E": "EH", "e@": "EH R", "eI": "EY", "i": "IY", "i:": "IY", "I": "IH", "I2": "IH", "I#": "IH", "i@": "IH R",
           "i@3": "IH R", "O:": "AO", "O": "AO", "O@": "AO R", "o@": "AO R", "OI": "OY", "oU": "OW", "0": "AA",
           "U": "UH", "u:": "UW", "U@": "UH R", "V": "AH", "b": "B", "d": "D", "f": "F", "g": "G", "h": "HH",
           "j": "Y", "k": "K", "l": "L", "m": "M", "n": "N", "N": "NG", "p": "P", "r": "R", "r-": "R", "s": "S",
           "S": "SH", "t": "T", "t#": "T", "T": "TH", "D": "DH", "v": "V", "w": "W", "z": "Z", "Z": "ZH", "tS": "CH",
           "dZ": "JH", "x": "K", "l/": "L", "n-": "N", "m-": "M", "?": "", ";": ""}


def espeak_pronunciations(words: list[str]) -> dict[str, str]:
    """How espeak-ng's letter-to-sound rules say words the dictionary lacks ('uav' as "you-av", not
    only spelled), in the acoustic model's phones; {} without espeak-ng, a word it cannot map left out."""
    import subprocess
    if not words or not shutil.which("espeak-ng"):
        return {}
    out = subprocess.run(["espeak-ng", "-v", "en-us", "-q", "-x", "--sep=_"], input="\n".join(words), text=True,
                         capture_output=True, check=False).stdout.splitlines()
    lines = [line.strip() for line in out if line.strip()]
    if len(lines) != len(words):      # a word read as two clauses: the lines no longer pair with the words
        return {}
    prons = {}
    for word, line in zip(words, lines):
        phones = [_ESPEAK.get(p.lstrip("'%,=")) for p in line.replace(" ", "_").split("_") if p.lstrip("'%,=")]
        if phones and None not in phones:
            merged = " ".join(phones).split()
            prons[word] = " ".join(ph for k, ph in enumerate(merged) if k == 0 or ph != merged[k - 1])
    return prons


_SUFFIXES = (("ed", "D"), ("d", "D"), ("es", "IH Z"), ("s", "Z"), ("ing", "IH NG"))


def _spell_digit(c: str) -> str:
    return _cmudict()[_ONES[int(c)]][0]


def _compound(word: str, d: dict) -> list[str] | None:
    """The split of ``word`` into the fewest dictionary words of 3+ letters, if there is one."""
    best: dict[int, list[str]] = {0: []}
    for end in range(3, len(word) + 1):
        for start in range(0, end - 2):
            if start in best and word[start:end] in d and (end not in best or len(best[start]) + 1 < len(best[end])):
                best[end] = best[start] + [word[start:end]]
    parts = best.get(len(word))
    return parts if parts and len(parts) > 1 else None


# --------------------------------------------------------------------------- the world's region names

@dataclass(frozen=True)
class RegionForm:
    """One way of saying a region's name: the recognizer's token, the region, how the transcript writes it."""
    token: str        # the recognizer's vocabulary entry ("rescue_area_one")
    region: str       # the world region it names
    written: str      # what the transcript says for it ("rescue area 1", "NFZ3")
    words: tuple[str, ...]

    @property
    def phones(self) -> str:
        """The form's phones for the recognizer's dictionary (letters as letters are said)."""
        return " ".join(pronounce(w).phones[0] if w not in _LETTERS else _LETTERS[w] for w in self.words)


def name_words(name: str) -> list[list[str]]:
    """How a region name is said: spelled ('NFZ3' -> n f z three), read as words ('home'), and with
    its code expanded ('R_nf1' -> no fly zone one, 'T2' -> target two)."""
    chunks = [c for c in re.findall(r"[A-Za-z]+|\d+", name)]
    spelled, expanded = [], []
    for i, c in enumerate(chunks):
        low = c.lower()
        if c.isdigit():
            said = number_words(c)
            spelled += said
            expanded += said
            continue
        word = [low] if len(low) >= 3 and low in _cmudict() else list(low)
        spelled += word
        nxt_is_number = i + 1 < len(chunks) and chunks[i + 1].isdigit()
        if low in _CODES and nxt_is_number:
            expanded += _CODES[low].split()
        elif not (low == "r" and i + 1 < len(chunks) and chunks[i + 1].lower() in _CODES):  # R_ is a prefix
            expanded += word
    return [spelled] + ([expanded] if expanded != spelled else [])


def region_forms(world: World) -> list[RegionForm]:
    """Every way of saying every region of ``world``; a spoken form two regions share is kept for the
    first (its alias or name) only, so a token always names one region."""
    forms: dict[str, RegionForm] = {}
    for r in world.regions:
        said = [(a, plain_words(a)) for a in r.aliases] + [(r.name, w) for w in name_words(r.name)]
        for written, words in said:
            token = "_".join(words)
            if words and token not in forms:
                forms[token] = RegionForm(token, r.name, written, tuple(words))
    return list(forms.values())


def _mention_re(written: list[str]) -> re.Pattern:
    alts = "|".join(re.escape(w) for w in sorted(set(written), key=len, reverse=True))
    return re.compile(r"(?<![\w-])(?:" + alts + r")(?![\w-])", re.IGNORECASE)


def spoken(text: str, world: World, slot: str | None = None) -> list[str]:
    """A sentence as the recognizer should hear it: its region mentions as the world's tokens (or
    ``slot`` for each), everything else as plain words."""
    return _speaker(world, slot)(text)


def _speaker(world: World, slot: str | None = None):
    forms = region_forms(world)
    by_written: dict[str, str] = {}
    for f in forms:
        by_written.setdefault(f.written.lower(), f.token)
    for r in world.regions:           # a name written in the sentence is said the first way
        first = next((f.token for f in forms if f.region == r.name), None)
        if first:
            by_written.setdefault(r.name.lower(), first)
    mentions = _mention_re(list(by_written))
    return lambda text: _slotted(text, mentions, lambda m: slot or by_written[m.lower()])


def _slotted(text: str, mentions: re.Pattern, token_of) -> list[str]:
    out, pos = [], 0
    for m in mentions.finditer(text):
        out += plain_words(text[pos:m.start()]) + [token_of(m.group())]
        pos = m.end()
    return out + plain_words(text[pos:])


# --------------------------------------------------------------------------- the mission language

REGION_SLOT, NUMBER_SLOT = "<region>", "<number>"


_CLAUSE = re.compile(r"[.;:!?]+(?:\s+|$)|,\s+|\s+-\s+|\s*[()]\s*")
Sentence = tuple[tuple[str, ...], ...]     # clauses of words


def _clauses(text: str, said) -> Sentence:
    return tuple(c for c in (tuple(said(part)) for part in _CLAUSE.split(text)) if c)


@lru_cache(maxsize=2)
def corpus(generated: int = GENERATED) -> tuple[Sentence, ...]:
    """The translator's training sentences as said, in clauses, each region mention a slot, and ``generated``
    sentences of the translator's own generator."""
    from skyspec.missions import stl
    from skyspec.missions.world import load_world
    from skyspec.translator import generator
    out: list[Sentence] = []
    speakers: dict[str, object] = {}
    for name in CORPUS_FILES:
        for line in (_DATA / name).read_text(encoding="utf-8").splitlines():
            row = json.loads(line)
            if row.get("world"):
                path = str((_DATA / row["world"]).resolve())
                if path not in speakers:
                    speakers[path] = _speaker(load_world(path), REGION_SLOT)
                out.append(_clauses(row["sentence"], speakers[path]))
            else:
                out.append(_clauses(row["sentence"], plain_words))
    groups = {phrase for phrase, _ in generator.GROUPS}
    rng = random.Random(17)
    for _ in range(generated):
        pair = generator.extended(rng, [])
        names = [a for a in stl.atoms(pair.formula) if a not in groups]
        mentions = _mention_re(names) if names else None
        out.append(_clauses(pair.sentence, lambda t: _slotted(t, mentions, lambda m: REGION_SLOT) if mentions
                            else plain_words(t)))
    return tuple(s for s in out if s)


def _numbers_as_class(sentences: list[list[str]]) -> tuple[list[list[str]], dict[str, float]]:
    """Each number said in the sentences -> NUMBER_SLOT; and P(member | <number>): each number said, as one token,
    and each number word alone, by how often the corpus says it (plus one)."""
    counts = Counter({w: 1 for w in _NUMBER_WORDS})
    out = []
    for words in sentences:
        said, i = [], 0
        while i < len(words):
            j = _read_number(words, i)[1]
            if j > i:
                counts["_".join(words[i:j])] += 1
                said.append(NUMBER_SLOT)
                i = j
            else:
                said.append(words[i])
                i += 1
        out.append(said)
    total = sum(counts.values())
    return out, {w: n / total for w, n in counts.items()}


def _filled(sentence: Sentence, tokens: list[str], rng: random.Random) -> list[str]:
    return [rng.choice(tokens) if w == REGION_SLOT else w for c in sentence for w in c]


def _arpa(sentences: list[list[str]]) -> str:
    import io

    from pocketsphinx.lm import ArpaBoLM
    lm = ArpaBoLM(text="\n".join(" ".join(s) for s in sentences), add_start=True)
    lm.compute()
    buf = io.StringIO()
    lm.write(buf)
    return buf.getvalue()


def _members(forms: list[RegionForm], classes: Classes) -> dict[str, float]:
    """P(token | <region>): each spoken form alike ("token"), or each region alike, shared by its forms ("region")."""
    if classes == "token":
        return {f.token: 1 / len(forms) for f in forms}
    per_region = Counter(f.region for f in forms)
    return {f.token: 1 / (len(per_region) * per_region[f.region]) for f in forms}


def _expanded(arpa: str, cls: str, members: dict[str, float]) -> str:
    """A class n-gram written out as a word n-gram: every n-gram with ``cls`` is repeated for each member, the
    member's probability P(cls | history) * P(member | cls); back-off weights stay the class's. Where a member is
    also a plain word of the corpus ('goal'), the two probabilities are added."""
    orders: dict[int, dict[tuple[str, ...], list[float | None]]] = {}
    log_member = {w: float(np.log10(q)) for w, q in members.items()}
    n = 0
    for line in arpa.splitlines():
        head = re.match(r"\\(\d)-grams:", line)
        if head:
            n = int(head.group(1))
            orders[n] = {}
            continue
        fields = line.split()
        if not n or len(fields) < n + 1 or line.startswith("\\"):
            continue
        logp, words = float(fields[0]), fields[1:n + 1]
        bow = float(fields[n + 1]) if len(fields) > n + 1 else None
        options = [list(members) if w == cls else [w] for w in words]
        grams = [()]
        for opt in options:
            grams = [g + (w,) for g in grams for w in opt]
        for g in grams:
            p, b = logp + (log_member[g[-1]] if words[-1] == cls else 0.0), bow
            if g in orders[n]:
                old_p, old_b = orders[n][g]
                p = float(np.log10(10 ** p + 10 ** old_p))
                b = old_b if b is None else b if old_b is None else max(b, old_b)
            orders[n][g] = [p, b]
    out = ["\\data\\"] + [f"ngram {k}={len(v)}" for k, v in orders.items()]
    for k, grams in orders.items():
        out += ["", f"\\{k}-grams:"]
        out += [f"{p:.4f} {' '.join(g)}" + (f" {b:.4f}" if b is not None else "") for g, (p, b) in grams.items()]
    return "\n".join(out + ["", "\\end\\", ""])


def _jsgf(sentences: tuple[Sentence, ...], tokens: list[str]) -> str:
    """The corpus's clauses, said in any order and number; regions and numbers as rules."""
    clauses: Counter = Counter()
    for clause in (c for s in sentences for c in s):
        words, i = list(clause), 0
        while i < len(words):                  # a run of number words is one <number>
            j = _read_number(words, i)[1]
            if j > i:
                words[i:j] = [NUMBER_SLOT]
            i += 1
        clauses[" ".join(words)] += 1
    # pocketsphinx searches the grammar as one word graph: with the clauses the corpus has 10 times it
    # ran 50x slower than real time (a trial), with those it has 20 times it keeps up
    common = [c for c, n in clauses.items() if n >= GRAMMAR_MIN_COUNT]

    def alt(xs):
        return " | ".join(sorted(xs))
    return "\n".join([
        "#JSGF V1.0;", "grammar mission;",
        "public <mission> = <clause>+;",
        f"<clause> = {alt(common)};",
        f"<region> = {alt(tokens)};",
        # numbers as any run of number words: the full number grammar, inlined at every clause that has
        # one, makes a word graph pocketsphinx searches slower than real time
        f"<number> = ({alt(_NUMBER_WORDS - {'point'})})+ [point ({alt(_ONES[:10])})+];",
    ]) + "\n"


# --------------------------------------------------------------------------- recognition

@dataclass(frozen=True)
class Word:
    """One recognized word: as written, its posterior confidence, when it was said, the region it names."""
    text: str                    # as written in the transcript ("rescue area 1", "sixty")
    confidence: float            # posterior probability of the word, 0..1
    start_s: float
    end_s: float
    region: str | None = None    # the world region, when the word is a region name
    number: bool = False
    said: tuple[str, ...] = ()   # the words heard ("rescue", "area", "one"; "sixty")
    joins: bool = False          # a word of JOINS between two region names

    @property
    def critical(self) -> bool:
        """A region, a number or a word that turns the logic (an 'or' heard in a pause makes a list a
        choice; 'then' between two places a sequence) heard wrong flies a different mission: these are
        asked back when unsure."""
        return self.region is not None or self.number or self.text in CONNECTIVES or self.joins

    def to_dict(self) -> dict:
        """The word as the JSON transcript lists it."""
        return {"word": self.text, "confidence": round(self.confidence, 3), "start_s": round(self.start_s, 2),
                "end_s": round(self.end_s, 2), "region": self.region}


@dataclass(frozen=True)
class Doubt:
    """A place where a region may have been heard wrong though no posterior is low there: the
    recognizer's next-best readings name another region, or plain words sound like a region's name."""
    heard: str          # what the transcript has there ('' when it has nothing)
    other: str          # what another reading has there ('' when it has nothing)
    at_s: float
    kind: Literal["region", "join", "sounds"] = field(default="region", compare=False)


@dataclass(frozen=True)
class Transcript:
    """What the recognizer heard: the text for the translator, each word with its confidence, and the cost."""
    text: str                              # what goes to the translator (digits, region names as written)
    words: tuple[Word, ...]
    audio_s: float
    decode_s: float
    mode: str
    threshold: float = CONFIDENCE
    spelled: tuple[str, ...] = field(default=())   # vocabulary words the dictionary lacked (spelled out)
    doubt: Doubt | None = None             # another reading names another region, or words sound like one
    cpu_s: float = 0.0                     # the decoding thread's CPU time: what decode_s is without other load

    @property
    def confidence(self) -> float:
        """The least confident word's confidence (0 with no words)."""
        return min((w.confidence for w in self.words), default=0.0)

    @property
    def uncertain(self) -> tuple[Word, ...]:
        """The words heard below the confidence threshold."""
        return tuple(w for w in self.words if w.confidence < self.threshold)

    @property
    def questions(self) -> tuple[Word, ...]:
        """Region names, numbers and connectives heard with too little confidence to act on."""
        return tuple(w for w in self.uncertain if w.critical)

    @property
    def real_time_factor(self) -> float:
        """Decoding time over audio time."""
        return self.decode_s / self.audio_s if self.audio_s else 0.0

    @property
    def cpu_real_time_factor(self) -> float:
        """Decoding CPU time over audio time (on a shared CPU the wall time also counts others' work)."""
        return self.cpu_s / self.audio_s if self.audio_s else 0.0

    def to_dict(self) -> dict:
        """The transcript as `translate --audio --json` prints it."""
        return {"transcript": self.text, "confidence": round(self.confidence, 3), "mode": self.mode,
                "words": [w.to_dict() for w in self.words], "uncertain": [w.text for w in self.uncertain],
                "audio_s": round(self.audio_s, 2), "decode_s": round(self.decode_s, 3),
                "decode_cpu_s": round(self.cpu_s, 3)}


class Recognizer:
    """pocketsphinx with a vocabulary and language of one world; ``transcribe`` is thread-safe."""

    def __init__(self, world: World, mode: Mode = "lm", cache: Path | None = None, classes: Classes = CLASSES,
                 numbers: Numbers = NUMBERS, generated: int = GENERATED, **config):
        from pocketsphinx import Decoder, get_model_path
        self.world, self.mode = world, mode
        self.forms = {f.token: f for f in region_forms(world)}
        tokens = sorted(self.forms)
        if classes == "off":
            rng = random.Random(0)
            sentences = [_filled(s, tokens, rng) for s in corpus(generated)]
            sentences += [[t] for t in tokens]
        else:
            sentences = [[w for c in s for w in c] for s in corpus(generated)] + [[REGION_SLOT]] * len(tokens)
        vocab = sorted(({w for s in sentences for w in s} | _NUMBER_WORDS | {"and"}) - set(tokens) - {REGION_SLOT})
        self.numbers: dict[str, float] = {}
        if numbers == "class" and mode == "lm":
            sentences, self.numbers = _numbers_as_class(sentences)
        forms = [(f.token, f.written, f.region) for f in self.forms.values()]
        key = hashlib.sha256(json.dumps([VERSION, mode, classes, numbers, GRAMMAR_MIN_COUNT, forms, corpus(generated),
                                         bool(shutil.which("espeak-ng"))]).encode())
        key = key.hexdigest()[:16]
        folder = (cache or _cache_dir()) / key
        self.spelled = tuple(w for w in vocab if w not in self.forms and pronounce(w).how == "spelled")
        if not (folder / "done").exists():
            folder.mkdir(parents=True, exist_ok=True)
            lines = [f"{t} {f.phones}" for t, f in self.forms.items()]
            said = espeak_pronunciations([w for w in vocab if w not in self.forms and pronounce(w).how != "dictionary"])
            for w in vocab:
                if w not in self.forms:
                    phones = list(dict.fromkeys(pronounce(w).phones + ((said[w],) if w in said else ())))
                    lines += [f"{w if i == 0 else f'{w}({i + 1})'} {p}" for i, p in enumerate(phones)]
            lines += [f"{w} {' '.join(pronounce(x).phones[0] for x in w.split('_'))}" for w in self.numbers if "_" in w]
            (folder / "words.dict").write_text("\n".join(lines) + "\n", encoding="utf-8")
            if mode == "lm":
                arpa = _arpa(sentences)
                if classes != "off":
                    arpa = _expanded(arpa, REGION_SLOT, _members(list(self.forms.values()), classes))
                (folder / "mission.lm").write_text(arpa, encoding="utf-8")
                if self.numbers:      # pocketsphinx's own class n-gram: P(<number> | history) * P(member | <number>)
                    (folder / "numbers.classdef").write_text(
                        f"LMCLASS {NUMBER_SLOT}\n" + "".join(f"{w} {q:.6g}\n" for w, q in self.numbers.items())
                        + f"END {NUMBER_SLOT}\n", encoding="utf-8")
                    (folder / "mission.lmctl").write_text(
                        f"{{ numbers.classdef }}\nmission.lm mission {{ {NUMBER_SLOT} }}\n", encoding="utf-8")
            else:
                (folder / "mission.gram").write_text(_jsgf(corpus(), tokens), encoding="utf-8")
            (folder / "done").touch()
        self.folder = folder
        search = {"jsgf": str(folder / "mission.gram")} if mode != "lm" else \
            {"lmctl": str(folder / "mission.lmctl"), "lmname": "mission"} if self.numbers \
            else {"lm": str(folder / "mission.lm")}
        self._decoder = Decoder(hmm=get_model_path("en-us/en-us"), dict=str(folder / "words.dict"), bestpath=True,
                                loglevel="FATAL", **(DECODER | search | config))
        self._lock = threading.Lock()

    def transcribe(self, samples: np.ndarray) -> Transcript:
        """Decode 16 kHz mono samples into a transcript with per-word confidences."""
        pcm = (np.clip(samples, -1.0, 1.0) * 32767).astype("<i2").tobytes()
        with self._lock:
            t0, c0 = time.perf_counter(), time.thread_time()
            d = self._decoder
            d.start_utt()
            d.process_raw(pcm, full_utt=True)
            d.end_utt()
            segs = [(s.word, s.start_frame, s.end_frame, s.prob) for s in d.seg()] if d.hyp() else []
            others = [h.hypstr for h, _ in zip(d.nbest(), range(NBEST))] if segs else []
            decode_s, cpu_s = time.perf_counter() - t0, time.thread_time() - c0
        words, text = self._written(segs)
        words = _marked_joins(words)
        readings = [_marked_joins(self._written([(w, 0, 0, 1.0) for w in o.split()])[0]) for o in others]
        doubt = next(filter(None, (_doubt(words, r) for r in readings)), None) \
            or next(filter(None, (_join_doubt(words, r) for r in readings)), None) \
            or _sounds_like_region(words, list(self.forms.values()))
        return Transcript(text, tuple(words), len(samples) / SAMPLE_RATE, decode_s, self.mode, spelled=self.spelled,
                          doubt=doubt, cpu_s=cpu_s)

    def _written(self, segs: list[tuple[str, int, int, float]]) -> tuple[list[Word], str]:
        """Recognized words (word, first frame, last frame, posterior) -> the transcript's words and text:
        numbers read as digits, region tokens as the region's written name, pauses as commas."""
        words: list[Word] = []
        parts: list[str] = []
        pending: list[tuple[str, int, int, float]] = []     # plain words, numbers read in one go
        last_end = None

        def flush():
            said = [p[0] for p in pending]
            k = 0
            while k < len(said):
                digits, j = _read_number(said, k)
                run = pending[k:max(j, k + 1)]
                text = digits or said[k]
                words.append(Word(text, min(p[3] for p in run), run[0][1] * FRAME_S, (run[-1][2] + 1) * FRAME_S,
                                  number=bool(digits), said=tuple(p[0] for p in run)))
                parts.append(text)
                k += len(run)
            pending.clear()

        for word, start, end, prob in segs:
            word = re.sub(r"\(\d+\)$", "", word)
            if word.startswith("<") or word.startswith("["):      # <s>, </s>, <sil>, [NOISE]
                if word == "<sil>" and (end - start + 1) * FRAME_S >= PAUSE_S and last_end is not None:
                    flush()
                    if parts and not parts[-1].endswith(","):
                        parts[-1] += ","
                continue
            last_end = end
            if word in self.numbers and "_" in word:      # a number said as one token: its words
                pending += [(w, start, end, prob) for w in word.split("_")]
                continue
            if word in self.forms:
                flush()
                if words and words[-1].region and parts and not parts[-1].endswith(","):
                    parts[-1] += ","       # regions said one after another are a list, written with commas
                f = self.forms[word]
                words.append(Word(f.written, prob, start * FRAME_S, (end + 1) * FRAME_S, region=f.region,
                                  said=f.words))
                parts.append(f.written)
            else:
                pending.append((word, start, end, prob))
        flush()
        text = " ".join(parts).rstrip(",")
        for said, written in _WRITTEN_UNITS.items():
            text = re.sub(rf"(?<=\d) {said}\b", f" {written}", text)
        return words, text


def _phone_distance(a: list[str], b: list[str]) -> int:
    row = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        prev, row[0] = row[0], i
        for j, y in enumerate(b, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (x != y))
    return row[-1]


SOUNDS_LIKE = 1          # phones apart: small words this close to a region's name may be that region misheard
SOUNDS_LIKE_MIN = 4      # phones a name needs before small words can sound like it by chance less often


def _sounds_like_region(words: list[Word], forms: list[RegionForm]) -> Doubt | None:
    """The first run of one to three plain words that sounds like a region's name ('the to' and T2,
    "t two", one phone apart): the region may be what was said, lost among small words."""
    names = [(f, f.phones.split()) for f in forms]
    names = [(f, p) for f, p in names if len(p) >= SOUNDS_LIKE_MIN]
    for i in range(len(words)):
        for n in (1, 2, 3):
            run = words[i:i + n]
            if len(run) < n or any(w.region or w.number for w in run):
                break
            said = [x for w in run for x in w.said or (w.text,)]
            options = [""]
            for x in said:
                options = [f"{o} {p}" for o in options for p in pronounce(x).phones][:16]
            for f, phones in names:
                if min(_phone_distance(o.split(), phones) for o in options) <= SOUNDS_LIKE:
                    return Doubt(" ".join(w.text for w in run), f.written, run[0].start_s, "sounds")
    return None


def _doubt(best: list[Word], other: list[Word]) -> Doubt | None:
    """The first place where another reading of the recording names other regions than the
    transcript, or None where they name the same ones in the same order. Numbers and connectives
    are left to their posteriors: read two ways they cost far more missions asked back for the
    missions they saved (docs/benchmarks.md, Spoken missions)."""
    a, b = [w for w in best if w.region], [w for w in other if w.region]
    for op, i1, i2, j1, j2 in difflib.SequenceMatcher(None, [w.region for w in a], [w.region for w in b],
                                                      autojunk=False).get_opcodes():
        if op != "equal":
            heard = " ".join(w.text for w in a[i1:i2])
            at = a[i1].start_s if i1 < len(a) else a[-1].end_s if a else 0.0
            return Doubt(heard, " ".join(w.text for w in b[j1:j2]), at)
    return None


def _marked_joins(words: list[Word]) -> list[Word]:
    """The words of JOINS between two region names marked (a list or a sequence of visits turns on them)."""
    at = [i for i, w in enumerate(words) if w.region]
    between = {i for a, b in zip(at, at[1:]) for i in range(a + 1, b)}
    return [replace(w, joins=True) if i in between and w.text in JOINS else w for i, w in enumerate(words)]


def _gaps(words: list[Word]) -> list[tuple[list[Word], str]]:
    """Between each two region names: the words there, and how they join the two: "sequence", "choice" or "list"
    (an 'and', a comma or nothing)."""
    at = [i for i, w in enumerate(words) if w.region]
    out = []
    for a, b in zip(at, at[1:]):
        joins = {w.text for w in words[a + 1:b] if w.joins}
        out.append((words[a + 1:b], "sequence" if joins & SEQUENCE else "choice" if "or" in joins else "list"))
    return out


def _join_doubt(best: list[Word], other: list[Word]) -> Doubt | None:
    """Where another reading names the same regions but joins two of them otherwise ('and' / 'then':
    a list or a sequence), the first such place."""
    if [w.region for w in best if w.region] != [w.region for w in other if w.region]:
        return None
    for (between, a), (others, b) in zip(_gaps(best), _gaps(other)):
        if a != b:
            said = lambda ws: " ".join(w.text for w in ws if w.joins)
            return Doubt(said(between), said(others), between[0].start_s if between else 0.0, "join")
    return None


def _cache_dir() -> Path:
    base = os.environ.get("SKYSPEC_CACHE") or os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "skyspec" / "speech"


def enrolled_path() -> Path:
    """Where this user's speaker enrollment (an MLLR transform of the acoustic model, gcs/speech_enroll.py) lives."""
    return _cache_dir() / "enrolled" / "mllr_matrix"


def enrolled() -> Path | None:
    """This user's enrolled transform, if the operator has enrolled."""
    path = enrolled_path()
    return path if path.exists() else None


_RECOGNIZERS: dict[tuple, Recognizer] = {}
_RLOCK = threading.Lock()


def recognizer(world: World, mode: Mode = "lm") -> Recognizer:
    """One per world content and mode per process (and enrollment: the operator's transform when there is one); on
    disk the model is rebuilt only when they change."""
    transform = enrolled()
    key = (mode, tuple((r.name, tuple(r.aliases)) for r in world.regions), transform and transform.stat().st_mtime)
    with _RLOCK:
        if key not in _RECOGNIZERS:
            _RECOGNIZERS[key] = Recognizer(world, mode, **({"mllr": str(transform)} if transform else {}))
        return _RECOGNIZERS[key]


# --------------------------------------------------------------------------- audio files

def load_audio(path: str | Path) -> np.ndarray:
    """A recording -> 16 kHz mono float samples in [-1, 1]. Other rates and channel counts are
    converted; a file that is no audio, is empty or holds no speech is refused with the reason."""
    import soundfile
    path = str(path)
    try:
        data, rate = soundfile.read(path, dtype="float32", always_2d=True)
    except (RuntimeError, soundfile.LibsndfileError, OSError) as e:
        raise InputError(f"cannot read {path} as audio: {e}", where=path,
                         expected="a WAV (or FLAC/OGG) recording") from None
    if data.shape[0] == 0:
        raise InputError(f"{path} holds no samples", where=path, expected="a recording of the spoken mission")
    return check_speech(to_16k_mono(data, rate), path)


def to_16k_mono(data: np.ndarray, rate: int) -> np.ndarray:
    """Audio as the recognizer takes it: mono (channels averaged), resampled to 16 kHz."""
    mono = data.mean(axis=1) if data.ndim == 2 else data
    if rate != SAMPLE_RATE:
        from math import gcd

        from scipy.signal import resample_poly
        g = gcd(int(rate), SAMPLE_RATE)
        mono = resample_poly(mono, SAMPLE_RATE // g, int(rate) // g)
    return np.asarray(mono, dtype=np.float32)


def loudest_dbfs(samples: np.ndarray, window_s: float = 0.03) -> float:
    """The loudest 30 ms window's level in dBFS (the level meter and the silence check)."""
    n = max(1, int(window_s * SAMPLE_RATE))
    frames = samples[: len(samples) // n * n].reshape(-1, n) if len(samples) >= n else samples.reshape(1, -1)
    rms = np.sqrt(np.mean(np.square(frames, dtype=np.float64), axis=1)).max()
    return float(20 * np.log10(max(rms, 1e-10)))


def check_speech(samples: np.ndarray, where: str) -> np.ndarray:
    """The samples, or a located error when the recording is silent."""
    level = loudest_dbfs(samples)
    if level < SILENCE_DBFS:
        raise InputError(f"{where} is silent (its loudest 30 ms is {level:.0f} dBFS, speech is above "
                         f"{SILENCE_DBFS:.0f} dBFS)", where=where, expected="a recording of the spoken mission")
    return samples


def transcribe_file(path: str | Path, world: World, mode: Mode = "lm") -> Transcript:
    """Transcribe a recording for the world; a located error when no word was recognized."""
    t = recognizer(world, mode).transcribe(load_audio(path))
    if not t.words:
        raise InputError(f"no words were recognized in {path}", where=str(path),
                         expected="a recording of the spoken mission")
    return t


def ask_back(t: Transcript, where: str, strict: bool = False) -> None:
    """Raise the question for the first region name, number or connective heard with too little
    confidence, else for the first place a region may be misheard (another reading names another
    region there, or small words sound like one: 'the to' for T2); ``strict`` (nobody
    reads the transcript before it flies): first for any word heard unsure."""
    unsure = t.uncertain if strict else t.questions
    if unsure:
        w = unsure[0]
        what = f"the region name {w.text!r}" if w.region else f"the number {w.text!r}" if w.number \
            else f"the word {w.text!r}"
        raise InputError(f"unsure of {what} at {w.start_s:.1f} s (confidence {w.confidence:.2f} < {t.threshold}): "
                         f"heard {t.text!r}", where=where,
                         expected=f"a clearer recording, or the instruction typed; did you say {w.text!r}?")
    if t.doubt:
        d = t.doubt
        heard, other = repr(d.heard) if d.heard else "nothing", repr(d.other) if d.other else "nothing"
        raise InputError(f"unsure at {d.at_s:.1f} s: heard {heard} there, but it may be {other}: "
                         f"heard {t.text!r}", where=where,
                         expected=f"a clearer recording, or the instruction typed; did you say {heard} or {other}?")
