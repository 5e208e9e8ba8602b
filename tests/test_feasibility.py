"""PX4-style pre-upload checks (missions.feasibility): each problem names its item."""
import dataclasses

import numpy as np
import pytest

from skyspec.missions import mission_items as mi
from skyspec.missions.compile import compile_plan, to_global
from skyspec.missions.feasibility import Limits, MissionCheckError, check, require

from sample_plans import sar


@pytest.fixture(scope="module")
def compiled():
    spec, plan = sar()
    return spec.world, compile_plan(plan, spec).mission


def replaced(mission, index, item):
    items = list(mission.items)
    items[index] = item
    return mission.with_items(items)


def codes(problems):
    return {(p.item, p.code) for p in problems}


def test_a_compiled_mission_passes(compiled):
    world, m = compiled
    assert check(m, Limits(max_speed=world.vehicle.v_max)) == []
    require(m)


def test_waypoint_in_a_no_fly_zone_is_named(compiled):
    world, m = compiled
    i = next(i for i, it in enumerate(m.items) if it.command == mi.Cmd.NAV_WAYPOINT)
    bad = dataclasses.replace(m.items[i], **dict(zip(("lat", "lon"), to_global(world, m.home, (27, 25, 10))[:2])))
    with pytest.raises(MissionCheckError) as e:
        require(replaced(m, i, bad))
    assert e.value.where == f"mission item {i}" and "R_nf1" in e.value.message and e.value.exit_code == 2


def test_waypoint_outside_the_fence(compiled):
    world, m = compiled
    i = len(m.items) - 2
    lat, lon, alt = to_global(world, m.home, (150, 50, 10))
    probs = check(replaced(m, i, mi.waypoint(lat, lon, alt)))
    assert (i, "outside_fence") in codes(probs)


def test_first_waypoint_too_far_from_home(compiled):
    world, m = compiled
    lat, lon, alt = to_global(world, m.home, (2000, 0, 10))
    probs = check(replaced(m, 0, mi.takeoff(lat, lon, alt)))
    assert (0, "first_too_far") in codes(probs)


def test_unsupported_command_low_takeoff_and_bad_speed(compiled):
    world, m = compiled
    items = list(m.items)
    items[0] = dataclasses.replace(items[0], alt=0.5)
    items[1] = mi.MissionItem(183, frame=mi.Frame.MISSION)            # DO_SET_SERVO
    items.insert(2, mi.change_speed(12.0))
    probs = check(m.with_items(items), Limits(max_speed=world.vehicle.v_max))
    assert {(0, "takeoff_alt"), (1, "unsupported"), (2, "speed")} <= codes(probs)
    assert "MAV_CMD 183 is not supported" in str([p for p in probs if p.item == 1][0])


def test_relative_altitudes_without_home(compiled):
    _, m = compiled
    probs = check(dataclasses.replace(m, home=None))
    assert {p.code for p in probs} == {"no_home"}
    assert min(p.item for p in probs) == 0


def test_exclusion_polygons_need_not_be_convex():
    home = mi.GeoPoint(47.0, 8.0, 400.0)
    from skyspec.missions.geodesy import LocalFrame
    f = LocalFrame(home)
    ring = np.array([(0, 0), (40, 0), (40, 40), (30, 40), (30, 10), (10, 10), (10, 40), (0, 40)], float)
    lat, lon, _ = f.from_enu(np.column_stack([ring, np.zeros(len(ring))]))
    fence = mi.Geofence((mi.FencePolygon(tuple(zip(lat, lon)), False, "U"),))

    m = mi.WaypointMission((mi.takeoff(*_ll(f, home, 20, 30)), mi.waypoint(*_ll(f, home, 20, 30)),
                            mi.waypoint(*_ll(f, home, 5, 30))), home, fence)
    assert codes(check(m)) == {(2, "in_exclusion")}


def _ll(f, home, x, y):
    la, lo, al = f.from_enu(np.array([x, y, 10.0]))
    return float(la), float(lo), float(al) - home.alt


def test_waypoints_on_the_fence_edges_pass(compiled):
    world, m = compiled
    on_edge = [mi.waypoint(*to_global(world, m.home, xy + (10.0,)))
               for xy in [(100.0, 50.0), (0.0, 30.0), (20.0, 25.0)]]
    # (100, 50) and (0, 30) lie on the workspace fence, (20, 25) on the edge of the no-fly zone R_nf1.
    probs = check(m.with_items(list(m.items[:1]) + on_edge + list(m.items[-1:])))
    assert probs == []
    inside = check(m.with_items(list(m.items[:1]) + [mi.waypoint(*to_global(world, m.home, (20.5, 25.0, 10.0)))]))
    assert [p.code for p in inside] == ["in_exclusion"]
