"""The station's one path: instruction -> STL -> plan -> (diagnose, repair) -> compile -> check
-> upload -> fly -> verify -> log. ``skyspec fly`` and ``skyspec demo`` run it; ``say`` gets
one line per stage for the progress display.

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

from skyspec.missions import qgc
from skyspec.missions.compile import CompileOptions, Compiled, compile_plan, home_of, offboard_stream
from skyspec.missions.errors import InputError
from skyspec.missions.feasibility import Limits, require
from skyspec.missions.spec import Spec, bind
from skyspec.missions.trajectory import Plan
from skyspec.missions.world import World

from .interrupt import Interrupted
from .preflight import PreflightError, check_vehicle
from .logbook import Logbook
from .verify import (SITL_SPEED, Disturbance, Run, Verification, evaluate_flight, flight_clearance, fly,
                     margin_steps, tighten_deadlines, verify)

EXIT_INFEASIBLE, EXIT_VERIFY_FAILED = 3, 4


@dataclass
class Request:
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
    try:
        from skyspec.translator import translate as _translate
    except ImportError:
        raise InputError("the translator is not available in this installation", where="instruction",
                         expected="--mission FILE or --stl TEXT") from None
    return _translate(instruction, world).to_dict()


def run(req: Request, say: Callable[[str, str], None] = lambda stage, text: None,
        translation: dict | None = None) -> Result:
    """``translation``: the translator's answer when the caller already translated; its STL is
    flown unless ``req.stl`` says otherwise. SIGINT/SIGTERM (``Interrupted``, see gcs.interrupt)
    ends the run with exit code 1 and the log closed; ``res.interrupted`` says where and what the
    vehicle was commanded."""
    res = Result(translation=translation)
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        res.timings[name + "_s"] = round(now - clock, 3)
        clock = now

    log = Logbook(req.log) if req.log else None
    res.log = log.path if log else None
    stage = ["start"]

    def said(name: str, text: str) -> None:
        stage[0] = name
        say(name, text)

    try:
        return _run(req, res, log, said, lap, translation)
    except Interrupted as e:
        res.exit_code = 1
        res.interrupted = {"signal": e.signal, "action": e.action, "stage": stage[0]}
        if log:
            log.record("/station/interrupted", res.interrupted)
        return res
    finally:
        res.summary = summarize(res)
        if log:
            log.note(res.summary)
            log.close()


def fenced(spec: Spec) -> Spec:
    """The STL on its world shrunk by the fence margin: what the planner is asked to meet."""
    return bind(spec.formula, inside_fence(spec.world, FENCE_MARGIN_M), spec.horizon)


def prepare(req: Request, say: Callable[[str, str], None] = lambda stage, text: None) -> Result:
    """The mission ``run`` would fly, without flying it: translate, plan, repair, compile and check
    (``res.plan``, ``res.spec``, ``res.compiled``; exit code 3 when nothing can be planned)."""
    res = Result()
    _prepare(req, res, None, say, lambda name: None, None)
    return res


def _run(req: Request, res: Result, log, say, lap, translation) -> Result:
    prepared = _prepare(req, res, log, say, lap, translation)
    if prepared is None:
        return res
    return _fly_verify(req, res, log, say, lap, *prepared)


def _prepare(req: Request, res: Result, log, say, lap, translation):
    """Up to the compiled, checked mission (on disk and in the log before anything flies).
    Returns (spec, plan, compiled), or None with ``res.exit_code`` set."""
    from skyspec import planner
    world = req.world
    if log:
        log.instruction(req.instruction)
        log.scene(world)
    # -- translate
    text = req.stl or (translation or {}).get("stl")
    if text is None:
        if not req.instruction:
            raise InputError("nothing to fly", where="instruction", expected="an instruction, --stl or --mission")
        say("translate", req.instruction)
        res.translation = translate(req.instruction, world)
        text = res.translation["stl"]
    lap("translate")
    spec = bind(text, world)
    res.stl = spec.dataset
    say("stl", spec.paper)
    if log:
        log.stl(res.stl, None, spec.paper)
    # -- plan inside the fence margin, and repair when infeasible
    options = planner.PlanOptions(time_limit=req.time_limit)
    asked = fenced(spec)
    plan = planner.plan(asked.world, asked, options)
    lap("plan")
    if not isinstance(plan, Plan):
        say("plan", f"infeasible ({plan.status}): {plan.reason}")
        repaired, plan = _repair(req, asked, options, res, log, say)
        spec = bind(repaired.formula, world, repaired.horizon)
        lap("repair")
        if plan is None:
            res.exit_code = EXIT_INFEASIBLE
            return None
    res.plan, res.spec = plan, spec
    say("plan", f"{plan.status}, robustness {plan.robustness:.2f} m, solved in {plan.solve_time_s:.1f} s")
    if log:
        if res.repaired_stl:
            log.stl(res.stl, res.repaired_stl, spec.paper)
        log.plan(plan.to_dict(), world)
    # -- compile and check
    spec, plan, compiled, widened = compile_mission(plan, spec, asked, options, res.repaired_stl is not None,
                                                    _asker(req), say)
    res.plan, res.spec, res.compiled = plan, spec, compiled
    if widened is not None:
        res.repaired_stl = spec.dataset
        if res.repair is not None:
            res.repair["timing_margin"] = widened
    plan_file = req.plan_file or Path(tempfile.mkdtemp(prefix="skyspec-")) / "mission.plan"
    res.plan_file = qgc.write_plan(compiled.mission, plan_file)
    if log:
        log.mission(compiled.mission)   # on disk before anything flies
    lap("compile")
    say("compile", f"{len(compiled.mission.items)} mission items ({len(compiled.keyframes)} waypoints of "
        f"{len(plan.trajectory)} plan steps), predicted robustness {compiled.robustness:.2f} m, "
        f"timing slack {compiled.slack_s:.1f} s; {res.plan_file}")
    return spec, plan, compiled


def _fly_verify(req: Request, res: Result, log, say, lap, spec: Spec, plan: Plan, compiled: Compiled) -> Result:
    world = req.world
    # -- fly in the SITL (the verification), then the real vehicle if asked
    stream = offboard_stream(plan, world) if req.offboard else None
    n = len(req.disturbances)
    say("fly", f"SITL, {'offboard' if stream else 'waypoint mission'}, {n} run{'s' * (n > 1)}")
    v = verify(spec, None if stream else compiled, stream, req.disturbances, req.speed, plan=plan,
               on_event=lambda e: say("vehicle", e), on_sample=log.live if log else None,
               on_run=lambda i, r: say("verify", f"run {i + 1}/{n}: {'PASS' if r.passed else 'FAIL'} "
                                       f"robustness {r.robustness:+.2f} m" + (f" ({r.error})" if r.error else "")))
    if v.verdict != "PASS" and not stream and v.diagnosis is not None and v.diagnosis.cause != "link":
        res.first_verification = v
        v, compiled, stream, plan, res.refinement = _refine(req, spec, plan, compiled, v, say, log)
        res.compiled, res.plan = compiled, plan
        if log:
            log.plan(plan.to_dict(), world)
        if not stream:
            res.plan_file = qgc.write_plan(compiled.mission, res.plan_file)
    res.verification = v
    lap("fly_verify")
    if log:
        # The mission that was verified last (refined, or the one the offboard flight replaced).
        log.mission(compiled.mission, res.plan_file)
        log.scene(world, compiled.mission)
        shown = v.worst if v.worst.flight is not None else next((r for r in v.runs if r.flight), None)
        if shown is not None:
            log.telemetry(shown.flight, world, t_offset=(time.time_ns() - log.start_ns) / 1e9 - shown.wall_s)
        if res.first_verification is not None:
            log.verification({"first_attempt": res.first_verification.to_dict()})
        log.verification(v.to_dict())
    if v.verdict != "PASS":
        res.exit_code = EXIT_VERIFY_FAILED
    elif req.connect:
        try:
            res.real_flight = _fly_real(req, spec, compiled, stream, log, say)
        except PreflightError as e:
            res.exit_code, res.refused = 1, str(e)
            say("preflight", f"refused: {e}")
            if log:
                log.record("/preflight", {"refused": str(e)})
            return res
        lap("real_flight")
        if not res.real_flight.passed:
            res.exit_code = EXIT_VERIFY_FAILED
    return res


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


def _refine(req: Request, spec: Spec, plan: Plan, compiled: Compiled, failed: Verification, say, log=None):
    """The waypoint mission failed where the plan passed. Try, until one passes verification
    against the same STL: the refined mission (more points, for a cut corner); for timing, a
    re-plan whose deadlines are earlier by the lag (a strengthening: it implies the STL); and
    the plan as an offboard stream. Returns (verification, compiled, stream, plan, which)."""
    from skyspec import planner
    say("refine", f"{failed.diagnosis.text}; trying: {failed.suggestion}")
    tries = []
    if failed.refined is not None:
        tries.append(("refined mission", failed.refined, None, plan))
    if failed.diagnosis.cause == "timing":
        strict = tighten_deadlines(spec, margin_steps(spec, failed.diagnosis))
        early = planner.plan(spec.world, strict, planner.PlanOptions(time_limit=req.time_limit)) if strict else None
        if isinstance(early, Plan):
            tries.append((f"re-plan for {strict.dataset}", compile_plan(early, strict), None, early))
        elif strict is not None:
            say("refine", f"no plan for the earlier deadlines {strict.dataset} ({early.status})")
    tries.append(("offboard stream", compiled, offboard_stream(plan, spec.world), plan))
    v = failed
    for name, compiled, stream, plan in tries:
        v = verify(spec, None if stream else compiled, stream, req.disturbances, req.speed, plan=plan,
                   on_event=lambda e: say("vehicle", e), on_sample=log.live if log else None)
        say("verify", f"{name}: {v.verdict}, worst margin {v.worst.robustness:+.2f} m")
        if v.verdict == "PASS":
            break
    return v, compiled, stream, plan, name


def _repair(req: Request, spec: Spec, options, res: Result, log, say):
    from skyspec import planner
    if req.repair == "never":
        diag = planner.diagnose(spec, options)
        res.repair = {"status": "infeasible", "diagnosis": diag.to_dict()}
        say("diagnose", diag.explanation)
        if log:
            log.diagnosis(diag.to_dict())
        return spec, None
    say("repair", "diagnosing and repairing (safety constraints are never relaxed)")
    rep = planner.repair(spec, req.instruction, options=options, time_limit=req.time_limit)
    res.repair = {k: v for k, v in rep.to_dict().items() if k != "plan"}
    if log:
        if rep.diagnosis is not None:
            log.diagnosis(rep.diagnosis.to_dict())
        log.repair(res.repair)
    if rep.status != "repaired":
        say("repair", rep.message)
        return spec, None
    say("repair", f"{rep.message} -> {rep.repaired.dataset}")
    # A repaired STL is not what the operator asked for: a real vehicle flies it only once accepted.
    ask = req.repair == "ask" or req.connect is not None
    if ask and not (req.confirm and req.confirm(f"Fly the repaired mission? {rep.message}")):
        say("repair", "the operator declined the repair")
        return spec, None
    res.repaired_stl = rep.repaired.dataset
    return rep.repaired, rep.plan


def _fly_real(req: Request, spec: Spec, compiled: Compiled, stream, log, say) -> Run:
    """The real vehicle, through the same link; evaluated like a verification run."""
    say("fly", f"real vehicle at {req.connect}")
    t0 = time.perf_counter()
    checked = {}

    def identity(home, heartbeat) -> None:
        checked.update(check_vehicle(home, compiled.mission.home or home_of(spec.world), heartbeat, req.connect))
        say("preflight", f"{checked['type']} on PX4, home {checked['home_offset_m']:.1f} m from the verified home")
        if log:
            log.record("/preflight", checked)

    flight = fly(spec.world, stream or compiled, float(compiled.mission.items[0].alt), url=req.connect,
                 on_event=lambda e: say("vehicle", e), on_interrupt=req.on_interrupt, check=identity,
                 signing_key=req.signing_key, on_sample=log.live if log else None)
    flown, report, err = evaluate_flight(spec, flight)
    run = Run(Disturbance(), flight, flown, report, err, time.perf_counter() - t0, flight_clearance(spec, flight))
    if log:
        log.telemetry(flight, spec.world, t_offset=(time.time_ns() - log.start_ns) / 1e9 - run.wall_s)
        log.verification({"real_flight": run.to_dict()})
    return run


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
