"""QGroundControl .plan and .waypoints import/export (missions.qgc)."""
import dataclasses
import json
import math

import pytest
from hypothesis import given, settings, strategies as st

from skyspec.missions import mission_items as mi, qgc
from skyspec.missions.compile import compile_plan
from skyspec.missions.errors import InputError

from sample_plans import sar

# A plan as QGroundControl 4.x saves it (PX4 multirotor): takeoff, a speed change, waypoints
# with hold and acceptance radius, RTL; an inclusion polygon, an exclusion circle, a rally point.
QGC_PLAN = """{
    "fileType": "Plan",
    "geoFence": {
        "circles": [
            {
                "circle": {
                    "center": [47.39774, 8.54623],
                    "radius": 25.5
                },
                "inclusion": false,
                "version": 1
            }
        ],
        "polygons": [
            {
                "inclusion": true,
                "polygon": [
                    [47.39670, 8.54450],
                    [47.39670, 8.54850],
                    [47.39900, 8.54850],
                    [47.39900, 8.54450]
                ],
                "version": 1
            }
        ],
        "version": 2
    },
    "groundStation": "QGroundControl",
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 12,
        "globalPlanAltitudeMode": 1,
        "hoverSpeed": 5,
        "items": [
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 20,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 22,
                "doJumpId": 1,
                "frame": 3,
                "params": [0, 0, 0, null, 47.3976, 8.5455, 20],
                "type": "SimpleItem"
            },
            {
                "autoContinue": true,
                "command": 178,
                "doJumpId": 2,
                "frame": 2,
                "params": [1, 4, -1, 0, 0, 0, 0],
                "type": "SimpleItem"
            },
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 20,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 16,
                "doJumpId": 3,
                "frame": 3,
                "params": [2, 1.5, 0, null, 47.3982, 8.5462, 20],
                "type": "SimpleItem"
            },
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 25,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 16,
                "doJumpId": 4,
                "frame": 3,
                "params": [0, 0, 0, null, 47.3986, 8.5472, 25],
                "type": "SimpleItem"
            },
            {
                "autoContinue": true,
                "command": 20,
                "doJumpId": 5,
                "frame": 2,
                "params": [0, 0, 0, 0, 0, 0, 0],
                "type": "SimpleItem"
            }
        ],
        "plannedHomePosition": [47.3977419, 8.5455939, 488.0],
        "vehicleType": 2,
        "version": 2
    },
    "rallyPoints": {
        "points": [
            [47.3979, 8.5458, 15]
        ],
        "version": 2
    },
    "version": 1
}
"""


def same_item(a: mi.MissionItem, b: mi.MissionItem) -> bool:
    nums = lambda it: list(it.params) + [it.lat, it.lon, it.alt]  # noqa: E731
    return (a.command, a.frame, a.autocontinue) == (b.command, b.frame, b.autocontinue) and all(
        (math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, abs=1e-9) for x, y in zip(nums(a), nums(b)))


def same_point(a: mi.GeoPoint, b: mi.GeoPoint) -> bool:
    return (a.lat, a.lon) == (b.lat, b.lon) and a.alt == pytest.approx(b.alt, abs=1e-9)


def test_a_plan_saved_by_qgroundcontrol_imports(tmp_path):
    f = tmp_path / "qgc.plan"
    f.write_text(QGC_PLAN)
    m = qgc.read_plan(f)
    assert [it.command for it in m.items] == [22, 178, 16, 16, 20]
    assert math.isnan(m.items[0].params[3])
    assert m.items[2].params[:2] == (2.0, 1.5) and m.items[2].lat == 47.3982 and m.items[3].alt == 25
    assert m.items[1].params[1] == 4 and m.items[1].frame == mi.Frame.MISSION
    # plannedHomePosition is above mean sea level; skyspec's home is above the ellipsoid
    # (Zurich: EGM96 undulation 47.3 m).
    assert (m.home.lat, m.home.lon) == (47.3977419, 8.5455939) and m.home.amsl == pytest.approx(488.0, abs=1e-9)
    assert m.home.alt == pytest.approx(488.0 + 47.33, abs=0.05)
    assert len(m.geofence.polygons) == 1 and m.geofence.polygons[0].inclusion
    assert m.geofence.circles[0].radius == 25.5 and not m.geofence.circles[0].inclusion
    assert m.rally == (mi.RallyPoint(47.3979, 8.5458, 15.0),)
    # ... and is written back the way it came.
    again = qgc.from_plan(json.loads(json.dumps(qgc.to_plan(m))))
    assert all(same_item(a, b) for a, b in zip(m.items, again.items)) and len(again.items) == 5
    assert again.geofence == m.geofence and again.rally == m.rally and same_point(again.home, m.home)


def test_compiled_mission_round_trips_through_plan_and_waypoints(tmp_path):
    spec, plan = sar()
    mission = compile_plan(plan, spec).mission
    back = qgc.read_plan(qgc.write_plan(mission, tmp_path / "m.plan"))
    assert len(back.items) == len(mission.items) and all(map(same_item, mission.items, back.items))
    assert [(p.vertices, p.inclusion) for p in back.geofence.polygons] == \
        [(p.vertices, p.inclusion) for p in mission.geofence.polygons]
    assert same_point(back.home, mission.home) and back.cruise_speed == mission.cruise_speed
    wpl = qgc.read_wpl(qgc.write_wpl(mission, tmp_path / "m.waypoints"))
    assert len(wpl.items) == len(mission.items) and all(map(same_item, mission.items, wpl.items))
    assert same_point(wpl.home, mission.home)
    assert all(map(same_item, qgc.read_mission_file(tmp_path / "m.waypoints").items, wpl.items))


def test_empty_fence_and_rally_blocks_are_always_written():
    spec, plan = sar()
    m = compile_plan(plan, spec).mission
    bare = mi.WaypointMission(m.items, m.home)
    doc = qgc.to_plan(bare)
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert doc["rallyPoints"] == {"points": [], "version": 2}


def test_waypoints_file_format():
    spec, plan = sar()
    text = qgc.to_wpl(compile_plan(plan, spec).mission)
    lines = text.splitlines()
    assert lines[0] == "QGC WPL 110"
    cols = lines[1].split("\t")
    assert len(cols) == 12 and cols[:4] == ["0", "1", "0", "16"]
    assert lines[2].split("\t")[3] == "22"


@pytest.mark.parametrize("mutate, where", [
    (lambda d: d["mission"]["items"].append({"type": "ComplexItem", "complexItemType": "survey"}), "mission.items[5]"),
    (lambda d: d["mission"]["items"][2].update(params=[0, 0, 0]), "mission.items[2].params"),
    (lambda d: d.update(fileType="Mission"), "fileType"),
    (lambda d: d["geoFence"]["polygons"][0].update(polygon=[[1, 2]]), "geoFence.polygons[0]"),
    (lambda d: d.update(geoFence=[]), "geoFence"),
    (lambda d: d["rallyPoints"].update(points={}), "rallyPoints.points"),
    (lambda d: d["geoFence"].update(circles=3), "geoFence.circles"),
])
def test_bad_plans_name_the_field(mutate, where):
    doc = json.loads(QGC_PLAN)
    mutate(doc)
    with pytest.raises(InputError) as e:
        qgc.from_plan(doc, "x.plan")
    assert where in str(e.value) and e.value.exit_code == 2


def test_bad_waypoints_name_the_line():
    with pytest.raises(InputError, match="x.waypoints:1"):
        qgc.from_wpl("QGC WPL 100\n", "x.waypoints")
    with pytest.raises(InputError, match="x.waypoints:3"):
        qgc.from_wpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t1\t2\t3\t1\n1\t0\t3\t16\t0\t0\n", "x.waypoints")
    with pytest.raises(InputError, match="x.waypoints:2"):
        qgc.from_wpl("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\tone\t2\t3\t1\n", "x.waypoints")


def test_unreadable_plan_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.plan"
    bad.write_text("{ not json")
    with pytest.raises(InputError, match="bad.plan:1"):
        qgc.read_plan(bad)
    binary = tmp_path / "binary.plan"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError, match="not a text file"):
        qgc.read_mission_file(binary)
    with pytest.raises(InputError, match="no such file"):
        qgc.read_mission_file(tmp_path / "missing.plan")

_finite = st.floats(-1e4, 1e4, allow_nan=False, width=64)
_item = st.builds(
    mi.MissionItem,
    command=st.sampled_from([16, 17, 19, 20, 21, 22, 93, 178]),
    params=st.tuples(_finite, _finite, _finite, st.one_of(_finite, st.just(math.nan))),
    lat=st.floats(-89.9, 89.9), lon=st.floats(-179.9, 179.9), alt=st.floats(-100, 5000),
    frame=st.sampled_from([0, 2, 3]), autocontinue=st.booleans())


@settings(max_examples=60, deadline=None)
@given(st.lists(_item, min_size=1, max_size=12))
def test_any_items_round_trip_through_both_formats(items):
    items = [it if it.positional else dataclasses.replace(it, lat=0.0, lon=0.0, alt=0.0) for it in items]
    m = mi.WaypointMission(tuple(items), mi.GeoPoint(47.0, 8.0, 400.0))
    via_plan = qgc.from_plan(json.loads(json.dumps(qgc.to_plan(m))))
    via_wpl = qgc.from_wpl(qgc.to_wpl(m))
    for back in (via_plan, via_wpl):
        assert len(back.items) == len(items) and all(map(same_item, items, back.items))
