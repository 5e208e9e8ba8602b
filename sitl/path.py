"""Straight legs with a jerk- and acceleration-limited speed profile: the reference the auto
modes track (PX4 shapes its auto setpoints the same way, MPC_ACC_HOR / MPC_JERK_AUTO).

A carrot moves from start to end. Its acceleration ramps at most ``jerk`` per second toward
+accel (to reach the cruise speed), 0 (cruising) or -accel (to arrive with ``v_end``); each tick
yields position, velocity and acceleration, the controller's feed-forward. A small creep speed
guarantees arrival when the braking estimate was conservative. The cruise speed is capped so
that the vertical part of the motion respects the climb/descent limits.
"""
from __future__ import annotations

import math

from .controller import Setpoint

CREEP = 0.2      # m/s


class Leg:
    def __init__(self, start, end, speed: float, accel: float, v_up: float, v_down: float,
                 v_start: float = 0.0, v_end: float = 0.0, yaw: float | None = None, jerk: float = 4.0):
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
        self.jerk = jerk
        self.v_end = min(v_end, self.cruise)
        self.s = 0.0
        self.v = min(max(v_start, 0.0), self.cruise)
        self.a = 0.0
        self.yaw = yaw

    @property
    def done(self) -> bool:
        return self.s >= self.length - 1e-9

    def _brake_distance(self) -> float:
        """Distance to slow from v to v_end at -accel, plus the jerk ramps (conservative)."""
        dv = max(self.v * self.v - self.v_end * self.v_end, 0.0)
        return dv / (2.0 * self.accel) + self.v * (self.accel + max(self.a, 0.0)) / self.jerk

    def step(self, dt: float) -> Setpoint:
        if self.done:
            self.s, self.v, self.a = self.length, self.v_end, 0.0
        else:
            A, J = self.accel, self.jerk
            floor = max(self.v_end, CREEP) if self.length - self.s > 1e-3 else self.v_end
            if self.a < 0 and self.v - self.a * self.a / (2.0 * J) + 2.0 * self.a * dt <= floor:
                target = 0.0                  # ease off the brake so as to meet the floor speed smoothly
            elif self.length - self.s <= self._brake_distance() and self.v > self.v_end:
                target = -A
            elif self.v + max(self.a, 0.0) ** 2 / (2.0 * J) < self.cruise:
                target = A
            else:
                target = 0.0 if self.v <= self.cruise else -A
            a = self.a + max(-J * dt, min(J * dt, target - self.a))
            v = self.v + a * dt
            if v < floor and a < 0:           # discretisation: hold the floor, keep easing off
                v = floor
            v = min(v, self.cruise)
            self.s += 0.5 * (self.v + v) * dt
            self.v, self.a = v, a
            if self.s >= self.length:
                self.s, self.v, self.a = self.length, self.v_end, 0.0
        d = self.dir
        return Setpoint(p=tuple(s + c * self.s for s, c in zip(self.start, d)),
                        v=tuple(c * self.v for c in d), a=tuple(c * self.a for c in d), yaw=self.yaw)

    def hold(self) -> Setpoint:
        return Setpoint(p=self.end, v=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0), yaw=self.yaw)
