"""An independent free-form DEV set for the translator: hand-written operator phrasings (radio
style, terse or polite, deadline first or last) over four worlds, with grounded labels.

Written apart from the training generator and the test sets. Each row is built from region
mentions whose grounding is known here, so labels use world region names, group phrases are
expanded to every region of their kind, and every obstacle / no-fly zone not avoided already is
appended as G[0:H](~R), as the station does. Durations are converted to steps with each world's dt.

    python -m skyspec.translator.devset      # writes translator/data/freeform_dev.jsonl
"""
from __future__ import annotations

import json
import random
from dataclasses import dataclass
from pathlib import Path

from skyspec.missions import stl
from skyspec.missions.world import World, load_world

DATA = Path(__file__).parent / "data"
OUT = DATA / "freeform_dev.jsonl"
SEED = 20261216
ROWS_PER_FAMILY = 13   # per world and family it supports: 351 rows in all

# World file (relative to translator/data/) -> how the operator names each region there.
WORLDS = {
    "../../missions/examples/sar.world.yaml": {
        "R_s1": ["R_s1", "rescue area 1", "search area 1", "area 1"],
        "R_s2": ["R_s2", "rescue area 2", "search area 2", "area 2"],
        "R_s3": ["R_s3", "rescue area 3", "search area 3", "area 3"],
        "H": ["home", "the launch point"],
        "R_nf1": ["R_nf1", "no-fly zone 1"], "R_nf2": ["R_nf2", "no-fly zone 2"],
        "R_nf3": ["R_nf3", "no-fly zone 3"], "R_nf4": ["R_nf4", "no-fly zone 4"],
        "R_nf5": ["R_nf5", "no-fly zone 5"],
    },
    "../../missions/examples/sar3.world.yaml": {
        "T1": ["T1", "target T1"], "T2": ["T2", "target T2"], "T3": ["T3", "target T3"],
        "NFZ1": ["NFZ1", "no-fly zone NFZ1"], "NFZ2": ["NFZ2", "no-fly zone NFZ2"],
        "NFZ3": ["NFZ3", "no-fly zone NFZ3"], "NFZ4": ["NFZ4", "no-fly zone NFZ4"],
        "NFZ5": ["NFZ5", "no-fly zone NFZ5"],
    },
    "worlds/campus.world.yaml": {
        "helipad": ["the helipad", "helipad", "the launch pad", "base"],
        "north tower": ["the north tower", "tower N"],
        "water tank": ["the water tank", "water tank"],
        "library roof": ["the library roof", "the library"],
        "parking lot B": ["parking lot B", "lot B"],
        "sports field": ["the sports field", "the field"],
        "landing pad 2": ["landing pad 2"],
        "checkpoint alpha": ["checkpoint alpha", "gate alpha"],
        "lab zone": ["the lab zone", "the laboratory zone"],
        "east corridor": ["the east corridor", "east corridor"],
        "NFZ1": ["NFZ1", "no-fly zone 1"], "NFZ2": ["NFZ2", "no-fly zone 2"],
        "crane": ["the crane", "the construction crane"],
    },
    "worlds/harbor.world.yaml": {
        "boathouse": ["the boathouse", "home", "the launch site"],
        "pier 1": ["pier 1", "pier one", "the north pier"],
        "pier 3": ["pier 3", "pier three"],
        "dock B": ["dock B", "dock bravo", "the dry dock"],
        "red buoy": ["the red buoy", "buoy 4", "the red marker"],
        "fuel jetty": ["the fuel jetty", "the jetty"],
        "outer anchorage": ["the outer anchorage", "search area 1", "the anchorage"],
        "breakwater reach": ["breakwater reach", "search area 2", "the breakwater"],
        "harbor gate": ["the harbor gate", "the customs gate", "gate H"],
        "container terminal": ["the container terminal", "the terminal", "the box yard"],
        "channel lane": ["the channel lane", "the shipping channel", "lane C"],
        "naval berth": ["the naval berth", "no-fly zone 1", "NFZ A"],
        "gas berth": ["the gas berth", "no-fly zone 2", "the LNG berth"],
        "gantry crane": ["the gantry crane", "the crane", "the gantry"],
    },
}
TASK_KINDS = ("target", "search", "landing")
AVOIDABLE_KINDS = ("no_fly", "obstacle", "restricted")
# Group phrases by kind; each must name a kind the world has.
GROUPS = {"no_fly": ["all no-fly zones", "the no-fly zones", "all NFZs", "all no fly zones"],
          "obstacle": ["all obstacles", "the obstacles"]}

# How operators say a duration, by seconds (each phrase is read by translator.units.to_steps).
SAY = {10: ["10 s", "ten seconds", "10 seconds"], 15: ["15 s", "fifteen seconds", "15 sec"],
       20: ["20 s", "twenty seconds", "20 secs"], 30: ["30 s", "half a minute", "thirty seconds", "30 seconds"],
       45: ["45 s", "45 seconds"], 60: ["60 s", "one minute", "1 min", "a minute", "sixty seconds"],
       90: ["90 s", "ninety seconds", "90 seconds"], 120: ["120 s", "2 mins", "two minutes", "120 seconds"],
       150: ["150 s", "150 seconds"], 180: ["3 mins", "three minutes", "180 s"], 210: ["210 s"],
       240: ["4 min", "four minutes", "240 seconds"], 300: ["5 minutes", "five minutes", "300 s"]}
DEADLINES = [30, 45, 60, 90, 120, 150, 180, 240, 300]

# Hand-written phrasings. {A} {B} {C}: task regions, {L}: a list of them, {T}: deadline,
# {h}: hold time, {T1}/{T2}: task and return deadlines, {H}: home, {G}: gate, {K}: corridor.
PHRASES = {
    "reach": [
        "Reach {A} within {T}.", "Drone 1, proceed to {A}, you have {T}. Over.",
        "Within {T}, get eyes on {A}.", "Fly to {A} in under {T}, please.", "{T} to reach {A}. Go.",
        "Need a recce of {A} inside {T}.", "Head over to {A}, deadline {T}. Thanks.",
        "Tasking: arrive at {A} no later than {T}.", "Please make your way to {A} within {T}, over.",
        "Recce {A}. Time limit {T}.", "Inspect {A}, you've got {T}.", "Overfly {A} within {T} and report.",
    ],
    "coverage": [
        "Search {L} within {T}, any order.", "Sweep {L}, order doesn't matter. You have {T}.",
        "Within {T}, cover {L}.", "Survey {L} in {T}, whichever first.",
        "Tasking: recce of {L}. All done inside {T}, sequence at your discretion.",
        "I need eyes on {L} within {T}, over.", "Check {L} before {T} is up, any sequence.",
        "Visit {L}. All of them within {T}, please.", "{T} on the clock. Scan {L}, any order you like.",
    ],
    "ordered2": [
        "Visit {A}, then {B}, within {T}.", "First {A}, after that {B}. Finish inside {T}.",
        "Go to {A} before {B}, wrap up in {T}.", "Within {T}: {A} first, then {B}. Over.",
        "In order please: {A} then {B}, {T} total.", "Check {A} and only after that {B}; you have {T}.",
    ],
    "ordered3": [
        "Visit {A}, then {B}, then {C}, all within {T}.", "In order: {A}, {B}, {C}. Complete within {T}.",
        "Within {T}: {A} first, then {B}, and finally {C}. Over.",
        "Sequence is {A}, {B}, {C}; you have {T}, over.",
        "Route {A} to {B} to {C}, in that order, inside {T}.",
        "{T} for the whole run. Start at {A}, then {B}, finish at {C}.",
    ],
    "hold": [
        "Loiter over {A} for {h}, within {T}.", "Get to {A} and orbit for {h}. Whole thing done in {T}.",
        "Within {T}, hold over {A} for {h}.", "Hover at {A} for {h}; total mission time {T}.",
        "Proceed to {A} and loiter {h}, all within {T}, over.", "Orbit {A} for {h}. You have {T} in total.",
        "{T} max: reach {A} and keep station there for {h}.", "Need a hold of {h} on {A}, complete inside {T}.",
    ],
    "return": [
        "Reach {A} in {T1}. Return to {H} by {T2}.", "Recce {A} within {T1}, then come back to {H} by {T2}.",
        "Get eyes on {A} within {T1} and be back over {H} by {T2}, over.",
        "By {T1} check {A}; by {T2} return to {H}.", "Inspect {A} inside {T1}, RTB to {H} no later than {T2}.",
        "Task: {A}, inside {T1}. After that head back to {H}, done by {T2}. Thanks.",
        "Survey {A} by {T1}, then RTB. Need you at {H} by {T2}.",
    ],
    "authorization": [
        "Check in at {G} before entering {A}. Reach {A} within {T}.",
        "You need clearance at {G} first, then proceed into {A}, {T} limit.",
        "Within {T}, get into {A}, but pass through {G} before you go in.",
        "Do not enter {A} until you have been through {G}. Be in {A} within {T}.",
        "Authorize at {G}, then fly into {A}; deadline {T}, over.",
        "Stop at {G} for authorization before {A}. Need you in {A} by {T}.",
    ],
    "corridor": [
        "Stay inside {K} and reach {A} within {T}.", "Transit via {K} only; get to {A} in {T}.",
        "Keep to {K} the whole way. Destination {A}, {T} max.",
        "Within {T}, reach {A}. Remain in {K} at all times.",
        "Fly to {A} inside {T}, do not leave {K}.", "{T} to get to {A}. Stay in {K} throughout, over.",
    ],
    "either": [
        "Reach either {A} or {B} within {T}.", "{A} or {B}, whichever is quicker, inside {T}.",
        "Get to {A} or {B} in {T}, your call.", "Within {T}, visit {A} or alternatively {B}.",
        "Divert to {A} or {B}, either one, {T} limit.", "Need one of them, {A} or {B}, inside {T}. Over.",
    ],
}
EXTRAS = {
    "avoid": ["Keep clear of {X}.", "Stay out of {X}.", "Avoid {X} at all times.", "Do not enter {X}.",
              "Steer clear of {X}."],
    "avoid_group": ["Avoid {X}.", "Keep out of {X}.", "Stay clear of {X} throughout.", "Mind {X}, stay out."],
    "floor": ["Stay above {a} m.", "Keep altitude at or above {a} m.", "Minimum altitude {a} metres."],
    "ceiling": ["Stay below {b} m.", "Do not climb above {b} m.", "Ceiling is {b} m."],
    "band": ["Hold altitude between {a} and {b} m.", "Keep between {a} m and {b} m altitude."],
    "speed": ["Cap speed at {v} m/s.", "Max ground speed {v} m/s.", "Keep it under {v} m/s, please."],
}


@dataclass(frozen=True)
class Row:
    sentence: str
    stl: str
    world: str
    family: str
    mentions: tuple[tuple[str, tuple[str, ...]], ...]   # (words in the sentence, regions they ground to)
    durations: int                                     # how many durations the sentence states

    def record(self) -> dict:
        return {"sentence": self.sentence, "stl": self.stl, "world": self.world, "family": self.family}


def families(world: World) -> list[str]:
    kinds = {r.kind for r in world.regions}
    out = ["reach", "coverage", "ordered", "hold", "either"]
    out += ["return"] if "home" in kinds else []
    out += ["authorization"] if {"authorization", "restricted"} <= kinds else []
    out += ["corridor"] if "corridor" in kinds else []
    return out


class _Builder:
    """One row: picks regions and durations, fills a phrasing, and writes its grounded label."""

    def __init__(self, rng: random.Random, world: World, say: dict[str, list[str]]):
        self.rng, self.world, self.say = rng, world, say
        self.mentions: list[tuple[str, tuple[str, ...]]] = []
        self.durations = 0

    def name(self, region: str) -> str:
        m = self.rng.choice(self.say[region])
        self.mentions.append((m, (region,)))
        return m

    def secs(self, s: int) -> str:
        self.durations += 1
        return self.rng.choice(SAY[s])

    def steps(self, s: int) -> int:
        return self.world.steps(s)

    def of_kind(self, *kinds: str) -> list[str]:
        return [r.name for r in self.world.of_kind(*kinds)]


def _task(b: _Builder, family: str) -> tuple[str, list[stl.Formula], set[str]]:
    rng, A = b.rng, stl.Atom
    pool = b.of_kind(*TASK_KINDS)
    T = rng.choice(DEADLINES)
    t = b.steps(T)
    if family in ("reach", "either", "hold", "corridor", "return"):
        picked = rng.sample(pool, 2 if family == "either" else 1)
    elif family in ("coverage", "ordered"):
        picked = rng.sample(pool, rng.choice([2, 3]) if len(pool) >= 3 else 2)
    else:
        picked = b.of_kind("restricted")[:1]
    fill: dict[str, str] = {}
    if family == "return":
        T1 = rng.choice([60, 90, 120])
        T2 = T1 + rng.choice([30, 60, 90, 120])
        home = b.of_kind("home")[0]
        fill = {"A": b.name(picked[0]), "T1": b.secs(T1), "T2": b.secs(T2), "H": b.name(home)}
        parts = [stl.Eventually(0, b.steps(T1), A(picked[0])),
                 stl.Eventually(b.steps(T1), b.steps(T2), A(home))]
        return _fill(b, "return", fill), parts, set(picked) | {home}
    if family == "hold":
        h = rng.choice([s for s in (10, 15, 20, 30, 45, 60) if s < T])
        fill = {"A": b.name(picked[0]), "h": b.secs(h), "T": b.secs(T)}
        return _fill(b, "hold", fill), [stl.Eventually(0, t - b.steps(h), stl.Always(0, b.steps(h), A(picked[0])))], \
            set(picked)
    if family == "ordered":
        key = f"ordered{len(picked)}"
        fill = dict(zip("ABC", map(b.name, picked)), T=b.secs(T))
        parts = [stl.Until(0, t, stl.Not(A(nxt)), A(cur)) for cur, nxt in zip(picked, picked[1:])]
        return _fill(b, key, fill), parts + [stl.Eventually(0, t, A(picked[-1]))], set(picked)
    if family == "coverage":
        names = [b.name(p) for p in picked]
        fill = {"L": ", ".join(names[:-1]) + " and " + names[-1], "T": b.secs(T)}
        return _fill(b, "coverage", fill), [stl.Eventually(0, t, A(p)) for p in picked], set(picked)
    if family == "either":
        fill = {"A": b.name(picked[0]), "B": b.name(picked[1]), "T": b.secs(T)}
        return _fill(b, "either", fill), [stl.Or(tuple(stl.Eventually(0, t, A(p)) for p in picked))], set(picked)
    if family == "authorization":
        gate = b.of_kind("authorization")[0]
        fill = {"A": b.name(picked[0]), "G": b.name(gate), "T": b.secs(T)}
        return _fill(b, "authorization", fill), [stl.Until(0, t, stl.Not(A(picked[0])), A(gate)),
                                                 stl.Eventually(0, t, A(picked[0]))], {picked[0], gate}
    if family == "corridor":
        lane = b.of_kind("corridor")[0]
        fill = {"A": b.name(picked[0]), "K": b.name(lane), "T": b.secs(T)}
        return _fill(b, "corridor", fill), [stl.Eventually(0, t, A(picked[0])), stl.Always(0, t, A(lane))], \
            {picked[0], lane}
    fill = {"A": b.name(picked[0]), "T": b.secs(T)}
    return _fill(b, "reach", fill), [stl.Eventually(0, t, A(picked[0]))], set(picked)


def _fill(b: _Builder, key: str, fill: dict[str, str]) -> str:
    text = b.rng.choice(PHRASES[key]).format(**fill)
    return text[0].upper() + text[1:]


def _extras(b: _Builder, used: set[str], H: int) -> tuple[list[str], list[stl.Formula]]:
    """Zero to two extra constraints over [0, H]: avoid a region or a group, altitude, speed."""
    rng = b.rng

    def G(p: stl.Formula) -> stl.Formula:
        return stl.Always(0, H, p)

    def lin(var: str, op: str, v: float) -> stl.Formula:
        return stl.Linear(((var, 1.0),), op, float(v))

    # One altitude constraint at most (a floor, a ceiling or a band), and none in planar worlds.
    options = ["avoid", "avoid_group", "speed"] + ([] if b.world.planar else ["altitude"])
    texts, parts = [], []
    for kind in rng.sample(options, rng.choice([0, 0, 1, 1, 2])):
        kind = rng.choice(["floor", "ceiling", "band"]) if kind == "altitude" else kind
        phrase = rng.choice(EXTRAS[kind])
        if kind == "avoid":
            x = rng.choice([r for r in b.of_kind(*AVOIDABLE_KINDS) if r not in used])
            texts.append(phrase.format(X=b.name(x)))
            parts.append(G(stl.Not(stl.Atom(x))))
        elif kind == "avoid_group":
            gk = rng.choice([k for k in GROUPS if b.of_kind(k)])
            words = rng.choice(GROUPS[gk])
            b.mentions.append((words, tuple(b.of_kind(gk))))
            texts.append(phrase.format(X=words))
            parts += [G(stl.Not(stl.Atom(r))) for r in b.of_kind(gk)]
        elif kind == "speed":
            v = rng.choice([2, 3, 4, 5])
            texts.append(phrase.format(v=v))
            parts += [G(lin(var, op, v if op == "<=" else -v)) for var in ("vx", "vy") for op in ("<=", ">=")]
        else:
            a, c = rng.choice([10, 15, 20, 25]), rng.choice([30, 40, 50])
            texts.append(phrase.format(a=a, b=c))
            parts += ([G(lin("z", ">=", a))] if kind in ("floor", "band") else []) + \
                     ([G(lin("z", "<=", c))] if kind in ("ceiling", "band") else [])
    return texts, parts


def _row(rng: random.Random, world: World, path: str, family: str) -> Row:
    b = _Builder(rng, world, WORLDS[path])
    text, task, used = _task(b, family)
    H = stl.horizon(stl.And(tuple(task)) if len(task) > 1 else task[0])
    extra_text, extra = _extras(b, used, H)
    parts = list(dict.fromkeys(task + extra))   # 'avoid NFZ5' and 'avoid all NFZs': one conjunct each
    avoided = {p.child.child.name for p in parts if isinstance(p, stl.Always) and isinstance(p.child, stl.Not)}
    # The station always enforces the world's obstacles and no-fly zones over the horizon.
    parts += [stl.Always(0, H, stl.Not(stl.Atom(r))) for r in b.of_kind("obstacle", "no_fly") if r not in avoided]
    pieces = [text] + extra_text
    if extra_text and rng.random() < 0.3:       # constraints first, task last, now and then
        pieces = extra_text + [text]
    label = parts[0] if len(parts) == 1 else stl.And(tuple(parts))
    return Row(" ".join(pieces), stl.to_dataset(label), path, family, tuple(b.mentions), b.durations)


def build(seed: int = SEED) -> list[Row]:
    rng = random.Random(seed)
    rows, seen = [], set()
    for path in WORLDS:
        world = load_world(DATA / path)
        for family in families(world):
            made = 0
            while made < ROWS_PER_FAMILY:
                r = _row(rng, world, path, family)
                if r.sentence not in seen:
                    seen.add(r.sentence)
                    rows.append(r)
                    made += 1
    return rows


def write(path: Path = OUT, seed: int = SEED) -> int:
    rows = build(seed)
    path.write_text("".join(json.dumps(r.record()) + "\n" for r in rows))
    return len(rows)


if __name__ == "__main__":
    print(f"{write()} rows -> {OUT}")
