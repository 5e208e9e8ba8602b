"""Pre-flight verification in the JSBSim SITL through MAVSDK (a UDP port per flight)."""
import contextlib
import json
import time

import numpy as np
import pytest

from skyspec.gcs.link import LinkError, LinkLost, Timeouts, VehicleLink
from skyspec.gcs.verify import OFFBOARD_SITL_SPEED, Disturbance, free_udp_port, monte_carlo, start_sitl, verify
from skyspec.missions import mission_items as mi, qgc
from skyspec.missions.compile import compile_plan, offboard_stream
from skyspec.missions.spec import bind
from skyspec.missions.world import load_mission

from locations import EXAMPLES
from sample_plans import sar

pytestmark = pytest.mark.sitl


def test_sar_mission_flown_in_sitl_passes_with_its_margin():
    spec, plan = sar()
    c = compile_plan(plan, spec)
    v = verify(spec, c, plan=plan)
    run = v.runs[0]
    assert v.verdict == "PASS", v.to_dict()
    assert run.robustness > 0 and v.to_dict()["robustness"] == run.robustness
    d = v.to_dict()
    assert d["per_subformula"][0]["node_id"] == "0" and len(d["per_subformula"]) > 8
    # The flown trajectory is on the plan's grid, close to the plan, and on the vehicle clock.
    assert len(run.flown) == spec.horizon + 1
    err = np.linalg.norm(run.flown.p - plan.trajectory.p, axis=1)
    assert err[0] < 1.0 and err[-1] < 1.0
    # A hand-made plan jumps to speed at once, so the vehicle runs a little behind it in time,
    # but on the planned path in space.
    dense = plan.trajectory.sample(np.linspace(0, 60, 6001)).p
    off_path = [np.min(np.linalg.norm(dense - q, axis=1)) for q in run.flown.p]
    assert max(off_path) < 2.0
    f = run.flight
    assert np.all(np.diff(f.t) > 0) and f.t_start is not None
    assert {"Armed", "Mode MISSION"} <= {text for _, _, text in f.status}


def test_a_late_waypoint_mission_is_diagnosed_as_timing_and_offboard_holds_the_clock():
    from skyspec import planner
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    spec = bind("G[0,40](~R_o) & F[0,23](R_g)", m.world)       # 23 s: the least feasible deadline
    plan = planner.plan(m.world, spec, planner.PlanOptions(time_limit=30))
    c = compile_plan(plan, spec)
    assert c.deviation <= 1.0, "the mission's own path follows the plan: only the vehicle's timing fails"
    # the PX4 model foresees it: too little time on the deadline (the station would ask for a
    # time-robust plan before flying; here the mission is flown as it is)
    assert c.robustness < 0 and c.short_margin is not None
    v = verify(spec, c, plan=plan)
    # (re-timed, the mission keeps the plan's clock on average: the lag is a few tenths either way)
    assert v.verdict == "FAIL" and v.diagnosis.cause == "timing" and abs(v.diagnosis.lag_s) < 1.0
    assert "offboard" in v.suggestion
    failing = [n for n in v.worst.report.nodes if n.robustness < 0]
    assert any(n.text.startswith("F[0:23]") for n in failing)
    said = []
    v2 = verify(spec, stream=offboard_stream(plan, m.world), plan=plan, on_event=said.append)
    assert v2.verdict == "PASS" and v2.mode == "offboard", v2.to_dict()
    # the stream is timed on the station's clock, so it flies slower than a waypoint mission
    assert any("flies at 5x" in e for e in said)
    run = v2.runs[0]
    assert (run.flight.t[-1] - run.flight.t[0]) / run.wall_s <= OFFBOARD_SITL_SPEED


def test_monte_carlo_with_wind_reports_worst_margin_and_pass_fraction():
    spec, plan = sar()
    c = compile_plan(plan, spec)
    runs = monte_carlo(2, wind_speed=5.0, seed=3)
    assert runs[0].wind != runs[1].wind and abs(np.hypot(*runs[0].wind) - 5.0) <= 1.0
    v = verify(spec, c, disturbances=runs, plan=plan)
    d = v.to_dict()
    assert d["runs"] == 2 and d["pass_fraction"] == sum(r.passed for r in v.runs) / 2
    assert d["worst_margin"] == min(r.robustness for r in v.runs)
    assert {tuple(r["disturbance"]["wind"]) for r in d["run_results"]} == {tuple(r.wind) for r in runs}


@contextlib.contextmanager
def sitl_link(world, timeouts=Timeouts()):
    """A SITL vehicle on its own port and a link to it, both closed afterwards."""
    port = free_udp_port()
    vehicle = start_sitl(world, port, Disturbance(), speed=20.0)
    try:
        with VehicleLink(f"udpin://127.0.0.1:{port}", timeouts) as link:
            yield vehicle, link
    finally:
        vehicle.stop()


def test_upload_download_and_fence_through_the_link():
    spec, plan = sar()
    c = compile_plan(plan, spec)
    with sitl_link(spec.world) as (_, link):
        home = link.wait_healthy()
        assert abs(home.lat - c.mission.home.lat) < 1e-6 and abs(home.lon - c.mission.home.lon) < 1e-6
        link.upload(c.mission)
        back = link.download()
        assert [it.command for it in back] == [it.command for it in c.mission.items]
        assert all(abs(a.lat - b.lat) < 1e-7 and abs(a.alt - b.alt) < 1e-3 for a, b in zip(back, c.mission.items))
        # MAVSDK's own QGroundControl importer reads what we write, fence included.
        data = link.mission_raw.import_qgroundcontrol_mission_from_string(json.dumps(qgc.to_plan(c.mission)))
        assert [m.command for m in data.mission_items] == [it.command for it in c.mission.items]
        assert len(data.geofence_items) == len(c.mission.geofence.items())


def test_a_lost_link_is_reported_not_a_hang():
    spec, plan = sar()
    c = compile_plan(plan, spec)
    with sitl_link(spec.world, Timeouts(silence=1.5, step=3.0, retries=1)) as (vehicle, link):
        link.wait_healthy()
        link.upload(c.mission)
        link.arm()
        link.start_mission()
        vehicle.set_link(False)
        t0 = time.monotonic()
        with pytest.raises(LinkLost, match="link lost during the mission"):
            link.wait_mission(600.0)
        assert time.monotonic() - t0 < 5.0
        with pytest.raises(LinkError):
            link.hold()


def test_no_vehicle_is_a_link_error_within_the_timeout():
    t0 = time.monotonic()
    with pytest.raises(LinkError, match="no autopilot"):
        VehicleLink(f"udpin://127.0.0.1:{free_udp_port()}", Timeouts(connect=1.0)).connect()
    assert time.monotonic() - t0 < 5.0


def test_mission_item_values_reach_mavlink_unchanged():
    it = mi.waypoint(22.5886451, 113.9706486, 10.0, hold=2.0, acceptance=0.5)
    raw = it.to_mavlink(3)
    assert raw["x"] == 225886451 and raw["y"] == 1139706486 and raw["seq"] == 3 and raw["current"] == 0
    back = mi.MissionItem.from_mavlink(raw)
    assert back.params[:2] == (2.0, 0.5) and abs(back.lat - it.lat) < 1e-7
