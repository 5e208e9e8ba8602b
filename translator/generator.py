"""Varied, correct (sentence, STL) pairs: the dataset's five families by re-filling its own
(training-split) sentences, and the mission families operators use that the dataset lacks,
composed clause by clause. Bounds are steps; durations may be written in seconds or minutes
and are converted by ``units.to_steps`` before the model sees them (the label is in steps)."""
from __future__ import annotations

import random
import re
from dataclasses import dataclass

from skyspec.missions import stl

from . import lexicon as lex
from .data import Pair, Template, fill, make_template

A, E, G, N, U = stl.Atom, stl.Eventually, stl.Always, stl.Not, stl.Until

COLOURS = "red blue green yellow white black gray grey orange purple brown silver teal cream pink golden".split()
SIDES = "left right north south east west upper lower front rear main old new central".split()
THINGS = ("tower roof helipad antenna mast water tank bridge pier dock gate checkpoint hangar depot warehouse "
          "clinic school field parking lot crane chimney silo barn greenhouse pylon substation quarry lake "
          "shore beacon relay station fuel point rooftop stairwell courtyard fountain plaza tent camp "
          "landing pad loading bay container shed marker buoy").split()
CODES = ["R_s{}", "T{}", "WP{}", "NFZ{}", "zone {}", "area {}", "sector {}", "site {}", "pad {}", "R_nf{}",
         "waypoint {}", "target {}", "checkpoint {}", "rescue area {}", "search area {}", "building {}"]
SYLL = "ka lo mi ra ve tu no si de ban gor lin tas mer pol dun fey zor qui wex".split()
GROUPS = [("no-fly zones", "no_fly"), ("no fly zones", "no_fly"), ("obstacles", "obstacle"),
          ("no-fly areas", "no_fly"), ("restricted airspace zones", "no_fly")]


def random_name(rng: random.Random, pool: list[str]) -> str:
    r = rng.random()
    if r < 0.35 and pool:
        return rng.choice(pool)
    if r < 0.55:
        return rng.choice(CODES).format(rng.choice([rng.randint(1, 9), rng.randint(1, 30), rng.choice("ABCDEF")]))
    if r < 0.7:
        word = "".join(rng.choice(SYLL) for _ in range(rng.randint(2, 3)))
        return f"{word} {rng.choice(THINGS)}" if rng.random() < 0.6 else word
    parts = [rng.choice(COLOURS + SIDES)] if rng.random() < 0.8 else []
    if rng.random() < 0.3:
        parts.append(rng.choice(SIDES))
    parts.append(rng.choice(THINGS))
    return " ".join(parts)


def distinct_names(rng: random.Random, pool: list[str], k: int) -> list[str]:
    out: list[str] = []
    while len(out) < k:
        n = random_name(rng, pool)
        if all(n not in o and o not in n for o in out):
            out.append(n)
    return out


# --------------------------------------------------------------------------- dataset families

def from_templates(templates: list[Template], rng: random.Random, n: int, pool: list[str]) -> list[Pair]:
    out = []
    while len(out) < n:
        t = rng.choice(templates)
        k = len(_slots(t.formula))
        deadline = rng.choice([rng.randrange(10, 130, 10), rng.randint(8, 300)])
        nums = [deadline] + [rng.choice([2, 3, 5, 5, 8, 10, 10, 15, 20, 25, 30][: 5 + rng.randint(0, 6)])
                             for _ in t.numbers[1:]]
        nums = [v if v < deadline or i == 0 else max(1, deadline // 4) for i, v in enumerate(nums)]
        p = fill(t, distinct_names(rng, pool, k), nums[: len(t.numbers)])
        if p is not None:
            out.append(p)
    return out


def _slots(f: stl.Formula) -> set[str]:
    return {a for a in stl.atoms(f)}


# --------------------------------------------------------------------------- extended families
#
# Operators write the same clause in many registers (imperative, radio shorthand, questions,
# passive, deadline first); the model is trained from scratch and only knows what it has seen,
# so every clause is drawn from many phrasings.  Every phrasing keeps the label conventions of
# translator/model/README.md, and atoms stay verbatim (an article may precede a name).

_NUMWORD = {3: "three", 5: "five", 8: "eight", 10: "ten", 15: "fifteen", 20: "twenty", 30: "thirty",
            40: "forty", 50: "fifty", 60: "sixty", 90: "ninety"}


def _dur(rng: random.Random, steps: int) -> str:
    """A duration in steps written the way operators write it (dt = 1 s); every form is one
    ``units.to_steps`` converts back to exactly ``steps``."""
    forms = [f"{steps} seconds", f"{steps} secs", f"{steps} sec", f"{steps} s", f"{steps}s",
             f"{steps} steps", f"{steps} timesteps", f"{steps} time steps"]
    if steps in _NUMWORD:
        forms += [f"{_NUMWORD[steps]} seconds", f"{_NUMWORD[steps]} secs"]
    if steps == 30:
        forms += ["half a minute"] * 3
    if steps % 60 == 0:
        m = steps // 60
        unit = ["minutes", "mins", "min"] if m > 1 else ["minute", "min"]
        forms += [f"{m} {u}" for u in unit] * 2
        if m == 1:
            forms += ["a minute", "one minute"] * 2
        elif m in _NUMWORD:
            forms += [f"{_NUMWORD[m]} minutes"] * 2
    elif steps % 30 == 0 and steps > 60:
        forms += [f"{steps / 60:g} minutes", f"{steps / 60:g} min"]
    return rng.choice(forms)


# A deadline after the task ("reach A within 90 s"); the terse postfix forms would be ambiguous
# after a hold duration ("hover 10 s, 60 s max"), so `clear` leaves them out.
_WITHIN = ["within {d}", "within {d}", "in {d}", "in under {d}", "in less than {d}", "under {d}", "no later than {d}",
           "by {d}", "before {d}", "inside {d}", "inside of {d}", "in no more than {d}", "within the first {d}",
           "within {d} of launch", "within {d} from takeoff", "with a {d} deadline", "with a time limit of {d}",
           "within a {d} window", "in the next {d}", "NLT {d}",
           "within {d} of takeoff", "within {d} after launch",
           "within {d} of the mission kicking off", "within {d} of wheels up", "inside a {d} window", "within a {d} time limit",
           "within a time budget of {d}", "on a {d} clock", "before the {d} mark", "by the {d} mark",
           "before the clock hits {d}", "before the timer reaches {d}", "by T+{d}", "no later than T+{d}",
           "no later than {d} into the flight", "no later than {d} after takeoff",
           "at the latest {d} after launch", "by {d} at the latest", "at the latest by {d}", "in {d} or less",
           "in at most {d}", "in no longer than {d}", "taking no more than {d}", "taking no longer than {d}",
           "using no more than {d}", "in the first {d} of flight", "within the first {d} of the mission",
           "sometime in the next {d}", "at some point in the next {d}", "any time within {d}",
           "at any point before the {d} mark", "within {d} total", "within {d} of flight time",
           "within the allotted {d}", "within {d} from launch", "within {d} from now", "with a {d} cutoff",
           "with a hard limit of {d}", "against a {d} deadline", "under a {d} limit", "NLT T+{d}",
           "by no later than {d}", "before {d} is up", "in less than {d} total"]
_WITHIN_TERSE = ["{d} max", "{d} tops", "- {d} max", "({d} max)", ", {d} max", "at most {d}", "max {d}",
                 ", deadline {d}", ", time limit {d}", "{d} or less", ", you have {d}",
                 "{d} or under", "{d} or sooner", ", {d} limit", "({d} limit)", "[{d} max]", "- {d} tops",
                 ", {d} tops", ", {d} on the clock", ", clock {d}", ", window {d}", ", {d} window", ", {d} budget",
                 ", NTE {d}", "/ {d} max", ", no more than {d}", ", {d} cap", ", {d} allowed", ", {d} at the latest",
                 ", {d} latest", ", latest {d}", "(deadline {d})", "- deadline {d}", ", {d} hard limit",
                 ", limit {d}", "{d} at most", ", max of {d}", "- no more than {d}", ", hard stop at {d}",
                 ", cutoff {d}", "(within {d})", ", done in {d} or less"]
# A deadline before the task ("In 90 s, reach A"); the clause then no longer starts with a verb.
_LEAD = ["in {d}, ", "within {d}, ", "you have {d}: ", "you have {d} to ", "time limit {d}: ", "deadline {d}. ",
         "{d} max: ", "{d} window: ", "under {d}: ", "inside {d}, ", "no later than {d}, ", "over the next {d}, ",
         "in the next {d}, ", "max {d} - ", "clock is {d}. ", "T+{d} latest: ", "by {d}, ", "by {d} ",
         "{d} for the whole run. ", "{d} for the whole mission. ", "{d} total. ", "{d} end to end. ",
         "you have {d} in all. ", "overall limit {d}. ", "{d} for the lot: ",
         "you've got {d} to ", "you get {d} to ", "take no more than {d} to ", "within the next {d}, ",
         "{d} on the clock: ", "{d} on the clock - ", "with a {d} limit, ", "with a {d} deadline, ",
         "on a {d} clock, ", "time budget {d}: ", "max time {d}. ", "within {d} of launch, ", "by T+{d}, ",
         "no later than T+{d}, ", "NLT {d}, ", "NLT T+{d}: ", "your window is {d}: ", "window {d}. ", "limit: {d}. ",
         "deadline: {d}. ", "you have up to {d} to ", "in no more than {d}, ", "in less than {d}, ", "in under {d}, ",
         "within a {d} window, ", "{d} is all you get: ", "{d} is the limit: ", "we have {d}: ", "we've got {d} - ",
         "we need this done in {d}: ", "{d} to complete: ", "{d} deadline: ", "{d} limit - ", "hard deadline {d}: ",
         "hard limit of {d}: ", "tight window, {d}: ", "total time {d}: ", "time allowed: {d}. ",
         "allotted time {d}. ", "sometime in the next {d}, ", "at some point in the next {d}, ",
         "before the {d} mark, ", "before {d} is up, ", "within {d} from takeoff, ", "you have no more than {d} to ",
         "no more than {d}: "]
# A deadline as its own sentence after the task.
_AFTER = [". Deadline {d}", ". Time limit {d}", ". You have {d}", ", and do it within {d}",
          ". Must be done within {d}", ". Complete within {d}", ". Window is {d}", "; clock is {d}",
          ", all inside {d}", ". Be done in {d}",
          ". Needs doing within {d}", ". Get it done in {d}", ". Have it done by {d}", ". Done by T+{d}",
          ". Need it within {d}", "; deadline is {d}", "; time limit is {d}", " - deadline {d}", " - you've got {d}",
          ". Time allowed: {d}", ". Time budget {d}", ". Hard deadline {d}", ". Don't take longer than {d}",
          ". Take no more than {d}", ". That needs to happen within {d}", ". We need that within {d}",
          ". Finish no later than {d}", ". Wrap it up within {d}", ", and be done by {d}",
          ", finishing no later than {d}", ", completing within {d}", " and finish inside {d}", ". The window is {d}",
          ". Limit is {d}", ". Clock runs from launch, {d} total", "; NLT {d}", ". NLT T+{d}", " (deadline {d})",
          " (within {d})", ". All of it inside {d}", ". Should be done inside {d}",
          ". You've got {d} for this", ", all before the {d} mark"]
_AFTER_TERSE = [". {d} max", " - {d} tops",
                ". {d} limit", " ({d} max)", " - {d} or less", ". Max {d}", "; {d} tops", ". {d} or under",
                " [{d} max]", ". No more than {d}", ". {d} at most", " / {d} max", ". {d} latest",
                " - {d} is the limit", "; max {d}", " - NTE {d}"]


def _within(rng: random.Random, T: int, clear: bool = False) -> str:
    pool = _WITHIN if clear else _WITHIN + _WITHIN_TERSE
    return rng.choice(pool).format(d=_dur(rng, T))


@dataclass
class Clause:
    text: str
    formula: list[stl.Formula]
    verb: bool = True     # starts with an imperative verb, so "Please " or "I need you to " may precede it


def _task(rng: random.Random, verbal: list[str], free: list[str], T: int, clear: bool = False, **slots) -> tuple[str, bool]:
    """A task phrase: either a verb-first body given its deadline after, before or as a separate
    sentence, or a free form (question, passive, fragment) that carries its own deadline {W}/{d}."""
    if free and rng.random() < len(free) / (len(free) + len(verbal)):
        t = rng.choice(free)
        return t.format(W=_within(rng, T, clear), d=_dur(rng, T), **slots), False
    body = rng.choice(verbal).format(**slots)
    r = rng.random()
    if r < 0.6:
        w = _within(rng, T, clear)
        return (body.rstrip(",") if w.startswith(",") else body + " ") + w, True
    body = body.rstrip(",")     # "check A, any order," reads whole only before a trailing deadline
    if r < 0.8:
        return rng.choice(_LEAD).format(d=_dur(rng, T)) + body, False
    return body + rng.choice(_AFTER + ([] if clear else _AFTER_TERSE)).format(d=_dur(rng, T)), True


def _the(rng: random.Random, n: str) -> str:
    return ("the " + n) if rng.random() < 0.4 else n


def _list(rng: random.Random, names: list[str]) -> str:
    art = rng.random() < 0.3
    ns = [("the " + n if art else n) for n in names]
    if len(ns) == 2 and rng.random() < 0.3:
        return rng.choice(["both {} and {}", "{} along with {}", "{} plus {}", "{} + {}"]).format(*ns)
    if rng.random() < 0.15:
        return rng.choice([" / ", " & ", " + "]).join(ns)
    return ", ".join(ns[:-1]) + rng.choice([" and ", ", and ", " & ", ", "]) + ns[-1]


_REACH_V = ["reach {a}", "fly to {a}", "get to {a}", "go to {a}", "head to {a}", "head over to {a}", "proceed to {a}",
            "make your way to {a}", "navigate to {a}", "move to {a}", "travel to {a}", "arrive at {a}",
            "get over {a}", "be over {a}", "be at {a}", "overfly {a}", "fly over {a}", "push to {a}",
            "transit to {a}", "reposition to {a}", "get eyes on {a}", "recce {a}", "tag {a}", "hit {a}",
            "visit {a}", "check {a}", "inspect {a}", "get above {a}", "fly out to {a}", "route to {a}",
            "get the drone to {a}", "put the UAV over {a}",
            "pop over to {a}", "nip over to {a}", "swing by {a}", "stop by {a}", "drop by {a}", "pass over {a}",
            "make a pass over {a}", "do a flyover of {a}", "do a flyby over {a}", "get over to {a}", "get out to {a}",
            "run out to {a}", "hop over to {a}", "take off and head to {a}", "launch and fly to {a}",
            "depart for {a}", "set course for {a}", "steer for {a}", "vector to {a}", "divert to {a}",
            "redirect to {a}", "relocate to {a}", "advance to {a}", "press on to {a}", "push out to {a}",
            "make for {a}", "head for {a}", "go check on {a}", "go take a look at {a}", "take a look at {a}",
            "check on {a}", "check out {a}", "scout {a}", "scout out {a}", "investigate {a}", "examine {a}",
            "do a recon of {a}", "conduct a recon of {a}", "carry out an overflight of {a}", "get a visual on {a}",
            "get a look at {a}", "get imagery of {a}", "arrive over {a}", "show up at {a}", "fly directly to {a}",
            "proceed direct to {a}", "go direct to {a}", "respond to {a}", "deploy to {a}", "attend {a}",
            "get overhead {a}", "be overhead {a}", "get on top of {a}", "get on station over {a}",
            "go and have a look at {a}", "fly out and check {a}", "get a shot of {a}", "deliver the package to {a}",
            "make a delivery to {a}", "fly up to {a}", "come over to {a}", "go {a}"]
_REACH_F = ["can you get to {a} {W}?", "could you fly to {a} {W}?", "can you be over {a} {W}?",
            "{a} must be reached {W}", "{a} needs to be visited {W}", "{a} has to be reached {W}",
            "eyes on {a} {W}", "need eyes on {a} {W}", "I need you at {a} {W}", "I want the drone over {a} {W}",
            "target is {a}; be there {W}", "objective {a}, {d} max", "destination: {a}, {W}",
            "{a}, {d} max", "{a} {W}", "we need the UAV at {a} {W}",
            "would you head to {a} {W}?", "any chance you can get to {a} {W}?", "are you able to reach {a} {W}?",
            "can the drone make it to {a} {W}?", "could you please get eyes on {a} {W}?",
            "can we get the UAV over {a} {W}?", "{a} is to be reached {W}", "{a} should be overflown {W}",
            "{a} to be visited {W}", "a visit to {a} is required {W}", "an overflight of {a} is needed {W}",
            "inspection of {a} {W}", "overflight of {a}, {W}", "recon of {a}, {W}", "flyover of {a} required {W}",
            "quick look at {a} {W}, please", "{a} is the target, {W}", "{a} is your destination; get there {W}",
            "the job is to get to {a} {W}", "all I need is the drone at {a} {W}", "just need a look at {a} {W}",
            "want you overhead {a} {W}", "{a}: get there {W}", "{a} - be overhead {W}", "next stop {a}, {W}",
            "straight to {a}, {W}", "direct to {a}, {W}", "{a} needs a visit {W}", "UAV to {a}, {W}",
            "send the drone to {a} {W}", "take the drone over to {a} {W}", "make sure you reach {a} {W}",
            "make sure the drone gets to {a} {W}", "be sure to hit {a} {W}", "ensure {a} is reached {W}",
            "the aircraft shall reach {a} {W}", "the UAV is to proceed to {a} {W}",
            "the drone needs to arrive at {a} {W}", "arrival at {a} required {W}", "get me a visual of {a} {W}",
            "I would like the drone to get to {a} {W}", "if you could get over {a} {W}, that would be great",
            "you've got {d} to get to {a}", "{d} to reach {a}", "get to {a}; {d} is the limit", "{a} in {d} or less",
            "{a} by T+{d}", "over {a} no later than {d}", "pls get to {a} {W}", "drone must go to {a} {W}",
            "we need a look at {a} {W}", "the drone has to be at {a} {W}", "how fast can you get to {a}? {d} max",
            "show me {a} {W}", "{a}, {d} is all you have", "{a} please, {W}", "we would like eyes over {a} {W}",
            "your destination is {a}, {W}", "head to {a} and report on arrival, {W}"]


def reach(rng, a, T):
    text, verb = _task(rng, _REACH_V, _REACH_F, T, a=_the(rng, a))
    return Clause(text, [E(0, T, A(a))], verb)


_COVER_V = ["search {l}", "visit {l} in any order", "cover {l}", "inspect each of {l}", "survey {l}",
            "check {l}, any order,", "fly over {l}", "sweep {l}", "scan {l}", "recce {l}", "overfly {l}",
            "tag {l}", "hit {l}", "visit all of {l}", "visit every one of {l}", "search each of {l}",
            "clear {l}", "get eyes on {l}", "check out {l}", "have a look at {l}", "do a pass over {l}",
            "photograph {l}", "map {l}", "image {l}", "visit {l} in whatever order you like",
            "cover {l}, order doesn't matter,", "search {l} in any sequence", "hit {l}, any order,",
            "fly a sweep over {l}", "sweep through {l}", "search all of {l}",
            # "sequence" / "first" without an order: still coverage, not an ordered chain
            "check {l}, any sequence,", "visit {l}, sequence at your discretion,", "survey {l}, whichever first,",
            "cover {l} in whatever sequence suits", "search {l}, sequence up to you,", "inspect {l}, no set sequence,",
            "check all of {l}", "look at each of {l}", "inspect all of {l}", "go to all of {l}", "fly to each of {l}",
            "get to all of {l}", "get over each of {l}", "visit each of {l}", "survey all of {l}",
            "image each of {l}", "photograph all of {l}", "search through {l}", "run a search over {l}",
            "do a sweep of {l}", "conduct a search of {l}", "perform a survey of {l}", "carry out inspections of {l}",
            "comb {l}", "work through {l} in any order", "knock out {l} in any order", "tick off {l}, any order,",
            "cover {l} in no particular order", "visit {l} in no particular order", "visit {l}, order is up to you,",
            "make the rounds of {l}", "hit all of {l}", "tag each of {l}", "look over {l}",
            "take a look at each of {l}", "get eyes on each of {l}", "overfly each of {l}",
            "fly over every one of {l}", "search {l}, in whatever order is quickest,",
            "visit {l} in the most efficient order", "survey {l}, order is your call,",
            "inspect {l} in any order you like", "sweep {l}, no particular order,",
            "cover {l}, sequence doesn't matter,", "recon {l}", "scout {l}", "check on {l}", "pass over {l}",
            "do flyovers of {l}", "get imagery of {l}", "collect imagery over {l}", "map out {l}",
            "do a mapping run over {l}", "thermal-scan {l}", "look for survivors at {l}",
            "search {l} for the missing hiker", "check {l} for hot spots", "inspect {l} for damage",
            "check the crops at {l}", "inspect the turbines at {l}", "check the power lines at {l}",
            "grab shots of {l}", "get round all of {l}", "cover every one of {l}",
            "hit {l}, doesn't matter which order,", "go to {l}, no matter the order,"]
_COVER_F = ["can you search {l} {W}?", "could you sweep {l} {W}?", "{l} must each be visited {W}",
            "{l} all need to be searched {W}", "{l} need to be covered {W}", "I need {l} searched {W}",
            "eyes on {l} {W}", "search areas: {l}, {W}", "targets {l}, any order, {W}",
            "{l}: sweep all, {d} max", "I want {l} checked {W}", "{l}, any sequence, {W}",
            "{l} in any sequence, {W}", "{l}, whichever first, {W}",
            "{l}, in any order, {W}", "all of {l} {W}", "each of {l} needs a visit {W}",
            "every one of {l} must be checked {W}", "search of {l} required {W}", "inspection of {l} {W}",
            "can you get to all of {l} {W}?", "could you check {l} for me {W}?", "is it possible to cover {l} {W}?",
            "any chance of a look at {l} {W}?", "I need eyes on all of {l} {W}", "want all of {l} covered {W}",
            "{l} are to be searched {W}", "{l} are all to be visited {W}", "{l} should each be checked {W}",
            "{l} - search each, any order, {W}", "targets: {l}. Any order, {W}", "areas to check: {l} ({d} max)",
            "sites: {l}; any order; {W}", "visit list: {l}, {W}", "I want photos of {l} {W}",
            "need imagery of {l} {W}", "get me eyes on {l} {W}", "{l}: check them all {W}",
            "{l} - all need a look {W}", "{l} each need a pass {W}", "coverage of {l} required {W}",
            "full coverage of {l} {W}", "a sweep of {l}, any order, {W}", "a look at each of {l} {W}",
            "every one of {l} visited {W}", "{l}, all of them, {d} tops",
            "{l} - whatever order, just get them all {W}", "do {l} in whatever order, {W}",
            "search tasking: {l}, order at your discretion, {W}", "the drone must visit each of {l} {W}",
            "the UAV shall survey {l} {W}, in any order", "send the drone over {l} {W}",
            "make sure {l} all get checked {W}", "ensure each of {l} is visited {W}",
            "you've got {d} to get round {l}", "{d} to cover {l}, any order", "{l} in {d} or less, any order",
            "{l}: all of them {W}, order not important", "how about a quick sweep of {l} {W}?",
            "could the drone check on {l} {W}?", "pls check {l} {W}", "{l} need looking at {W}",
            "{l} all want checking {W}", "we need {l} surveyed {W}"]


def coverage(rng, names, T):
    text, verb = _task(rng, _COVER_V, _COVER_F, T, l=_list(rng, names))
    return Clause(text, [E(0, T, A(n)) for n in names], verb)


def _seq(rng: random.Random, ns: list[str]) -> str:
    """An ordered list of 2-3 names in one of the ways operators state an order."""
    if len(ns) == 2:
        a, b = ns
        forms = ["first {a}, then {b}", "{a} first and {b} after", "{a} first, then {b}", "{a}, then {b}",
                 "{a} and then {b}", "{a} -> {b}", "{a} before {b}", "{a}, followed by {b}", "1) {a} 2) {b}",
                 "{a}, after that {b}", "start at {a}, finish at {b}", "{a} then {b}",
                 "leg 1 {a}, leg 2 {b}",
                 # the order given by a connective after the first name, or by ordinals (never
                 # "{b} second": "site 7 second" would read as a duration)
                 "{a} and only after that {b}", "{a}, and only then {b}", "{a} and only then {b}",
                 "{a}, only after that {b}", "{a} and after that {b}", "{a}, and afterwards {b}",
                 "{a} and subsequently {b}", "{a}, then on to {b}", "{a}, {b} next", "{a}, {b} after that",
                 "first {a}, second {b}", "{a} first, {b} next", "first {a}, after that {b}",
                 "start with {a}, end with {b}", "begin at {a}, end at {b}", "{a} to {b}, in that order",
                 "{a} first, {b} afterwards", "{a}, and once that's done, {b}", "{a}; when finished there, {b}",
                 "begin with {a}, then move on to {b}", "{a} and then on to {b}", "{a} followed by {b}",
                 "{a} then onward to {b}", "initially {a}, then {b}", "{a} to start, {b} to finish",
                 "stop 1: {a}, stop 2: {b}", "{a} => {b}", "{a} --> {b}", "{a}, and next {b}",
                 "{a} first, and when you're done there, {b}", "{a}, then proceed to {b}",
                 "{a}, then continue on to {b}", "{a}, then straight on to {b}", "{a} ahead of {b}",
                 "{a} prior to {b}", "{a} first and {b} later", "{a} and {b}, in that order",
                 "{a} and {b} in that sequence", "{a}, {b} - in that order", "{a} and afterwards {b}",
                 "{a}, and when that's complete, {b}", "{a} and, after that, {b}", "{a}, thereafter {b}",
                 "{a}, with {b} after it", "{a}, later {b}", "{a} then over to {b}", "{a}, then across to {b}",
                 "{a} first - {b} last", "{a} to begin with, then {b}", "{a} up front, {b} at the end",
                 "{a} at the start and {b} at the end", "opening with {a}, closing with {b}",
                 "{a} before moving on to {b}", "{a} before heading to {b}", "{a} before going on to {b}",
                 "{a} and, once done, {b}", "{a}, and {b} right after", "{a} and then finally {b}",
                 "{a} first then {b}", "1st {a}, 2nd {b}", "{a}, then {b}, in that order",
                 "{a} and from there to {b}", "{a}, from there on to {b}", "{a}, then carry on to {b}",
                 "{a} followed later by {b}", "{a}, next up {b}", "{a} then {b}, that order"]
        return rng.choice(forms).format(a=a, b=b)
    a, b, c = ns
    forms = ["first {a}, then {b}, finally {c}", "{a} -> {b} -> {c}", "{a}, {b}, then {c}",
             "start at {a}, then {b}, finish at {c}", "{a} first, then {b}, and {c} last", "1) {a} 2) {b} 3) {c}",
             "{a}, then {b}, then {c}", "{a} then {b} then {c}", "{a}, followed by {b}, followed by {c}",
             "{a}, next {b}, and finally {c}", "{a} before {b} before {c}",
             "1. {a}, 2. {b}, 3. {c}", "leg 1 {a}, leg 2 {b}, leg 3 {c}", "{a}, after that {b}, and lastly {c}",
             "first {a}, second {b}, third {c}", "{a} first, {b} next, {c} last", "{a} first, then {b}, {c} third",
             "{a}, and only after that {b}, and then {c}", "{a}, then {b}, and only then {c}",
             "start with {a}, then {b}, end with {c}", "begin at {a}, continue to {b}, end at {c}",
             "start at {a}, then {b}, and finish at {c}", "{a}, next {b}, last {c}", "{a}, subsequently {b}, finally {c}",
             "{a}, then on to {b}, then {c}", "{a} to {b} to {c}, in that order", "from {a} to {b} to {c}, in order",
             "{a}, then {b}, and finally {c}", "first {a}, next {b}, last {c}",
             "{a} first, {b} after that, {c} at the end", "{a} => {b} => {c}", "{a} --> {b} --> {c}",
             "stop 1: {a}, stop 2: {b}, stop 3: {c}", "begin with {a}, move on to {b}, wrap up at {c}",
             "{a} and then {b} and then {c}", "{a}, then on to {b}, and lastly {c}", "{a}, {b}, {c}, in that order",
             "{a}, {b} and {c} in that sequence", "{a} to start, {b} in the middle, {c} to finish",
             "{a} first, {b} in between, {c} last", "{a} followed by {b} and then {c}", "{a}, next {b}, then {c}",
             "{a}; after it {b}; finally {c}", "{a}, then {b}, ending at {c}",
             "from {a}, on to {b}, and finally {c}", "opening at {a}, then {b}, closing at {c}",
             "{a}, then {b}, then finish with {c}", "{a} first then {b} then {c}", "1st {a}, 2nd {b}, 3rd {c}",
             "{a} -> {b}, then {c}", "{a}, and after that {b}, and after that {c}",
             "{a}, followed by {b}, with {c} last", "{a}, thereafter {b}, and finally {c}",
             "{a}, then {b}, {c} to close", "kick off at {a}, then {b}, finish up at {c}",
             "{a} and {b} and {c}, in exactly that order", "{a}, then {b}, and {c} at the very end",
             "{a} up first, then {b}, {c} last", "leg one {a}, leg two {b}, leg three {c}",
             "{a} then {b}, {c} after that", "{a} first, and then {b}, and then {c}",
             "{a}, proceeding to {b}, then {c}", "{a}, moving on to {b} and then {c}",
             "{a}, then {b}, then wrap up at {c}", "{a} > {b} > {c}", "{a}, {b}, and then {c}",
             "{a} before {b}, then {c}", "{a} to begin, {b} next, {c} to end",
             "{a}, then over to {b}, then across to {c}", "{a}, {b}, {c} - that order", "{a} / {b} / {c}, in order",
             "{a}, from there {b}, and from there {c}"]
    return rng.choice(forms).format(a=a, b=b, c=c)


_ORDER_V = ["visit {s}", "go to {s}", "fly to {s}", "hit {s}", "overfly {s}", "route {s}", "fly {s}", "do {s}",
            "proceed {s}", "search {s}", "inspect {s}", "sweep {s}", "visit {l} in that order", "visit {l} in this order",
            "fly to {l} in sequence", "visit {l} in order", "visit in order: {l},", "overfly {l} in sequence",
            "hit {l} in exactly that order", "search {l}, strictly in that order,", "tag {l} in order",
            "go through {l} in that sequence", "visit {s}, in that order,", "fly the route {s}",
            "check {s}", "survey {s}", "photograph {s}", "scan {s}", "patrol {s}", "tour {s}", "fly over {s}",
            "work through {s}", "make a pass over {s}", "image {s}", "check out {s}", "recon {s}", "look at {s}",
            "run {s}", "swing by {s}", "deliver to {l} in that order",
            "inspect {l} one after another in the order listed", "visit {l}, in the order given,",
            "fly to {l}, keeping to that order,", "check {l} in the listed order", "survey {l} in the order I gave",
            "go to {l} sequentially", "overfly {l} one by one, in that order,", "hit {l} in the order stated",
            "work through {l} in order", "inspect {l} in exactly this order", "search {l} in the order listed",
            "route through {s}", "navigate {s}", "proceed through {s}", "fly past {s}", "pass over {s}",
            "transit {s}", "recce {s}", "map {s}", "film {s}", "spray {s}", "sample {s}", "fly this sequence: {s}",
            "take pictures of {s}", "get eyes on {s}", "check in at {s}", "call at {l}, in that order,",
            "pay a visit to {l} in order", "visit {l}, order matters,", "inspect {l}, keeping that order,",
            "go through {s}"]
_ORDER_F = ["sequence: {s}, {W}", "route {s}, {W}", "order matters: {s}, {W}", "strict order: {s}, {W}",
            "waypoints in sequence {l}, {W}", "can you fly {s} {W}?", "{s}, all {W}", "{s}; {d} max",
            "{l} must be visited in that order {W}", "{l} in sequence, {W}",
            "could you visit {s} {W}?", "can you hit {l} in that order {W}?", "would you be able to fly {s} {W}?",
            "is it possible to do {s} {W}?", "I need {s}, {W}", "we need {l} visited in that exact order {W}",
            "{l} are to be visited in the order listed, {W}", "{l}, to be inspected in that order {W}",
            "inspection of {l} in the order given, {W}", "ordered visit: {s}, {W}", "sequenced route {s}, {W}",
            "the route is {s}, {W}", "your route: {s}, {W}", "flight plan: {s}, {W}", "tasking is {s} {W}",
            "{s} - order is important - {W}", "{s}, keep the order, {W}", "{s}, don't change the order, {W}",
            "{l} in exactly that order please, {W}", "{l}, in the order listed, {W}", "{l}, sequentially, {W}",
            "order: {s}; time: {d}", "visits: {l}, in sequence, {W}", "the drone should go {s} {W}",
            "the UAV is to visit {s} {W}", "UAV to proceed {s}, {W}",
            "the aircraft must visit {l} in that order {W}", "deliveries: {s}, {W}",
            "drop-offs in this order: {l}, {W}", "{s}. Keep to that sequence and be done {W}", "{s}; all legs {W}",
            "{s}, entire route {W}", "{s}, whole thing {W}", "{s}, the lot {W}",
            "how fast can you do {s}? Need it {W}", "please do {s} {W}", "I would like {s}, {W}", "let's do {s}, {W}",
            "{l} - in that order - {W}", "sequence {s}, to be completed {W}",
            "visits to {l} must follow that order, {W}", "the order of visits is {s}, {W}",
            "{s}, with everything done {W}", "hit {s} and be done {W}", "{d} to fly {s}", "{d} for {s}",
            "{s}: {d} for the whole route", "{s}, total time {d}", "{s} - total {d}"]


# An order stated on its own, as a list under an order marker ("In order: A, B, C") or as a
# sequence without a verb ("Start at A, then B, finish at C"), or as a route "A to B to C".
_ORDER_MARK = ["in order: {o}", "in this order: {o}", "in that order: {o}", "sequence is {o}", "the sequence is {o}",
               "order: {o}", "in sequence: {o}", "visit order: {o}", "route order is {o}", "order of visits: {o}",
               "in order please: {o}", "strictly in order: {o}", "sequence {o}", "ordered route: {o}",
               "{o}, in that order", "{o}, in this order", "{o}, strictly in sequence", "{o} (in order)",
               "order of flight: {o}", "fly in this order: {o}", "in the following order: {o}", "the order is {o}",
               "order is {o}", "following sequence: {o}", "sequence of visits: {o}", "visits in order: {o}",
               "visit sequence: {o}", "visiting order: {o}", "order of inspection: {o}", "inspection order: {o}",
               "route sequence: {o}", "route: {o} (in order)", "ordered visits: {o}", "ordered list: {o}",
               "sequenced: {o}", "waypoint order: {o}", "leg order: {o}", "run order: {o}", "order (strict): {o}",
               "strict sequence: {o}", "exact order: {o}", "in exactly this order: {o}", "one after the other: {o}",
               "sequentially: {o}", "in order, please: {o}", "keep this order: {o}", "follow this order: {o}",
               "{o} - in that order", "{o}, that exact order", "{o}, in exactly that order", "{o} (strict order)",
               "{o} [in order]", "{o}, in the order given", "{o}, in the order listed", "{o}, sequentially",
               "{o}, one after the other", "{o}, order matters", "{o} - order is fixed",
               "{o}, no change to the order", "sequence to fly: {o}", "order of the legs: {o}", "route order: {o}",
               "the order will be {o}", "the order should be {o}", "planned order: {o}", "flight order {o}"]
_ROUTE_V = ["route {r}", "fly {r}", "go from {r}", "fly from {r}", "transit from {r}", "route from {r}",
            "run the route {r}", "fly the leg {r}", "hop {r}", "go {r}",
            "fly a route from {r}", "plot a route from {r}", "take the route {r}", "follow the route {r}",
            "run {r}", "transit {r}", "move from {r}", "travel from {r}", "head from {r}",
            "make the run from {r}", "proceed from {r}",
            "go straight from {r}", "navigate from {r}", "run the leg {r}",
            "fly the sortie from {r}", "hop from {r}", "carry out the route {r}", "do the run {r}", "do {r}",
            "deliver from {r}", "ferry from {r}", "reposition from {r}", "survey from {r}", "trace the route {r}"]
_ROUTE_END = ["", "", ", in that order", ", in this order", ", in order", ", strictly in that order",
              ", in the order given", ", in that sequence", " in exactly that order", " (in order)",
              ", one after the other", ", sequentially", ", keeping that order", ", no reordering",
              " - order matters", ", that order"]
# The deadline of a standalone statement: after it, or as a sentence before it.
_STMT_AFTER = ["; you have {d}", ". Complete within {d}", ", {d} total", ", all within {d}", ". Finish inside {d}",
               "; {d} max", ", done within {d}", ". Deadline {d}", ". Time limit {d}", ". You have {d}",
               ". Must be done within {d}", ", wrap up in {d}", ". Be done in {d}", " - {d} for all of it",
               ". Whole thing within {d}", ", everything inside {d}", " - all of it in {d}", ". Total time {d}",
               ". You've got {d} for this", ", and be finished within {d}", ". Needs doing within {d}",
               ". Timebox {d}", " (total {d})", " ({d} for the lot)", ". Hard deadline {d}", ", {d} on the clock",
               ". Allow no more than {d}", ". All complete within {d}", ". The entire sequence within {d}",
               ", finishing no later than {d}", ". Wrap it up within {d}", ". Get it done in {d}",
               ". Done by {d}, please", ", complete in {d} or less", ". Overall limit {d}",
               ". Clock is {d} for everything", "; total time allowed {d}", ". Max {d} end to end",
               ", with {d} for the whole run", ". Budget {d} in total", ". {d} is the limit",
               " - must be done by {d}", ". Whole route inside {d}"]
_STMT_LEAD = ["{d} for the whole run. ", "{d} for the whole mission. ", "{d} total. ", "you have {d}. ",
              "time limit {d}. ", "within {d}: ", "deadline {d}. ", "{d} end to end. ", "in {d}: ",
              "by {d}: ", "overall limit {d}. ", "clock is {d}. ",
              "you've got {d}. ", "total time {d}. ", "window: {d}. ", "time available: {d}. ", "{d} on the clock. ",
              "mission time {d}. ", "hard deadline {d}. ", "max mission time {d}. ", "{d} allotted. ",
              "allotted time {d}. ", "timebox {d}: ", "{d} is all you get. ", "everything inside {d}: ",
              "all of this within {d}: ", "from takeoff you have {d}. ", "no more than {d} for this: ",
              "inside {d}: ", "under {d}: ", "in under {d}: ", "give it {d} total. ", "{d} to do the lot. ",
              "time limit for the whole route: {d}. ", "budget: {d}. ", "within {d} of launch: ",
              "complete the following within {d}: ", "next {d}: "]


def _olist(rng: random.Random, ns: list[str]) -> str:
    """Names listed in visiting order (the order itself is stated by the caller)."""
    sep = rng.choice([", ", ", ", ", ", "; ", " - "])
    last = rng.choice([sep, sep, " and ", ", then ", " then ", ", and finally "])
    return sep.join(ns[:-1]) + last + ns[-1]


def _statement(rng: random.Random, body: str, T: int, names: list[str]) -> str:
    d = _dur(rng, T)
    r = rng.random()
    if r < 0.45:
        return body + rng.choice(_STMT_AFTER).format(d=d)
    if r < 0.7:
        return body + rng.choice([", ", " ", ", ", " - "]) + _within(rng, T)
    return rng.choice(_STMT_LEAD).format(d=d) + _cap(body, names)


def ordered(rng, names, T):
    ns = [_the(rng, n) for n in names]
    r = rng.random()
    parts: list[stl.Formula] = [U(0, T, N(A(names[i + 1])), A(names[i])) for i in range(len(names) - 1)]
    label = parts + [E(0, T, A(names[-1]))]
    if r < 0.3:
        if r < 0.12:
            body = rng.choice(_ORDER_MARK).format(o=_olist(rng, ns))
            verb = False
        elif r < 0.2:
            body = _seq(rng, ns)
            verb = False
        else:
            body = rng.choice(_ROUTE_V).format(r=" to ".join(ns)) + rng.choice(_ROUTE_END)
            verb = True
        text = _statement(rng, body, T, names)
        return Clause(text, label, verb and text.startswith(body))
    if len(names) == 2 and rng.random() < 0.15:
        a, b = ns     # the later target named first: "B only after A"
        text = rng.choice(["visit {b}, but only after {a}", "go to {b} only after {a}", "{b} only after {a}",
                           "reach {b}, but not before {a}", "hit {b} after you have hit {a}"]).format(a=a, b=b)
        text += " " + _within(rng, T)
        verb = not text.startswith(b)
    else:
        text, verb = _task(rng, _ORDER_V, _ORDER_F, T, s=_seq(rng, ns), l=_list(rng, names))
    return Clause(text, label, verb)


_HOLD_V = ["loiter over {a} for {h}", "hover at {a} for {h}", "hold position at {a} for {h}", "stay at {a} for {h}",
           "orbit {a} for {h}", "remain over {a} for {h}", "hold over {a} for {h}", "hover above {a} for {h}",
           "circle {a} for {h}", "keep station over {a} for {h}", "maintain position at {a} for {h}",
           "spend {h} over {a}", "stay on station at {a} for {h}", "loiter {h} at {a}", "park over {a} for {h}",
           "keep eyes on {a} for {h}", "dwell at {a} for {h}", "hold {h} over {a}", "watch {a} for {h} continuously",
           "remain above {a} for {h}", "provide overwatch of {a} for {h}", "get to {a} and hover there for {h}",
           "reach {a} and stay there for {h}", "fly to {a}, then hold for {h}", "sit over {a} for {h}",
           "be over {a} continuously for {h}", "loiter at {a} for a full {h}", "circle over {a} for {h} straight",
           "orbit over {a} for {h} without leaving", "hover over {a} for {h} uninterrupted",
           "do a {h} loiter over {a}", "hold at {a} for {h}",
           "hover over {a} for a good {h}", "go to {a} and loiter there {h}", "fly out to {a} and orbit there for {h}",
           "remain overhead {a} for {h}", "loiter overhead {a} for {h}", "station-keep over {a} for {h}",
           "hang over {a} for {h}", "stay put over {a} for {h}", "sit above {a} for {h}",
           "keep overwatch on {a} for {h}", "maintain overwatch of {a} for {h} straight",
           "hold a steady hover at {a} for {h}", "give me {h} of hover time over {a}",
           "give me {h} on station over {a}", "spend a continuous {h} above {a}",
           "monitor {a} for {h} from overhead", "film {a} for {h} from a steady hover",
           "keep hovering at {a} for {h} nonstop", "hover stationary above {a} for {h}", "pause over {a} for {h}",
           "stay directly above {a} for {h}", "camp over {a} for {h}", "linger over {a} for {h}",
           "linger at {a} for {h}", "hold a tight orbit over {a} for {h}",
           "watch over {a} for {h} from above without interruption", "hover on {a} during {h}",
           "make hover over {a} during {h}", "stay {h} over {a}", "remain {h} above {a}",
           "hold station above {a} for {h}", "keep the aircraft over {a} for {h}", "keep the bird over {a} for {h}",
           "circle overhead {a} for {h} continuously", "orbit {a} continuously for {h}",
           "fly to {a} and hold there {h}", "get over {a} and stay there a full {h}", "go hover over {a} for {h}",
           "dwell {h} over {a}", "be on station over {a} for {h}", "stay overhead at {a} for {h}",
           "keep watch over {a} for {h}", "do {h} of loitering over {a}", "do one unbroken {h} hover over {a}",
           "give {a} {h} of continuous overhead cover", "make your way to {a} and hover there for {h}",
           "head to {a}, then circle there for {h}", "arrive over {a} and hold for {h} without drifting off",
           "position over {a} and stay there {h} straight", "hold over {a} for {h} with no break",
           "loiter above {a} for {h} solid"]
_HOLD_F = ["{a}: hold {h}, done {W}", "{a} - orbit {h}, finished {W}", "a {h} hover at {a}, completed {W}",
           "can you loiter over {a} for {h} {W}?", "{a} needs {h} of continuous coverage {W}",
           "by {d} you must have held {h} over {a}", "loiter {a}, {h} on station, done {W}",
           "hold over {a} for {h} and be finished {W}", "{h} hover over {a}, complete {W}",
           "{h} loiter at {a}, wrapped up {W}", "I need {h} of continuous hover over {a} {W}",
           "requesting {h} of orbit over {a}, to be complete {W}", "could you hold over {a} for {h}, finishing {W}?",
           "can you give me {h} over {a} {W}?", "would you be able to hover at {a} for {h}, all done {W}?",
           "is it possible to loiter at {a} for {h} and be done {W}?", "{a}, {h} hover, done {W}",
           "{a} / hold {h} / complete {W}", "{a}: {h} overhead, finished {W}",
           "loiter at {a}: {h} continuous, complete {W}", "hover task: {a}, duration {h}, finish {W}",
           "task: hold over {a}, hold time {h}, complete {W}", "{a} hold, {h} long, completed {W}",
           "an orbit over {a} lasting {h}, to finish {W}",
           "continuous presence over {a} for {h} is needed, finished {W}",
           "the drone is to hold over {a} for {h} and be finished {W}", "UAV to loiter {h} over {a}, completion {W}",
           "within {d}, complete {h} of hovering over {a}", "in the next {d}, spend {h} over {a}",
           "before {d} is up, hold over {a} for {h}", "you've got {d} to get {h} of hover in over {a}",
           "{d} total to do a {h} hold over {a}", "by the {d} mark, {h} of hover over {a} must be done",
           "total time {d}: hold {h} over {a}", "over {a}: hover {h}, everything wrapped up {W}",
           "overwatch on {a} for {h}, finished {W}", "{h} of overwatch on {a}, complete {W}",
           "dwell time over {a}: {h}; finish {W}", "{a} needs {h} of orbit, completed {W}",
           "have the UAV hover at {a} for {h}, done {W}", "I would like {h} of hovering above {a} {W}",
           "{a} needs eyes from directly overhead, {h} straight, job done {W}"]


def hold(rng, a, h, T):
    text, verb = _task(rng, _HOLD_V, _HOLD_F, T, clear=True, a=_the(rng, a), h=_dur(rng, h))
    return Clause(text, [E(0, T - h, G(0, h, A(a)))], verb)


_EITHER_V = ["visit {a} or {b}", "reach either {a} or {b}", "go to {a} or {b}", "get to {a} or {b}",
             "fly to one of {a} and {b}", "go to {a} or alternatively {b}", "reach at least one of {a} and {b}",
             "visit {a} or {b}, whichever is closer,", "go to {a} or {b}, whichever is quicker,",
             "reach {a} or {b}, whichever is nearer,", "get to {a} or {b}, whichever is faster,", "pick {a} or {b} and get there", "hit {a} or {b}, your call,",
             "check either {a} or {b}", "inspect {a} or else {b}", "make it to {a} or to {b}",
             "go to whichever of {a} and {b} you can reach",
             "go to {a} or else {b}", "fly to either {a} or {b}", "head to {a} or {b}", "check out {a} or {b}",
             "inspect either {a} or {b}", "reach one of {a} or {b}", "visit just one of {a} and {b}",
             "get to {a}, or failing that {b},", "go to {a}, or {b} if that's easier,",
             "fly to {a} or, if you prefer, {b}", "visit {a} or {b}, not necessarily both,",
             "get over {a} or {b}, either is fine,", "survey {a} or {b}, one is enough,",
             "search {a} or {b}, whichever you get to first,", "head for {a} or {b}", "make for either {a} or {b}",
             "pick one of {a} and {b} and fly there", "choose between {a} and {b} and go there",
             "select {a} or {b} and reach it", "go to {a} or {b} at your discretion", "get eyes on {a} or {b}",
             "overfly {a} or {b}", "recce either {a} or {b}", "visit at least one of {a} and {b}",
             "hit one of {a} or {b}", "get to either one of {a} and {b}", "check {a} or {b}, doesn't matter which,",
             "respond to {a} or {b}", "divert to {a} or {b}", "reach {a} or alternatively {b}",
             "go to {a} and/or {b}", "visit {a} or {b} or both", "inspect whichever of {a} and {b} is closer",
             "go to whichever is nearer, {a} or {b},", "take your pick of {a} or {b} and get there",
             "scout {a} or {b}", "cover {a} or {b}, one or the other,", "fly over either {a} or {b}",
             "survey one of {a} and {b}", "photograph {a} or {b}", "get a look at {a} or {b}",
             "visit either of {a} and {b}", "make it to either {a} or {b}", "reach any one of {a} and {b}"]
_EITHER_F = ["either {a} or {b} will do, {W}", "{a} or {b}, whichever is quicker, {W}",
             "one of the two, {a} or {b}, {W}", "{a} or {b}, whichever is closer, {W}", "{a} or {b}, {W}", "{a} or {b}, your choice, {d} max",
             "can you reach {a} or {b} {W}?", "one of {a} / {b} {W}",
             "either {a} or {b}, {W}", "one of {a} or {b} is enough, {W}", "only one of {a} and {b} needed, {W}",
             "{a}, or {b} if closer, {W}", "{a} or {b}, doesn't matter which, {W}",
             "{a} or {b}, whichever you can, {W}", "I need you at {a} or {b} {W}",
             "could you get to either {a} or {b} {W}?", "can you make {a} or {b} {W}?",
             "would {a} or {b} be doable {W}?", "{a}/{b}, either one, {W}", "{a} or {b} - either is fine - {d} max",
             "{a} or {b}, pick one, {W}", "{a} or {b}: reach one of them {W}",
             "need the drone over either {a} or {b} {W}", "I will take {a} or {b}, {W}",
             "{a} if you can, otherwise {b}, {W}", "{a}, failing that {b}, {W}", "a visit to {a} or {b} {W}",
             "{a} or {b} is fine, just get there {W}", "one of {a} and {b} must be reached {W}",
             "at least one of {a} and {b} has to be visited {W}", "{a} or {b} should be reached {W}",
             "either {a} or {b} needs a visit {W}", "your call, {a} or {b}, {W}",
             "{a} or {b} - you choose - {d} tops", "get me to {a} or {b} {W}", "{a} or {b} asap, {d} max",
             "you've got {d} to reach {a} or {b}", "{d} to get to {a} or {b}, either one",
             "{a} or {b} in {d} or less", "is it possible to reach {a} or {b} {W}?", "pls hit {a} or {b} {W}",
             "any one of {a} and {b} {W}", "the UAV shall reach {a} or {b} {W}", "eyes on {a} or {b} {W}",
             "whichever of {a} and {b} is closer, {W}", "{a} or {b}, no need for both, {W}",
             "overflight of {a} or {b} {W}"]


def either(rng, a, b, T):
    text, verb = _task(rng, _EITHER_V, _EITHER_F, T, a=_the(rng, a), b=_the(rng, b))
    return Clause(text, [stl.Or((E(0, T, A(a)), E(0, T, A(b))))], verb)


_EITHER_N_V = ["visit {l}", "reach either {l}", "go to {l}", "get to one of {l}", "fly to any one of {l}",
               "reach {l}, whichever is closest,", "check {l}, just one of them,", "head to {l}, your pick,",
               "go to whichever of {l} is nearest", "inspect one of {l}", "survey either {l}"]
_EITHER_N_F = ["{l}, whichever is quickest, {W}", "one of {l} {W}", "either {l} will do, {W}",
               "any one of {l}, {W}", "I need the drone at {l} {W}", "{l} - pick one - {d} max"]


def _choices(rng: random.Random, names: list[str]) -> str:
    ns = [_the(rng, n) for n in names]
    return rng.choice([", ".join(ns[:-1]) + " or " + ns[-1], ", ".join(ns[:-1]) + ", or " + ns[-1],
                       " or ".join(ns), " / ".join(ns)])


def either_n(rng, names: list[str], T):
    """A choice among three or four regions: "either A, B or C"."""
    text, verb = _task(rng, _EITHER_N_V, _EITHER_N_F, T, l=_choices(rng, names))
    return Clause(text, [stl.Or(tuple(E(0, T, A(n)) for n in names))], verb)




def avoid(rng, a, H):
    t = rng.choice(lex.KEEP_OUT_VERBS + lex.KEEP_OUT_STATEMENTS)
    return Clause(t.format(a=_the(rng, a)), [G(0, H, N(A(a)))], t in lex.KEEP_OUT_VERBS)




def avoid_group(rng, phrase, H):
    t = rng.choice(lex.KEEP_OUT_GROUP_VERBS + lex.KEEP_OUT_GROUP_STATEMENTS)
    return Clause(t.format(g=phrase), [G(0, H, N(A(phrase)))], t in lex.KEEP_OUT_GROUP_VERBS)


# The return comes after its tasks: "then ..." joins with a space, a bare form after any join.
_BACK = ["then return to {h}", "and come back to {h}", "then fly back to {h}", "then head back to {h}",
         "then RTB to {h}", "then go back to {h}", "and be back at {h}", "finally land at {h}", "then recover to {h}",
         "then return and land at {h}", "afterwards get back to {h}", "then make your way back to {h}",
         "then bring it back to {h}", "once done, return to {h}", "after that, fly back to {h}", "then back to {h}",
         "and finish at {h}", "then recover at {h}", "then land back at {h}", "and then return to {h}",
         "return to {h}", "RTB to {h}", "come back to {h}", "be back over {h}", "end the mission at {h}",
         "head home to {h}", "recover to {h}", "fly back to {h}",
         "then RTL to {h}", "then RTH to {h}", "and RTB to {h}", "RTL to {h}", "RTL at {h}", "then RTB at {h}",
         "after that head back to {h}", "after that, return to {h}", "and then get back to {h}", "land at {h}", "return and land at {h}", "be back at {h}", "get back to {h}",
         "go back to {h}", "head back to {h}", "make your way back to {h}", "then bring the drone back to {h}",
         "then land back on {h}", "then recover back to {h}", "and land back at {h}", "once finished, RTB to {h}", "afterwards head back to {h}",
         "then recover the aircraft at {h}", "then bring the aircraft back to {h}", "then RTB, landing at {h}",
         "then return straight to {h}", "then fly directly back to {h}", "then head straight back to {h}",
         "then return for landing at {h}", "then come back and land at {h}", "then come back and set down at {h}",
         "then touch down at {h}", "then set down at {h}", "then land on {h}", "then route back to {h}",
         "then finish up at {h}", "then end up back at {h}", "then end at {h}", "then close out at {h}",
         "then return to {h} and land", "then get yourself back to {h}", "then fly back over to {h}",
         "and return to {h}", "and then come back to {h}", "and head back to {h} afterwards",
         "and get back to {h} after", "and afterwards land at {h}", "and finally return to {h}",
         "and finish the mission at {h}", "and finally set down at {h}", "finally come back to {h}",
         "finally return to {h}", "finally recover at {h}", "finally, head back to {h}", "after that, RTB to {h}",
         "after that come back to {h}", "afterwards, return to {h}", "after you're done, come back to {h}",
         "after finishing, fly back to {h}", "after the job, head back to {h}", "once complete, return to {h}",
         "once that's done, head back to {h}", "once you're finished, land at {h}", "once done, RTL to {h}",
         "once clear, RTB to {h}", "return directly to {h}", "fly straight back to {h}", "recover at {h}",
         "set down at {h}", "touch down at {h}", "RTH to {h}", "return for landing at {h}"]
_BACK_BY = ["by {d}", "no later than {d}", "within {d}", "before {d}", "in under {d}", "by the {d} mark",
            "at the latest by {d}", "NLT {d}", "by {d} at the latest", "within {d} total",
            ", done by {d}", ", back by {d}", "by T+{d}", ", wheels down by {d}", ", landed by {d}",
            "no later than the {d} mark", "by {d} total", ", all done by {d}",
            "inside {d}", "by no later than {d}", "before {d} is up", "before {d} elapses", "by {d} into the flight",
            "by {d} after takeoff", "within {d} of takeoff", ", on the ground by {d}", ", touchdown by {d}",
            ", wheels on the ground by {d}", ", recovered by {d}", ", mission complete by {d}", ", finished by {d}",
            "- by {d}", "(by {d})", "({d} latest)", ", {d} latest", ", latest {d}", "by {d} overall",
            "by {d} mission time", "by {d} flight time", "at {d} latest", "no later than {d} overall",
            "within {d} overall", ", before {d} runs out", ", with everything wrapped up by {d}",
            "by {d} at the very latest", "on or before {d}", "by {d} from launch"]
_BACK_LEAD = ["by {d}, be back at {h}", "by {d} be back over {h}", "no later than {d}, return to {h}",
              "at {d} latest, RTB to {h}", "{h} by {d}", "wheels down at {h} by {d}",
              "by {d} return to {h}", "by {d}, RTB to {h}", "by {d} be back at {h}", "by {d}, land at {h}",
              "by {d} RTL to {h}", "{d} latest, be back at {h}", "be at {h} by {d}", "need you at {h} by {d}",
              "I want it back at {h} by {d}", "back at {h} no later than {d}",
              "recovery point {h}, be there by {d}", "RTB point is {h}; be there by {d}", "land at {h} by {d}",
              "by {d}, I want it at {h}", "by {d} the drone must be at {h}",
              "by {d} the aircraft should be back at {h}", "no later than {d}, land at {h}",
              "no later than {d} be back over {h}", "before {d}, come back to {h}",
              "before {d} is up, return to {h}", "by {d}, fly back to {h}", "by {d}, head back to {h} and land",
              "by {d} it should be on the ground at {h}", "by {d}, wheels down at {h}", "{d} latest, back at {h}",
              "{d} latest: RTB to {h}", "{h} no later than {d}", "{h} by {d} latest", "back at {h} by {d}",
              "back over {h} by {d}", "then be at {h} by {d}", "then be back over {h} no later than {d}",
              "then by {d} be back at {h}", "then, no later than {d}, return to {h}", "and by {d} be back at {h}",
              "and no later than {d}, land at {h}", "and be on the ground at {h} by {d}",
              "and have it back at {h} by {d}", "after that, be at {h} by {d}", "after which, return to {h} by {d}",
              "afterwards, {h} by {d}", "once done, be back at {h} by {d}", "once finished, back to {h} by {d}",
              "RTB {h} NLT {d}", "RTB to {h}, {d} max", "end the flight at {h} by {d}", "landing at {h} by {d}",
              "expect recovery at {h} by {d}", "plan to be back at {h} by {d}", "you should be back at {h} by {d}",
              "I want the drone back at {h} no later than {d}", "landing site is {h}; be there by {d}",
              "return point: {h}, by {d}", "have it on {h} by {d}", "the drone must be back at {h} by {d}",
              "{h} for landing, by {d}", "make it back to {h} by {d}", "at the latest by {d}, be back at {h}",
              "and, by {d}, be back over {h}"]
# A return announced without its place, which a second sentence names with the deadline.
_BACK_SPLIT = ["then RTB. Need you at {h} by {d}", "then RTB; be at {h} by {d}", "then RTL. Be back at {h} by {d}",
               "then come back. I need you at {h} by {d}", "then head back - be over {h} by {d}",
               "then RTB; wheels down at {h} by {d}", "then return. Be back at {h} by {d}",
               "then RTH. Want you at {h} no later than {d}", "and RTB after. Land at {h} by {d}", "then RTB. Recovery at {h}, {d} latest",
               "then RTB. Be on the ground at {h} by {d}", "then come back. {h} by {d} at the latest",
               "then head back; land at {h} no later than {d}", "then return. Landing at {h}, no later than {d}",
               "then RTL - {h} by {d}", "then RTB. Recovery point {h}, NLT {d}",
               "then head back. Wheels down on {h} by {d}", "then return. I want it at {h} by {d}",
               "then come back; {h} by {d}", "and then RTB. Land on {h} by {d}",
               "and return. Should be at {h} by {d}", "then RTB please. {h} by {d}",
               "then come back - we need it at {h} by {d}", "then RTH. {h} is the landing site, be there by {d}",
               "then RTL. Set down at {h} by {d}", "then head back. Be over {h} by {d}"]


def back_home(rng, home, T1, T2):
    h, d = _the(rng, home), _dur(rng, T2)
    r = rng.random()
    if r < 0.1:
        return Clause(rng.choice(_BACK_SPLIT).format(h=h, d=d), [E(T1, T2, A(home))], False)
    if r < 0.3:
        t = rng.choice(_BACK_LEAD).format(h=h, d=d)
        verb = False
    else:
        t = rng.choice(_BACK).format(h=h) + " " + rng.choice(_BACK_BY).format(d=d)
        verb = not t.startswith(("then", "and", "finally", "after", "once"))
    return Clause(t, [E(T1, T2, A(home))], verb)


_M = ["m", "m", "meters", "metres", "m AGL"]
_ALT_BAND = ["keep the altitude between {a} and {b} {m}", "fly between {a} {m} and {b} {m}", "stay in the {a}-{b} m band",
             "keep within {a}-{b} {m}", "stay between {a} and {b} {m}", "hold altitude between {a} and {b} {m}",
             "fly no lower than {a} {m} and no higher than {b} {m}",
             "stay between {a} {m} and {b} {m}", "keep altitude in the {a} to {b} {m} band", "fly at {a}-{b} {m}",
             "keep the height between {a} and {b} {m}", "operate between {a} and {b} {m}",
             "stay within the {a}-{b} {m} block", "remain between {a} and {b} {m}",
             "keep above {a} {m} and below {b} {m}", "stay above {a} {m} but under {b} {m}",
             "never go below {a} {m} or above {b} {m}", "hold between {a} and {b} {m}",
             "keep it between {a} and {b} {m}", "fly no lower than {a} and no higher than {b} {m}"]
_ALT_BAND_F = ["altitude band {a}-{b} m", "between {a} and {b} {m}", "altitude {a} to {b} {m}",
               "floor {a} {m}, ceiling {b} {m}", "min alt {a} {m}, max alt {b} {m}", "alt block {a}-{b} m",
               "altitude window {a}-{b} {m}", "{a} to {b} {m} altitude", "height {a}-{b} {m}", "alt {a}-{b} {m}",
               "min {a} {m}, max {b} {m}", "not below {a} {m} and not above {b} {m}",
               "between {a} {m} and {b} {m} altitude", "altitude block {a} to {b} {m}",
               "{a} {m} floor, {b} {m} ceiling", "hard deck {a} {m}, ceiling {b} {m}", "from {a} up to {b} {m}"]


def altitude(rng, H):
    lo, hi = rng.choice([5, 10, 15, 20, 25, 30]), rng.choice([30, 40, 50, 60, 80, 90, 100, 120])
    z = lambda op, v: G(0, H, stl.Linear((("z", 1.0),), op, float(v)))
    m = rng.choice(_M)
    r = rng.random()
    if r < 0.35:
        t, f = rng.choice(lex.FLOOR_VERBS + lex.FLOOR_STATEMENTS), [z(">=", lo)]
        verb = t in lex.FLOOR_VERBS
    elif r < 0.7:
        t, f = rng.choice(lex.CEILING_VERBS + lex.CEILING_STATEMENTS), [z("<=", hi)]
        verb = t in lex.CEILING_VERBS
    else:
        t, f = rng.choice(_ALT_BAND + _ALT_BAND_F), [z(">=", lo), z("<=", hi)]
        verb = t in _ALT_BAND
    return Clause(t.format(v=lo if r < 0.35 else hi, a=lo, b=hi, m=m), f, verb)


_MS = ["m/s", "m/s", "metres per second", "meters per second", "mps"]
_SPEED = ["keep the speed under {v} {u}", "do not fly faster than {v} {u}", "limit speed to {v} {u}",
          "never exceed {v} {u}", "cap speed at {v} {u}", "keep it slow, under {v} {u}", "hold speed below {v} {u}",
          "stay under {v} {u} horizontally", "fly no faster than {v} {u}", "keep ground speed at or below {v} {u}",
          "don't go faster than {v} {u}",
          "keep below {v} {u}", "stay under {v} {u}", "do not exceed {v} {u}", "don't exceed {v} {u} ground speed",
          "fly at {v} {u} or slower", "keep ground speed under {v} {u}", "hold the speed to {v} {u} or less",
          "keep your speed at or below {v} {u}", "stay slower than {v} {u}", "restrict speed to {v} {u}",
          "go no faster than {v} {u}", "cruise at no more than {v} {u}", "keep horizontal speed under {v} {u}",
          "never go faster than {v} {u}", "take it slow, max {v} {u}"]
_SPEED_F = ["max {v} {u}", "no faster than {v} {u}", "speed limit {v} {u}", "max ground speed {v} {u}",
            "{v} {u} max", "top speed {v} {u}", "not more than {v} {u}",
            "speed cap {v} {u}", "max speed {v} {u}", "{v} {u} speed limit", "ground speed at most {v} {u}",
            "no more than {v} {u}", "not faster than {v} {u}", "speed no higher than {v} {u}",
            "horizontal speed max {v} {u}", "below {v} {u} at all times", "cruise speed max {v} {u}",
            "speed under {v} {u}", "{v} {u} or slower", "slow flight, {v} {u} max", "vmax {v} {u}"]
_CLIMB = ["climb no faster than {v} {u}", "keep the climb rate under {v} {u}", "ascend no faster than {v} {u}",
          "cap climb rate at {v} {u}", "limit ascent to {v} {u}", "don't climb faster than {v} {u}",
          "climb at no more than {v} {u}", "limit the climb rate to {v} {u}", "never climb faster than {v} {u}",
          "keep ascent rate at or below {v} {u}", "hold the climb to {v} {u} or less",
          "restrict ascent rate to {v} {u}", "go up no faster than {v} {u}", "rise no faster than {v} {u}",
          "keep the rate of climb under {v} {u}", "don't ascend faster than {v} {u}"]
_CLIMB_F = ["max climb {v} {u}", "climb rate limit {v} {u}", "vertical speed up to {v} {u}", "max climb rate {v} {u}",
            "climb rate max {v} {u}", "max ascent rate {v} {u}", "ascent limit {v} {u}",
            "rate of climb at most {v} {u}", "climb capped at {v} {u}", "ascent no faster than {v} {u}",
            "{v} {u} max climb"]


def speed(rng, H):
    v, u = rng.choice([2, 3, 4, 5, 6, 8, 10]), rng.choice(_MS)
    if rng.random() < 0.25:
        t = rng.choice(_CLIMB + _CLIMB_F)
        return Clause(t.format(v=v, u=u), [G(0, H, stl.Linear((("vz", 1.0),), "<=", float(v)))], t in _CLIMB)
    lin = lambda var, op, c: G(0, H, stl.Linear(((var, 1.0),), op, float(c)))
    t = rng.choice(_SPEED + _SPEED_F)
    return Clause(t.format(v=v, u=u), [lin("vx", "<=", v), lin("vx", ">=", -v), lin("vy", "<=", v), lin("vy", ">=", -v)],
                  t in _SPEED)




def corridor(rng, c, H):
    t = rng.choice(lex.STAY_IN_VERBS + lex.STAY_IN_STATEMENTS)
    return Clause(t.format(c=_the(rng, c)), [G(0, H, A(c))], t in lex.STAY_IN_VERBS)


_AUTH_V = ["do not enter {a} until cleared at {b}, and reach {a}", "get authorization at {b} before entering {a}, reaching {a}",
           "stay out of {a} until you have checked in at {b}; get to {a}", "wait for clearance at {b} before going into {a}",
           "check in at {b} first, then enter {a}", "clear through {b} before entering {a}, and get to {a}",
           "pass {b} before entering {a}, then reach it", "go through {b} first, only then enter {a},",
           "hit {b} for authorization, then get into {a}", "get cleared at {b}, then proceed to {a}",
           "report at {b} before you go into {a}, and get there", "don't go into {a} before visiting {b}; reach {a}",
           "enter {a} only after checking in at {b}, and do reach it", "visit {b} for permission, then reach {a}",
           "hold off on {a} until you have cleared {b}, then go in", "obtain clearance at {b}, then fly into {a}",
           "touch {b} before entering {a} and get to {a}", "check in with {b} and then proceed into {a}",
           "keep out of {a} until {b} clears you, then get to {a}", "route via {b} for clearance and on to {a}",
           "get permission at {b} first and only then fly into {a}",
           "stop at {b} for clearance before going into {a}, then enter {a}",
           "don't cross into {a} until you've checked in over {b}; then proceed into {a}",
           "do not penetrate {a} before you have been cleared at {b}, then push into {a}",
           "wait at {b} for the green light, then enter {a}", "go via {b} to get clearance and only then into {a}",
           "sign in at {b}, after which you may enter {a}; do get to {a}",
           "pick up clearance at {b}, then fly on into {a}",
           "make {b} your first stop for clearance, then continue into {a}",
           "report in over {b}, wait for the go-ahead, then enter {a}",
           "overfly {b} to get cleared, then proceed into {a}",
           "get your clearance at {b} and then make entry into {a}",
           "get the all-clear at {b} before heading into {a}, and reach {a}",
           "hold short of {a} until you have passed {b}, then go into {a}",
           "remain outside {a} until cleared at {b}, then enter {a}",
           "keep clear of {a} until you have been to {b}, then get into {a}",
           "stay outside {a} until you've visited {b}, and then reach {a}",
           "only enter {a} once you've been through {b}, and make sure you get there",
           "approach {a} only after clearing {b}, and reach it",
           "log in at {b} prior to entering {a}, and then get into {a}",
           "call in at {b} and, once cleared, enter {a}", "fly to {b}, get cleared, then fly into {a}",
           "go to {b} first for the OK, then on into {a}",
           "swing by {b} for authorization before you go into {a}, then go in",
           "do not enter {a} without first passing {b}; reach {a}", "never enter {a} before {b}, and get to {a}",
           "don't go inside {a} until you've touched {b}, then get to {a}",
           "obtain entry clearance over {b} and then proceed into {a}", "secure clearance at {b}, then enter {a}",
           "get the go-ahead at {b} and only then enter {a}", "clear {b} first, then continue into {a}",
           "orbit {b} until cleared, then push into {a}", "enter {a} only via {b}, and do reach {a}",
           "enter {a}, but not until you have been to {b},", "get into {a}, but only after checking in at {b},",
           "reach {a}, but stay out of it until {b} has cleared you,",
           "make it into {a}, though only once you've passed {b},",
           "go into {a} after, and only after, clearing {b},", "proceed into {a} only once cleared at {b}",
           "penetrate {a} only after authorisation at {b}",
           "get authorisation from {b} before you set off into {a}, then get to {a}",
           "check in over {b}, then and only then fly into {a}"]
_AUTH_F = ["{a} is off limits until you pass {b}; reach {a} {W}", "no entry to {a} before {b}; get to {a} {W}",
           "you need clearance at {b} to enter {a}; be in {a} {W}", "{b} first for clearance, then {a}, {W}",
           "gate {b} before {a}, reach {a} {W}", "can you clear {b} and then get into {a} {W}?",
           "{a} only after {b} clearance, {W}", "authorization at {b} is required before entering {a}; reach {a} {W}",
           "{a} requires clearance at {b} first; be inside {a} {W}",
           "entry to {a} is gated by {b}: clear {b}, then enter {a} {W}",
           "clearance point {b}, then {a}; get into {a} {W}", "no going into {a} until {b}; {a} reached {W}",
           "{b} then {a} - no entering {a} before {b}, {W}", "{a}: closed until you check in at {b}; reach it {W}",
           "could you check in at {b} and then enter {a} {W}?",
           "can you get cleared at {b} before heading into {a}, all {W}?",
           "is it possible to clear {b} first and then reach {a} {W}?",
           "would you stop at {b} for clearance and then get into {a} {W}?",
           "first {b} for authorization, then into {a}, {W}", "clear @ {b}, then enter {a}, {W}",
           "{b} before {a}, and end up in {a} {W}", "authorisation at {b} needed before {a}; reach {a} {W}",
           "entry into {a} only once cleared by {b}; {a} to be reached {W}",
           "the UAV is to obtain clearance at {b} before entering {a}, and is to reach {a} {W}",
           "{a} may only be entered after {b} has been visited; {a} must be reached {W}",
           "after passing {b} - and not before - enter {a}, {W}", "within {d}: check in at {b}, then enter {a}",
           "you have {d} to clear {b} and then get into {a}", "{d} to get authorized at {b} and then into {a}",
           "in {d}, clear through {b} and then enter {a}", "{a} is locked until you pass {b}; reach {a} {W}",
           "{a} opens to you only after {b}; get into {a} {W}",
           "hold outside {a} until cleared at {b}, then enter it {W}",
           "{b} is the gate: no entry to {a} before it, and reach {a} {W}",
           "you must check in at {b} before going into {a}; be in {a} {W}",
           "go into {a} {W}, but only after clearing {b}", "reach {a} {W} - but check in at {b} before you enter",
           "get into {a} {W}; {b} has to clear you first", "permission from {b} first, then on into {a}, {W}",
           "{a} after {b} clears you, not before; in there {W}"]


def authorization(rng, area, gate, T):
    text, verb = _task(rng, _AUTH_V, _AUTH_F, T, a=_the(rng, area), b=_the(rng, gate))
    return Clause(text, [U(0, T, N(A(area)), A(gate)), E(0, T, A(area))], verb)


_PREFIX = ["", "", "", "", "Mission: ", "Tasking: ", "Priority: ", "Priority tasking: ", "UAV, ", "Drone 1, ",
           "Alpha, ", "Ops: ", "New task: ", "Request: ", "Orders: ", "Next job: ", "SAR tasking: ", "Okay, ",
           "Alright, ", "Task: ", "Heads up: ", "Eagle 1, ",
           "", "", "", "", "", "", "Tasking order: ", "Control to UAV: ", "Hey, ", "Hi there, ",
           "Hello, ", "So, ", "Right, ", "OK so ", "Listen up: ", "Next up: ", "Job: ", "Assignment: ",
           "Flight plan: ", "Instructions: ", "Work order: ", "Note: ", "Operator request: ", "Command: ",
           "Directive: ", "Brief: ", "From ops: ", "Incident command: ", "Dispatch: ", "Good morning, ",
           "Quick one: ", "Roger, ", "Copy that, ", "Mission brief: ", "Skyeye, ", "Control: ", "Pilot, "]
_VPREFIX = ["The UAV must ", "The drone should ", "Please ", "I need you to ", "You must ", "We need you to ",
            "Go ahead and ", "Kindly ", "UAV, please ",
            "Could you please ", "Can you ", "Would you ", "Request you ", "Your job is to ", "Your task is to ",
            "I want you to ", "I would like you to ", "We would like you to ", "The aircraft is to ", "The UAV is to ",
            "The drone needs to ", "Be sure to ", "Make sure to ", "Remember to ", "You need to ", "You should ",
            "You are to ", "Pls ", "Please do ", "We want the drone to ", "Just "]
_SUFFIX = ["", "", ".", ".", ".", "!", ". Over.", ", over.", ". Copy?", " - copy?", ". Thanks.", ", thanks!",
           ". Out.", ". Acknowledge.", ". Report when done.", ". Confirm.",
           "", "", "", "", ".", ".", ".", ".", ".", " - over", ". Over and out.", ". How copy?", ". Read back.",
           ". Cheers.", ". Thank you.", ". Much appreciated.", ". Good luck.", ". Let me know when it's done.",
           ". Report back.", ". Standing by.", ". Copy.", ". Wilco?", ". Acknowledge receipt.", ". Ack?", ". Thx",
           " pls", ". Ty", "!!", ". Ready when you are.", ". Execute.", ". Proceed when ready.", ". End of tasking.",
           ". End of message.", ". Call when complete."]
# No bare "as": units.to_steps reads "a s" / "as" as one second.
_FILLER = [" asap", " please", ", when ready", " for the survey team", ", thanks", " for the SAR team", " per the brief",
           " for me", ", if you would", " right away",
           " for the fire crew", " for the inspection team", " for the client", " for ops", " for command",
           " please and thank you", ", cheers", ", thank you", " per the tasking order", " per SOP",
           " for the film crew", " for incident command", " for the utility crew", " kindly", ", appreciate it",
           " for us", ", roger", " for the crop survey", " per the flight plan", " for the search party"]
_JOIN = [", ", " and ", "; ", ". ", " - ", ", also ", ", plus "]
_VJOIN = [", while you ", " and also ", ", and please ", ". Also ", ". Make sure you "]


# A negated clause ("do not enter A") cannot follow "I need you to " or ", while you ".
_NEG = ("do not", "don't", "never", "at no time", "under no")


def _cap(text: str, atoms: list[str]) -> str:
    """Upper-case the first letter unless the text starts with an atom (atoms stay verbatim)."""
    if not text or any(text.startswith(a) for a in atoms):
        return text
    return text[0].upper() + text[1:]


def extended(rng: random.Random, pool: list[str]) -> Pair:
    """One mission of 1-3 task clauses plus optional safety / envelope clauses, in varied order,
    joins, prefixes and filler."""
    T = rng.choice([rng.randrange(20, 200, 10), rng.randint(10, 300), 30, 60, 90, 120, 180,
                    rng.randrange(200, 610, 10), rng.choice([240, 300, 360, 420, 480, 600])])
    names = distinct_names(rng, pool, 7)
    # ordered and return (the nested and two-deadline shapes) are drawn twice as often
    kind = rng.choice(["coverage", "ordered", "ordered", "hold", "reach", "authorization", "either", "return",
                       "return", "corridor"])
    tasks: list[Clause] = []
    fam = kind
    if kind == "coverage":
        tasks.append(coverage(rng, names[: rng.randint(2, 4)], T))
    elif kind == "ordered":
        tasks.append(ordered(rng, names[: rng.randint(2, 3)], T))
    elif kind == "hold":
        h = rng.choice([3, 5, 10, 15, 20, 30, 40, 45, 60, 90, 120])
        T = max(T, h + 5)
        tasks.append(hold(rng, names[0], h, T))
    elif kind == "reach":
        tasks.append(reach(rng, names[0], T))
    elif kind == "authorization":
        tasks.append(authorization(rng, names[0], names[1], T))
    elif kind == "either" and rng.random() < 0.4:
        tasks.append(either_n(rng, names[: rng.randint(3, 4)], T))
    elif kind == "either":
        tasks.append(either(rng, names[0], names[1], T))
    elif kind == "corridor":
        tasks.append(reach(rng, names[0], T))
        tasks.append(corridor(rng, rng.choice(["corridor", "corridor " + rng.choice("ABC12"), names[1]]), T))
    H = T
    if kind == "return":
        T2 = T + rng.choice([10, 20, 30, 40, 60, 60, 90, 120, 180, 240])
        home = rng.choice(["home", "home base", "launch point", "H", names[1], "base"])
        tasks.append(reach(rng, names[0], T) if rng.random() < 0.5 else coverage(rng, names[2:4], T))
        tasks.append(back_home(rng, home, T, T2))
        H = T2
    extra: list[Clause] = []
    if rng.random() < 0.5:
        extra.append(avoid(rng, names[5], H))
    if rng.random() < 0.3:
        extra.append(avoid_group(rng, rng.choice(GROUPS)[0], H))
    if rng.random() < 0.25:
        extra.append(altitude(rng, H))
    if rng.random() < 0.15:
        extra.append(speed(rng, H))
    rng.shuffle(extra)
    # Safety clauses go before and after the tasks, or between a task and its return.
    cut = rng.randint(0, len(extra))
    if kind == "return" and rng.random() < 0.3:
        clauses = extra[:cut] + tasks[:1] + extra[cut:] + tasks[1:]
    else:
        clauses = extra[:cut] + tasks + extra[cut:]
    atoms = sorted({a for c in clauses for f in c.formula for a in stl.atoms(f)}, key=len, reverse=True)
    if rng.random() < 0.25:     # filler the model must learn to ignore
        i = rng.randrange(len(clauses))
        c = clauses[i]
        clauses[i] = Clause(c.text + rng.choice(_FILLER), c.formula, c.verb)
    text = clauses[0].text
    for c in clauses[1:]:
        if c.text.startswith(("then", "and ")):
            j = rng.choice([" ", ", "])
        else:
            j = rng.choice(_JOIN + (_VJOIN if c.verb and not c.text.startswith(_NEG) else []))
        nxt = _cap(c.text, atoms) if j.rstrip().endswith(".") else c.text
        text += j + nxt
    if clauses[0].verb and not clauses[0].text.startswith(_NEG) and rng.random() < 0.3:
        text = rng.choice(_VPREFIX) + text
    else:
        pre = rng.choice(_PREFIX)
        text = pre + (_cap(text, atoms) if pre.endswith(": ") and rng.random() < 0.5 else text)
    text = _cap(text, atoms) if rng.random() < 0.8 else text
    text += rng.choice(_SUFFIX)
    # Tidy the seams of free forms ("be there , 60 s max", "...?." ).
    text = re.sub(r"\?[.;,]", "?", text.replace(" ,", ",").replace(",,", ","))
    parts = [f for c in clauses for f in c.formula]
    f = stl.And(tuple(parts)) if len(parts) > 1 else parts[0]
    return Pair(text, f, fam, "generator")


def generate(templates: list[Template], pool: list[str], n_template: int, n_extended: int, seed: int) -> list[Pair]:
    rng = random.Random(seed)
    out = from_templates(templates, rng, n_template, pool)
    out += [extended(rng, pool) for _ in range(n_extended)]
    return out


def templates_of(pairs: list[Pair]) -> list[Template]:
    return [t for t in (make_template(p) for p in pairs) if t is not None]


def _phrase_lists() -> list[list]:
    """Every phrasing list: the generator's own and the lexicon's it shares with the station."""
    own = [v for k, v in globals().items() if k.startswith("_") and k.isupper() and isinstance(v, list)]
    return own + [v for k, v in vars(lex).items() if k.isupper() and isinstance(v, list)]


def phrasing_words() -> frozenset[str]:
    """The words the phrasings put around region names (verbs, time words, fillers, units),
    without the words names are made of: a copied 'region' made only of these is the model
    pointing at the wrong words ('whichever is quicker' -> 'quicker'), not a region the operator named."""
    def words(s: str) -> set[str]:
        return set(re.findall(r"[a-z]+", re.sub(r"\{\w*\}", " ", s.lower())))
    lists = _phrase_lists()
    said = set().union(*(words(s) for v in lists for s in v if isinstance(s, str)))
    named = set().union(*(words(s) for s in COLOURS + SIDES + THINGS + CODES + SYLL + [g for g, _ in GROUPS]))
    return frozenset(said - named)


def slot_leaders() -> frozenset[str]:
    """What comes right before a region in some phrasing: a verb ('avoid {a}') or a verb and its
    preposition ('fly to {a}' -> 'fly to'), lower case."""
    lists = _phrase_lists()
    found = set()
    for s in (s for v in lists for s in v if isinstance(s, str) and not re.search(r"\{[vmu]\}", s)):
        for m in re.finditer(r"(?:([A-Za-z]+)\s+)?([A-Za-z]+)\s+(?:the\s+)?\{[abchlsorg]\}", s):
            prev, word = (m.group(1) or "").lower(), m.group(2).lower()
            found.add(f"{prev} {word}" if word in _LINKS and prev else word)
    return frozenset(found)


# words that only link a verb to its region ('fly to {a}'): the leader is the pair, not the word
_LINKS = {"to", "at", "over", "into", "through", "from", "via", "near", "around", "inside", "outside", "of",
                 "on", "in", "for", "with", "by", "before", "after", "until", "and", "or", "then", "is", "a", "all",
                 "any", "either", "else", "than", "within", "out", "off", "up"}
