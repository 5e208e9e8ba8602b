"""Varied, correct (sentence, STL) pairs: the dataset's five families by re-filling its own
(training-split) sentences, and the mission families operators use that the dataset lacks,
composed clause by clause. Bounds are steps; durations may be written in seconds or minutes
and are converted by ``units.to_steps`` before the model sees them (the label is in steps)."""
from __future__ import annotations

import random
from dataclasses import dataclass

from missions import stl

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

def _dur(rng: random.Random, steps: int) -> str:
    """A duration in steps written the way operators write it (dt = 1 s)."""
    r = rng.random()
    if steps % 60 == 0 and r < 0.3:
        m = steps // 60
        return rng.choice([f"{m} minutes" if m > 1 else "1 minute", f"{m} min"])
    if r < 0.55:
        return rng.choice([f"{steps} seconds", f"{steps} s", f"{steps}s", f"{steps} sec"])
    return rng.choice([f"{steps} timesteps", f"{steps} steps", f"{steps} time steps"])


def _list(rng: random.Random, names: list[str]) -> str:
    art = rng.random() < 0.3
    ns = [("the " + n if art else n) for n in names]
    last = rng.choice([" and ", ", and ", " & "])
    return ", ".join(ns[:-1]) + last + ns[-1]


@dataclass
class Clause:
    text: str
    formula: list[stl.Formula]


def _the(rng: random.Random, n: str) -> str:
    return ("the " + n) if rng.random() < 0.4 else n


def reach(rng, a, T):
    t = rng.choice(["reach {a} within {T}", "fly to {a} within {T}", "get to {a} in under {T}",
                    "go to {a} within {T}", "head to {a} no later than {T}", "arrive at {a} within {T}",
                    "make it to {a} in {T}", "navigate to {a} within {T}", "visit {a} within {T}"])
    return Clause(t.format(a=_the(rng, a), T=_dur(rng, T)), [E(0, T, A(a))])


def coverage(rng, names, T):
    t = rng.choice(["search {l} within {T}", "visit {l} in any order within {T}", "cover {l} within {T}",
                    "inspect each of {l} within {T}", "survey {l} within {T}", "check {l}, any order, within {T}",
                    "within {T}, visit {l}", "fly over {l} within {T}"])
    return Clause(t.format(l=_list(rng, names), T=_dur(rng, T)), [E(0, T, A(n)) for n in names])


def ordered(rng, names, T):
    if rng.random() < 0.5:
        seq = rng.choice([", then ", ", after that ", " and then ", ", next "]).join(_the(rng, n) for n in names[:-1])
        t = rng.choice(["first visit {s}, and finally {z} within {T}", "go to {s}, then {z}, all within {T}",
                        "fly first to {s} and then to {z} within {T}"])
        text = t.format(s=seq, z=_the(rng, names[-1]), T=_dur(rng, T))
    else:
        t = rng.choice(["visit {l} in that order within {T}", "visit {l} in this order within {T}",
                        "fly to {l} in sequence within {T}", "within {T}, visit {l} in order"])
        text = t.format(l=_list(rng, names), T=_dur(rng, T))
    parts: list[stl.Formula] = [U(0, T, N(A(names[i + 1])), A(names[i])) for i in range(len(names) - 1)]
    return Clause(text, parts + [E(0, T, A(names[-1]))])


def hold(rng, a, h, T):
    t = rng.choice(["loiter over {a} for {h} within {T}", "hover at {a} for {h}, done within {T}",
                    "hold position at {a} for {h} within {T}", "stay at {a} for {h} within {T}",
                    "within {T}, loiter at {a} for {h}", "orbit {a} for {h} within {T}",
                    "remain over {a} for {h} within {T}"])
    return Clause(t.format(a=_the(rng, a), h=_dur(rng, h), T=_dur(rng, T)), [E(0, T - h, G(0, h, A(a)))])


def either(rng, a, b, T):
    t = rng.choice(["visit {a} or {b} within {T}", "reach either {a} or {b} within {T}",
                    "go to {a} or {b} within {T}"])
    return Clause(t.format(a=_the(rng, a), b=_the(rng, b), T=_dur(rng, T)), [stl.Or((E(0, T, A(a)), E(0, T, A(b))))])


def avoid(rng, a, H):
    t = rng.choice(["avoid {a}", "stay away from {a}", "never enter {a}", "keep out of {a}", "steer clear of {a}",
                    "do not fly over {a}", "keep clear of {a}"])
    return Clause(t.format(a=_the(rng, a)), [G(0, H, N(A(a)))])


def avoid_group(rng, phrase, H):
    t = rng.choice(["avoid all {g}", "stay clear of every one of the {g}", "keep out of all {g}",
                    "never enter any of the {g}", "avoid the {g}", "stay out of all {g}"])
    return Clause(t.format(g=phrase), [G(0, H, N(A(phrase)))])


def back_home(rng, home, T1, T2):
    t = rng.choice(["then return to {h} by {T}", "and come back to {h} within {T}", "then fly back to {h} by {T}",
                    "and return to {h} no later than {T}", "finally land back at {h} by {T}"])
    return Clause(t.format(h=_the(rng, home), T=_dur(rng, T2)), [E(T1, T2, A(home))])


def altitude(rng, H):
    lo, hi = rng.choice([5, 10, 15, 20, 25, 30]), rng.choice([30, 40, 50, 60, 80, 100, 120])
    z = lambda op, v: G(0, H, stl.Linear((("z", 1.0),), op, float(v)))
    r = rng.random()
    if r < 0.35:
        return Clause(rng.choice(["stay above {v} m", "keep altitude above {v} meters", "fly no lower than {v} m",
                                  "stay at least {v} m high"]).format(v=lo), [z(">=", lo)])
    if r < 0.7:
        return Clause(rng.choice(["stay below {v} m", "do not exceed {v} m altitude", "fly no higher than {v} m",
                                  "keep under {v} meters"]).format(v=hi), [z("<=", hi)])
    return Clause(rng.choice(["keep the altitude between {a} and {b} m", "fly between {a} m and {b} m",
                              "stay between {a} and {b} meters high"]).format(a=lo, b=hi), [z(">=", lo), z("<=", hi)])


def speed(rng, H):
    v = rng.choice([2, 3, 4, 5, 6, 8, 10])
    if rng.random() < 0.25:
        return Clause(rng.choice(["climb no faster than {v} m/s", "keep the climb rate under {v} m/s"]).format(v=v),
                      [G(0, H, stl.Linear((("vz", 1.0),), "<=", float(v)))])
    lin = lambda var, op, c: G(0, H, stl.Linear(((var, 1.0),), op, float(c)))
    return Clause(rng.choice(["keep the speed under {v} m/s", "do not fly faster than {v} m/s",
                              "limit speed to {v} m/s", "never exceed {v} m/s"]).format(v=v),
                  [lin("vx", "<=", v), lin("vx", ">=", -v), lin("vy", "<=", v), lin("vy", ">=", -v)])


def corridor(rng, c, H):
    t = rng.choice(["stay inside {c}", "remain within {c}", "keep to {c}", "fly only inside {c}", "never leave {c}"])
    return Clause(t.format(c=_the(rng, c)), [G(0, H, A(c))])


def authorization(rng, area, gate, T):
    t = rng.choice(["do not enter {a} until cleared at {b}, and reach {a} within {T}",
                    "get authorization at {b} before entering {a}, reaching {a} within {T}",
                    "stay out of {a} until you have checked in at {b}; get to {a} within {T}",
                    "wait for clearance at {b} before going into {a} within {T}"])
    return Clause(t.format(a=_the(rng, area), b=_the(rng, gate), T=_dur(rng, T)),
                  [U(0, T, N(A(area)), A(gate)), E(0, T, A(area))])


_PREFIX = ["", "", "The UAV must ", "The drone should ", "Please ", "I need you to ", "Mission: ", "UAV, ",
           "You must ", "Task: "]
_JOIN = [", ", " and ", "; ", ". ", ", while you ", " and also "]


def extended(rng: random.Random, pool: list[str]) -> Pair:
    """One mission of 1-3 task clauses plus optional safety / envelope clauses."""
    T = rng.choice([rng.randrange(20, 200, 10), rng.randint(10, 300), 60, 90, 120])
    names = distinct_names(rng, pool, 7)
    kind = rng.choice(["coverage", "ordered", "hold", "reach", "authorization", "either", "return", "corridor"])
    tasks: list[Clause] = []
    fam = kind
    if kind == "coverage":
        tasks.append(coverage(rng, names[: rng.randint(2, 4)], T))
    elif kind == "ordered":
        tasks.append(ordered(rng, names[: rng.randint(2, 3)], T))
    elif kind == "hold":
        h = rng.choice([3, 5, 10, 15, 20, 30])
        T = max(T, h + 5)
        tasks.append(hold(rng, names[0], h, T))
    elif kind == "reach":
        tasks.append(reach(rng, names[0], T))
    elif kind == "authorization":
        tasks.append(authorization(rng, names[0], names[1], T))
    elif kind == "either":
        tasks.append(either(rng, names[0], names[1], T))
    elif kind == "corridor":
        tasks.append(reach(rng, names[0], T))
        tasks.append(corridor(rng, rng.choice(["the corridor", "corridor " + rng.choice("ABC12"), names[1]]), T))
    H = T
    if kind == "return":
        T2 = T + rng.choice([10, 20, 30, 40, 60])
        home = rng.choice(["home", "the home base", "the launch point", "H", names[1], "base"])
        tasks.append(reach(rng, names[0], T) if rng.random() < 0.5 else coverage(rng, names[2:4], T))
        tasks.append(back_home(rng, home.removeprefix("the "), T, T2))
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
    clauses = tasks + extra
    if rng.random() < 0.3 and extra:
        clauses = extra + tasks
    text = clauses[0].text
    for c in clauses[1:]:
        j = rng.choice(_JOIN) if not c.text.startswith(("then", "and ")) else " "
        text += j + c.text
    text = rng.choice(_PREFIX) + text
    text = text[0].upper() + text[1:] if rng.random() < 0.8 else text
    text += rng.choice([".", ".", "", "!"])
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
