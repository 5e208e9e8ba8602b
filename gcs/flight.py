"""A recorded flight: telemetry as the vehicle reported it, on the vehicle's own clock.

The link fills a ``Recorder`` from its callbacks; ``Flight`` is the frozen result that
verification, the logbook and the plots read. The vehicle clock (MAVLink time_boot_ms) is
used rather than the station's wall clock, so a SITL running faster than real time records
the same trajectory as a real flight.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from skyspec.missions.geodesy import GeoPoint, ned_to_enu
from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import World


@dataclass(frozen=True)
class Flight:
    """A recorded flight's telemetry, frozen: position and velocity by vehicle time, attitude, battery, modes,
    progress."""
    t: np.ndarray                 # (N,) vehicle time, s
    lat: np.ndarray               # (N,) degrees
    lon: np.ndarray
    rel_alt: np.ndarray           # (N,) metres above home
    vel_ned: np.ndarray           # (N, 3) m/s
    home: GeoPoint
    attitude: tuple = ()          # (t, w, x, y, z)
    battery: tuple = ()           # (t, voltage V, remaining 0..1 or nan)
    modes: tuple = ()             # (t, PX4 mode name)
    progress: tuple = ()          # (t, current item, total items)
    status: tuple = ()            # (t, MAV_SEVERITY, text)
    t_start: float | None = None  # vehicle time at which plan time 0 is
    truth: np.ndarray | None = None   # (M, 4) t, x, y, z: a SITL's own track (world ENU, its rate)

    def __len__(self) -> int:
        return len(self.t)

    def local(self, world: World) -> tuple[np.ndarray, np.ndarray]:
        """Positions (N, 3) in the world's ENU frame and velocities (N, 3) ENU."""
        p = world.frame.to_enu(self.lat, self.lon, self.rel_alt + self.home.alt)
        v = ned_to_enu(self.vel_ned)
        return np.atleast_2d(p), v

    def covered(self) -> float:
        """Seconds of plan time the recording covers after t_start."""
        if self.t_start is None or not len(self.t):
            return 0.0
        return float(self.t[-1] - self.t_start)

    def path(self, world: World) -> tuple[np.ndarray, np.ndarray]:
        """Every position there is, densest first: (times, (N, 3) world ENU): the reported
        samples and, from a SITL, its own track."""
        p, _ = self.local(world)
        if self.truth is None or not len(self.truth):
            return np.asarray(self.t, dtype=float), p
        return (np.concatenate([self.truth[:, 0], self.t]), np.vstack([self.truth[:, 1:4], p]))

    def trajectory(self, world: World, horizon_steps: int) -> Trajectory:
        """The flown trajectory on the plan's grid: plan step k is vehicle time t_start + k dt."""
        if self.t_start is None:
            raise ValueError("the flight never reached the plan's start")
        times = self.t_start + world.dt * np.arange(horizon_steps + 1)
        p, v = self.local(world)
        flown = Trajectory(np.asarray(self.t, dtype=float), p, v).sample(times)
        return Trajectory(times - self.t_start, flown.p, flown.v)


@dataclass
class Recorder:
    """Thread-safe accumulation of telemetry from MAVLink callbacks."""

    home: GeoPoint | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    rows: list = field(default_factory=list)          # (t, lat, lon, rel_alt, vn, ve, vd)
    attitude: list = field(default_factory=list)
    battery: list = field(default_factory=list)
    modes: list = field(default_factory=list)
    progress: list = field(default_factory=list)
    status: list = field(default_factory=list)
    t_start: float | None = None
    listeners: list = field(default_factory=list)     # f(kind, row, home) after each row (e.g. a live log)

    def add(self, kind: str, row: tuple) -> None:
        """Append one telemetry row of a kind (rows, attitude, modes, ...) and tell the listeners."""
        with self._lock:
            getattr(self, kind).append(row)
        for f in self.listeners:
            f(kind, row, self.home)

    @property
    def last_time(self) -> float | None:
        """The vehicle time of the last position row (None before any)."""
        with self._lock:
            return self.rows[-1][0] if self.rows else None

    def last_row(self):
        """The last position row (None before any)."""
        with self._lock:
            return self.rows[-1] if self.rows else None

    def freeze(self) -> Flight:
        """The recording so far as a Flight: rows in vehicle-time order, re-sent duplicates dropped."""
        with self._lock:
            rows = sorted(set(self.rows))              # by vehicle time; duplicates from re-sent messages
            a = np.asarray(rows, dtype=float).reshape(-1, 7)
            _, first = np.unique(a[:, 0], return_index=True)
            a = a[first]
            return Flight(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4:7], self.home or GeoPoint(0, 0, 0),
                          tuple(self.attitude), tuple(self.battery), tuple(self.modes), tuple(self.progress),
                          tuple(self.status), self.t_start)
