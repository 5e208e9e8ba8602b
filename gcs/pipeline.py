"""``skyspec fly``: instruction -> STL -> plan -> (diagnose, repair) -> compile -> check ->
verify in the SITL -> upload -> fly -> log, as one run of the station model (``gcs.station``,
the window's own session, driven inline): each stage is the station's, and this module only
orders them, asks the operator what the CLI asks, and reports (``Result``; ``say`` gets one line
per stage for the progress display). ``skyspec demo`` runs it too.

Without ``connect`` nothing but the SITL is ever flown. With it, the mission is verified in
the SITL first and sent to the real vehicle only after that verification passed.
"""
from __future__ import annotations

import dataclasses
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from skyspec.missions.compile import Compiled, CompileOptions, compile_plan
from skyspec.missions.errors import InputError
from skyspec.missions.feasibility import Limits, require
from skyspec.missions.spec import Spec, bind
from skyspec.missions.trajectory import Plan
from skyspec.missions.world import World

from .interrupt import Interrupted
from .link import LinkError
from .preflight import PreflightError
from .verify import SITL_SPEED, Disturbance, Run, Verification, tighten_deadlines

EXIT_INFEASIBLE, EXIT_VERIFY_FAILED = 3, 4


@dataclass
class Request:
    """What `skyspec fly` was asked: the world, the instruction or STL, how to repair, the vehicle and outputs."""
    world: World
    instruction: str | None = None
    stl: str | None = None                 # given: the translator is not used
    repair: str = "auto"                   # auto | ask | never
    connect: str | None = None             # a real vehicle's URL; None: SITL only
    offboard: bool = False
    disturbances: list[Disturbance] = field(default_factory=lambda: [Disturbance()])
    log: Path | None = None
    plan_file: Path | None = None
    time_limit: float = 30.0
    speed: float | None = SITL_SPEED       # SITL real-time factor
    confirm: Callable[[str], bool] | None = None   # --repair ask: the operator's answer
    on_interrupt: str = "auto"             # SIGINT/SIGTERM mid-flight: auto | hold | return
    signing_key: bytes | None = field(default=None, repr=False)   # MAVLink 2 signing of the real link; never shown


@dataclass
class Result:
    """What one pipeline run produced, stage by stage, and its exit code."""
    exit_code: int = 0
    stl: str | None = None
    repaired_stl: str | None = None
    translation: dict | None = None
    plan: Plan | None = None
    spec: Spec | None = None
    repair: dict | None = None
    compiled: Compiled | None = None
    verification: Verification | None = None
    first_verification: Verification | None = None   # the waypoint mission's, when a refinement flew instead
    refinement: str | None = None                     # which refinement was verified last
    real_flight: Run | None = None
    log: Path | None = None
    plan_file: Path | None = None
    timings: dict = field(default_factory=dict)
    summary: str = ""
    interrupted: dict | None = None                   # {"signal", "action", "stage"} after SIGINT/SIGTERM
    refused: str | None = None                        # why the real vehicle was not flown (pre-flight checks)

    def to_dict(self) -> dict:
        """The one JSON object `skyspec fly --json` prints."""
        v = self.verification
        return {
            "stl": self.stl, "repaired_stl": self.repaired_stl,
            "plan": self.plan.to_dict() if self.plan else None,
            "mission_items": len(self.compiled.mission.items) if self.compiled else 0,
            "verification": v.to_dict() if v else None,
            "first_verification": self.first_verification.to_dict() if self.first_verification else None,
            "refinement": self.refinement,
            "real_flight": self.real_flight.to_dict() if self.real_flight else None,
            "translation": self.translation, "repair": self.repair,
            "compiled": self.compiled.to_dict() if self.compiled else None,
            "log": str(self.log) if self.log else None,
            "plan_file": str(self.plan_file) if self.plan_file else None,
            "timings": self.timings, "exit_code": self.exit_code, "summary": self.summary,
            "interrupted": self.interrupted, "refused": self.refused,
        }


FENCE_MARGIN_M = 2.0   # plans keep this far inside the workspace, which is the inclusion fence, so that
                       # tracking error never breaches it (a PX4 fence breach ends the mission in HOLD)


def inside_fence(world: World, margin: float) -> World:
    """The world with its horizontal workspace shrunk by ``margin`` (never past the start):
    a strengthening, the regions and the fence stay as they are."""
    lo, hi, p = np.array(world.lo), np.array(world.hi), np.array(world.start.p)
    for i in range(2):
        lo[i] = min(lo[i] + margin, p[i])
        hi[i] = max(hi[i] - margin, p[i])
    return dataclasses.replace(world, lo=tuple(lo.tolist()), hi=tuple(hi.tolist()))


def translate(instruction: str, world: World) -> dict:
    """The translator's answer for the instruction; a located error when the translator is not installed."""
    try:
        from skyspec.translator import translate as _translate
    except ImportError:
        raise InputError("the translator is not available in this installation", where="instruction",
                         expected="--mission FILE or --stl TEXT") from None
    return _translate(instruction, world).to_dict()


def fenced(spec: Spec) -> Spec:
    """The STL on its world shrunk by the fence margin: what the planner is asked to meet."""
    return bind(spec.formula, inside_fence(spec.world, FENCE_MARGIN_M), spec.horizon)


def run(req: Request, say: Callable[[str, str], None] = lambda stage, text: None,
        translation: dict | None = None) -> Result:
    """``translation``: the translator's answer when the caller already translated; its STL is
    flown unless ``req.stl`` says otherwise. SIGINT/SIGTERM (``Interrupted``, see gcs.interrupt)
    ends the run with exit code 1 and the log closed; ``res.interrupted`` says where and what the
    vehicle was commanded."""
    res = Result(translation=translation)
    station, stage = _station(req, say, log=True)
    res.log = station.log_path
    clock = [time.perf_counter()]

    def lap(name: str) -> None:
        now = time.perf_counter()
        res.timings[name + "_s"] = round(now - clock[0], 3)
        clock[0] = now

    try:
        if _prepare(req, res, station, stage.say, lap, translation):
            _fly_verify(req, res, station, stage.say, lap)
        return res
    except Interrupted as e:
        res.exit_code = 1
        res.interrupted = {"signal": e.signal, "action": e.action, "stage": stage.last}
        station.record("/station/interrupted", res.interrupted)
        return res
    finally:
        res.summary = summarize(res)
        station.note(res.summary)
        station.close("the run ended")


def prepare(req: Request, say: Callable[[str, str], None] = lambda stage, text: None) -> Result:
    """The mission ``run`` would fly, without flying it: translate, plan, repair, compile and check
    (``res.plan``, ``res.spec``, ``res.compiled``; exit code 3 when nothing can be planned)."""
    res = Result()
    station, stage = _station(req, say, log=False)
    try:
        _prepare(req, res, station, stage.say, lambda name: None, None)
    finally:
        station.close()
    return res


class _Lines:
    """The station's events as ``skyspec fly``'s stage lines (``say(stage, text)``); ``last``:
    the stage said last (where an interrupt found the run)."""

    def __init__(self, say: Callable[[str, str], None]):
        self._say, self.last = say, "start"

    def say(self, stage: str, text: str) -> None:
        self.last = stage
        self._say(stage, text)

    def __call__(self, e) -> None:
        from . import station as st
        if isinstance(e, st.Planned):
            if e.plan is None:
                self.say("plan", f"infeasible ({e.status}): {e.reason}")
            elif e.reason:
                self.say("refine", f"flying the {e.reason}")
            else:
                self.say("plan", f"{e.plan.status}, robustness {e.plan.robustness:.2f} m, "
                         f"solved in {e.plan.solve_time_s:.1f} s")
        elif isinstance(e, st.Note):
            self.say(e.stage, e.text)
        elif isinstance(e, st.StatusText):
            self.say("vehicle", f"vehicle: {e.text}")
        elif isinstance(e, st.VerifyProgress):
            self.say("verify", f"run {e.done}/{e.total}: {'PASS' if e.passed else 'FAIL'} robustness "
                     f"{e.robustness:+.2f} m" + (f" ({e.error})" if e.error else ""))
        elif isinstance(e, st.Diagnosed):
            self.say("diagnose", e.diagnosis.explanation)
        elif isinstance(e, st.LinkChanged) and e.message:
            self.say("link", f"{e.state.value}: {e.message}")


def _station(req: Request, say, log: bool):
    """The session ``skyspec fly`` drives (``gcs.station``, as the window does), inline in this
    process, with its stage lines."""
    from .link import Timeouts
    from .station import Station
    plan_file = req.plan_file or (Path(tempfile.mkdtemp(prefix="skyspec-")) / "mission.plan" if log else None)
    station = Station(req.world, log=req.log if log else None, time_limit=req.time_limit, timeouts=Timeouts(),
                      inline=True, verify_speed=req.speed, instruction=req.instruction, plan_file=plan_file)
    lines = _Lines(say)
    station.subscribe(lines)
    return station, lines


def _prepare(req: Request, res: Result, station, say, lap, translation) -> bool:
    """Up to the compiled, checked mission (on disk and in the log before anything flies):
    ``res.plan``, ``res.spec``, ``res.compiled``; False with ``res.exit_code`` set when nothing
    can be planned."""
    if req.stl is None and translation is None:
        if not req.instruction:
            raise InputError("nothing to fly", where="instruction", expected="an instruction, --stl or --mission")
        say("translate", req.instruction)
        res.translation = station.translate(req.instruction)
    elif req.stl is None:
        station.use_translation(translation)
    else:
        station.set_stl(req.stl)
    lap("translate")
    if station.spec is None:
        raise station.spec_error or InputError("empty specification", where="stl", expected="STL text")
    res.stl = station.spec.dataset
    say("stl", station.spec.paper)
    if station.plan(infeasible="stop") is None:
        lap("plan")
        if not _repair(req, res, station, say):
            res.exit_code = EXIT_INFEASIBLE
            return False
        lap("repair")
    else:
        lap("plan")
    res.plan, res.spec, res.compiled = station.plan_result, station.spec, station.compiled
    res.plan_file = station.plan_file
    c = res.compiled
    say("compile", f"{len(c.mission.items)} mission items ({len(c.keyframes)} waypoints of "
        f"{len(res.plan.trajectory)} plan steps), predicted robustness {c.robustness:.2f} m, "
        f"timing slack {c.slack_s:.1f} s" + (f"; {res.plan_file}" if res.plan_file else ""))
    return True


def _repair(req: Request, res: Result, station, say) -> bool:
    """The infeasible STL diagnosed (--repair never) or repaired, and the repair applied once the
    operator accepted it where they must (--repair ask, --connect): True when it was."""
    if req.repair == "never":
        res.repair = {"status": "infeasible", "diagnosis": station.diagnose().to_dict()}
        return False
    say("repair", "diagnosing and repairing (safety constraints are never relaxed)")
    rep = station.propose_repair()
    res.repair = {k: v for k, v in rep.to_dict().items() if k != "plan"}
    if rep.status != "repaired":
        say("repair", rep.message)
        return False
    say("repair", f"{rep.message} -> {rep.repaired.dataset}")
    # A repaired STL is not what the operator asked for: a real vehicle flies it only once accepted.
    ask = req.repair == "ask" or req.connect is not None
    if ask and not (req.confirm and req.confirm(f"Fly the repaired mission? {rep.message}")):
        say("repair", "the operator declined the repair")
        return False
    station.apply_repair(accept=_asker(req))
    res.repaired_stl = station.stl_text
    if station.widened is not None:
        res.repair["timing_margin"] = station.widened
    return True


def _fly_verify(req: Request, res: Result, station, say, lap) -> None:
    """Verify in the SITL (a failed waypoint mission refined: ``Station.verify``), then fly the
    real vehicle if asked, through the station's own link, upload and start."""
    if req.offboard:
        station.use_offboard()
    n = len(req.disturbances)
    say("fly", f"SITL, {'offboard' if station.stream is not None else 'waypoint mission'}, {n} run{'s' * (n > 1)}")
    v = station.verify(disturbances=req.disturbances)
    res.verification, res.first_verification, res.refinement = v, station.first_verification, station.refinement
    res.plan, res.compiled = station.plan_result, station.compiled
    lap("fly_verify")
    if v.verdict != "PASS":
        res.exit_code = EXIT_VERIFY_FAILED
        return
    if not req.connect:
        return
    try:
        res.real_flight = _fly_real(req, station, say)
    except PreflightError as e:
        res.exit_code, res.refused = 1, str(e)
        say("preflight", f"refused: {e}")
        return
    lap("real_flight")
    if not res.real_flight.passed:
        res.exit_code = EXIT_VERIFY_FAILED


def _fly_real(req: Request, station, say) -> Run:
    """The real vehicle: connected (signed when a key is given), checked (``gcs.preflight``)
    before anything is sent, uploaded, armed and started; the flight judged like a verification
    run. Interrupted, the vehicle is commanded to hold or return (``req.on_interrupt``) first."""
    say("fly", f"real vehicle at {req.connect}")
    try:
        station.connect(req.connect, req.signing_key)
        if station.needs_acceptance:          # the operator accepted the repair when it was proposed
            station.accept_repair()
        station.upload()
        station.arm_and_start()
        while not station.wait_flight(0.2):
            pass
    except Interrupted as e:
        if station.link is not None:
            e.action = station.interrupt(req.on_interrupt)
            say("vehicle", f"interrupted: commanded {e.action}")
        raise
    if station.real_flight is None:
        raise LinkError(station.flight_error or station.flight_outcome or "the flight ended without a recording")
    return station.real_flight


def _asker(req: Request) -> Callable[[str], bool] | None:
    """Who accepts a widened repair: nobody asked (auto), or the operator (ask; no answer is no)."""
    if req.repair != "ask":
        return None
    return req.confirm or (lambda question: False)


def compile_mission(plan: Plan, spec: Spec, asked: Spec, options, repaired: bool,
                    accept: Callable[[str], bool] | None = None,
                    say: Callable[[str, str], None] = lambda stage, text: None):
    """The plan as a checked waypoint mission that keeps its margin once flown: compiled, re-planned
    for timing when the PX4 model predicts a short deadline margin (``_time_robust``), then checked
    against the vehicle's limits. ``asked``: the fenced STL that was planned before any repair;
    ``repaired``: ``spec`` is a repair of it; ``accept``: asked before a repair is widened (None:
    widen without asking). Returns (spec, plan, compiled, widened): ``widened`` says how the repair
    was widened (``spec`` is then the widened STL), else None."""
    compiled = compile_plan(plan, spec, CompileOptions())
    widened = None
    if compiled.short_margin is not None or compiled.robustness < 0:
        spec, plan, compiled, widened = _time_robust(spec, asked, plan, compiled, options, repaired, accept, say)
    require(compiled.mission, Limits(max_speed=spec.world.vehicle.v_max))
    return spec, plan, compiled, widened


def _time_robust(spec: Spec, original: Spec, plan: Plan, compiled: Compiled, options, repaired: bool,
                 accept: Callable[[str], bool] | None, say):
    """The PX4 model says the waypoint mission keeps too little time on a deadline. Ask the
    planner for a time-robust plan: every deadline m steps earlier (a strengthening of the STL,
    m from the predicted lag plus the margin wanted). A repaired mission whose repair already
    took the least feasible deadline has no earlier plan: there the repair leaves the waypoint
    vehicle its m steps instead (the same plan, each deadline the repair moved m steps later, a
    task deadline only, said to the operator and, with --repair ask, asked of them).
    Returns (spec, plan, compiled, widened) as ``compile_mission``."""
    from skyspec import planner
    lag = max([pred - t for _, t, pred in compiled.arrivals] + [0.0])
    m = int(np.ceil((lag + compiled.min_margin_s) / spec.world.dt))
    short = compiled.short_margin if compiled.short_margin is not None else 0.0
    say("compile", f"the PX4 model predicts {lag:.1f} s of lag and a deadline margin of {short:.1f} s; "
        f"asking for a plan that meets every deadline {m * spec.world.dt:g} s early")
    strict = tighten_deadlines(spec, m)
    fenced = bind(strict.formula, original.world, strict.horizon) if strict else None
    early = planner.plan(fenced.world, fenced, options) if fenced else None
    if isinstance(early, Plan):
        c = compile_plan(early, spec, CompileOptions())
        if c.robustness >= 0:
            say("compile", f"time-robust plan for {strict.dataset}: predicted robustness {c.robustness:.2f} m")
            return spec, early, c, None
    if repaired:
        wide = _widen_repair(original, spec, m)
        strict = tighten_deadlines(wide, m) if wide is not None else None
        # the time-robust plan of the widened repair: the repaired deadlines, on its longer horizon
        again = planner.plan(original.world, bind(strict.formula, original.world, wide.horizon), options) \
            if strict is not None else None
        if isinstance(again, Plan):
            c = compile_plan(again, wide, CompileOptions())
            asked = f"Give the waypoint vehicle {m * spec.world.dt:g} s more: {wide.dataset}?"
            if c.robustness >= 0 and (accept is None or accept(asked)):
                note = f"the repair leaves the waypoint vehicle {m * spec.world.dt:g} s more: {wide.dataset}"
                say("repair", note)
                return wide, again, c, note
    say("compile", "no time-robust plan: the mission flies with the margin it has")
    return spec, plan, compiled, None


def _widen_repair(original: Spec, repaired: Spec, steps: int) -> Spec | None:
    """The repaired STL with each deadline that the repair moved later (an F or U bound) moved
    ``steps`` later still; None when the repair moved none."""
    from skyspec.missions import stl
    orig = dict(stl.walk(original.formula))
    f, moved = repaired.formula, False
    for nid, node in list(stl.walk(repaired.formula)):
        before = orig.get(nid)
        if isinstance(node, (stl.Eventually, stl.Until)) and type(before) is type(node) and node.b > before.b:
            f = stl.replace_at(f, nid, dataclasses.replace(node, b=node.b + steps))
            moved = True
    if not moved:
        return None
    horizon = max(repaired.horizon, stl.horizon(f))
    return bind(f, repaired.world, horizon)


def summarize(res: Result) -> str:
    """A plain-language paragraph for the operator."""
    if res.interrupted is not None:
        i = res.interrupted
        did = f"; the vehicle was commanded: {i['action']}" if i.get("action") else ""
        return f"Interrupted by {i['signal']} during {i['stage']}{did}. Log: {res.log}." if res.log else \
            f"Interrupted by {i['signal']} during {i['stage']}{did}."
    if res.plan is None:
        rep = res.repair or {}
        if rep.get("status") == "repaired":
            return (f"Not flown: the mission {res.stl} is infeasible, and the operator declined the proposed repair "
                    f"({rep.get('message')}: {rep.get('repaired_stl')}).")
        msg = rep.get("message") or (rep.get("diagnosis") or {}).get("explanation")
        return f"Not flown: the mission {res.stl or ''} is infeasible. {msg or ''}".strip()
    parts = []
    if res.repaired_stl:
        parts.append(f"The mission as given was infeasible; it was repaired to {res.repaired_stl} "
                     f"({(res.repair or {}).get('message', '')}"
                     + (f"; {res.repair['timing_margin']}" if (res.repair or {}).get('timing_margin') else '') + ").")
    parts.append(f"The plan satisfies the STL with a margin of {res.plan.robustness:.2f} m.")
    if res.compiled:
        parts.append(f"It was compiled into {len(res.compiled.mission.items)} mission items.")
    v = res.verification
    first = res.first_verification
    if first is not None and first.diagnosis is not None:
        parts.append(f"The waypoint mission failed verification ({first.diagnosis.cause}: {first.diagnosis.text}); "
                     f"the {res.refinement} was verified instead.")
    if v is not None:
        if len(v.runs) == 1:
            parts.append(f"Flown in the SITL, the vehicle kept the STL with a margin of {v.worst.robustness:.2f} m: "
                         f"{v.verdict}." if v.worst.report else f"The SITL flight failed: {v.worst.error}.")
        else:
            parts.append(f"In {len(v.runs)} SITL runs {v.pass_fraction:.0%} passed; the worst margin was "
                         f"{v.worst.robustness:.2f} m: {v.verdict}.")
        breach = next((r.breach for r in v.runs if r.breach is not None), None)
        if breach is not None and not (v.diagnosis and v.diagnosis.text.startswith(breach.text)):
            parts.append("Keep-out: " + breach.text + ".")
        if v.diagnosis and v.diagnosis.cause != "link":
            parts.append("Why: " + v.diagnosis.text + ".")
        if v.suggestion:
            parts.append("Suggestion: " + v.suggestion + ".")
    if res.refused:
        parts.append(f"The real vehicle was not flown: {res.refused}.")
    if res.real_flight is not None:
        parts.append(f"The real vehicle flew it with a margin of {res.real_flight.robustness:.2f} m.")
    if res.log:
        parts.append(f"Log: {res.log}.")
    return " ".join(parts)
