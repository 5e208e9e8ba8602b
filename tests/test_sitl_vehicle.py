"""The vehicle through its Python API, lockstep in the test's thread (no MAVLink)."""
import math
import struct

import numpy as np
import pytest

from skyspec.sitl import Environment, Gust, MotorFailure, Vehicle
from skyspec.sitl.battery import Battery
from skyspec.sitl.controller import Setpoint
from skyspec.sitl.geofence import FenceCircle, FencePolygon, Geofence
from skyspec.sitl.mission import (
    DO_CHANGE_SPEED,
    NAV_DELAY,
    NAV_LAND,
    NAV_LOITER_TIME,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    Item,
    check,
)
from skyspec.sitl.params import Params
from skyspec.sitl.reference import demo_plan, fly_offboard

NAN = float("nan")


def airborne(v: Vehicle, z: float = 10.0) -> Vehicle:
    assert v.arm() is None
    assert v.takeoff(z) is None
    assert v.run_until(lambda v: v.mode == "HOLD" and not v.commander.landed, 30)
    v.run_for(3)
    return v


def mission(v: Vehicle, *items) -> list[Item]:
    out = [Item(i, cmd, params, x, y, z) for i, (cmd, params, x, y, z) in enumerate(items)]
    v.upload_mission(out)
    return out


def test_same_seed_same_flight_bit_for_bit_and_another_seed_differs():
    env = lambda: Environment(wind=(4.0, -2.0), turbulence=3, gps_noise=0.5,   # noqa: E731
                              gusts=[Gust(at=8.0, east=3.0, north=1.0)])
    def fly(seed):
        v = Vehicle(seed=seed, env=env())
        h = v.home
        mission(v, (NAV_TAKEOFF, (0, 0, 0, 0), None, None, 8.0),
                (NAV_WAYPOINT, (0, 0, 0, NAN), h[0] + 20, h[1] + 10, 8.0))
        v.arm()
        v.set_mode("MISSION")
        v.run_for(25)
        return np.array([(t, *p, *vel) for t, p, vel, _ in v.track])
    a, b, c = fly(7), fly(7), fly(8)
    assert a.shape == b.shape and np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_mission_items_speed_delay_loiter_and_land_at_a_position():
    v = Vehicle(seed=1)
    h = v.home
    mission(v, (NAV_TAKEOFF, (0, 0, 0, 0), None, None, 10.0),
            (DO_CHANGE_SPEED, (1, 2.0, -1, 0), None, None, None),
            (NAV_WAYPOINT, (0, 0.5, 0, NAN), h[0] + 30, h[1], 10.0),
            (NAV_DELAY, (4.0, -1, -1, -1), None, None, None),
            (NAV_LOITER_TIME, (3.0, 0, 0, NAN), h[0] + 30, h[1] + 10, 10.0),
            (NAV_LAND, (0, 0, 0, NAN), h[0] + 20, h[1] + 10, None))
    assert v.arm() is None and v.set_mode("MISSION") is None
    speeds, reached, times = [], [], {}
    while v.armed and v.time < 200:
        v.run_for(0.1)
        if v.commander.current == 2 and v.commander._phase == "fly":
            speeds.append(math.hypot(*v.truth.v[:2]))
        while v.commander.events:
            e = v.commander.events.popleft()
            if e[0] == "reached":
                reached.append(e[1])
                times[e[1]] = v.time
    assert reached == [0, 1, 2, 3, 4, 5]
    assert float(np.median(speeds)) == pytest.approx(2.0, abs=0.05)   # DO_CHANGE_SPEED 2 m/s
    assert max(speeds) < 2.6
    assert times[3] - times[2] == pytest.approx(4.0, abs=0.15)   # NAV_DELAY 4 s
    assert math.dist(v.truth.p[:2], (h[0] + 20, h[1] + 10)) < 0.5 and abs(v.truth.p[2]) < 0.05
    assert not v.armed and v.commander.mission_done


def test_fly_through_waypoints_keep_speed_where_stopping_ones_do_not():
    def fly(hold):
        v = Vehicle(seed=1)
        h = v.home
        mission(v, (NAV_TAKEOFF, (0, 0, 0, 0), None, None, 10.0),
                (NAV_WAYPOINT, (hold, 0, 0, NAN), h[0] + 30, h[1], 10.0),
                (NAV_WAYPOINT, (0, 0, 0, NAN), h[0] + 60, h[1], 10.0))
        v.arm()
        v.set_mode("MISSION")
        slowest = math.inf
        while not v.commander.mission_done and v.time < 120:
            v.run_for(0.1)
            if abs(v.truth.p[0] - (h[0] + 30)) < 1.0:
                slowest = min(slowest, math.hypot(*v.truth.v[:2]))
        return slowest, v.time
    through, t_through = fly(0.0)
    stop, t_stop = fly(1.0)
    assert through > 4.0 and stop < 0.5 and t_through < t_stop - 3


def test_holds_position_in_8_m_s_wind_with_a_gust():
    v = airborne(Vehicle(seed=1, env=Environment(wind=(8.0, 0.0), gusts=[Gust(at=20.0, east=0.0, north=4.0)])))
    target = v.commander._hold_sp.p
    worst = 0.0
    for _ in range(200):
        v.run_for(0.1)
        worst = max(worst, math.dist(v.truth.p, target))
    assert worst < 1.5
    assert math.dist(v.truth.p, target) < 0.3
    assert math.degrees(v.truth.rpy[1]) > 1.0 or abs(math.degrees(v.truth.rpy[0])) > 1.0   # leans into the wind


def test_survives_a_motor_losing_a_quarter_of_its_thrust():
    v = airborne(Vehicle(seed=1, env=Environment(motor_failures=[MotorFailure(at=15.0, rotor=0, efficiency=0.75)])))
    target = v.commander._hold_sp.p
    v.run_for(20)
    assert math.dist(v.truth.p, target) < 0.5
    assert v.throttle[0] > 1.2 * max(v.throttle[1:])      # the weak rotor is commanded harder


def test_gps_dropout_beyond_the_dead_reckoning_timeout_lands():
    v = airborne(Vehicle(seed=1, env=Environment(gps_noise=0.3)))
    v.env.gps_dropouts.append((v.time, v.time + 60.0))
    v.run_for(4)
    assert v.mode == "HOLD"
    v.run_for(2)
    assert v.mode == "LAND"
    assert v.run_until(lambda v: not v.armed, 40)


def test_offboard_loss_holds_and_offboard_needs_a_setpoint():
    v = airborne(Vehicle(seed=1))
    assert v.set_mode("OFFBOARD") is not None            # no setpoint yet
    p = v.truth.p
    v.set_offboard(Setpoint(p=(p[0] + 5, p[1], p[2])))
    assert v.set_mode("OFFBOARD") is None
    v.run_for(0.5)
    assert v.mode == "OFFBOARD"
    v.run_for(1.0)                                       # COM_OF_LOSS_T = 1 s without a new setpoint
    assert v.mode == "HOLD"


def test_integrators_stay_frozen_on_the_ground():
    v = Vehicle(seed=1, env=Environment(wind=(5.0, 0.0)))
    v.arm()
    v.set_offboard(Setpoint(p=(v.home[0] + 3, v.home[1], 0.0)))   # a position on the ground
    v.set_mode("OFFBOARD")
    v.run_for(3)
    assert v.controller.vel_int == [0.0, 0.0, 0.0] and v.commander.landed


def test_battery_drains_with_thrust_and_triggers_return():
    b = Battery()
    b.drain([15.0] * 4, 60.0)
    hover_wh = b.capacity_wh - b.energy_wh
    b2 = Battery()
    b2.drain([25.0] * 4, 60.0)
    assert 8.0 < hover_wh < 12.0                          # ~600 W hover for a minute
    assert b2.capacity_wh - b2.energy_wh > 1.9 * hover_wh
    v = airborne(Vehicle(seed=1), z=6.0)
    v.battery.energy_wh = v.battery.capacity_wh * 0.0705
    v.run_for(5)
    assert v.mode == "RTL"


def test_geofence_geometry():
    square = FencePolygon(((0, 0), (10, 0), (10, 10), (0, 10)), inclusion=True)
    f = Geofence([square], [FenceCircle((5, 5), 2.0, inclusion=False)])
    assert not f.breached(1, 1) and f.breached(5, 6) and f.breached(11, 5) and f.breached(-0.1, 5)
    assert Geofence().empty and not Geofence().breached(1e6, 1e6)


def test_params_are_checked_and_ints_encoded_bytewise():
    p = Params()
    assert not p.set("MPC_XY_CRUISE", 100.0) and p["MPC_XY_CRUISE"] == 5.0
    assert not p.set("GF_ACTION", 2.5) and not p.set("NOPE", 1.0) and not p.set("MIS_TAKEOFF_ALT", NAN)
    assert p.set("GF_ACTION", 5)
    raw = p.encode("GF_ACTION")
    assert struct.unpack("<i", struct.pack("<f", raw))[0] == 5
    assert p.decode("GF_ACTION", raw, 6) == 5.0


def test_mission_item_checks_name_the_bad_parameter():
    assert check(Item(0, 31000)) == "unsupported command"
    assert check(Item(0, NAV_WAYPOINT, (0, -1, 0, 0), 1.0, 1.0, 5.0)) == "param2"
    assert check(Item(0, NAV_WAYPOINT, (0, 0, 0, 0), None, None, 5.0)) == "x"
    assert check(Item(0, NAV_DELAY, (-1, 10, 30, 0))) == "param1"
    assert check(Item(0, DO_CHANGE_SPEED, (1, 99, -1, 0))) == "param2"
    assert check(Item(0, NAV_TAKEOFF, (0, 0, 0, 0), None, None, None)) == "z"
    assert check(Item(0, NAV_WAYPOINT, (0, 0, 0, NAN), 1.0, 1.0, 5.0)) is None


def test_mixer_gives_up_yaw_before_roll_and_pitch():
    v = Vehicle(seed=1)
    c = v.controller
    hover = v.airframe.mass * 9.80665
    u = c.mix(hover, 2.0, 0.0, 0.0)
    u_yaw = c.mix(hover, 2.0, 0.0, 50.0)                  # an impossible yaw demand on top
    t = [x * v.airframe.thrust_max for x in u_yaw]
    roll = sum(-r.y * ti for r, ti in zip(v.airframe.rotors, t))
    assert roll == pytest.approx(2.0, rel=0.02)            # roll torque kept
    assert all(0.0 <= x <= 1.0 for x in u_yaw) and u != u_yaw


def test_tracks_a_sampled_plan_with_feed_forward():
    v = airborne(Vehicle(seed=1), z=10.0)
    plan = demo_plan((v.truth.p[0], v.truth.p[1], 10.0), seconds=30, seed=5)
    assert np.linalg.norm(plan.v, axis=1).max() <= 5.0 + 1e-9 and np.linalg.norm(plan.u, axis=1).max() <= 1.0 + 1e-9
    err = fly_offboard(v, plan)
    assert math.sqrt(np.mean(np.square(err))) < 0.3


def test_pre_arm_checks_refuse_with_a_reason():
    v = Vehicle(seed=1, env=Environment(gps_dropouts=[(0.0, 2.0)]))
    v.run_for(0.5)
    assert v.arm() == "no position fix"
    v.run_for(2.0)
    v.commander.fence = Geofence([FencePolygon(((100, 100), (120, 100), (120, 120), (100, 120)), True)])
    assert v.arm() == "outside the geofence"
    v.commander.fence = Geofence()
    v.battery.energy_wh = 0.1 * v.battery.capacity_wh
    assert v.arm() == "battery low"
    v.battery.energy_wh = v.battery.capacity_wh
    assert v.arm() is None and v.armed


def test_the_flown_truth_comes_back_as_a_missions_trajectory():
    from skyspec.missions.robustness import robustness
    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_world
    world = load_world("missions/examples/sar3.world.yaml")
    v = Vehicle(world, seed=1)
    airborne(v, z=world.planar_altitude)
    t0 = v.time
    v.run_for(5)
    tr = v.trajectory(t0, t0 + 5)
    assert tr.t[0] == pytest.approx(0.0, abs=0.011) and tr.t[-1] == pytest.approx(5.0, abs=0.011)
    assert np.allclose(tr.p[-1], v.truth.p, atol=0.01)
    obstacle = world.of_kind("no_fly")[0].name
    rho = robustness(bind(f"G[0:4](~({obstacle}))", world), tr.sample(np.arange(0.0, 5.0, 1.0)))
    assert rho > 0           # hovering at home stays clear of the obstacle
    with pytest.raises(ValueError):
        v.trajectory(1e6)


def test_rtl_goes_to_the_closest_rally_point_and_lands_there():
    v = airborne(Vehicle(seed=1), z=8.0)
    h = v.home
    v.commander.rally = [(h[0] + 25.0, h[1], 0.0), (h[0] - 80.0, h[1], 0.0)]
    v.commander.reposition(v.state, (h[0] + 20.0, h[1] + 5.0, 8.0))
    v.run_for(12)
    assert v.set_mode("RTL") is None
    assert v.run_until(lambda v: not v.armed, 90)
    assert math.dist(v.truth.p[:2], (h[0] + 25.0, h[1])) < 0.5
    assert max(p[2] for _, p, _, m in v.track if m == "RTL") == pytest.approx(v.params["RTL_RETURN_ALT"], abs=0.5)


def test_an_injected_link_drop_without_a_mavlink_peer_is_a_data_link_loss():
    # lockstep (no endpoint): the station falls silent at the drop's start, on simulated time
    v = airborne(Vehicle(seed=1))
    v.env.link_drops.append((v.time, v.time + 30.0))
    v.run_for(v.params["COM_DL_LOSS_T"] - 0.5)
    assert v.mode == "HOLD"
    v.run_for(1.0)
    assert v.mode == "RTL"                          # NAV_DLL_ACT 2: return
