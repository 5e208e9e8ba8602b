"""Straight legs with a jerk- and acceleration-limited speed profile: the reference the auto
modes track. The model lives in missions.px4 so that missions.compile predicts with the very
code the vehicle flies."""
from skyspec.missions.px4 import CREEP, Leg  # noqa: F401
