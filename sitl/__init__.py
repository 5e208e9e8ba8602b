"""JSBSim multirotor + PX4-style flight controller + MAVLink endpoint (pymavlink)."""

from .environment import Environment, Gust, MotorFailure
from .vehicle import Vehicle

__all__ = ["Vehicle", "Environment", "Gust", "MotorFailure"]
