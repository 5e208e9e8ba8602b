"""The position the autopilot believes: truth plus GPS error, dead reckoning during dropouts.

GPS error is a first-order Gauss-Markov process (correlation time 10 s) with the requested
1-sigma, drawn from the vehicle's seeded generator so that runs repeat bit for bit.
"""
from __future__ import annotations

import math

import numpy as np


class Estimator:
    TAU = 10.0

    def __init__(self, sigma: float, rng: np.random.Generator):
        self.sigma = sigma
        self.rng = rng
        self.err = [0.0, 0.0, 0.0]
        self.p = None
        self.gps_ok = True
        self.lost_for = 0.0

    def update(self, s, dt: float, gps: bool):
        if self.sigma > 0:
            k = math.exp(-dt / self.TAU)
            q = self.sigma * math.sqrt(1.0 - k * k)
            n = self.rng.standard_normal(3)
            self.err = [k * self.err[0] + q * n[0], k * self.err[1] + q * n[1], k * self.err[2] + 0.5 * q * n[2]]
        if gps or self.p is None:
            self.p = tuple(s.p[i] + self.err[i] for i in range(3))
            self.lost_for = 0.0
        else:       # inertial dead reckoning on the true velocity: the estimate stops being corrected
            self.p = tuple(self.p[i] + s.v[i] * dt for i in range(3))
            self.lost_for += dt
        self.gps_ok = gps
        return self.p
