"""What the flight controller needs to know about an airframe, read from the loaded JSBSim model.

The aircraft XML declares its constants as properties (rotor/*); rotor positions come from the
external force locations. Nothing airframe-specific lives in Python.
"""
from __future__ import annotations

from dataclasses import dataclass

from .units import SLUG, SLUG_FT2, m_from_in


@dataclass(frozen=True)
class Rotor:
    x: float      # body frame (forward), m from the CG
    y: float      # body frame (right), m
    spin: float   # +1 CCW seen from above, -1 CW


@dataclass(frozen=True)
class Airframe:
    name: str
    mass: float                      # kg
    inertia: tuple[float, float, float]   # Ixx, Iyy, Izz kg m^2
    rotors: tuple[Rotor, ...]
    thrust_max: float                # N per rotor
    torque_per_thrust: float         # m (yaw torque = k * thrust)
    motor_bandwidth: float           # rad/s of the first-order motor lag
    rest_height: float               # CG height above the ground when standing on the gear, m

    @staticmethod
    def from_fdm(fdm, name: str) -> "Airframe":
        n = int(fdm["rotor/count"])
        rotors = []
        for i in range(n):
            # Structural frame (x aft, y right) -> body frame (x forward, y right), about the CG.
            xs = m_from_in(fdm[f"external_reactions/rotor{i + 1}/location-x-in"])
            ys = m_from_in(fdm[f"external_reactions/rotor{i + 1}/location-y-in"])
            rotors.append(Rotor(-xs, ys, float(fdm[f"rotor/spin[{i}]"])))
        feet = [m_from_in(fdm["contact/unit/z-position" if i == 0 else f"contact/unit[{i}]/z-position"])
                for i in range(int(fdm["gear/num-units"]))]
        mass = fdm["inertia/mass-slugs"] * SLUG
        return Airframe(
            name=name,
            mass=mass,
            inertia=tuple(fdm[f"inertia/i{a}-slugs_ft2"] * SLUG_FT2 for a in ("xx", "yy", "zz")),
            rotors=tuple(rotors),
            thrust_max=float(fdm["rotor/thrust-max-N"]),
            torque_per_thrust=float(fdm["rotor/torque-per-thrust-m"]),
            motor_bandwidth=float(fdm["rotor/bandwidth-rad_s"]),
            rest_height=-min(feet) if feet else 0.0,
        )
