"""Battery that drains with rotor power (momentum theory: P ~ T^1.5), two TB60-class packs."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Battery:
    capacity_wh: float = 548.0          # 2 x 274 Wh
    v_full: float = 52.8                # 12S, per cell 4.4 V
    v_empty: float = 42.0               # 3.5 V per cell
    k_power: float = 2.47               # W per N^1.5 and rotor: ~600 W hover at 6.3 kg
    idle_w: float = 25.0                # avionics
    energy_wh: float = 548.0

    @property
    def remaining(self) -> float:
        return max(self.energy_wh / self.capacity_wh, 0.0)

    @property
    def voltage(self) -> float:
        return self.v_empty + (self.v_full - self.v_empty) * self.remaining

    def drain(self, thrusts, dt: float) -> float:
        """Take ``dt`` seconds of power for these rotor thrusts (N); returns the current (A)."""
        p = self.idle_w + sum(self.k_power * max(t, 0.0) ** 1.5 for t in thrusts)
        self.energy_wh = max(self.energy_wh - p * dt / 3600.0, 0.0)
        return p / self.voltage
