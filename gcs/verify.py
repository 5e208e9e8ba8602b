"""Pre-flight verification: fly the compiled mission in the SITL through the same MAVSDK path a
real flight uses, record telemetry, resample it onto the plan's time grid and evaluate the STL
robustness of what was flown, per subformula. PASS when every run keeps robustness >= 0.

Monte-Carlo runs draw wind, turbulence and GPS noise per run (seeded); the result is the worst
margin and the fraction that passed. A failure is explained (timing: the vehicle flew the
path but late or early; corner cutting: it left the path) and a refined mission is offered.
"""
from __future__ import annotations

import socket
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from skyspec.missions import stl
from skyspec.missions.compile import Compiled, CompileOptions, SetpointStream, compile_plan
from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.robustness import Report, evaluate
from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Plan, Trajectory
from skyspec.missions.world import World

from .flight import Flight
from .interrupt import Interrupted, safe_stop
from .link import LinkError, Timeouts, VehicleLink

# SITL real-time factor for verification: the SITL streams telemetry at up to 50 Hz of wall
# time, so 20x keeps 2.5 samples per second of vehicle time (a 60 s mission flies in ~3 s).
SITL_SPEED = 20.0
# An offboard stream is timed by the station, which sends each setpoint on its own clock: at 20x
# every 10 ms the station is held up under load is 0.2 s of vehicle time, enough to fail a tight
# deadline that a real (1x) flight keeps. So a stream flies at most this fast.
OFFBOARD_SITL_SPEED = 5.0
REFINE_STEPS = 2             # plan steps either side of a cut corner that a refinement keeps
START_ALT_TOL = 0.5          # m: takeoff is complete this close to the first point's altitude (PX4 and SITL)


@dataclass(frozen=True)
class Disturbance:
    """One run's seeded disturbances: mean wind, turbulence, GPS noise and discrete gusts."""
    wind: tuple[float, float] = (0.0, 0.0)    # mean wind toward (east, north), m/s
    turbulence: int = 0                       # MIL-F-8785C severity 0..7
    gps_noise: float = 0.0                    # 1-sigma horizontal, m
    seed: int = 0
    gusts: tuple[tuple[float, float, float], ...] = ()   # (vehicle time s, peak east, peak north m/s): 1 s rise, 2 s, 1 s fall

    def to_dict(self) -> dict:
        """The disturbance as the JSON result lists it."""
        d = {"wind": list(self.wind), "turbulence": self.turbulence, "gps_noise": self.gps_noise, "seed": self.seed}
        return {**d, "gusts": [list(g) for g in self.gusts]} if self.gusts else d


def monte_carlo(n: int, wind_speed: float, turbulence: int = 1, gps_noise: float = 0.3, seed: int = 0,
                gusts: int = 0, gust_within: tuple[float, float] = (10.0, 60.0)) -> list[Disturbance]:
    """n disturbances: wind of ``wind_speed`` from a uniformly drawn direction (+-20% speed),
    the given turbulence severity and GPS noise, one seed per run; with ``gusts``, that many
    discrete gusts per run, each peaking at half the wind speed from a drawn direction at a drawn
    vehicle time in ``gust_within``."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        heading = rng.uniform(0, 2 * np.pi)
        speed = wind_speed * rng.uniform(0.8, 1.2) if wind_speed > 0 else 0.0
        g = []
        for _ in range(gusts):
            at, h = rng.uniform(*gust_within), rng.uniform(0, 2 * np.pi)
            g.append((float(at), float(0.5 * wind_speed * np.sin(h)), float(0.5 * wind_speed * np.cos(h))))
        out.append(Disturbance((float(speed * np.sin(heading)), float(speed * np.cos(heading))), turbulence,
                               gps_noise, seed + i, tuple(g)))
    return out


@dataclass(frozen=True)
class Run:
    """One verification flight: its disturbance, what was flown, the robustness report, a keep-out breach or error."""
    disturbance: Disturbance
    flight: Flight | None
    flown: Trajectory | None
    report: Report | None
    error: str | None = None
    wall_s: float = 0.0
    breach: Breach | None = None     # the flown path entered a keep-out region

    @property
    def passed(self) -> bool:
        """PASS: the STL holds on the flown path (robustness >= 0) and no keep-out was entered."""
        return self.report is not None and self.report.satisfied and self.breach is None

    @property
    def robustness(self) -> float:
        """The run's margin: the STL's robustness, lowered to minus the depth of a keep-out breach."""
        rho = self.report.robustness if self.report is not None else float("-inf")
        return min(rho, -self.breach.depth) if self.breach is not None else rho

    def to_dict(self) -> dict:
        """The run as the JSON result lists it (verdict, margin, per subformula, disturbance)."""
        d = {"verdict": "PASS" if self.passed else "FAIL", "robustness": _finite(self.robustness),
             "disturbance": self.disturbance.to_dict(), "wall_s": round(self.wall_s, 2)}
        if self.report is not None:
            d["per_subformula"] = self.report.to_dict()["per_subformula"]
        if self.error:
            d["error"] = self.error
        if self.breach is not None:
            d["breach"] = self.breach.to_dict()
        return d


@dataclass(frozen=True)
class Breach:
    """The deepest point at which the flown path was inside an obstacle or a no-fly zone."""

    region: str
    t: float          # plan time, s (negative: before plan time 0, during the takeoff)
    depth: float      # m inside the region
    samples: int      # samples inside any keep-out region

    @property
    def text(self) -> str:
        """The breach in words: where, when and how deep."""
        return (f"the flown path entered {self.region} at t = {self.t:.1f} s ({self.depth:.2f} m deep, "
                f"{self.samples} sample{'s' * (self.samples != 1)} inside keep-out regions)")

    def to_dict(self) -> dict:
        """The breach as the JSON result lists it."""
        return {"region": self.region, "t": round(self.t, 2), "depth_m": round(self.depth, 3),
                "samples": self.samples, "text": self.text}


def clearance(world: World, flight: Flight, until: float | None = None) -> Breach | None:
    """Every position the vehicle reported, and a SITL's own track at its rate, against every
    obstacle and no-fly zone, up to vehicle time ``until``: not once per plan step, so a path
    that crosses a wall between two steps is caught."""
    t, p = flight.path(world)
    if until is not None:
        keep = t <= until
        t, p = t[keep], p[keep]
    worst, inside = None, 0
    for r in world.of_kind("obstacle", "no_fly"):
        depth = np.asarray(r.shape.depth(p, world.dims), dtype=float).reshape(-1)
        hit = depth > 0
        inside += int(hit.sum())
        if hit.any():
            i = int(np.argmax(depth))
            if worst is None or depth[i] > worst[2]:
                worst = (r.name, float(t[i]), float(depth[i]))
    if worst is None:
        return None
    t0 = flight.t_start if flight.t_start is not None else 0.0
    return Breach(worst[0], worst[1] - t0, worst[2], inside)


@dataclass(frozen=True)
class Diagnosis:
    """Why a verification failed: late (timing), off the planned path (corner cutting), the link, or none found."""
    cause: str                # "timing" | "corner cutting" | "link" | "none"
    text: str
    lag_s: float = 0.0        # best time shift of the flown path against the plan (+: late)
    off_path_m: float = 0.0   # distance from the planned path at the critical step
    step: int | None = None   # the critical step (plan time / dt) of the failing subformula

    def to_dict(self) -> dict:
        """The diagnosis as the JSON result lists it."""
        return {"cause": self.cause, "text": self.text, "lag_s": round(self.lag_s, 2),
                "off_path_m": round(self.off_path_m, 2), "step": self.step}


@dataclass(frozen=True)
class Verification:
    """Every run of one verification, its diagnosis when it failed, and a refined mission when that is the remedy."""
    spec_text: str
    mode: str                          # "mission" | "offboard"
    runs: tuple[Run, ...]
    diagnosis: Diagnosis | None = None
    refined: Compiled | None = None    # a mission with more points, when that is the remedy
    suggestion: str | None = None

    @property
    def verdict(self) -> str:
        """PASS only when every run passed."""
        return "PASS" if self.runs and all(r.passed for r in self.runs) else "FAIL"

    @property
    def worst(self) -> Run:
        """The run with the smallest margin."""
        return min(self.runs, key=lambda r: r.robustness)

    @property
    def pass_fraction(self) -> float:
        """The fraction of runs that passed."""
        return sum(r.passed for r in self.runs) / len(self.runs) if self.runs else 0.0

    def to_dict(self) -> dict:
        """The one JSON object `skyspec verify --json` prints: verdict, worst margin, per subformula, every run."""
        w = self.worst
        d = {"verdict": self.verdict, "robustness": _finite(w.robustness), "stl": self.spec_text, "mode": self.mode,
             "per_subformula": w.report.to_dict()["per_subformula"] if w.report else [],
             "runs": len(self.runs), "passed": sum(r.passed for r in self.runs), "pass_fraction": self.pass_fraction,
             "worst_margin": _finite(w.robustness), "run_results": [r.to_dict() for r in self.runs]}
        if self.diagnosis:
            d["diagnosis"] = self.diagnosis.to_dict()
        if self.suggestion:
            d["suggestion"] = self.suggestion
        if self.refined is not None:
            d["refined"] = self.refined.to_dict()
        return d


def _finite(x: float):
    return float(x) if np.isfinite(x) else None


# --------------------------------------------------------------------------- flying in the SITL

def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing uses now (for one SITL's MAVLink)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_sitl(world: World, port: int, d: Disturbance, speed: float | None):
    """The project's SITL vehicle at the world's home, sending MAVLink to 127.0.0.1:port."""
    from skyspec.sitl.environment import Environment, Gust
    from skyspec.sitl.vehicle import Vehicle
    env = Environment(wind=tuple(d.wind), turbulence=d.turbulence, gps_noise=d.gps_noise,
                      gusts=[Gust(at, east, north) for at, east, north in d.gusts])
    return Vehicle(world, listen=f"udpout:127.0.0.1:{port}", speed=speed, env=env, seed=d.seed).start()


def fly(world: World, what: Compiled | SetpointStream, takeoff_alt: float, d: Disturbance = Disturbance(),
        speed: float | None = SITL_SPEED, url: str | None = None, timeouts: Timeouts = Timeouts(),
        on_event: Callable[[str], None] | None = None, max_vehicle_s: float | None = None,
        on_interrupt: str = "auto", check: Callable[[GeoPoint, dict | None], None] | None = None,
        signing_key: bytes | None = None, on_sample: Callable | None = None, tail_s: float = 0.5) -> Flight:
    """Fly a compiled mission (or an offboard stream) and return the recorded flight. Without
    ``url`` a SITL vehicle is started for this flight alone and stopped afterwards. Interrupted
    (SIGINT/SIGTERM) while a vehicle at ``url`` flies, the vehicle is commanded to hold or return
    (``on_interrupt``) before the interrupt goes on. ``check(home, heartbeat)`` runs once the
    vehicle is ready and before anything is sent to it; it refuses by raising. ``signing_key``: the
    link to ``url`` is MAVLink 2 signed (through sitl.signing.SigningRelay: MAVSDK cannot sign).
    ``on_sample(kind, row, home)``: every telemetry row as it arrives (Logbook.live). ``tail_s``: a
    SITL flight is recorded this long after the STL's horizon."""
    vehicle = None
    if url is None:
        port = free_udp_port()
        vehicle = start_sitl(world, port, d, speed)
        url = f"udpin://127.0.0.1:{port}"
    relay = None
    if signing_key is not None and vehicle is None:
        from skyspec.sitl.signing import SigningRelay
        relay = SigningRelay(url, signing_key).__enter__()
        url = relay.url
    try:
        with VehicleLink(url, timeouts, on_event) as link:
            if on_sample is not None:
                link.rec.listeners.append(on_sample)
            try:
                return _fly(link, vehicle, what, takeoff_alt, max_vehicle_s, on_event, check, tail_s)
            except Interrupted as e:
                if vehicle is None:   # a SITL of our own stops with the station
                    e.action = safe_stop(link, on_interrupt, not isinstance(what, SetpointStream), on_event)
                raise
    finally:
        if vehicle is not None:
            vehicle.stop()
        if relay is not None:
            relay.__exit__()


def _fly(link: VehicleLink, vehicle, what, takeoff_alt: float, max_vehicle_s, on_event, check,
         tail_s: float = 0.5) -> Flight:
    home = link.wait_healthy()
    if check is not None:
        deadline = time.monotonic() + 3.0            # HEARTBEAT comes at 1 Hz
        while link.heartbeat is None and time.monotonic() < deadline:
            time.sleep(0.05)
        check(home, link.heartbeat)
    if isinstance(what, SetpointStream):
        link.fly_offboard(what, takeoff_alt)
        flight = link.rec.freeze()
    else:
        link.upload(what.mission)
        link.arm()
        link.start_mission()
        flight = record_mission(link, what, takeoff_alt, own_sitl=vehicle is not None, max_vehicle_s=max_vehicle_s,
                                on_event=on_event, tail_s=tail_s)[0]
    if vehicle is not None:
        track = list(vehicle.track)
        flight = replace(flight, truth=np.array([(t, *p[:3]) for t, p, _, _ in track], dtype=float).reshape(-1, 4))
    return flight


def record_mission(link: VehicleLink, what: Compiled, takeoff_alt: float, own_sitl: bool,
                   max_vehicle_s: float | None = None, on_event: Callable[[str], None] | None = None,
                   tail_s: float = 0.5) -> tuple[Flight, str]:
    """The started mission flown to its end and recorded: (flight, how it ended). A SITL of the
    station's own ends once the STL's horizon is recorded (the landing after it adds nothing to
    check); a vehicle that a failsafe took over is recorded until the plan's horizon, so that the
    STL is judged on the whole flight."""
    duration = float(what.predicted.t[-1])
    limit = max_vehicle_s or duration * 2 + 120.0
    if own_sitl:
        outcome = link.wait_mission(limit, until=lambda: _covered(link.rec.freeze(), takeoff_alt, duration, tail_s))
        t_start = takeoff_time(link.rec.freeze(), takeoff_alt)
    else:
        outcome = link.wait_mission(limit)
        t_start = takeoff_time(link.rec.freeze(), takeoff_alt)
        if outcome.startswith("left") and t_start is not None:
            if on_event:
                on_event(f"the vehicle {outcome}; recording until t = {duration:.0f} s")
            link.wait_mission(duration + 10.0, until=lambda: (link.rec.last_time or 0.0) >= t_start + duration)
    return replace(link.rec.freeze(), t_start=t_start), outcome


def judge(spec: Spec, flight: Flight, d: Disturbance = Disturbance(), wall_s: float = 0.0) -> Run:
    """A recorded flight as a verification run: its robustness against the STL and its clearance."""
    flown, report, err = evaluate_flight(spec, flight)
    return Run(d, flight, flown, report, err, wall_s, flight_clearance(spec, flight))


def _covered(flight: Flight, takeoff_alt: float, duration: float, tail_s: float = 0.5) -> bool:
    t0 = takeoff_time(flight, takeoff_alt)
    return t0 is not None and float(flight.t[-1]) >= t0 + duration + tail_s


def takeoff_time(flight: Flight, takeoff_alt: float) -> float | None:
    """Plan time 0: the first sample at the first point's altitude (the takeoff item is done)."""
    ok = np.nonzero(flight.rel_alt >= takeoff_alt - START_ALT_TOL)[0]
    return float(flight.t[ok[0]]) if len(ok) else None


def evaluate_flight(spec: Spec, flight: Flight) -> tuple[Trajectory | None, Report | None, str | None]:
    """The flown trajectory on the plan's grid and its robustness report, or why there is none."""
    if flight.t_start is None:
        return None, None, "the vehicle never reached the mission's first point"
    need = spec.horizon * spec.world.dt
    if flight.covered() < need - 1e-9:
        return None, None, f"the recording covers {flight.covered():.1f} s of the {need:.0f} s the STL needs"
    flown = flight.trajectory(spec.world, spec.horizon)
    return flown, evaluate(spec, flown), None


def flight_clearance(spec: Spec, flight: Flight) -> Breach | None:
    """``clearance`` over the flight up to the end of the STL's horizon (the landing after it
    is not the mission's)."""
    until = None if flight.t_start is None else flight.t_start + spec.horizon * spec.world.dt + 0.5
    return clearance(spec.world, flight, until)


# --------------------------------------------------------------------------- verification

def verify(spec: Spec, compiled: Compiled | None = None, stream: SetpointStream | None = None,
           disturbances: list[Disturbance] | None = None, speed: float | None = SITL_SPEED,
           on_event: Callable[[str], None] | None = None, on_run: Callable[[int, Run], None] | None = None,
           plan: Plan | None = None, timeouts: Timeouts = Timeouts(),
           should_stop: Callable[[], bool] | None = None, on_sample: Callable | None = None) -> Verification:
    """Fly ``compiled`` (a waypoint mission) or ``stream`` (offboard) once per disturbance;
    ``should_stop`` (an operator's Cancel) is asked before each run, and the runs flown so far
    are the verification (none: no runs, verdict FAIL). ``on_sample``: see ``fly``."""
    if (compiled is None) == (stream is None):
        raise ValueError("verify a compiled mission or an offboard stream, one of them")
    mode = "mission" if compiled is not None else "offboard"
    alt = _first_altitude(compiled, stream)
    if stream is not None and (speed is None or speed > OFFBOARD_SITL_SPEED):
        speed = OFFBOARD_SITL_SPEED
        if on_event:
            on_event(f"the offboard stream flies at {speed:g}x: the station times its setpoints on its own clock")
    runs = []
    for i, d in enumerate(disturbances or [Disturbance()]):
        if should_stop is not None and should_stop():
            break
        t0 = time.perf_counter()
        try:
            flight = fly(spec.world, compiled if compiled is not None else stream, alt, d, speed,
                         timeouts=timeouts, on_event=on_event, on_sample=on_sample)
            run = judge(spec, flight, d, time.perf_counter() - t0)
        except LinkError as e:
            run = Run(d, None, None, None, str(e), time.perf_counter() - t0)
        runs.append(run)
        if on_run:
            on_run(i, run)
    v = Verification(spec.dataset, mode, tuple(runs))
    if v.verdict == "FAIL" and runs:
        reference = plan.trajectory if plan is not None else (compiled.predicted if compiled else None)
        slack = compiled.slack_s if compiled is not None else None
        diag = explain(spec, reference, v.worst, slack) if reference is not None else None
        refined, suggestion = remedy(spec, plan, compiled, diag)
        v = replace(v, diagnosis=diag, refined=refined, suggestion=suggestion)
    return v


def _first_altitude(compiled: Compiled | None, stream: SetpointStream | None) -> float:
    if compiled is not None:
        return float(compiled.mission.items[0].alt)
    return float(-stream.p_ned[0, 2])


def explain(spec: Spec, planned: Trajectory, run: Run, slack_s: float | None = None) -> Diagnosis:
    """Why the flown trajectory failed where the plan passed. Timing: the flown path stays near
    the planned *path* but not near the planned *position at that time* (the best time shift
    says how late); corner cutting: at the failing step it is off the planned path itself."""
    if run.report is None or run.flown is None:
        return Diagnosis("link", run.error or "no flight recorded")
    if run.breach is not None and run.report.satisfied:
        # The STL held at every plan step, but the path between steps crossed a keep-out region.
        k = int(np.clip(round(run.breach.t / spec.world.dt), 0, len(run.flown) - 1))
        off = float(np.min(np.linalg.norm(planned.p - run.flown.p[k], axis=1)))
        return Diagnosis("corner cutting", f"{run.breach.text}, between the plan's samples", _best_lag(planned, run.flown),
                         off, k)
    failing = sorted((n for n in run.report.nodes if n.robustness < 0 and n.critical_step is not None),
                     key=lambda n: n.robustness)
    flown = run.flown
    k = failing[0].critical_step if failing else int(np.argmax(np.linalg.norm(flown.p - planned.p, axis=1)))
    k = min(k, len(flown) - 1)
    dense = planned.sample(np.linspace(planned.t[0], planned.t[-1], 20 * len(planned)))
    off_path = float(np.min(np.linalg.norm(dense.p - flown.p[k], axis=1)))
    off_time = float(np.linalg.norm(planned.p[min(k, len(planned) - 1)] - flown.p[k]))
    lag = _best_lag(planned, flown)
    node = failing[0].text if failing else "the formula"
    t = k * spec.world.dt
    warned = [text for _, sev, text in (run.flight.status if run.flight else ()) if sev <= 4]
    said = f"; the vehicle reported: {', '.join(dict.fromkeys(warned))}" if warned else ""
    if off_path <= max(1.0, 0.5 * off_time):
        return Diagnosis("timing", f"{node} failed at t = {t:.0f} s: the vehicle flew the planned path but "
                         f"{abs(lag):.1f} s {'late' if lag >= 0 else 'early'} (it was {off_time:.1f} m from where "
                         f"the plan was at that time, on the path itself"
                         + (f"; the mission tolerated {slack_s:.1f} s of delay" if slack_s is not None else "")
                         + f"){said}", lag, off_path, k)
    return Diagnosis("corner cutting", f"{node} failed at t = {t:.0f} s: the vehicle left the planned path by "
                     f"{off_path:.1f} m there (cutting a corner between waypoints){said}", lag, off_path, k)


def _best_lag(planned: Trajectory, flown: Trajectory) -> float:
    """The time shift s that best explains flown(t) = planned(t - s), s in [-10, 10] s."""
    shifts = np.arange(-10.0, 10.01, 0.1)
    err = [np.mean(np.linalg.norm(planned.sample(np.clip(flown.t - s, planned.t[0], planned.t[-1])).p - flown.p, axis=1))
           for s in shifts]
    return float(shifts[int(np.argmin(err))])


def remedy(spec: Spec, plan: Plan | None, compiled: Compiled | None, diag: Diagnosis | None) -> tuple[Compiled | None, str]:
    """More waypoints for corner cutting; for timing, a re-plan with earlier deadlines (see
    ``tighten_deadlines``) or the plan as an offboard stream (which holds the plan's clock)."""
    if diag is None or diag.cause == "link":
        return None, "check the link and fly the verification again"
    if diag.cause == "corner cutting" and plan is not None and compiled is not None:
        # Every plan step around the corner becomes a waypoint, and the rest follows the plan closer.
        near = range(max(diag.step - REFINE_STEPS, 0), diag.step + REFINE_STEPS + 1)
        tighter = CompileOptions(tolerance=min(0.25, compiled.deviation / 2), keep_margin=0.95,
                                 acceptance_radius=0.5, keep=tuple(sorted(set(compiled.keyframes) | set(near))))
        refined = compile_plan(plan, spec, tighter)
        return refined, (f"a refined mission with {len(refined.keyframes)} waypoints (was {len(compiled.keyframes)}), "
                         f"every plan step around t = {diag.step * spec.world.dt:.0f} s among them; "
                         "or re-plan with a larger gamma")
    return None, (f"re-plan with every deadline {margin_steps(spec, diag) * spec.world.dt:.0f} s earlier (the vehicle "
                  f"ran {diag.lag_s:+.1f} s off the plan's clock), or fly the plan as an offboard setpoint stream "
                  "(skyspec fly --offboard), which holds its clock")


def margin_steps(spec: Spec, diag: Diagnosis) -> int:
    """Deadline steps a re-plan should leave for the lag that was seen (one step to spare)."""
    return int(np.ceil(max(diag.lag_s, 0.0) / spec.world.dt)) + 1


def tighten_deadlines(spec: Spec, steps: int) -> Spec | None:
    """The STL with every deadline ``steps`` earlier: the upper bound of each eventually / until
    of positive polarity (and of each always under a negation). The result implies the original
    (nothing is weakened, safety included), so a plan for it leaves a late vehicle ``steps`` of
    slack on the original deadlines. None when no deadline can move."""
    moved = False

    def rec(f: stl.Formula, positive: bool) -> stl.Formula:
        nonlocal moved
        if isinstance(f, stl.Not):
            return stl.Not(rec(f.child, not positive))
        if isinstance(f, (stl.And, stl.Or)):
            f = replace(f, children=tuple(rec(c, positive) for c in f.children))
        elif isinstance(f, (stl.Always, stl.Eventually)):
            f = replace(f, child=rec(f.child, positive))
        elif isinstance(f, stl.Until):
            f = replace(f, left=rec(f.left, positive), right=rec(f.right, positive))
        tightens = isinstance(f, (stl.Eventually, stl.Until)) if positive else isinstance(f, stl.Always)
        if tightens and f.b > f.a:
            moved = True
            return replace(f, b=max(f.a, f.b - steps))
        return f

    formula = rec(spec.formula, True)
    return Spec(formula, spec.world, stl.to_dataset(formula), spec.horizon) if moved else None


def per_subformula_lines(report: Report, limit: int = 12) -> list[str]:
    """Plain lines for the top-level subformulas: margin and where it is smallest."""
    top = [n for n in report.nodes if n.node_id.count(".") <= 1]
    out = []
    for n in top[:limit]:
        where = f" (critical at step {n.critical_step})" if n.critical_step is not None else ""
        mark = "ok " if n.robustness >= 0 else "VIOLATED "
        out.append(f"  {mark}{n.text}: margin {n.robustness:+.2f} m{where}")
    return out

