"""Straight legs with an acceleration-limited speed profile: the reference that auto modes track.

A carrot moves from start to end; its speed ramps at ``accel`` toward the cruise speed and
brakes so that it arrives with ``v_end``. Each tick yields position, velocity and acceleration
(the controller's feed-forward). The cruise speed is capped so that the vertical part of the
motion respects the climb/descent limits.
"""
from __future__ import annotations

import math

from .controller import Setpoint


class Leg:
    def __init__(self, start, end, speed: float, accel: float, v_up: float, v_down: float,
                 v_start: float = 0.0, v_end: float = 0.0, yaw: float | None = None):
        self.start = tuple(start)
        self.end = tuple(end)
        d = [e - s for s, e in zip(self.start, self.end)]
        self.length = math.sqrt(sum(c * c for c in d))
        self.dir = tuple(c / self.length for c in d) if self.length > 1e-9 else (0.0, 0.0, 0.0)
        vz = self.dir[2]
        cap = speed
        if vz > 1e-9:
            cap = min(cap, v_up / vz)
        elif vz < -1e-9:
            cap = min(cap, v_down / -vz)
        self.cruise = max(cap, 0.05)
        self.accel = accel
        self.v_end = min(v_end, self.cruise)
        self.s = 0.0
        self.v = min(max(v_start, 0.0), self.cruise)
        self.yaw = yaw

    @property
    def done(self) -> bool:
        return self.s >= self.length - 1e-9

    def step(self, dt: float) -> Setpoint:
        if self.done:
            self.s, v_new = self.length, self.v_end
        else:
            brake = math.sqrt(self.v_end ** 2 + 2.0 * self.accel * max(self.length - self.s, 0.0))
            v_new = min(self.v + self.accel * dt, self.cruise, brake)
            v_new = max(v_new, min(self.v - self.accel * dt, v_new))
            self.s = min(self.s + 0.5 * (self.v + v_new) * dt, self.length)
        a = (v_new - self.v) / dt if dt > 0 else 0.0
        if self.done and self.v_end == 0.0:
            v_new, a = 0.0, 0.0
        self.v = v_new
        d = self.dir
        return Setpoint(p=tuple(s + c * self.s for s, c in zip(self.start, d)),
                        v=tuple(c * v_new for c in d), a=tuple(c * a for c in d), yaw=self.yaw)

    def hold(self) -> Setpoint:
        return Setpoint(p=self.end, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0), yaw=self.yaw)
