"""The JSBSim airframe and the cascaded controller, without the MAVLink layer."""
import math

import pytest

from skyspec.missions.world import load_world
from skyspec.sitl.controller import Controller, Setpoint
from skyspec.sitl.physics import Physics

WORLD = "missions/examples/sar3.world.yaml"


@pytest.fixture
def craft():
    w = load_world(WORLD)
    ph = Physics(w.frame, w.start.p)
    return ph, Controller(ph.airframe)


def fly(ph, c, sp, seconds):
    for _ in range(int(round(seconds / ph.dt))):
        ph.step(c.update(ph.state(), sp, ph.dt, landed=False))
    return ph.state()


def test_airframe_is_read_from_the_aircraft_file(craft):
    ph, _ = craft
    af = ph.airframe
    assert af.mass == pytest.approx(6.3, rel=1e-6)
    assert af.inertia[0] == pytest.approx(0.20, rel=1e-3) and af.inertia[2] == pytest.approx(0.36, rel=1e-3)
    assert len(af.rotors) == 4 and sorted(r.spin for r in af.rotors) == [-1, -1, 1, 1]
    assert all(math.hypot(r.x, r.y) == pytest.approx(0.4474, abs=1e-3) for r in af.rotors)


def test_rests_on_its_gear_with_motors_off(craft):
    ph, _ = craft
    for _ in range(300):
        ph.step([0.0] * 4)
    s = ph.state()
    assert s.on_ground and abs(s.p[2]) < 0.02      # z is the gear's contact point
    assert max(abs(x) for x in s.v) < 0.01


def test_hovers_and_flies_to_a_waypoint(craft):
    ph, c = craft
    x0, y0, _ = ph.state().p
    s = fly(ph, c, Setpoint(p=(x0, y0, 10.0)), 15.0)
    assert abs(s.p[2] - 10.0) < 0.05 and math.hypot(s.p[0] - x0, s.p[1] - y0) < 0.05
    hover = sum(s.thrust)
    assert hover == pytest.approx(ph.airframe.mass * 9.80665, rel=0.02)   # thrust carries the weight
    s = fly(ph, c, Setpoint(p=(x0 + 20.0, y0 - 10.0, 12.0), yaw=math.radians(90)), 15.0)
    assert math.dist(s.p, (x0 + 20.0, y0 - 10.0, 12.0)) < 0.1
    assert abs(math.remainder(s.rpy[2] - math.radians(90), 2 * math.pi)) < math.radians(1)


def test_motor_lag_limits_thrust_rise(craft):
    ph, _ = craft
    ph.step([1.0] * 4)
    first = ph.state().thrust[0]
    for _ in range(99):
        ph.step([1.0] * 4)
    full = ph.state().thrust[0]
    # first-order lag: one 10 ms step reaches a small fraction of the final value, then the limit
    assert 0.05 * full < first < 0.3 * full
    assert full == pytest.approx(ph.airframe.thrust_max, rel=0.01)


def test_a_second_airframe_is_a_second_file():
    w = load_world(WORLD)
    heavy = Physics(w.frame, w.start.p, aircraft="m300_mtow")
    assert heavy.airframe.mass == pytest.approx(9.0, rel=1e-6)
    assert heavy.airframe.inertia[0] == pytest.approx(0.26, rel=1e-3)
    c = Controller(heavy.airframe)
    x0, y0, _ = heavy.state().p
    s = fly(heavy, c, Setpoint(p=(x0 + 10.0, y0, 8.0)), 20.0)
    assert math.dist(s.p, (x0 + 10.0, y0, 8.0)) < 0.1
    assert sum(s.thrust) == pytest.approx(9.0 * 9.80665, rel=0.02)


def test_unknown_aircraft_is_refused():
    w = load_world(WORLD)
    with pytest.raises(FileNotFoundError):
        Physics(w.frame, w.start.p, aircraft="no_such_airframe")
