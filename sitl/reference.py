"""A sampled plan (missions.Trajectory, e.g. 1 s steps) as a continuous reference.

Between samples the planner's model is a double integrator with piecewise-constant
acceleration u_k, so position, velocity and acceleration at any time follow exactly; this is
what a GCS streams as offboard setpoints (position + velocity + acceleration feed-forward).
Without u the acceleration is recovered from consecutive velocities.
"""
from __future__ import annotations

import bisect

import numpy as np

from skyspec.missions.trajectory import Trajectory

from .controller import Setpoint


class SampledReference:
    def __init__(self, traj: Trajectory):
        self.t = [float(x) for x in traj.t]
        self.p = np.asarray(traj.p, dtype=float)
        self.v = np.asarray(traj.v, dtype=float)
        if traj.u is not None:
            self.u = np.asarray(traj.u, dtype=float)
        else:
            dt = np.diff(traj.t)[:, None]
            self.u = np.diff(self.v, axis=0) / dt if len(self.t) > 1 else np.zeros((0, 3))

    @property
    def duration(self) -> float:
        return self.t[-1] - self.t[0]

    def at(self, t: float) -> Setpoint:
        """Reference at absolute plan time ``t`` (held at the ends)."""
        if t <= self.t[0] or len(self.t) == 1:
            return Setpoint(p=tuple(self.p[0]), v=tuple(self.v[0]), a=(0.0, 0.0, 0.0))
        if t >= self.t[-1]:
            return Setpoint(p=tuple(self.p[-1]), v=tuple(self.v[-1]), a=(0.0, 0.0, 0.0))
        k = bisect.bisect_right(self.t, t) - 1
        tau = t - self.t[k]
        a = self.u[k]
        p = self.p[k] + self.v[k] * tau + 0.5 * a * tau * tau
        v = self.v[k] + a * tau
        return Setpoint(p=tuple(float(c) for c in p), v=tuple(float(c) for c in v), a=tuple(float(c) for c in a))


def demo_plan(start, seconds: int = 40, v_max: float = 5.0, a_max: float = 1.0, seed: int = 0) -> Trajectory:
    """A 1 s-sampled, dynamically feasible test plan (|v| <= v_max, |a| <= a_max, horizontal,
    constant altitude): accelerations drawn smoothly at random, clipped to the envelope, and the
    last seconds brake to rest. For benchmarks and tests of tracking."""
    rng = np.random.default_rng(seed)
    p = np.array(start, dtype=float)
    v = np.zeros(3)
    ps, vs, us = [p.copy()], [v.copy()], []
    heading = rng.uniform(0, 2 * np.pi)
    for k in range(seconds):
        if k >= seconds - int(np.ceil(v_max / a_max)) - 1:
            u = -v.copy()
            n = np.linalg.norm(u)
            if n > a_max:
                u *= a_max / n
        else:
            heading += rng.normal(0, 0.5)
            u = a_max * np.array([np.cos(heading), np.sin(heading), 0.0])
            nv = v + u
            if np.linalg.norm(nv) > v_max:      # keep the speed inside the envelope
                nv *= v_max / np.linalg.norm(nv)
                u = nv - v
                if np.linalg.norm(u) > a_max:
                    u *= a_max / np.linalg.norm(u)
        p = p + v + 0.5 * u
        v = v + u
        ps.append(p.copy())
        vs.append(v.copy())
        us.append(u.copy())
    t = np.arange(seconds + 1, dtype=float)
    return Trajectory(t, np.array(ps), np.array(vs), np.array(us))


def fly_offboard(vehicle, plan: Trajectory, feed_forward: bool = True) -> np.ndarray:
    """Stream ``plan`` to an airborne vehicle as offboard setpoints, one per simulation step
    (p + v + a feed-forward, or position only), and return the horizontal error of the true
    position against the continuous reference at every step."""
    ref = SampledReference(plan)
    t0 = vehicle.time
    vehicle.set_offboard(ref.at(0.0))
    vehicle.set_mode("OFFBOARD")
    err = []
    while vehicle.time - t0 < ref.duration:
        sp = ref.at(vehicle.time - t0 + vehicle.dt)
        vehicle.set_offboard(sp if feed_forward else Setpoint(p=sp.p))
        vehicle.step()
        want = ref.at(vehicle.time - t0).p
        err.append(np.hypot(vehicle.truth.p[0] - want[0], vehicle.truth.p[1] - want[1]))
    return np.asarray(err)
