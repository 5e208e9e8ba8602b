"""Cascaded multirotor controller: position -> velocity -> attitude -> rate -> mixer.

PX4's structure in a few lines: P position loop with velocity feed-forward, PI velocity loop
with acceleration feed-forward (integrators frozen on the ground and while saturated), thrust
vector with a tilt limit (vertical first), geometric attitude error, P rate loop, and a mixer
that keeps roll/pitch authority and gives up yaw first. Position/velocity are world ENU;
attitude and rates are PX4's NED/FRD. Plain floats: this runs at 100 Hz inside the lockstep.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyspec.missions.px4 import Setpoint  # the auto modes' setpoint, shared with the mission model

from .airframe import Airframe

G = 9.80665


@dataclass
class Gains:
    pos_xy: float = 1.0
    pos_z: float = 1.5
    vel_xy: float = 2.5
    vel_z: float = 4.0
    vel_i_xy: float = 0.6
    vel_i_z: float = 1.5
    att_rp: float = 6.0
    att_yaw: float = 2.0
    rate_rp: float = 12.0
    rate_yaw: float = 4.0
    tilt_max: float = math.radians(35.0)
    v_xy_max: float = 15.0
    v_up_max: float = 6.0
    v_down_max: float = 5.0
    rate_rp_max: float = math.radians(200.0)
    rate_yaw_max: float = math.radians(90.0)


class Controller:
    def __init__(self, airframe: Airframe, gains: Gains | None = None):
        self.af = airframe
        self.g = gains or Gains()
        r = airframe.rotors
        a = np.array([[1.0] * len(r), [-q.y for q in r], [q.x for q in r],
                      [q.spin * airframe.torque_per_thrust for q in r]])
        inv = np.linalg.pinv(a)          # rotors x (T, L, M, N)
        self._mix = [tuple(float(c) for c in row) for row in inv]
        self.vel_int = [0.0, 0.0, 0.0]
        self.yaw_hold: float | None = None

    def reset(self) -> None:
        self.vel_int = [0.0, 0.0, 0.0]
        self.yaw_hold = None

    def update(self, s, sp: Setpoint, dt: float, landed: bool) -> list[float]:
        g, af = self.g, self.af
        # ---- position -> velocity
        v_sp = list(sp.v) if sp.v is not None else [0.0, 0.0, 0.0]
        if sp.p is not None:
            v_sp[0] += g.pos_xy * (sp.p[0] - s.p[0])
            v_sp[1] += g.pos_xy * (sp.p[1] - s.p[1])
            v_sp[2] += g.pos_z * (sp.p[2] - s.p[2])
        h = math.hypot(v_sp[0], v_sp[1])
        if h > g.v_xy_max:
            v_sp[0] *= g.v_xy_max / h
            v_sp[1] *= g.v_xy_max / h
        v_sp[2] = min(max(v_sp[2], -g.v_down_max), g.v_up_max)
        # ---- velocity -> acceleration (PI + feed-forward)
        a_ff = sp.a if sp.a is not None else (0.0, 0.0, 0.0)
        e = [v_sp[i] - s.v[i] for i in range(3)]
        kv = (g.vel_xy, g.vel_xy, g.vel_z)
        a_sp = [a_ff[i] + kv[i] * e[i] + self.vel_int[i] for i in range(3)]
        # ---- thrust vector (ENU, N), tilt limit keeping the vertical component
        m = af.mass
        fx, fy, fz = m * a_sp[0], m * a_sp[1], m * (a_sp[2] + G)
        fz_min = 0.1 * m * G
        sat_z = fz < fz_min
        fz = max(fz, fz_min)
        fh, fh_max = math.hypot(fx, fy), fz * math.tan(g.tilt_max)
        sat_xy = fh > fh_max
        if sat_xy:
            fx, fy = fx * fh_max / fh, fy * fh_max / fh
        f_max = 0.95 * len(af.rotors) * af.thrust_max
        fn = math.sqrt(fx * fx + fy * fy + fz * fz)
        if fn > f_max:
            sat_z = True
            k = f_max / fn
            fx, fy, fz = fx * k, fy * k, fz * k
            fn = f_max
        if not landed:   # integrators frozen on the ground and while saturated
            ki = (g.vel_i_xy, g.vel_i_xy, g.vel_i_z)
            for i in range(3):
                if not ((i < 2 and sat_xy) or (i == 2 and sat_z and e[i] * self.vel_int[i] > 0)):
                    self.vel_int[i] += ki[i] * e[i] * dt
        # ---- desired attitude from the thrust direction (NED) and the heading
        zb = (-fy / fn, -fx / fn, fz / fn)          # body z (down) = -thrust direction, in NED
        roll, pitch, yaw = s.rpy
        if sp.yaw is not None:
            self.yaw_hold = sp.yaw
        elif self.yaw_hold is None:
            self.yaw_hold = yaw
        yd = self.yaw_hold
        xc = (math.cos(yd), math.sin(yd), 0.0)
        yb = _unit(_cross(zb, xc))
        xb = _cross(yb, zb)
        rd = ((xb[0], yb[0], zb[0]), (xb[1], yb[1], zb[1]), (xb[2], yb[2], zb[2]))
        r = _dcm(roll, pitch, yaw)
        # geometric attitude error e_R = 1/2 vee(Rd^T R - R^T Rd)
        m_ = [[sum(rd[k][i] * r[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        er = (0.5 * (m_[2][1] - m_[1][2]), 0.5 * (m_[0][2] - m_[2][0]), 0.5 * (m_[1][0] - m_[0][1]))
        rate_sp = (-g.att_rp * er[0], -g.att_rp * er[1], -g.att_yaw * er[2])
        rate_sp = (_clip(rate_sp[0], g.rate_rp_max), _clip(rate_sp[1], g.rate_rp_max),
                   _clip(rate_sp[2], g.rate_yaw_max))
        # ---- rate loop -> torques
        ix, iy, iz = af.inertia
        w = s.rates
        tl = ix * g.rate_rp * (rate_sp[0] - w[0])
        tm = iy * g.rate_rp * (rate_sp[1] - w[1])
        tn = iz * g.rate_yaw * (rate_sp[2] - w[2])
        # collective along the current body z
        thrust = max(0.0, -(fy * r[0][2] + fx * r[1][2] - fz * r[2][2]))
        return self.mix(thrust, tl, tm, tn)

    def mix(self, thrust: float, tl: float, tm: float, tn: float) -> list[float]:
        """Rotor thrusts -> normalised commands. Roll/pitch first, then collective, yaw last."""
        tmax = self.af.thrust_max
        trp = [row[1] * tl + row[2] * tm for row in self._mix]
        lo, hi = min(trp), max(trp)
        if hi - lo > tmax:
            k = tmax / (hi - lo)
            trp = [t * k for t in trp]
            lo, hi = lo * k, hi * k
        base = [min(max(row[0] * thrust, -lo), tmax - hi) + t for row, t in zip(self._mix, trp)]
        ty = [row[3] * tn for row in self._mix]
        k = 1.0
        for b, y in zip(base, ty):
            if y > 0:
                k = min(k, (tmax - b) / y)
            elif y < 0:
                k = min(k, -b / y)
        k = max(k, 0.0)
        return [min(max((b + k * y) / tmax, 0.0), 1.0) for b, y in zip(base, ty)]


def _clip(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(a):
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return (a[0] / n, a[1] / n, a[2] / n)


def _dcm(roll: float, pitch: float, yaw: float):
    """Body -> NED rotation matrix for ZYX Euler angles."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return ((cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy),
            (cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy),
            (-sp, sr * cp, cr * cp))
