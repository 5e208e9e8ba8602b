"""The station model: one operator session, with no Qt in it.

It owns the world, the instruction, the translation, the STL, the plan, the repair proposal, the
compiled mission, the verification and the vehicle link; it drives the existing stages
(``gcs.pipeline``, ``gcs.verify``, ``gcs.link``) and tells what happened through plain events
(the dataclasses below) to whoever subscribed. The desktop window renders these events and
calls the methods; nothing here knows about widgets.

Methods are synchronous: ``skyspec fly`` (``gcs.pipeline``) calls them in order, inline, and
the window through ``submit``. ``submit`` runs one on a
worker thread instead, as the window does: the mission work (translate, plan, repair, verify)
on one worker, vehicle commands on another, so Hold or Return is never queued behind a solve.
Events are emitted from those threads; a face that needs its own thread marshals them there.

Guards, as QGroundControl guards them: Upload only for the mission that passed verification
(same items, same STL), Arm + Start only for that mission once uploaded, and every vehicle
command only while the link is up. A vehicle at a MAVLink URL (not the embedded SITL) gets the
gates of ``skyspec fly --connect``: the link signed with the operator's key when one is given,
the pre-flight identity checks before anything is sent, and a repaired STL uploaded only once
the operator accepted it (``accept_repair``).

The session's MCAP log holds what ``skyspec fly`` logs: the instruction, each STL, diagnosis,
repair proposal, plan and compiled mission as it happens (on disk before anything flies), the
telemetry of every verification and flight as it arrives (``/telemetry/live``), each
verification's worst run in full, and the QGroundControl .plan of the verified mission.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import threading
import time
import traceback
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Callable, Literal

import numpy as np

from skyspec.missions import mission_items as mi, qgc, stl
from skyspec.missions.compile import Compiled, SetpointStream, home_of
from skyspec.missions.errors import InputError, SkyspecError
from skyspec.missions.robustness import signal, trajectory_leaves
from skyspec.missions.spec import Spec, bind
from skyspec.missions.trajectory import Plan, Trajectory
from skyspec.missions.world import World

from . import worker as work
from .interrupt import safe_stop
from .link import LinkError, Timeouts, VehicleLink
from .logbook import Logbook
from .pipeline import FENCE_MARGIN_M, fenced, inside_fence
from .preflight import PreflightError, check_vehicle
from .sitl_process import SitlProcess
from .verify import (
    SITL_SPEED,
    Disturbance,
    Run,
    Verification,
    free_udp_port,
    judge,
    margin_steps,
    monte_carlo,
    record_mission,
    tighten_deadlines,
)


class LinkState(Enum):
    """The vehicle link as the window shows it; LOST is a link that fell silent, not one the operator closed."""
    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"
    CONNECTED = "connected"
    LOST = "lost"


# ---------------------------------------------------------------------------- events

@dataclass(frozen=True)
class Busy:
    """A job (translate, plan, verify, a vehicle command) started or ended: the window disables the controls it needs meanwhile."""
    job: str
    busy: bool


@dataclass(frozen=True)
class Failed:
    """A submitted job ended in an error: its message (a located error's text, or the traceback of a bug)."""
    job: str
    message: str


@dataclass(frozen=True)
class Translated:
    """The translator's answer for the operator's instruction."""
    instruction: str
    translation: dict              # the translator's answer (stl, paper, think, atoms, added_safety, ...)


@dataclass(frozen=True)
class SpecChanged:
    """The STL text changed: its bound Spec, or why it does not parse or bind."""
    text: str
    spec: Spec | None              # None: the text does not parse or bind
    error: str | None = None
    regions: tuple[str, ...] = ()  # the world regions the STL names


@dataclass(frozen=True)
class Planned:
    """The planner's answer: a plan and its compiled mission, or no plan and why (the status says which)."""
    plan: Plan | None
    status: str
    reason: str = ""
    compiled: Compiled | None = None


@dataclass(frozen=True)
class RepairProposed:
    """A repair of the infeasible STL, proposed for the operator to apply (never applied unasked)."""
    result: object                 # planner.repair's RepairResult: diagnosis, choices, repaired spec and plan


@dataclass(frozen=True)
class RepairApplied:
    """The operator applied a repair: the STL before and after, and what changed."""
    before: str
    after: str
    changes: tuple[str, ...]


@dataclass(frozen=True)
class Diagnosed:
    """Why the STL is infeasible, when only a diagnosis was asked for."""
    diagnosis: object              # planner's Diagnosis of an infeasible STL (no repair asked for)


@dataclass(frozen=True)
class VerifyProgress:
    """One verification run flew: how many of how many, its verdict and margin."""
    done: int
    total: int
    passed: bool
    robustness: float
    error: str = ""                # why the run has no verdict (the link, the recording)


@dataclass(frozen=True)
class Verified:
    """The verification ended (or was cancelled), with the worst run's series for the plots."""
    verification: Verification | None   # None: cancelled before any run
    cancelled: bool = False
    series: dict = field(default_factory=dict)   # worst run: t, robustness, altitude, speed (np arrays)


@dataclass(frozen=True)
class LinkChanged:
    """The vehicle link changed state (with its URL, and why when it failed or was lost)."""
    state: LinkState
    url: str | None = None
    message: str = ""


@dataclass(frozen=True)
class Telemetry:
    """The vehicle's state for the telemetry panel, sampled from the link (NaN: not heard yet)."""
    mode: str = "-"
    armed: bool = False
    battery_pct: float = math.nan
    gps_fix: str = "-"
    satellites: int = 0
    altitude_m: float = math.nan        # above home
    ground_speed: float = math.nan
    heading_deg: float = math.nan       # course over ground, from north clockwise
    item: tuple[int, int] = (0, 0)      # current mission item, total
    last_heard_s: float = math.nan
    p_enu: tuple[float, float] | None = None   # in the world's frame


@dataclass(frozen=True)
class StatusText:
    """A STATUSTEXT message from the vehicle."""
    text: str


@dataclass(frozen=True)
class Note:
    """A station message for the session log and the window's log panel, with the stage that said it."""
    text: str                        # a station message for the session log
    stage: str = "station"           # which stage said it (compile, repair, verify, vehicle, preflight, ...)


@dataclass(frozen=True)
class Uploaded:
    """The verified mission is on the vehicle (its number of items)."""
    items: int


@dataclass(frozen=True)
class FlightEnded:
    """The vehicle's flight ended: how, and the flight judged against the STL."""
    outcome: str                     # "disarmed", "finished", "left MISSION for HOLD", or why it failed
    run: Run | None = None           # the flight judged against the STL, as a verification run is


@dataclass(frozen=True)
class Guards:
    """Which guarded actions are allowed now (upload, start, the vehicle commands) and why not."""
    upload: bool
    start: bool
    command: bool
    why: str                         # why Upload / Start are off (shown next to them)


@dataclass(frozen=True)
class VerifySettings:
    """The operator's Monte-Carlo settings for verification (runs, wind, gusts, GPS noise, seed)."""
    runs: int = 1
    wind_speed: float = 0.0          # m/s, direction drawn per run
    turbulence: int = 0              # gusts: MIL-F-8785C severity 0..7
    gps_noise: float = 0.0           # 1-sigma, m
    seed: int = 0

    def disturbances(self) -> list[Disturbance]:
        """One seeded disturbance per run; settings out of range are located errors."""
        if self.runs < 1:
            raise InputError(f"runs must be at least 1, got {self.runs}", where="runs", expected="1 or more")
        if not 0 <= self.turbulence <= 7:
            raise InputError(f"gust severity {self.turbulence} is not 0..7", where="gusts", expected="0..7")
        if self.wind_speed < 0 or self.gps_noise < 0:
            raise InputError("wind and GPS noise cannot be negative", where="wind", expected=">= 0")
        return monte_carlo(self.runs, self.wind_speed, self.turbulence, self.gps_noise, self.seed)


def fingerprint(mission: mi.WaypointMission, spec: Spec) -> str:
    """This exact mission for this exact STL: what a verification vouches for."""
    items = [it.to_mavlink(i) for i, it in enumerate(mission.items)]
    return hashlib.sha256(json.dumps([spec.dataset, items], sort_keys=True, default=str).encode()).hexdigest()


def regions_of(spec: Spec) -> tuple[str, ...]:
    """The world regions the spec's atoms name, in first-mention order."""
    return tuple(dict.fromkeys(spec.region(a).name for a in stl.atoms(spec.formula)))


class _NoLog:
    """A session that records nothing (no log path given)."""

    path = None

    def __getattr__(self, name):
        return lambda *a, **k: None


# ---------------------------------------------------------------------------- the session

class Station:
    """One operator session: the mission's state from instruction to flight, the vehicle link and its log (no Qt)."""
    def __init__(self, world: World, log: str | Path | None = None, sitl_speed: float = 1.0,
                 time_limit: float = 30.0, timeouts: Timeouts = Timeouts(silence=3.0), inline: bool = False,
                 verify_speed: float | None = SITL_SPEED, instruction: str | None = None,
                 plan_file: str | Path | None = None):
        """``inline``: the mission work runs in this process (a script without a window, the CLI),
        not in the worker process that keeps a GUI thread free (``gcs.worker``).
        ``sitl_speed``: the embedded vehicle's real-time factor; ``verify_speed``: the
        verification SITL's. ``plan_file``: where the compiled mission's QGroundControl .plan
        goes (default: next to the log; none without a log)."""
        self.world = world
        self.sitl_speed = sitl_speed
        self.verify_speed = verify_speed
        self.time_limit = time_limit
        self.timeouts = timeouts
        self.instruction: str | None = None
        self.translation: dict | None = None
        self.stl_text = ""
        self._spec_error: SkyspecError | None = None
        self.spec: Spec | None = None
        self.plan_result: Plan | None = None
        self.compiled: Compiled | None = None
        self.stream: SetpointStream | None = None   # set when the plan is flown as an offboard stream instead
        self.infeasible = None                # the planner's Infeasible for the current STL
        self.diagnosis = None                 # its diagnosis, when only that was asked for
        self.proposal = None                  # planner RepairResult while one awaits Apply
        self.applied = None                   # the repair that made the current STL
        self.repaired_from: str | None = None   # the STL it repaired (dataset notation)
        self.widened: str | None = None       # how the applied repair was widened for the waypoint vehicle
        self._accepted_key: str | None = None   # the repaired mission the operator accepted for a real vehicle
        self.verification: Verification | None = None
        self.first_verification: Verification | None = None   # the waypoint mission's, when a refinement passed
        self.refinement: str | None = None    # which refinement passed verification instead
        self._verified_key: str | None = None
        self._uploaded_key: str | None = None
        self.link: VehicleLink | None = None
        self.link_state = LinkState.DISCONNECTED
        self.telemetry = Telemetry()
        self.flight_outcome: str | None = None
        self.real_flight: Run | None = None   # the last flight of the connected vehicle, judged against the STL
        self.flight_error: str | None = None  # why that flight has no recording (the link)
        self._flight_done = threading.Event()
        self._stopped: str | None = None      # what an interrupt commanded the flying vehicle
        self._listeners: list[Callable[[object], None]] = []
        self._sitl = None
        self._relay = None                    # sitl.signing.SigningRelay of a signed link
        self._embedded = False                # the link is to the embedded SITL
        self.link_name = ""                   # the vehicle's URL as the operator gave it
        self._gps = ("-", 0)
        self._home = None
        self._closing = threading.Event()
        self._flying = False
        self._watch: threading.Thread | None = None
        self._flight: threading.Thread | None = None
        self._work = cf.ThreadPoolExecutor(1, thread_name_prefix="station-work")
        self._worker = work.Worker(self._progress, inline=inline)
        self._vehicle = cf.ThreadPoolExecutor(1, thread_name_prefix="station-vehicle")
        self._log_lock = threading.Lock()
        self._guards_lock = threading.RLock()
        self._log = Logbook(log) if log else _NoLog()
        self.plan_file = Path(plan_file) if plan_file else (self._log.path.with_suffix(".plan") if log else None)
        if instruction is not None:
            self.set_instruction(instruction)
        self._logged("scene", world)

    # ------------------------------------------------------------------ plumbing

    def subscribe(self, listener: Callable[[object], None]) -> None:
        """Call ``listener`` with every event from now on (from the thread that emits it)."""
        self._listeners.append(listener)

    def unsubscribe(self, listener: Callable[[object], None]) -> None:
        """Stop calling ``listener``."""
        self._listeners = [fn for fn in self._listeners if fn is not listener]

    def emit(self, event) -> None:
        """Tell every listener about ``event``."""
        for fn in list(self._listeners):
            fn(event)

    @property
    def log_path(self) -> Path | None:
        """Where the session's MCAP log is written (None: the session records nothing)."""
        return self._log.path

    def _logged(self, what: str, *args) -> None:
        with self._log_lock:
            getattr(self._log, what)(*args)

    def record(self, topic: str, payload: dict) -> None:
        """A face's own record in the session log (an interrupt, its summary)."""
        self._logged("record", topic, payload)

    def note(self, text: str) -> None:
        """Write a station message into the session log (/station/log, beside the vehicle's STATUSTEXT)."""
        self._logged("note", text)

    VEHICLE_JOBS = ("connect", "disconnect", "upload", "arm_and_start", "hold", "return_to_launch", "land")

    def submit(self, job: str, *args) -> cf.Future:
        """Run method ``job`` on its worker; Busy before and after, Failed when it raised."""
        pool = self._vehicle if job in self.VEHICLE_JOBS else self._work
        fn = getattr(self, job)

        def run():
            self.emit(Busy(job, True))
            try:
                return fn(*args)
            except SkyspecError as e:
                self.emit(Failed(job, str(e)))
            except Exception:  # a bug reaches the operator's log, never kills the session
                self.emit(Failed(job, traceback.format_exc()))
            finally:
                self.emit(Busy(job, False))
                self._guards()
        return pool.submit(run)

    # ------------------------------------------------------------------ mission

    def set_instruction(self, instruction: str) -> None:
        """The operator's sentence, recorded (typed or heard) once, whether or not it is translated."""
        if instruction != self.instruction:
            self.instruction = instruction
            self._logged("instruction", instruction)

    def translate(self, instruction: str) -> dict:
        """Translate the instruction (in the worker process) and make its STL the session's."""
        self.set_instruction(instruction)
        return self.use_translation(self._worker.call(work.translate, instruction, self.world))

    def use_translation(self, translation: dict) -> dict:
        """The translator's answer for the instruction (computed here or by the caller); its STL
        becomes the session's."""
        self.translation = translation
        self.emit(Translated(self.instruction, translation))
        self.set_stl(translation["stl"])
        return translation

    def set_stl(self, text: str) -> Spec | None:
        """The STL as the operator has it now (typed, translated or repaired): checked against the
        world at once; anything planned or verified for another STL is dropped."""
        text = text.strip()
        if text == self.stl_text and (self.spec is not None or not text):
            return self.spec
        try:
            spec, error = (bind(text, self.world) if text else None), None
        except SkyspecError as e:
            spec, error = None, e
        return self._adopt_spec(text, spec, error)

    @property
    def spec_error(self) -> SkyspecError | None:
        """Why the STL as typed does not check (located: line, column, region), or None."""
        return self._spec_error

    def _adopt_spec(self, text: str, spec: Spec | None, error: SkyspecError | None = None) -> Spec | None:
        self.stl_text = text
        self.plan_result = self.compiled = self.stream = self.proposal = self.verification = None
        self.infeasible = self.diagnosis = None
        self.first_verification = self.refinement = None
        self.applied = self.repaired_from = self.widened = None
        self._verified_key = self._accepted_key = None
        self.spec, self._spec_error = spec, error
        if error is not None:
            self.emit(SpecChanged(text, None, str(error)))
        else:
            self.emit(SpecChanged(text, spec, None if text else "empty specification", regions_of(spec) if spec else ()))
        self._guards()
        return spec

    def _require_spec(self) -> Spec:
        if self.spec is None:
            raise InputError(f"the STL does not check: {self._spec_error}" if self.stl_text else "empty specification",
                             where="stl",
                             expected="an instruction to translate, or STL such as F[0:60](R_s1)")
        return self.spec

    def plan(self, infeasible: Literal["repair", "diagnose", "stop"] = "repair") -> Plan | None:
        """Plan inside the fence margin and compile for timing robustness. Infeasible
        (``self.infeasible`` says why): the repair proposal, only the diagnosis (``skyspec fly
        --repair never``), or nothing more (the caller goes on)."""
        spec = self._require_spec()
        self._logged("stl", spec.dataset, None, spec.paper)
        result = self._worker.call(work.plan, fenced(spec), self.time_limit)
        if spec is not self.spec:        # the operator typed another STL meanwhile
            return None
        if isinstance(result, Plan):
            compiled = self._compile(result, fenced(spec), repaired=False)
            if compiled is None:
                return None
            self._adopt_plan(*compiled[:3], notes=compiled[4])
            return self.plan_result
        self.infeasible = result
        self.emit(Planned(None, result.status, result.reason))
        if infeasible == "repair":
            self.propose_repair()
        elif infeasible == "diagnose":
            self.diagnose()
        return None

    def diagnose(self):
        """Why the STL is infeasible (the IIS), without proposing a repair."""
        spec = self._require_spec()
        diag = self.diagnosis = self._worker.call(work.diagnose, fenced(spec), self.time_limit)
        self._logged("diagnosis", diag.to_dict())
        self.emit(Diagnosed(diag))
        return diag

    def _compile(self, plan: Plan, asked: Spec, repaired: bool, accept: Callable[[str], bool] | None = None):
        """``gcs.pipeline.compile_mission`` in the worker: (spec, plan, compiled, widened, notes),
        the spec widened only for a repair (Apply was the operator's choice; ``accept``, inline
        only, asks them first as ``skyspec fly --repair ask`` does; a real vehicle flies a repaired
        STL only once it is accepted, see ``upload``); None when the operator changed the STL
        meanwhile."""
        spec = self.spec
        out = self._worker.call(work.compile_mission, plan, spec, asked, self.time_limit, repaired, accept)
        if spec is not self.spec:
            return None
        return out

    def _adopt_plan(self, spec: Spec, plan: Plan, compiled: Compiled, stream: SetpointStream | None = None,
                    how: str = "", notes=()) -> None:
        """The mission that would fly now: logged with its .plan before anything flies."""
        if spec is not self.spec:         # a widened repair: the STL that flies
            applied, before, widened = self.applied, self.repaired_from, self.widened
            self._adopt_spec(spec.dataset, spec)
            self.applied, self.repaired_from, self.widened = applied, before, widened
        self.plan_result, self.compiled, self.stream = plan, compiled, stream
        self.first_verification = self.refinement = None
        self._logged("plan", plan.to_dict(), self.world)
        self._logged("mission", compiled.mission)
        if self.plan_file is not None:
            qgc.write_plan(compiled.mission, self.plan_file)
        self.emit(Planned(plan, plan.status, how, compiled))
        for stage, text in notes:
            self.emit(Note(text, stage))
        self._guards()

    def use_offboard(self) -> None:
        """Fly the plan as an offboard setpoint stream (which holds the plan's clock) instead of
        the waypoint mission: another mission, to be verified anew."""
        if self.plan_result is None:
            raise InputError("no plan to stream", where="offboard", expected="Plan first")
        self.stream = self._worker.call(work.offboard, self.plan_result, self.world)
        self._guards()

    def propose_repair(self, overrides: dict[str, str] | None = None):
        """Diagnose the infeasible STL and propose a repair (safety is never relaxed);
        ``overrides``: the operator's choice per event node id, in place of the advisor's."""
        spec = self._require_spec()
        safety = self.proposal.diagnosis.safety if overrides and self.proposal and self.proposal.diagnosis else ()
        result = self._worker.call(work.repair, fenced(spec), self.instruction, overrides or None, safety,
                                   self.time_limit)
        if spec is not self.spec:
            return None
        self.proposal = result
        if result.diagnosis is not None:
            self._logged("diagnosis", result.diagnosis.to_dict())
        self._logged("repair", {k: v for k, v in result.to_dict().items() if k != "plan"})
        self.emit(RepairProposed(result))
        return result

    def apply_repair(self, overrides: dict[str, str] | None = None,
                     accept: Callable[[str], bool] | None = None) -> Plan | None:
        """Adopt the proposed repair (re-proposed first when the operator changed a choice).
        ``accept`` (inline only): asked before the repair is widened for the waypoint vehicle."""
        if self.proposal is None:
            raise InputError("no repair proposed", where="repair", expected="Plan an infeasible mission first")
        if overrides:
            self.propose_repair(overrides)
        rep = self.proposal
        if rep.status != "repaired":
            raise InputError(f"nothing to apply: {rep.message}", where="repair",
                             expected="another choice, or a changed instruction")
        original = self._require_spec()
        before = original.dataset                       # same notation as the repair
        # the repaired STL on the whole world, as it flies
        self._adopt_spec(rep.repaired.dataset, bind(rep.repaired.formula, self.world, rep.repaired.horizon))
        self.applied, self.repaired_from = rep, before
        compiled = self._compile(rep.plan, fenced(original), repaired=True, accept=accept)
        if compiled is None:
            return None
        spec, plan, compiled, widened, notes = compiled
        self.widened = widened
        self._logged("stl", before, spec.dataset, spec.paper)
        self.emit(RepairApplied(before, spec.dataset, tuple(c.text for c in rep.changes) + ((widened,) if widened else ())))
        self._adopt_plan(spec, plan, compiled, notes=notes)
        return plan

    def cancel(self) -> None:
        """Stop a verification after the run in flight."""
        self._worker.cancel()

    def _progress(self, item: tuple) -> None:
        """What a verification in the worker says as it flies: a run done, the vehicle's words,
        a telemetry sample (to the log as it arrives, what a crash keeps)."""
        kind, *rest = item
        if kind == "run":
            self.emit(VerifyProgress(*rest))
        elif kind == "event":           # the verification SITL's words: the session log's, not the vehicle panel's
            self.emit(Note(rest[0], "vehicle"))
        elif kind == "sample":
            self._logged("live", *rest)

    def verify(self, settings: VerifySettings = VerifySettings(),
               disturbances: list[Disturbance] | None = None) -> Verification | None:
        """Fly the mission in the SITL once per disturbance (``settings``' Monte-Carlo draw, or the
        given list) and judge it against the STL; a failed waypoint mission is refined (``_refine``)."""
        if self.compiled is None:
            raise InputError("no mission to verify", where="verify", expected="Plan first")
        spec, compiled, plan, stream = self.spec, self.compiled, self.plan_result, self.stream
        disturbances = disturbances if disturbances is not None else settings.disturbances()
        self._worker.clear_cancel()
        v = self._worker.call(work.verify, spec, compiled, stream, disturbances, self.verify_speed, plan)
        cancelled = self._worker.cancelled() and len(v.runs) < len(disturbances)
        if compiled is not self.compiled:   # the mission changed meanwhile: this verdict is for nothing
            return None
        if not v.runs:
            self.emit(Verified(None, cancelled=True))
            return None
        first = None
        if (v.verdict == "FAIL" and not cancelled and stream is None and v.diagnosis is not None
                and v.diagnosis.cause != "link"):
            first, v = v, self._refine(v, disturbances)
            if v is first:
                first = None
        self.verification, self.first_verification = v, first
        self._verified_key = self._key() if v.verdict == "PASS" and not cancelled else None
        self._log_verification(v, first)
        self.emit(Verified(v, cancelled, series(spec, v)))
        self._guards()
        return v

    def _log_verification(self, v: Verification, first: Verification | None) -> None:
        """The mission that was verified last with its .plan, the worst run's telemetry in full
        (placed to end now), and the verdicts."""
        mission = self.compiled.mission
        self._logged("mission", mission, self.plan_file)
        self._logged("scene", self.world, mission)
        shown = v.worst if v.worst.flight is not None else next((r for r in v.runs if r.flight), None)
        if shown is not None and self.log_path is not None:
            with self._log_lock:
                self._log.telemetry(shown.flight, self.world, (time.time_ns() - self._log.start_ns) / 1e9 - shown.wall_s)
        if first is not None:
            self._logged("verification", {"first_attempt": first.to_dict()})
        self._logged("verification", v.to_dict())

    def _refine(self, failed: Verification, disturbances) -> Verification:
        """The waypoint mission failed where the plan passed. Try the refined mission (more
        points, for a cut corner), then for timing a re-plan whose deadlines are earlier by the
        lag (a strengthening: it implies the STL), inside the fence margin and checked as every
        plan is, then the plan as an offboard setpoint stream (which holds the plan's clock), each
        verified against the same STL; the first that passes all runs is what flies
        (``self.refinement`` names it). None passes: the failed verification stands."""
        spec, plan = self.spec, self.plan_result
        self.emit(Note(f"{failed.diagnosis.text}; trying: {failed.suggestion}", "refine"))
        fenced_world = inside_fence(self.world, FENCE_MARGIN_M)
        tries = []
        if failed.refined is not None:
            tries.append(("refined mission", lambda: (plan, failed.refined)))
        if failed.diagnosis.cause == "timing":
            strict = tighten_deadlines(spec, margin_steps(spec, failed.diagnosis))
            if strict is not None:
                tries.append((f"re-plan for {strict.dataset}",
                              lambda: self._worker.call(work.early_plan, strict, fenced_world, self.time_limit)))
        tries.append(("offboard stream", lambda: (plan, self.compiled)))
        for name, make in tries:
            if self._worker.cancelled():
                break
            p, compiled = make()
            if compiled is None:
                self.emit(Note(f"no plan for the earlier deadlines of {name[len('re-plan for '):]}", "refine"))
                continue
            stream = self._worker.call(work.offboard, p, spec.world) if name == "offboard stream" else None
            v = self._worker.call(work.verify, spec, compiled, stream, disturbances, self.verify_speed, p)
            self.emit(Note(f"{name}: {v.verdict}, worst margin {v.worst.robustness:+.2f} m", "verify"))
            if v.verdict == "PASS" and len(v.runs) == len(disturbances):
                self._adopt_plan(self.spec, p, compiled, stream, f"{name}, verified")
                self.refinement = name
                return v
        return failed

    # ------------------------------------------------------------------ guards

    def _key(self) -> str | None:
        if self.compiled is None:
            return None
        return fingerprint(self.compiled.mission, self.spec) + ("+offboard" if self.stream is not None else "")

    @property
    def verified(self) -> bool:
        """True when this exact mission, for this exact STL, passed verification."""
        return self._verified_key is not None and self._verified_key == self._key()

    @property
    def connected(self) -> bool:
        """True while the vehicle link is up."""
        return self.link_state is LinkState.CONNECTED

    @property
    def real_vehicle(self) -> bool:
        """Connected to a vehicle at a MAVLink URL, not the embedded SITL."""
        return self.link is not None and not self._embedded

    @property
    def needs_acceptance(self) -> bool:
        """A repaired STL about to go to a real vehicle that the operator has not accepted yet."""
        return self.real_vehicle and self.repaired_from is not None and self._accepted_key != self._key()

    def accept_repair(self) -> None:
        """The operator accepts the repaired STL (shown with its diff) for the real vehicle:
        ``skyspec fly --connect``'s question, answered for this exact mission."""
        if self.repaired_from is None or self.compiled is None:
            raise InputError("no repaired mission to accept", where="repair", expected="Apply a repair first")
        self._accepted_key = self._key()
        self._logged("record", "/station/repair_accepted", {"before": self.repaired_from, "after": self.stl_text,
                                                            "vehicle": self.link_name})
        self._guards()

    def guards(self) -> Guards:
        """What the operator may do now and, when Upload or Start is off, why."""
        up = self.connected and self.verified and not self._flying
        start = up and self._uploaded_key == self._verified_key
        if not self.connected:
            why = "no vehicle link" if self.link_state is not LinkState.LOST else "LINK LOST"
        elif self.compiled is None:
            why = "no mission planned"
        elif not self.verified:
            why = "this mission has not passed verification"
        elif self._flying:
            why = "flying"
        elif not start and self.needs_acceptance:
            why = "verified, but repaired: accept the repaired STL on Upload"
        elif not start:
            why = "verified: upload before start"
        else:
            why = "uploaded and verified: ready to start"
        return Guards(up, start, self.connected, why)

    def _guards(self) -> None:
        # computed and emitted under one lock: threads that change the state at once (the link
        # watcher seeing silence, the flight watcher ending on it) emit in the order they computed,
        # so the last guards a face renders are the current ones
        with self._guards_lock:
            self.emit(self.guards())

    def _refuse(self, guard: bool, what: str) -> None:
        if not guard:
            raise InputError(f"{what} refused: {self.guards().why}", where=what)

    # ------------------------------------------------------------------ vehicle

    def connect(self, url: str | None = None, signing_key: bytes | None = None) -> None:
        """A MAVLink URL, or (None) the embedded SITL that the station starts at the world's home.
        ``signing_key``: the link to the URL is MAVLink 2 signed (``skyspec fly --signing-key``);
        the key is never shown or logged."""
        if signing_key is not None and url is None:
            raise InputError("a signing key signs the link to a vehicle at a MAVLink URL", where="signing key",
                             expected="a vehicle URL with it")
        if self.link is not None:
            self.disconnect()
        self._set_link(LinkState.CONNECTING, url or "embedded SITL")
        shown = url
        try:
            self._embedded = url is None
            if url is None:
                port = free_udp_port()
                self._sitl = SitlProcess(self.world, port, self.sitl_speed)
                url = shown = f"udpin://127.0.0.1:{port}"
            elif signing_key is not None:
                from skyspec.sitl.signing import SigningRelay
                self._relay = SigningRelay(url, signing_key).__enter__()
                url, shown = self._relay.url, f"{url} (signed)"
            link = VehicleLink(url, self.timeouts, self._vehicle_said)
            link.rec.listeners.append(self._live)
            link.connect()
            self.link = link
            link.telemetry.subscribe_gps_info(self._gps_info)
            self._home = link.wait_healthy()
        except Exception:
            self._teardown()
            self._set_link(LinkState.DISCONNECTED, shown, "connection failed")
            raise
        self._uploaded_key = None
        self.link_name = shown
        self._set_link(LinkState.CONNECTED, shown)
        self._closing.clear()
        self._watch = threading.Thread(target=self._watch_link, name="station-telemetry", daemon=True)
        self._watch.start()

    def _gps_info(self, g, _ud=None) -> None:
        self._gps = (g.fix_type.name, int(g.num_satellites))

    def _vehicle_said(self, text: str) -> None:
        """The vehicle's STATUSTEXT, and the link's own words (retries, mission progress)."""
        if text.startswith("vehicle: "):
            self.emit(StatusText(text[len("vehicle: "):]))
        else:
            self.emit(Note(text, "vehicle"))

    def _live(self, kind: str, row: tuple, home) -> None:
        if kind == "rows":
            self._logged("live", kind, row, home)

    def _set_link(self, state: LinkState, url: str | None = None, message: str = "") -> None:
        self.link_state = state
        self.emit(LinkChanged(state, url, message))
        self._guards()

    def _watch_link(self) -> None:
        """Telemetry at 10 Hz of wall time; silence past the timeout is a lost link."""
        link = self.link
        while not self._closing.wait(0.1) and link is self.link:
            self.telemetry = self._snapshot(link)
            self.emit(self.telemetry)
            silent = link.silence_s > self.timeouts.silence
            if silent and self.link_state is LinkState.CONNECTED:
                self._set_link(LinkState.LOST, self.link_name, f"no telemetry for {link.silence_s:.1f} s")
                self._logged("note", f"link lost: no telemetry for {link.silence_s:.1f} s", 4)
            elif not silent and self.link_state is LinkState.LOST:
                self._set_link(LinkState.CONNECTED, self.link_name, "link regained")



    def _snapshot(self, link: VehicleLink) -> Telemetry:
        rec = link.rec
        row = rec.last_row()
        mode = rec.modes[-1][1] if rec.modes else "-"
        battery = rec.battery[-1][2] * 100 if rec.battery else math.nan
        if row is None:
            return Telemetry(mode, link.armed, battery, *self._gps, item=link.progress, last_heard_s=link.silence_s)
        _, lat, lon, rel_alt, vn, ve, _vd = row
        p = self.world.frame.to_enu(lat, lon, rel_alt + (self._home.alt if self._home else self.world.origin.alt))
        speed = math.hypot(vn, ve)
        heading = math.degrees(math.atan2(ve, vn)) % 360 if speed > 0.2 else self.telemetry.heading_deg
        return Telemetry(mode, link.armed, battery, *self._gps, rel_alt, speed, heading, link.progress,
                         link.silence_s, (float(p[0]), float(p[1])))

    def upload(self) -> None:
        """Upload the verified mission after the pre-flight identity checks; refused when the guards say no."""
        self._refuse(self.guards().upload, "upload")
        if self.needs_acceptance:
            raise InputError(f"upload refused: the repaired STL {self.stl_text} (from {self.repaired_from}) is not "
                             "accepted for the real vehicle", where="upload", expected="the operator's acceptance")
        mission = self.compiled.mission
        # the vehicle must be the one the mission was verified for (type, autopilot, home): the
        # same gate `skyspec fly --connect` passes before it sends anything
        for _ in range(50):       # a HEARTBEAT comes at 1 Hz; the first may still be on its way
            if self.link.heartbeat is not None:
                break
            self._closing.wait(0.1)
        try:
            checked = check_vehicle(self._home, mission.home or home_of(self.world), self.link.heartbeat,
                                    self.link_name)
        except PreflightError as e:
            self._logged("record", "/preflight", {"refused": str(e)})
            raise
        self._logged("record", "/preflight", checked)
        self.emit(Note(f"{checked['type']} on PX4, home {checked['home_offset_m']:.1f} m from the verified home",
                       "preflight"))
        if self.stream is None:
            self.link.upload(mission)
        # else: the plan flies as an offboard stream (what was verified); the mission items stay
        # on the station, and the start streams the setpoints
        self._uploaded_key = self._verified_key
        self._logged("mission", mission)          # its .plan went into the log with the verification
        self._logged("scene", self.world, mission)
        self.emit(Uploaded(len(mission.items)))
        self._guards()

    def arm_and_start(self) -> None:
        """Arm and start the uploaded, verified mission; a watcher reports its end."""
        self._refuse(self.guards().start, "arm and start")
        self._logged("note", f"operator: arm and start the verified mission {self.stl_text}")
        self.flight_outcome = self.real_flight = self.flight_error = None
        self._flight_done.clear()
        self._stopped = None
        if self.stream is None:
            self.link.arm()
            self.link.start_mission()
        self._flying = True
        self._flight = threading.Thread(target=self._watch_flight, args=(self.link, self.spec, self.compiled, self.stream),
                                        name="station-flight", daemon=True)
        self._flight.start()
        self._guards()

    def _watch_flight(self, link: VehicleLink, spec: Spec, compiled: Compiled, stream: SetpointStream | None) -> None:
        """The flight to its end, recorded as a verification flight is (``gcs.verify``), then
        judged against the STL it was verified for."""
        t0 = time.perf_counter()
        flight = None
        try:
            if stream is not None:
                link.fly_offboard(stream, float(-stream.p_ned[0, 2]))
                flight, outcome = link.rec.freeze(), "offboard stream flown; holding at its last point"
            else:
                flight, outcome = record_mission(link, compiled, float(compiled.mission.items[0].alt),
                                                 own_sitl=False, on_event=self._vehicle_said)
        except Exception as e:  # noqa: BLE001 - the flight's end is reported whatever ended it
            # (a LinkError; or the link closed under a MAVSDK call by the station ending)
            self.flight_error = e.message if isinstance(e, LinkError) else traceback.format_exc()
            outcome = f"ended without the vehicle: {e.message if isinstance(e, LinkError) else e!r}"
        try:
            run = judge(spec, flight, wall_s=time.perf_counter() - t0) if flight is not None else None
            self.flight_outcome, self.real_flight = outcome, run
            self._logged("note", f"flight ended: {outcome}")
            self._logged("telemetry", flight if flight is not None else link.rec.freeze(), self.world)
            if run is not None:
                self._logged("verification", {"real_flight": run.to_dict()})
        finally:
            self._flying = False
            self.flight_outcome = outcome
            self._flight_done.set()
        self.emit(FlightEnded(outcome, run))
        self._guards()

    def wait_flight(self, timeout: float) -> bool:
        """Until the flight started by ``arm_and_start`` ended (True) or ``timeout`` s passed."""
        return self._flight_done.wait(timeout)

    def interrupt(self, choice: str = "auto") -> str:
        """SIGINT/SIGTERM or the window closing while connected: command the vehicle to hold or
        return (``gcs.interrupt.safe_stop``) once; returns what was commanded."""
        if self._stopped is None and self.link is not None:
            self._stopped = safe_stop(self.link, choice, self.stream is None)
        return self._stopped or "nothing: no vehicle link"

    def _command(self, name: str, fn: Callable[[], None]) -> None:
        self._refuse(self.connected, name)
        self._logged("note", f"operator: {name}")
        fn()

    def hold(self) -> None:
        """Command the vehicle to hold where it is (any time the link is up)."""
        self._command("hold", lambda: self.link.hold())

    def return_to_launch(self) -> None:
        """Command the vehicle to return to its launch point (any time the link is up)."""
        self._command("return", lambda: self.link.return_to_launch())

    def land(self) -> None:
        """Command the vehicle to land where it is (any time the link is up)."""
        self._command("land", lambda: self.link.land())

    def disconnect(self) -> None:
        """Close the vehicle link (and stop the embedded SITL) on the operator's word."""
        self._closing.set()
        self._teardown()
        self._set_link(LinkState.DISCONNECTED)

    def _teardown(self) -> None:
        link, self.link = self.link, None
        if link is not None:
            link.close()
        sitl, self._sitl = self._sitl, None
        if sitl is not None:
            sitl.stop()
        relay, self._relay = self._relay, None
        if relay is not None:
            relay.__exit__()

    def stop_sitl(self) -> None:
        """The embedded vehicle goes away as a real one would (power, radio): the link notices."""
        sitl, self._sitl = self._sitl, None
        if sitl is not None:
            sitl.stop()

    def close(self, why: str = "window closed") -> Path | None:
        """End the session: the vehicle link, the embedded SITL, the log (then readable). A real
        vehicle still flying is first commanded to return from a mission or hold from an offboard
        stream, as ``skyspec fly --connect`` does on SIGINT/SIGTERM (``why``: what ended it)."""
        if self._flying and self.real_vehicle and self.link is not None and self._stopped is None:
            action = self.interrupt("auto")
            self._logged("record", "/station/interrupted", {"signal": why, "action": action, "stage": "flight"})
        self._worker.cancel()
        self._closing.set()
        self._work.shutdown(wait=True, cancel_futures=True)
        self._worker.close()
        self._vehicle.shutdown(wait=True, cancel_futures=True)
        if self._watch is not None:
            self._watch.join(2.0)
        self._teardown()
        if self._flight is not None:      # its link is closed: it records what it has and ends
            self._flight.join(10.0)
        self.link_state = LinkState.DISCONNECTED
        with self._log_lock:
            path = self._log.path
            self._log.close()
            self._log = _NoLog()        # a thread that outlives the session (a flight watcher) writes nothing
            self._log.path = path
        return self.log_path


def series(spec: Spec, v: Verification) -> dict:
    """For the plots, from the worst run: each top-level subformula's body over time (for
    F_[a,b] R: how far inside R the vehicle was at t; for G ¬R: how far outside), the altitude
    and the ground speed."""
    return track_series(spec, v.worst.flown) if v.worst.flown is not None else {}


def track_series(spec: Spec, flown: Trajectory) -> dict:
    """``series`` of a trajectory sampled every ``dt`` (a plan-grid flight, or a replayed track)."""
    n = len(flown)
    leaf = trajectory_leaves(spec, flown)
    top = spec.formula.children if isinstance(spec.formula, stl.And) else (spec.formula,)
    bodies = {}
    for f in top:
        body = f.child if isinstance(f, (stl.Always, stl.Eventually)) else f
        rho = signal(body, leaf, n)
        bodies[stl.to_dataset(f)] = (flown.t[:len(rho)], rho)
    return {"t": flown.t, "bodies": bodies, "altitude": flown.p[:, 2],
            "speed": np.linalg.norm(flown.v[:, :2], axis=1)}


def replay_series(spec: Spec, t: np.ndarray, p: np.ndarray) -> dict:
    """``series`` of a logged track (positions at the log's times): resampled every ``dt`` of the
    world, so that a bound in steps means what it means in the STL; velocity by differences."""
    if len(t) < 2 or t[-1] <= t[0]:
        return {}
    dt = spec.world.dt
    grid = np.arange(t[0], t[-1] + 1e-9, dt)
    q = np.column_stack([np.interp(grid, t, p[:, i]) for i in range(3)])
    v = np.gradient(q, dt, axis=0) if len(grid) > 1 else np.zeros_like(q)
    return track_series(spec, Trajectory(grid, q, v))
