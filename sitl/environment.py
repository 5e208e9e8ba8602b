"""What the world does to the vehicle, injectable from tests: wind, turbulence and gusts through
JSBSim's atmosphere, GPS noise and dropouts, a motor losing thrust, the data link dropping.
Times are simulation seconds."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Gust:
    at: float                 # s
    east: float               # m/s, peak
    north: float
    rise: float = 1.0         # s
    steady: float = 2.0
    fall: float = 1.0


@dataclass(frozen=True)
class MotorFailure:
    at: float
    rotor: int                # 0-based, PX4 order
    efficiency: float         # remaining fraction of thrust


@dataclass
class Environment:
    wind: tuple[float, float] = (0.0, 0.0)       # mean wind toward (east, north), m/s
    turbulence: int = 0                          # MIL-F-8785C severity 0 (off) .. 7
    gusts: list[Gust] = field(default_factory=list)
    gps_noise: float = 0.0                       # 1-sigma horizontal position error, m (Gauss-Markov)
    gps_dropouts: list[tuple[float, float]] = field(default_factory=list)   # [start, end) s
    motor_failures: list[MotorFailure] = field(default_factory=list)
    link_drops: list[tuple[float, float]] = field(default_factory=list)     # MAVLink lost both ways

    def gps_available(self, t: float) -> bool:
        return not any(a <= t < b for a, b in self.gps_dropouts)

    def link_up(self, t: float) -> bool:
        return not any(a <= t < b for a, b in self.link_drops)

    def link_down_for(self, t: float) -> float:
        """Seconds the link has been down at ``t`` (0 while it is up)."""
        return max((t - a for a, b in self.link_drops if a <= t < b), default=0.0)
