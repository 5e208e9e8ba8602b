"""Legs: the reference auto modes fly. Limits hold and the carrot arrives."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from skyspec.missions.px4 import Leg


def run(leg, dt=0.01, limit=200000):
    out = []
    for _ in range(limit):
        out.append(leg.step(dt))
        if leg.done:
            out.append(leg.step(dt))
            break
    return out


@settings(max_examples=40, deadline=None)
@given(length=st.floats(0.5, 200), speed=st.floats(0.5, 15), accel=st.floats(0.5, 4),
       climb=st.floats(-20, 20), v_end=st.floats(0, 5))
def test_limits_hold_and_the_end_is_reached(length, speed, accel, climb, v_end):
    leg = Leg((0, 0, 10), (length, 0, 10 + climb), speed, accel, v_up=3.0, v_down=1.5, v_end=v_end)
    sps = run(leg)
    assert leg.done and sps[-1].p == pytest.approx(leg.end, abs=1e-9)
    dt = 0.01
    for i, (a, b) in enumerate(zip(sps, sps[1:])):
        sa = math.sqrt(sum(c * c for c in a.v))
        assert sa <= leg.cruise + 1e-9
        assert a.v[2] <= 3.0 + 1e-9 and a.v[2] >= -1.5 - 1e-9
        acc = math.sqrt(sum(c * c for c in b.a))
        assert acc <= accel + 1e-9
        jerk = math.sqrt(sum((y - x) ** 2 for x, y in zip(a.a, b.a))) / dt
        if i < len(sps) - 3:                  # the arrival itself snaps to (end, v_end, 0)
            assert jerk <= leg.jerk + 1e-6


def test_stops_at_the_end_when_asked():
    leg = Leg((0, 0, 0), (50, 0, 0), 5.0, 2.0, 3.0, 1.5)
    sps = run(leg)
    t = len(sps) * 0.01
    assert sps[-1].v == (0.0, 0.0, 0.0)
    assert 50 / 5.0 + 5.0 / 2.0 - 0.5 < t < 50 / 5.0 + 5.0 / 2.0 + 3.0     # cruise + ramps, no long creep
