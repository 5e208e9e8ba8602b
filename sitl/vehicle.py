"""The simulated vehicle: JSBSim physics + estimator + commander + controller in lockstep,
optionally exposed over MAVLink. In-process API for tests and the gcs room:

    v = Vehicle(world, listen="udpout:127.0.0.1:14540", speed=20, wind=(3, 0), seed=1)
    v.start()          # runs in a thread; a MAVSDK client connects with "udpin://0.0.0.0:14540"
    ...
    v.stop()

Without ``start()`` the caller steps it: ``v.run_for(seconds)`` (no threads, bit-for-bit
repeatable for a seed). ``speed`` is the real-time factor (None: as fast as possible).
"""
from __future__ import annotations

import csv
import dataclasses
import math
import threading
import time
import traceback
from pathlib import Path

import numpy as np

from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import World, load_world

from .battery import Battery
from .commander import Commander
from .controller import Controller, Setpoint
from .environment import Environment
from .estimator import Estimator
from .mission import Item
from .params import Params
from .physics import Physics

DEFAULT_WORLD = Path(__file__).resolve().parent.parent / "missions" / "examples" / "sar3.world.yaml"
IDLE = 0.05            # armed, on the ground: motors spin at idle
GPS_TIMEOUT = 5.0      # s of dead reckoning before the position estimate is declared lost (EKF2_NOAID_TOUT)
LOG_FIELDS = ["t", "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "mode", "armed", "landed",
              "battery", "mission_current"]


class Vehicle:
    def __init__(self, world: World | str | Path | None = None, listen: str | None = None,
                 speed: float | None = None, wind: tuple[float, float] = (0.0, 0.0), seed: int = 0,
                 env: Environment | None = None, aircraft: str = "m300", log: str | Path | None = None,
                 dt: float = 0.01, signing_key: bytes | None = None, any_peer: bool = False):
        if world is None or isinstance(world, (str, Path)):
            world = load_world(world or DEFAULT_WORLD)
        if speed is not None and not speed > 0:
            raise ValueError(f"speed must be positive, got {speed}")
        self.world = world
        self.frame = world.frame
        self.ground = 0.0
        self.home = (world.start.p[0], world.start.p[1], self.ground)
        self.env = env or Environment(wind=tuple(wind))
        if env is None:
            self.env.wind = tuple(wind)
        self.speed = speed
        self.dt = dt
        self.seed = seed
        self.physics = Physics(self.frame, self.home, aircraft=aircraft, dt=dt, seed=seed, ground_alt=self.ground)
        self.airframe = self.physics.airframe
        self.params = Params()
        self.commander = Commander(self.home, self.params, ground=self.ground)
        self.controller = Controller(self.airframe)
        self.battery = Battery()
        self.estimator = Estimator(self.env.gps_noise, np.random.default_rng(seed))
        self.physics.set_wind(*self.env.wind)
        self.physics.set_turbulence(self.env.turbulence, math.hypot(*self.env.wind))
        self.lock = threading.RLock()
        self.truth = self.physics.state()
        self.state = self.truth                  # the estimate (what telemetry shows)
        self.current_a = 0.0
        self.throttle = [0.0] * len(self.airframe.rotors)
        self.track: list[tuple] = []             # (t, truth p, truth v, mode) at 10 Hz
        self._log_path = Path(log) if log else None
        self._log_rows: list[list] = []
        self._gusts = sorted(self.env.gusts, key=lambda g: g.at)
        self._failures = sorted(self.env.motor_failures, key=lambda f: f.at)
        self._steps = 0
        self._link_forced_down = False
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.endpoint = None
        self.error: Exception | None = None
        if listen:
            from .mavlink_endpoint import Endpoint
            self.endpoint = Endpoint(self, listen, signing_key=signing_key, any_peer=any_peer)

    # ------------------------------------------------------------------ clocks and link
    @property
    def time(self) -> float:
        return self.truth.t

    def link_clock(self) -> float:
        """GCS-facing timeouts run on the GCS's clock: wall time when a MAVLink peer exists."""
        return time.monotonic() if self.endpoint is not None else self.truth.t

    def link_up(self) -> bool:
        return not self._link_forced_down and self.env.link_up(self.truth.t)

    def set_link(self, up: bool) -> None:
        """Drop (False) or restore (True) the MAVLink link both ways, now."""
        self._link_forced_down = not up

    # ------------------------------------------------------------------ lockstep
    def step(self) -> None:
        with self.lock:
            t = self.truth.t
            while self._gusts and self._gusts[0].at <= t:
                g = self._gusts.pop(0)
                self.physics.start_gust(g.east, g.north, g.rise, g.steady, g.fall)
            while self._failures and self._failures[0].at <= t:
                f = self._failures.pop(0)
                self.physics.set_rotor_efficiency(f.rotor, f.efficiency)
                self.commander.text(2, f"Motor {f.rotor + 1} failure")
            s = self.truth
            gps = self.env.gps_available(t)
            p_est = self.estimator.update(s, self.dt, gps)
            est = dataclasses.replace(s, p=p_est)
            self.state = est
            c = self.commander
            c.t_link = self.link_clock()
            if self.endpoint is not None:
                link_lost = self.endpoint.link_lost()
            else:   # lockstep, no MAVLink peer: an injected drop is the station falling silent, on simulated time
                link_lost = self.env.link_down_for(t) > self.params["COM_DL_LOSS_T"]
            sp = c.tick(est, self.dt, link_lost, self.estimator.lost_for < GPS_TIMEOUT, self.battery.remaining)
            if not c.armed:
                self.throttle = [0.0] * len(self.throttle)
                self.controller.reset()
            elif sp is None:
                self.throttle = [IDLE] * len(self.throttle)
                self.controller.reset()
            else:
                self.throttle = self.controller.update(est, sp, self.dt, landed=c.landed)
            self.physics.step(self.throttle)
            self.truth = self.physics.state()
            self.current_a = self.battery.drain(self.truth.thrust, self.dt) if c.armed else 0.0
            self._steps += 1
            if self._steps % 10 == 0:
                self._record()

    def _record(self) -> None:
        s, c = self.truth, self.commander
        self.track.append((s.t, s.p, s.v, c.mode))
        if self._log_path is not None:
            self._log_rows.append([f"{s.t:.2f}", *(f"{x:.3f}" for x in s.p), *(f"{x:.3f}" for x in s.v),
                                   *(f"{math.degrees(math.remainder(a, 2 * math.pi)):.2f}" for a in s.rpy),
                                   c.mode, int(c.armed),
                                   int(c.landed), f"{self.battery.remaining:.4f}", c.current])

    def run_for(self, seconds: float) -> None:
        """Step the simulation for ``seconds`` of simulated time in the caller's thread."""
        if self._thread is not None:
            raise RuntimeError("the vehicle runs in its own thread; use start()/stop() or run_for, not both")
        for _ in range(int(round(seconds / self.dt))):
            self.step()
            if self.endpoint is not None:
                self.endpoint.service()

    def run_until(self, predicate, timeout: float) -> bool:
        """Step until ``predicate(vehicle)`` holds or ``timeout`` simulated seconds pass."""
        end = self.truth.t + timeout
        while self.truth.t < end:
            self.run_for(0.1)
            if predicate(self):
                return True
        return False

    # ------------------------------------------------------------------ threaded
    def start(self) -> "Vehicle":
        if self._thread is not None:
            return self
        self._stop.clear()
        self._thread = threading.Thread(target=self._loop, name="sitl-vehicle", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join(timeout=10)
            self._thread = None
        if self.endpoint is not None:
            self.endpoint.close()
        self.write_log()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    def _loop(self) -> None:
        try:
            self._run_loop()
        except Exception as e:           # the vehicle is dead: say so loudly, keep the error for the caller
            self.error = e
            traceback.print_exc()

    def _run_loop(self) -> None:
        wall0, sim0 = time.perf_counter(), self.truth.t
        while not self._stop.is_set():
            self.step()
            if self.endpoint is not None:
                self.endpoint.service()
            if self.speed is not None:
                ahead = (self.truth.t - sim0) / self.speed - (time.perf_counter() - wall0)
                if ahead > 0.002:
                    time.sleep(ahead)
                elif ahead < -0.5:       # fell behind (slow machine): do not try to catch up in a burst
                    wall0, sim0 = time.perf_counter(), self.truth.t

    # ------------------------------------------------------------------ commands (Python API)
    def arm(self) -> str | None:
        with self.lock:
            return self.commander.arm(self.state, self.estimator.gps_ok, self.battery.remaining)

    def disarm(self) -> str | None:
        with self.lock:
            return self.commander.disarm()

    def set_mode(self, mode: str) -> str | None:
        with self.lock:
            return self.commander.set_mode(mode, self.state)

    def takeoff(self, altitude: float | None = None) -> str | None:
        """Take off to ``altitude`` (ENU z, m) or MIS_TAKEOFF_ALT above the ground."""
        with self.lock:
            return self.commander.takeoff(self.state, altitude)

    def upload_mission(self, items: list[Item]) -> None:
        with self.lock:
            self.commander.set_mission(items)

    def set_offboard(self, sp: Setpoint) -> None:
        with self.lock:
            self.commander.set_offboard(sp, self.link_clock())

    def trajectory(self, t0: float = 0.0, t1: float = math.inf) -> Trajectory:
        """The flown ground truth between t0 and t1 (simulated s, 10 Hz) as a missions Trajectory,
        times relative to t0: what missions.robustness checks a plan's STL against."""
        rows = [(t, p, v) for t, p, v, _ in list(self.track) if t0 - 1e-9 <= t <= t1 + 1e-9]
        if not rows:
            raise ValueError(f"no flight recorded between {t0} s and {t1} s")
        return Trajectory(np.array([r[0] - t0 for r in rows]), np.array([r[1] for r in rows]),
                          np.array([r[2] for r in rows]))

    @property
    def mode(self) -> str:
        return self.commander.mode

    @property
    def armed(self) -> bool:
        return self.commander.armed

    # ------------------------------------------------------------------ log
    def write_log(self) -> None:
        if self._log_path is None:
            return
        with open(self._log_path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(LOG_FIELDS)
            w.writerows(self._log_rows)
