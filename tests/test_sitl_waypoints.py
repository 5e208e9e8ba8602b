"""PX4 waypoint following: the parameters over MAVLink, and a compiled mission flown through
MAVSDK MissionRaw in the JSBSim SITL arriving when missions.compile predicted (the physics and
the controller are the independent answer to the model of missions.px4)."""
import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mav

from skyspec.gcs.verify import Disturbance, evaluate_flight, fly
from skyspec.gcs.waypoint_bench import arrival_errors
from skyspec.missions.compile import compile_plan
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Plan
from skyspec.missions.world import load_mission
from skyspec.planner import plan
from skyspec.sitl import Vehicle

from locations import EXAMPLES
from mavlink_peer import Peer

pytestmark = pytest.mark.sitl

PX4_NAMES = ("MPC_XY_CRUISE", "MPC_XY_VEL_MAX", "MPC_ACC_HOR", "MPC_JERK_AUTO", "MPC_XY_TRAJ_P", "NAV_ACC_RAD",
             "NAV_MC_ALT_RAD", "MPC_TKO_SPEED", "MPC_LAND_SPEED", "MPC_Z_V_AUTO_UP", "MPC_Z_V_AUTO_DN",
             "MIS_TAKEOFF_ALT")


def test_waypoint_parameters_are_listed_and_set_over_mavlink():
    peer = Peer()
    v = Vehicle(listen=f"udpout:127.0.0.1:{peer.port}", speed=10.0, seed=3).start()
    try:
        peer.recv("HEARTBEAT")
        peer.mav.param_request_list_send(1, 1)
        seen = {}
        while set(PX4_NAMES) - set(seen):
            m = peer.recv("PARAM_VALUE")
            seen[m.param_id] = m.param_value
        assert seen["MPC_JERK_AUTO"] == pytest.approx(4.0) and seen["MPC_XY_TRAJ_P"] == pytest.approx(0.5)
        peer.mav.param_set_send(1, 1, b"MPC_JERK_AUTO", 8.0, mav.MAV_PARAM_TYPE_REAL32)
        echo = peer.recv("PARAM_VALUE", where=lambda m: m.param_id == "MPC_JERK_AUTO")
        assert echo.param_value == pytest.approx(8.0) and v.params["MPC_JERK_AUTO"] == 8.0
        peer.mav.param_set_send(1, 1, b"MPC_XY_TRAJ_P", 3.0, mav.MAV_PARAM_TYPE_REAL32)    # out of [0.1, 1]
        assert peer.recv("PARAM_ERROR").error == mav.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
        assert v.params["MPC_XY_TRAJ_P"] == 0.5
    finally:
        v.stop()
        peer.sock.close()
    assert v.error is None


@pytest.mark.slow
def test_a_compiled_mission_arrives_when_predicted_and_passes():
    m = load_mission(EXAMPLES / "task1.mission.yaml")
    spec = bind(m.stl, m.world)
    p = plan(m.world, spec)
    assert isinstance(p, Plan)
    c = compile_plan(p, spec)
    assert c.robustness >= 0 and min(s for _, s in c.margins) >= c.min_margin_s
    # 5x real time: telemetry every ~0.1 s of vehicle time, fine enough to time the arrivals
    flight = fly(spec.world, c, float(c.mission.items[0].alt), Disturbance(), speed=5.0)
    _, report, err = evaluate_flight(spec, flight)
    assert err is None and report.satisfied, report.robustness if report else err
    assert {mode for _, mode in flight.modes} == {"MISSION"}       # a waypoint mission, nothing else
    errs = arrival_errors(c, spec.world, flight)
    assert len(errs) >= 5 and not np.isnan(errs).any()
    assert np.abs(errs).max() <= 0.3, errs


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sar3", "random_3t_4z seed 9"])
def test_slow_ends_and_sharp_turns_arrive_when_predicted(name):
    # The two plans whose waypoints once missed the prediction (0.34 s, 0.62 s): each ends creeping
    # at 0.2-0.3 m/s, where the vehicle's ~0.1 m braking error was seconds, and seed 9 turns 130
    # degrees into its crawl. Flown in lockstep (bit for bit repeatable) by the JSBSim vehicle.
    from skyspec.gcs.regress import lockstep
    from skyspec.gcs.waypoint_bench import instances
    from skyspec.sitl.environment import Environment
    [(_, spec, p)] = instances(10, f"^{name}$")
    c = compile_plan(p, spec)
    flight = lockstep.fly(spec, c, Environment(), seed=0)
    _, report, err = evaluate_flight(spec, flight)
    assert err is None and report.satisfied
    errs = arrival_errors(c, spec.world, flight)
    assert len(errs) >= 10 and not np.isnan(errs).any()
    assert np.abs(errs).max() <= 0.3, errs
