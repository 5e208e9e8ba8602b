"""The JSBSim side of the vehicle: load an aircraft file, place it, step it, read its state in SI.

Positions cross from JSBSim's ECEF (feet) to the world's local ENU through an affine map built
once from missions.geodesy (exact WGS84; JSBSim 1.3 uses the same ellipsoid).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import jsbsim
import numpy as np

from skyspec.missions.geodesy import LocalFrame, geodetic_to_ecef

from .airframe import Airframe
from .units import FT, ft_from_m

AIRCRAFT_ROOT = Path(__file__).parent


@dataclass
class State:
    """Ground truth in the world frame: ENU position/velocity (m, m/s) of the gear's contact
    point (the CG lowered by the airframe's rest height, so z = ground when standing), attitude
    as the NED->body rotation (roll, pitch, yaw rad), body rates FRD (rad/s)."""

    t: float
    p: tuple[float, float, float]
    v: tuple[float, float, float]
    rpy: tuple[float, float, float]
    rates: tuple[float, float, float]
    on_ground: bool
    thrust: tuple[float, ...]         # actual rotor thrusts, N


class Physics:
    def __init__(self, frame: LocalFrame, start_enu, aircraft: str = "m300", dt: float = 0.01,
                 seed: int = 0, ground_alt: float = 0.0):
        jsbsim.FGJSBBase().debug_lvl = 0          # no banner on stdout (the CLI's --json owns it)
        self.fdm = jsbsim.FGFDMExec(str(AIRCRAFT_ROOT))
        self.fdm.set_debug_level(0)
        self.fdm.set_aircraft_path("aircraft")
        if not self.fdm.load_model(aircraft):
            raise FileNotFoundError(f"aircraft {aircraft!r} not found under {AIRCRAFT_ROOT / 'aircraft'}")
        self.fdm.set_dt(dt)
        self.dt = dt
        self.frame = frame
        self.ground_alt = ground_alt     # ENU z of the ground
        self.fdm["simulation/randomseed"] = seed
        self.fdm["atmosphere/randomseed"] = seed
        self.fdm.run_ic()     # mass properties are computed here; the real IC follows
        self.airframe = Airframe.from_fdm(self.fdm, aircraft)
        self.n = len(self.airframe.rotors)
        # ENU = R (ecef - o): rows of R are the images of the ENU unit vectors.
        o = geodetic_to_ecef(*frame.from_enu(np.zeros(3)))
        rows = [geodetic_to_ecef(*frame.from_enu(e)) - o for e in np.eye(3)]
        self._o = tuple(float(c) for c in o)
        self._r = tuple(tuple(float(c) for c in row) for row in rows)
        lat, lon, alt = frame.from_enu(np.array([start_enu[0], start_enu[1], ground_alt]))
        f = self.fdm
        f["ic/lat-geod-deg"] = float(lat)
        f["ic/long-gc-deg"] = float(lon)
        f["ic/terrain-elevation-ft"] = ft_from_m(float(alt))
        f["ic/h-agl-ft"] = ft_from_m(self.airframe.rest_height + 0.003)
        f["ic/psi-true-deg"] = 0.0
        f.run_ic()
        self._cmd_keys = [f"fcs/throttle-cmd-norm[{i}]" for i in range(self.n)]
        self._thrust_keys = [f"rotor/thrust-N[{i}]" for i in range(self.n)]

    # ------------------------------------------------------------------ stepping
    def step(self, throttle) -> None:
        f = self.fdm
        for k, u in zip(self._cmd_keys, throttle):
            f[k] = u
        f.run()

    def state(self) -> State:
        f = self.fdm
        ex, ey, ez = f["position/ecef-x-ft"] * FT - self._o[0], f["position/ecef-y-ft"] * FT - self._o[1], \
            f["position/ecef-z-ft"] * FT - self._o[2]
        r = self._r
        p = (r[0][0] * ex + r[0][1] * ey + r[0][2] * ez,
             r[1][0] * ex + r[1][1] * ey + r[1][2] * ez,
             r[2][0] * ex + r[2][1] * ey + r[2][2] * ez - self.airframe.rest_height)
        v = (f["velocities/v-east-fps"] * FT, f["velocities/v-north-fps"] * FT, -f["velocities/v-down-fps"] * FT)
        return State(
            t=f["simulation/sim-time-sec"], p=p, v=v,
            rpy=(f["attitude/phi-rad"], f["attitude/theta-rad"], f["attitude/psi-rad"]),
            rates=(f["velocities/p-rad_sec"], f["velocities/q-rad_sec"], f["velocities/r-rad_sec"]),
            on_ground=p[2] - self.ground_alt < 0.05,
            thrust=tuple(f[k] for k in self._thrust_keys))

    # ------------------------------------------------------------------ environment
    def set_wind(self, east: float, north: float, down: float = 0.0) -> None:
        """Mean wind, the velocity of the air (m/s, toward)."""
        self.fdm["atmosphere/wind-east-fps"] = ft_from_m(east)
        self.fdm["atmosphere/wind-north-fps"] = ft_from_m(north)
        self.fdm["atmosphere/wind-down-fps"] = ft_from_m(down)

    def set_turbulence(self, severity: int, wind_at_20ft: float) -> None:
        """JSBSim's MIL-F-8785C (Dryden) turbulence; severity 0 (off) .. 7."""
        f = self.fdm
        f["atmosphere/turb-type"] = 3 if severity > 0 else 0
        f["atmosphere/turbulence/milspec/severity"] = severity
        f["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = ft_from_m(wind_at_20ft)

    def start_gust(self, east: float, north: float, rise: float, steady: float, fall: float) -> None:
        """JSBSim's (1 - cos) gust, in the local NED frame."""
        f = self.fdm
        mag = math.hypot(east, north)
        if mag == 0:
            return
        f["atmosphere/cosine-gust/startup-duration-sec"] = rise
        f["atmosphere/cosine-gust/steady-duration-sec"] = steady
        f["atmosphere/cosine-gust/end-duration-sec"] = fall
        f["atmosphere/cosine-gust/magnitude-ft_sec"] = ft_from_m(mag)
        f["atmosphere/cosine-gust/frame"] = 3     # JSBSim's gfLocal: the direction is NED
        f["atmosphere/cosine-gust/X-velocity-ft_sec"] = north / mag   # a direction, normalised by JSBSim
        f["atmosphere/cosine-gust/Y-velocity-ft_sec"] = east / mag
        f["atmosphere/cosine-gust/Z-velocity-ft_sec"] = 0.0
        f["atmosphere/cosine-gust/start"] = 1

    def set_rotor_efficiency(self, rotor: int, efficiency: float) -> None:
        self.fdm[f"fcs/rotor-efficiency[{rotor}]"] = efficiency
