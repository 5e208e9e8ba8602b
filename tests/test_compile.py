"""Plan -> waypoint mission, offboard stream and geofence (missions.compile)."""
import dataclasses

import numpy as np
import pytest

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import CompileOptions, compile_plan, geofence, home_of, offboard_stream, predict, to_local
from skyspec.missions.robustness import robustness
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import load_mission

from locations import EXAMPLES
from sample_plans import as_plan, polyline, sar


def test_reduced_mission_keeps_the_stl_and_the_timing():
    spec, plan = sar()
    assert plan.robustness > 0
    c = compile_plan(plan, spec)
    assert c.robustness >= c.required >= 0.8 * plan.robustness - 1e-9
    assert robustness(spec, c.predicted) == pytest.approx(c.robustness)
    assert c.deviation <= 1.0
    waypoints = [it for it in c.mission.items if it.command == mi.Cmd.NAV_WAYPOINT]
    assert len(waypoints) < len(plan.trajectory) / 3, "reduction kept too many points"
    # Each waypoint is the plan's sample at the plan time it carries.
    for it in waypoints:
        k = int(round(it.t))
        q = to_local(spec.world, c.mission.home, it.lat, it.lon, it.alt)
        assert np.linalg.norm(q - plan.trajectory.p[k]) < 1e-3
    # On the PX4 model the re-timed legs keep each arrival near its plan time: this plan starts
    # at 4 m/s from rest and turns on the spot, which PX4's jerk limit cannot (1.75 s behind at
    # the first waypoint, measured), and catches up after.
    late = [pred - t for _, t, pred in c.arrivals]
    assert len(late) == len(waypoints) and max(late) < 2.0 and abs(late[-2]) < 0.5
    cmds = [it.command for it in c.mission.items]
    assert cmds[0] == mi.Cmd.NAV_TAKEOFF and cmds[-1] == mi.Cmd.NAV_LAND
    assert mi.Cmd.DO_CHANGE_SPEED in cmds


def test_robustness_check_adds_the_corner_a_loose_tolerance_would_cut():
    # Around the obstacle of Task 3 with a 1 m clearance: without the check, the
    # straight line from start to goal crosses the obstacle.
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind("G[0,60](~R_o) & F[0,60](R_g)", m.world)
    z = m.world.planar_altitude
    traj = polyline([(5, 50, z), (34, 76, z), (66, 76, z), (90, 50, z)], 2.0, 60)
    plan = as_plan(spec, traj)
    assert plan.robustness > 0
    endpoints = compile_plan(plan, spec, CompileOptions(tolerance=1e3, keep_margin=-1e9))
    assert robustness(spec, endpoints.predicted) < 0, "the test needs a plan whose chord cuts the obstacle"
    c = compile_plan(plan, spec, CompileOptions(tolerance=1e3))
    assert c.robustness >= c.required > 0
    assert len(c.keyframes) > 2


def test_a_wait_in_the_plan_becomes_a_delay():
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind("F[0,40](G[0,10](R_g))", m.world)
    z = m.world.planar_altitude
    traj = polyline([(5, 50, z), (30, 80, z), (70, 80, z), (90, 50, z)], 5.0, 50, waits={3: 12})
    plan = as_plan(spec, traj)
    c = compile_plan(plan, spec)
    delays = [it for it in c.mission.items if it.command == mi.Cmd.NAV_DELAY]
    assert delays and sum(d.params[0] for d in delays) >= 10
    assert c.robustness >= c.required > 0


def test_predict_follows_commanded_speeds_and_holds():
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    w = m.world
    home = home_of(w)
    from skyspec.missions.compile import to_global
    a = to_global(w, home, (5, 50, 10))
    b = to_global(w, home, (25, 50, 10))
    mission = mi.WaypointMission((mi.takeoff(*a), mi.change_speed(4.0), mi.waypoint(*b, hold=3.0),
                                  mi.change_speed(2.0), mi.waypoint(*a)), home)
    tr = predict(mission, w, np.arange(0, 30.0, 0.05))
    from skyspec.missions.compile import arrivals
    (i1, _, t1), (i2, _, t2) = [(i, a, b) for i, a, b in arrivals(mission.with_items(
        [dataclasses.replace(it, t=0.0) for it in mission.items]), w)]
    # 20 m from rest to rest at 4 m/s, MPC_ACC_HOR 2, MPC_JERK_AUTO 4: a jerk-limited trapezoid
    # of L/v + v/A + A/J = 7.5 s, after the last half metre of the climb
    at = lambda t: tr.p[int(round(t / 0.05))]  # noqa: E731
    assert 7.0 < t1 < 9.0
    assert at(t1) == pytest.approx([25, 50, 10], abs=0.05)
    assert at(t1 + 2.9) == pytest.approx([25, 50, 10], abs=0.05)       # holding 3 s
    assert np.linalg.norm(tr.v[int(round((t1 + 3.0 + 6.0) / 0.05))]) == pytest.approx(2.0, abs=0.01)  # back at 2 m/s
    assert t2 - t1 == pytest.approx(3.0 + 20 / 2.0 + 2.0 / 2.0 + 2.0 / 4.0, abs=0.6)


def test_the_px4_leg_is_a_jerk_limited_trapezoid():
    from skyspec.missions import px4
    for length, v, a, j in ((20.0, 4.0, 2.0, 4.0), (60.0, 5.0, 3.0, 8.0), (100.0, 12.0, 2.0, 4.0)):
        leg, t = px4.Leg((0, 0, 10), (length, 0, 10), v, a, 3.0, 1.5, jerk=j), 0.0
        while not leg.done:
            sp = leg.step(0.01)
            t += 0.01
            assert abs(sp.a[0]) <= a + 1e-9 and sp.v[0] <= v + 1e-9
        # the time-optimal S-curve's time; the carrot reaches the end at ~0.3 m/s and stops there
        assert t == pytest.approx(length / v + v / a + a / j, rel=0.05)


def test_px4_speed_at_a_waypoint():
    from skyspec.missions import px4
    lim = px4.Limits(cruise=5.0, accel=2.0, jerk=4.0, traj_p=0.5)
    # straight on: the cruise speed; a 90 degree turn through radius R: sqrt(MPC_XY_TRAJ_P A R tan 45)
    assert px4.speed_at_waypoint((0, 0), (50, 0), (100, 0), 5.0, lim, 2.0) == pytest.approx(5.0)
    assert px4.speed_at_waypoint((0, 0), (50, 0), (50, 50), 5.0, lim, 2.0) == pytest.approx(np.sqrt(0.5 * 2 * 2))
    # a short next leg: no faster than PX4 can stop at its end (it looks one waypoint ahead)
    b = 4 * 2 * 2 / 4
    assert px4.speed_at_waypoint((0, 0), (50, 0), (53, 0), 5.0, lim, 1.0) == pytest.approx(
        0.5 * (-b + np.sqrt(b * b + 4 * 2 * 2 * 3)))
    assert px4.speed_at_waypoint((0, 0), (50, 0), None, 5.0, lim, 2.0) == 0.0


def test_offboard_stream_is_the_plan_in_ned_about_home():
    spec, plan = sar()
    s = offboard_stream(plan, spec.world, rate_hz=4.0)
    assert s.rate_hz == pytest.approx(4.0)
    tr = plan.trajectory
    sx, sy, _ = spec.world.start.p
    for k in (0, 13, 37, 60):
        i = int(np.argmin(abs(s.t - tr.t[k])))
        north, east, down = s.p_ned[i]
        assert (east, north, -down) == pytest.approx((tr.p[k, 0] - sx, tr.p[k, 1] - sy, tr.p[k, 2]), abs=0.01)
    p, v = s.at(1e6)
    assert np.allclose(v, 0)
    with pytest.raises(ValueError):
        offboard_stream(plan, spec.world, rate_hz=1.0)


def test_offboard_stream_uses_the_exact_double_integrator():
    spec, _ = sar()
    t = np.arange(0.0, 5.0)
    u = np.tile([1.0, 0.0, 0.0], (4, 1))
    v = np.column_stack([t, 0 * t, 0 * t])
    p = np.column_stack([5 + 0.5 * t ** 2, 5 + 0 * t, 10 + 0 * t])
    plan = as_plan(bind("F[0,4](H)", spec.world), Trajectory(t, p, v, u))
    s = offboard_stream(plan, spec.world, rate_hz=10)
    i = int(np.argmin(abs(s.t - 2.5)))
    assert s.p_ned[i, 1] == pytest.approx(0.5 * 2.5 ** 2, abs=1e-3)
    assert s.v_ned[i, 1] == pytest.approx(2.5, abs=1e-6)


def test_geofence_has_the_workspace_and_every_no_fly_zone():
    spec, plan = sar()
    w = spec.world
    fence = geofence(w, plan.trajectory)
    inc = [p for p in fence.polygons if p.inclusion]
    exc = {p.name: p for p in fence.polygons if not p.inclusion}
    assert len(inc) == 1 and set(exc) == {r.name for r in w.of_kind("no_fly", "obstacle")}
    for r in w.of_kind("no_fly"):
        lat, lon = np.array(exc[r.name].vertices).T
        back = w.frame.to_enu(lat, lon, w.origin.alt)[:, :2]
        assert np.allclose(back, np.asarray(r.shape.vertices), atol=1e-3)
    items = fence.items()
    assert all(it.params[0] == 4 for it in items)
    back = mi.Geofence.from_items(items).polygons
    assert [(p.vertices, p.inclusion) for p in back] == [(p.vertices, p.inclusion) for p in fence.polygons]


def test_geofence_leaves_out_an_obstacle_the_plan_flies_over():
    import dataclasses

    from skyspec.missions.regions import Prism, Region
    spec, plan = sar()
    w = spec.world
    low = Region("low_block", "obstacle", Prism.box(40, 50, 0, 10, 0, 5))
    w3 = dataclasses.replace(w, planar_altitude=None, regions=w.regions + (low,))
    fence = geofence(w3, plan.trajectory)
    assert "low_block" not in {p.name for p in fence.polygons}
    assert any("low_block" in n for n in fence.notes)


def test_timing_slack_is_how_late_the_mission_may_run():
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    z = m.world.planar_altitude
    traj = polyline([(5, 50, z), (34, 78, z), (66, 78, z), (90, 50, z)], 4.0, 40)
    goal = m.world.region("R_g").shape
    t_in = float(traj.t[np.argmax(goal.depth(traj.p, 2) >= 0)])
    from skyspec.missions.compile import timing_slack
    spec = bind("G[0,40](~R_o) & F[0,27](R_g)", m.world)
    assert 27 - t_in - 1.0 <= timing_slack(spec, traj) <= 27 - t_in + 0.25
    assert timing_slack(bind("F[0,40](R_g)", m.world), traj, longest=3.0) == 3.0
    # the compiled slack is the PX4 model's: this polyline leaves the start at 4 m/s at once,
    # which a jerk-limited vehicle cannot, so it runs up to a second behind the plan
    slack = compile_plan(as_plan(spec, traj), spec).slack_s
    assert timing_slack(spec, traj) - 1.5 <= slack <= timing_slack(spec, traj)


def test_three_dimensional_plan_keeps_its_altitudes():
    import dataclasses
    spec2, _ = sar()
    w3 = dataclasses.replace(spec2.world, planar_altitude=None)
    spec = bind("F[0,40](R_s3) & G[0,40](~R_nf4)", w3)
    traj = polyline([(5, 5, 10), (5, 60, 25), (20, 88, 25), (53, 88, 12)], 4.0, 40)
    plan = as_plan(spec, traj)
    c = compile_plan(plan, spec)
    assert c.robustness >= c.required > 0
    alts = [it.alt for it in c.mission.items if it.command == mi.Cmd.NAV_WAYPOINT]
    assert max(alts) == pytest.approx(25.0, abs=0.05)
    assert alts[-1] == pytest.approx(12.0, abs=0.5)           # within the hold radius of the end
    assert c.deviation <= 1.0                                   # the mission's path, altitudes included
    from skyspec.missions.feasibility import check
    assert check(c.mission) == []


def test_a_crawling_leg_flies_at_the_least_speed_and_holds_until_its_time():
    # The plan creeps the last 3 m at 0.25 m/s: a waypoint passed that slowly has no sharp time
    # (the vehicle ends a braking ~0.1 m off its setpoint), so the leg flies at min_speed and holds.
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind("G[0,22](~R_o)", m.world)
    z = m.world.planar_altitude
    ts = np.arange(0.0, 22.0 + 1e-9)
    kt, kp = [0.0, 10.0, 22.0], np.array([(5, 50, z), (30, 80, z), (33, 80, z)], float)
    p = np.stack([np.interp(ts, kt, kp[:, j]) for j in range(3)], axis=1)
    plan = as_plan(spec, Trajectory(ts, p, np.gradient(p, 1.0, axis=0)))
    c = compile_plan(plan, spec)
    speeds = [it.params[1] for it in c.mission.items if it.command == mi.Cmd.DO_CHANGE_SPEED]
    assert min(speeds) >= CompileOptions().min_speed
    held = {i: it for i, it in enumerate(c.mission.items) if it.command == mi.Cmd.NAV_WAYPOINT and it.params[0] > 0}
    assert held and max(it.params[0] for it in held.values()) > 1.0, "the crawl's waypoints hold"
    for i, t, pred in c.arrivals:
        if i in held:          # on the PX4 model: early at the waypoint, and leaves it at its plan time
            assert pred + held[i].params[0] == pytest.approx(t, abs=0.5)
    assert c.robustness >= c.required > 0
