"""Regression suite files (YAML, docs/regress.md): missions x a disturbance grid x seeded runs,
and the rule a mission x cell must meet. Every error names file:line:col and the field."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from skyspec.missions.world import _Reader
from skyspec.missions.yamlfile import load_located

MAX_FLIGHTS = 100_000       # a suite beyond this is a typo, not a CI job
MAX_RUNS = 10_000
WIND_MAX = 50.0             # m/s, as skyspec verify --wind
SEED_MAX = 2**31 - 1
ROTORS = 4                  # the SITL's airframes (sitl/aircraft) are quadrotors, PX4 rotor order

_SUITE_FIELDS = {"name", "description", "missions", "grid", "runs", "seed", "pass"}
_MISSION_FIELDS = {"name", "mission", "world", "stl", "instruction", "repair", "pass"}
_GRID_FIELDS = {"wind", "turbulence", "gps_noise", "gust", "fault"}
_PASS_FIELDS = {"verdict", "min_margin", "pass_fraction"}
_WIND_FIELDS = {"speed", "from"}
_GUST_FIELDS = {"at", "speed", "from", "rise", "steady", "fall"}
_MOTOR_FIELDS = {"rotor", "efficiency", "at"}
_SPAN_FIELDS = {"at", "for"}
# What the SITL can inject (sitl.environment). A fault not listed is refused, never ignored.
FAULTS = {"motor": "a rotor losing thrust", "link_drop": "the data link lost both ways",
          "gps_dropout": "no GPS fix"}


class Verdict(str, Enum):
    """What a run must show to count: PASS (robustness >= 0, no breach), or any verdict, the margin alone."""
    PASS = "PASS"     # a run counts only if it passed (robustness >= 0, no keep-out breach)
    ANY = "any"       # only the margin counts


@dataclass(frozen=True)
class PassRule:
    """When a case passes: the verdict and minimum margin each run needs, and the fraction of runs that must."""
    verdict: Verdict = Verdict.PASS
    min_margin: float = 0.0          # m: every counted run keeps at least this robustness
    pass_fraction: float = 1.0       # of a cell's runs that must meet the rule

    def met(self, passed: bool, margin: float | None) -> bool:
        """Whether one run meets the rule."""
        if self.verdict is Verdict.PASS and not passed:
            return False
        return margin is not None and margin >= self.min_margin

    def text(self) -> str:
        """The rule in words, for the report."""
        need = "PASS and " if self.verdict is Verdict.PASS else ""
        return f"{need}margin >= {self.min_margin:g} m in {self.pass_fraction:.0%} of the runs"

    def to_dict(self) -> dict:
        """The rule as the JSON report lists it."""
        return {"verdict": self.verdict.value, "min_margin": self.min_margin, "pass_fraction": self.pass_fraction}


@dataclass(frozen=True)
class Wind:
    """A steady wind: its speed and the compass direction it blows from."""
    speed: float = 0.0               # m/s
    from_deg: float = 0.0            # compass direction it blows from (meteorological), degrees

    @property
    def toward(self) -> tuple[float, float]:
        """(east, north) m/s: the direction the air moves, as the SITL takes it."""
        a = math.radians(self.from_deg)
        return (round(-self.speed * math.sin(a), 9) + 0.0, round(-self.speed * math.cos(a), 9) + 0.0)

    def label(self) -> str:
        """The wind in words ("calm", or speed and direction)."""
        return "calm" if self.speed == 0 else f"wind {self.speed:g} m/s from {self.from_deg:g} deg"


@dataclass(frozen=True)
class GustSpec:
    """One discrete gust: when, how strong, from where, and its rise and steady times."""
    at: float                        # s of vehicle time (arming is t = 0)
    speed: float
    from_deg: float
    rise: float = 1.0
    steady: float = 2.0
    fall: float = 1.0

    def label(self) -> str:
        """The gust in words."""
        return f"gust {self.speed:g} m/s from {self.from_deg:g} deg at {self.at:g} s"


@dataclass(frozen=True)
class Fault:
    """Injected failures, vehicle time from arming (s). ``motor``: (rotor, efficiency, at)."""

    motor: tuple[int, float, float] | None = None
    link_drop: tuple[float, float] | None = None      # (at, for)
    gps_dropout: tuple[float, float] | None = None

    def label(self) -> str:
        """The injected failures in words."""
        parts = []
        if self.motor:
            r, e, at = self.motor
            parts.append(f"motor {r + 1} at {e:.0%} from {at:g} s")
        if self.link_drop:
            parts.append(f"link drop {self.link_drop[0]:g}-{sum(self.link_drop):g} s")
        if self.gps_dropout:
            parts.append(f"GPS dropout {self.gps_dropout[0]:g}-{sum(self.gps_dropout):g} s")
        return ", ".join(parts) or "no fault"


@dataclass(frozen=True)
class Cell:
    """One point of the disturbance grid."""

    wind: Wind = Wind()
    turbulence: int = 0
    gps_noise: float = 0.0
    gust: GustSpec | None = None
    fault: Fault = Fault()

    def label(self) -> str:
        """The cell's disturbances in words, as JUnit names the case."""
        parts = [self.wind.label()]
        if self.turbulence:
            parts.append(f"turbulence {self.turbulence}")
        if self.gps_noise:
            parts.append(f"GPS noise {self.gps_noise:g} m")
        if self.gust:
            parts.append(self.gust.label())
        if self.fault != Fault():
            parts.append(self.fault.label())
        return ", ".join(parts)

    def environment(self):
        """The SITL's environment for this cell (a fresh one per flight: it is mutable)."""
        from skyspec.sitl.environment import Environment, Gust, MotorFailure
        gusts = []
        if self.gust:
            e, n = Wind(self.gust.speed, self.gust.from_deg).toward
            gusts.append(Gust(self.gust.at, e, n, self.gust.rise, self.gust.steady, self.gust.fall))
        f = self.fault
        return Environment(
            wind=self.wind.toward, turbulence=self.turbulence, gusts=gusts, gps_noise=self.gps_noise,
            gps_dropouts=[(f.gps_dropout[0], sum(f.gps_dropout))] if f.gps_dropout else [],
            motor_failures=[MotorFailure(f.motor[2], f.motor[0], f.motor[1])] if f.motor else [],
            link_drops=[(f.link_drop[0], sum(f.link_drop))] if f.link_drop else [])

    def to_dict(self) -> dict:
        """The cell as the JSON report lists it."""
        return {"label": self.label(), "wind": {"speed": self.wind.speed, "from": self.wind.from_deg,
                                                "toward_en": list(self.wind.toward)},
                "turbulence": self.turbulence, "gps_noise": self.gps_noise,
                "gust": None if self.gust is None else {"at": self.gust.at, "speed": self.gust.speed,
                                                        "from": self.gust.from_deg, "rise": self.gust.rise,
                                                        "steady": self.gust.steady, "fall": self.gust.fall},
                "fault": {"motor": list(self.fault.motor) if self.fault.motor else None,
                          "link_drop": list(self.fault.link_drop) if self.fault.link_drop else None,
                          "gps_dropout": list(self.fault.gps_dropout) if self.fault.gps_dropout else None}}


class Repair(str, Enum):
    """Whether an infeasible suite mission is repaired (never a safety constraint) or an error."""
    NEVER = "never"    # an infeasible mission is an error of the suite
    AUTO = "auto"      # repaired as skyspec fly --repair auto does (never a safety constraint)


@dataclass(frozen=True)
class MissionEntry:
    """One mission of the suite as written: its file or world and STL or instruction, rule, repair."""
    name: str
    where: str                       # file:line:col of the entry
    mission: Path | None = None
    world: Path | None = None
    stl: str | None = None
    instruction: str | None = None
    repair: Repair = Repair.NEVER
    rule: PassRule = PassRule()
    stl_where: str = ""              # file:line:col of the stl field, when given


@dataclass(frozen=True)
class Suite:
    """A regression suite: missions x disturbance cells x seeds."""
    name: str
    source: str
    missions: tuple[MissionEntry, ...]
    cells: tuple[Cell, ...]
    seeds: tuple[int, ...]
    rule: PassRule = PassRule()

    @property
    def flights(self) -> int:
        """How many flights the suite flies."""
        return len(self.missions) * len(self.cells) * len(self.seeds)

    def short_labels(self) -> tuple[list[str], str]:
        """Per cell, only what differs between cells; and what every cell shares."""
        parts = [c.label().split(", ") for c in self.cells]
        shared = [p for p in parts[0] if all(p in q for q in parts)] if len(parts) > 1 else []
        return [", ".join(p for p in q if p not in shared) or q[0] for q in parts], ", ".join(shared)


# --------------------------------------------------------------------------- loading

class _SuiteReader(_Reader):
    def choice(self, path: tuple, enum):
        v = self.get(path)
        for e in enum:
            if isinstance(v, str) and v.lower() == e.value.lower():
                return e
        raise self.fail(path, f"{v!r} is not allowed", expected=" or ".join(e.value for e in enum))

    def ranged(self, path: tuple, lo: float, hi: float, what: str = "") -> float:
        v = self.number(path)
        if not lo <= v <= hi:
            raise self.fail(path, f"{v:g} is out of range", expected=f"{what or 'a number'} in [{lo:g}, {hi:g}]")
        return v

    def integer(self, path: tuple, lo: int, hi: int) -> int:
        v = self.get(path)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(path, f"expected a whole number, got {v!r}")
        if not lo <= v <= hi:
            raise self.fail(path, f"{v} is out of range", expected=f"a whole number in [{lo}, {hi}]")
        return v

    def axis(self, path: tuple) -> list[tuple]:
        """A grid axis: one value or a non-empty list of them; the paths of its values."""
        v = self.get(path)
        if isinstance(v, list):
            if not v:
                raise self.fail(path, "empty list", expected="at least one value (an axis of one value is fine)")
            return [path + (i,) for i in range(len(v))]
        return [path]

    def none(self, path: tuple) -> bool:
        v = self.get(path)
        return v is None or (isinstance(v, str) and v.strip().lower() == "none")


def load_suite(path: str | Path) -> Suite:
    """Read a suite file; a wrong field is a located error (file:line:col)."""
    doc = load_located(path)
    r = _SuiteReader(doc)
    d = r.mapping((), _SUITE_FIELDS, {"missions"})
    folder = Path(path).parent
    name = r.text(("name",)) if "name" in d else Path(path).name.split(".")[0]
    rule = _rule(r, ("pass",), PassRule()) if "pass" in d else PassRule()
    if not isinstance(d["missions"], list) or not d["missions"]:
        raise r.fail(("missions",), "expected a non-empty list of missions")
    missions = [_mission(r, ("missions", i), folder, rule) for i in range(len(d["missions"]))]
    seen: dict[str, int] = {}
    for i, m in enumerate(missions):
        if m.name in seen:
            raise r.fail(("missions", i, "name") if "name" in d["missions"][i] else ("missions", i),
                         f"mission name {m.name!r} is used twice (first by missions[{seen[m.name]}])",
                         expected="a unique name per mission (give one with name:)")
        seen[m.name] = i
    cells = _grid(r, ("grid",)) if "grid" in d else [Cell()]
    runs = r.integer(("runs",), 1, MAX_RUNS) if "runs" in d else 1
    seed = r.integer(("seed",), 0, SEED_MAX - runs) if "seed" in d else 0
    suite = Suite(name, str(path), tuple(missions), tuple(cells), tuple(range(seed, seed + runs)), rule)
    if suite.flights > MAX_FLIGHTS:
        raise r.fail((), f"{suite.flights} flights ({len(missions)} missions x {len(cells)} cells x {runs} runs)",
                     expected=f"at most {MAX_FLIGHTS}")
    return suite


def _rule(r: _SuiteReader, path: tuple, base: PassRule) -> PassRule:
    d = r.mapping(path, _PASS_FIELDS, set())
    return PassRule(r.choice(path + ("verdict",), Verdict) if "verdict" in d else base.verdict,
                    r.ranged(path + ("min_margin",), -1000.0, 1000.0, "metres") if "min_margin" in d else base.min_margin,
                    r.ranged(path + ("pass_fraction",), 0.0, 1.0, "a fraction") if "pass_fraction" in d
                    else base.pass_fraction)


def _file(r: _SuiteReader, path: tuple, folder: Path) -> Path:
    p = folder / r.text(path)
    if not p.is_file():
        raise r.fail(path, f"file {r.get(path)!r} not found (paths are relative to the suite file)")
    return p


def _mission(r: _SuiteReader, path: tuple, folder: Path, rule: PassRule) -> MissionEntry:
    d = r.mapping(path, _MISSION_FIELDS, set())
    where = r.doc.where(path)
    if ("mission" in d) == ("world" in d):
        raise r.fail(path, "give either mission: FILE or world: FILE",
                     expected="mission: FILE (its STL, or stl: to override), or world: FILE with stl: or instruction:")
    if "stl" in d and "instruction" in d:
        raise r.fail(path + ("instruction",), "both stl and instruction are given",
                     expected="one of them: the STL is flown as written, an instruction is translated")
    if "world" in d and not ("stl" in d or "instruction" in d):
        raise r.fail(path, "a world alone is no mission", expected="stl: TEXT or instruction: TEXT with the world")
    mission = _file(r, path + ("mission",), folder) if "mission" in d else None
    world = _file(r, path + ("world",), folder) if "world" in d else None
    name = r.text(path + ("name",)) if "name" in d else (mission or world).name.split(".")[0]
    return MissionEntry(name, where, mission, world,
                        r.text(path + ("stl",)) if "stl" in d else None,
                        r.text(path + ("instruction",)) if "instruction" in d else None,
                        r.choice(path + ("repair",), Repair) if "repair" in d else Repair.NEVER,
                        _rule(r, path + ("pass",), rule) if "pass" in d else rule,
                        r.doc.where(path + ("stl",)) if "stl" in d else "")


def _grid(r: _SuiteReader, path: tuple) -> list[Cell]:
    d = r.mapping(path, _GRID_FIELDS, set())
    winds = [_wind(r, p) for p in r.axis(path + ("wind",))] if "wind" in d else [Wind()]
    turb = [r.integer(p, 0, 7) for p in r.axis(path + ("turbulence",))] if "turbulence" in d else [0]
    gps = [r.ranged(p, 0.0, 100.0, "metres") for p in r.axis(path + ("gps_noise",))] if "gps_noise" in d else [0.0]
    gusts = [None if r.none(p) else _gust(r, p) for p in r.axis(path + ("gust",))] if "gust" in d else [None]
    faults = [Fault() if r.none(p) else _fault(r, p) for p in r.axis(path + ("fault",))] if "fault" in d else [Fault()]
    cells = [Cell(*c) for c in itertools.product(winds, turb, gps, gusts, faults)]
    labels: dict[str, int] = {}
    for c in cells:
        labels[c.label()] = labels.get(c.label(), 0) + 1
    dup = next((k for k, n in labels.items() if n > 1), None)
    if dup is not None:
        raise r.fail(path, f"the cell {dup!r} appears twice in the grid", expected="distinct values on each axis")
    return cells


def _wind(r: _SuiteReader, path: tuple) -> Wind:
    d = r.mapping(path, _WIND_FIELDS, {"speed"})
    speed = r.ranged(path + ("speed",), 0.0, WIND_MAX, "m/s")
    if speed > 0 and "from" not in d:
        raise r.fail(path, "missing field 'from'", expected="from: DEGREES, the compass direction the wind blows from")
    return Wind(speed, r.ranged(path + ("from",), 0.0, 360.0, "degrees") if "from" in d else 0.0)


def _gust(r: _SuiteReader, path: tuple) -> GustSpec:
    d = r.mapping(path, _GUST_FIELDS, {"at", "speed", "from"})
    get = {k: r.ranged(path + (k,), 0.0, 3600.0 if k != "from" else 360.0) for k in d}
    if get["speed"] > WIND_MAX:
        raise r.fail(path + ("speed",), f"{get['speed']:g} is out of range", expected=f"m/s in [0, {WIND_MAX:g}]")
    return GustSpec(get["at"], get["speed"], get["from"], get.get("rise", 1.0), get.get("steady", 2.0),
                    get.get("fall", 1.0))


def _span(r: _SuiteReader, path: tuple) -> tuple[float, float]:
    r.mapping(path, _SPAN_FIELDS, {"at", "for"})
    at, dur = r.ranged(path + ("at",), 0.0, 3600.0, "seconds"), r.ranged(path + ("for",), 0.0, 3600.0, "seconds")
    if dur <= 0:
        raise r.fail(path + ("for",), "a dropout of no time", expected="seconds > 0")
    return at, dur


def _fault(r: _SuiteReader, path: tuple) -> Fault:
    d = r.get(path)
    if not isinstance(d, dict) or not d:
        raise r.fail(path, f"expected none or a mapping of faults, got {d!r}",
                     expected="none, or any of " + ", ".join(FAULTS))
    for k in d:
        if k not in FAULTS:
            raise r.fail(path + (k,), f"fault {k!r} is not supported by the SITL",
                         expected="one of " + ", ".join(f"{n} ({what})" for n, what in FAULTS.items()))
    motor = None
    if "motor" in d:
        p = path + ("motor",)
        r.mapping(p, _MOTOR_FIELDS, {"rotor", "efficiency", "at"})
        motor = (r.integer(p + ("rotor",), 1, ROTORS) - 1, r.ranged(p + ("efficiency",), 0.0, 1.0, "a fraction of thrust"),
                 r.ranged(p + ("at",), 0.0, 3600.0, "seconds"))
    return Fault(motor, _span(r, path + ("link_drop",)) if "link_drop" in d else None,
                 _span(r, path + ("gps_dropout",)) if "gps_dropout" in d else None)

