"""QGroundControl's own layouts of .plan files load as QGC reads them (missions.qgc).

The fixtures are ours; their layouts are facts read in QGroundControl's repository:
``test/plans/PX4SITL-PX4-MultiRotor.plan`` (a Mixed plan: Relative, AMSL and above-terrain
items, DO_SET_ROI_LOCATION, loiter, land), ``src/MissionManager/UnitTest/SectionTest.plan``
(the older item layout, 4 params + ``coordinate``, with a version-1 fence and rally block),
``MissionItem::_convertJsonV1ToV2`` (param1..param4 keys) and ``MissionController``'s DO_JUMP
fix-up (param1 names the target's doJumpId in the file, its sequence number on the vehicle).
"""
import copy
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from skyspec.missions import mission_items as mi, qgc
from skyspec.missions.errors import InputError
from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.geoid import undulation

HOME = [47.3969, 8.5461, 488.0]      # AMSL, as QGC writes plannedHomePosition


def item(command, frame, params, jump_id, mode=None, altitude=None, terrain=None):
    d = {"autoContinue": True, "command": command, "doJumpId": jump_id, "frame": frame, "params": params,
         "type": "SimpleItem"}
    if mode is not None:
        d.update({"AMSLAltAboveTerrain": terrain, "Altitude": altitude, "AltitudeMode": mode})
    return d


def plan(items, fence=None, rally=None, global_mode=0, home=HOME):
    return {"fileType": "Plan", "geoFence": fence or {"circles": [], "polygons": [], "version": 2},
            "groundStation": "QGroundControl",
            "mission": {"cruiseSpeed": 15, "firmwareType": 12, "globalPlanAltitudeMode": global_mode, "hoverSpeed": 5,
                        "items": items, "plannedHomePosition": home, "vehicleType": 2, "version": 2},
            "rallyPoints": rally or {"points": [], "version": 2}, "version": 1}


# The PX4 multirotor sample's shape, with the above-terrain item's altitude computed (QGC fills
# AMSLAltAboveTerrain and param7 once it has terrain data).
MIXED = plan([
    item(22, 3, [0, 0, 0, None, 47.3975, 8.5461, 30], 1, 1, 30),
    item(16, 3, [0, 0, 0, None, 47.4050, 8.5600, 60], 2, 1, 60),
    item(178, 2, [1, 10, -1, 0, 0, 0, 0], 3),
    item(16, 0, [0, 0, 0, None, 47.3969, 8.5800, 640.5], 4, 2, 640.5),
    item(195, 3, [0, 0, 0, 0, 47.3800, 8.5800, 0], 5, 1, 0),
    item(16, 0, [0, 0, 0, None, 47.3800, 8.5800, 551.2], 6, 3, 80, terrain=551.2),
    item(19, 3, [30, 0, 50, 0, 47.3800, 8.5461, 100], 7, 1, 100),
    item(177, 2, [2, 1, 0, 0, 0, 0, 0], 8),                 # jump to doJumpId 2 once more
    item(21, 3, [0, 0, 0, None, 47.3975, 8.5461, 0], 9, 1, 0),
])


def test_a_mixed_plan_loads_with_its_frames_altitudes_and_jump():
    m = qgc.from_plan(copy.deepcopy(MIXED), "mixed.plan")
    assert [it.command for it in m.items] == [22, 16, 178, 16, 195, 16, 19, 177, 21]
    assert [it.frame for it in m.items if it.positional] == [3, 3, 0, 0, 3, 3]
    assert m.items[3].alt == 640.5 and m.items[5].alt == 551.2          # AMSL: what the vehicle is sent
    assert m.items[7].params[:2] == (1.0, 1.0)                           # doJumpId 2 is sequence number 1
    assert m.home.amsl == pytest.approx(488.0) and m.home.alt == pytest.approx(488.0 + undulation(*HOME[:2]))
    # AMSL items are placed against the home's AMSL altitude: 640.5 m AMSL is 152.5 m above home.
    assert mi.alt_above_home(m.items[3], m.home) == pytest.approx(152.5, abs=1e-9)


def test_writing_a_mixed_mission_says_mixed_and_keeps_the_jump_target():
    m = qgc.from_plan(copy.deepcopy(MIXED))
    doc = qgc.to_plan(m)
    assert doc["mission"]["globalPlanAltitudeMode"] == qgc.AltMode.MIXED
    assert [d.get("AltitudeMode") for d in doc["mission"]["items"]] == [1, 1, None, 2, None, 2, 1, None, 1]
    assert doc["mission"]["items"][7]["params"][0] == 2                  # back to the target's doJumpId
    assert doc["mission"]["plannedHomePosition"][2] == pytest.approx(488.0, abs=1e-9)
    relative = mi.WaypointMission(tuple(it for it in m.items if it.frame != mi.Frame.GLOBAL
                                        and it.command != mi.Cmd.DO_JUMP), m.home)
    assert qgc.to_plan(relative)["mission"]["globalPlanAltitudeMode"] == qgc.AltMode.RELATIVE


def test_an_above_terrain_item_without_terrain_data_is_refused():
    doc = copy.deepcopy(MIXED)
    doc["mission"]["items"][5].update(AMSLAltAboveTerrain=None)
    doc["mission"]["items"][5]["params"][6] = None                       # as QGC saves it offline
    with pytest.raises(InputError, match=r"mission.items\[5\].AMSLAltAboveTerrain") as e:
        qgc.from_plan(doc, "px4.plan")
    assert e.value.exit_code == 2


@pytest.mark.parametrize("mutate, where", [
    (lambda d: d["mission"]["items"][3].update(frame=3), r"items\[3\].AltitudeMode"),       # AMSL mode, relative frame
    (lambda d: d["mission"]["items"][1].update(Altitude=65), r"items\[1\].Altitude"),       # QGC would send 65
    (lambda d: d["mission"]["items"][1].update(AltitudeMode=7), r"items\[1\].AltitudeMode"),
    (lambda d: d["mission"]["items"][5].update(AMSLAltAboveTerrain=560.0), r"items\[5\].AMSLAltAboveTerrain"),
    (lambda d: d["mission"]["items"][7]["params"].__setitem__(0, 42), r"items\[7\].params\[0\]"),
    (lambda d: d["mission"]["items"][2].update(doJumpId=1), r"items\[2\].doJumpId"),
    (lambda d: d["mission"]["items"][1]["params"].__setitem__(6, None), r"items\[1\].params"),
    (lambda d: d["geoFence"].update(breachReturn=[47.39, 8.54, 500]), "geoFence.breachReturn"),
])
def test_a_plan_that_would_fly_other_than_it_reads_is_refused(mutate, where):
    doc = copy.deepcopy(MIXED)
    mutate(doc)
    with pytest.raises(InputError, match=where):
        qgc.from_plan(doc, "x.plan")


def old_item(command, frame, params4, coordinate, jump_id):
    return {"autoContinue": True, "command": command, "coordinate": coordinate, "doJumpId": jump_id,
            "frame": frame, "params": params4, "type": "SimpleItem"}


# SectionTest.plan's layout: items with 4 params and a coordinate; fence and rally version 1.
OLD = {"fileType": "Plan", "geoFence": {"polygon": [], "version": 1}, "groundStation": "QGroundControl",
       "mission": {"cruiseSpeed": 15, "firmwareType": 12, "hoverSpeed": 5, "items": [
           old_item(22, 3, [0, 0, 0, None], [47.6331, -122.0908, 20], 1),
           old_item(16, 3, [0, 0, 0, None], [47.6337, -122.0893, 20], 2),
           old_item(205, 2, [0, 0, 0, 0], [0, 0, 2], 3),                 # DO_MOUNT_CONTROL: param7 is the mode
           old_item(16, 3, [0, 0, 0, None], [47.6326, -122.0866, 25], 4)],
           "plannedHomePosition": [47.6334, -122.0908, 20], "vehicleType": 2, "version": 2},
       "rallyPoints": {"points": [], "version": 1}, "version": 1}


def test_the_older_item_layout_loads():
    m = qgc.from_plan(copy.deepcopy(OLD), "section.plan")
    assert [it.command for it in m.items] == [22, 16, 205, 16]
    assert (m.items[1].lat, m.items[1].lon, m.items[1].alt) == (47.6337, -122.0893, 20.0)
    assert math.isnan(m.items[0].params[3]) and m.items[3].alt == 25.0
    assert m.items[2].alt == 2.0 and m.geofence.empty
    back = qgc.from_plan(json.loads(json.dumps(qgc.to_plan(m))))         # written in today's layout
    assert back.items[2].alt == 2.0 and [it.lat for it in back.items] == [it.lat for it in m.items]


def test_the_oldest_item_layout_param_keys_loads():
    doc = copy.deepcopy(OLD)
    for d in doc["mission"]["items"]:
        p = d.pop("params")
        d.update({f"param{k + 1}": 0 if v is None else v for k, v in enumerate(p)}, type="missionItem")
    m = qgc.from_plan(doc)
    assert [it.command for it in m.items] == [22, 16, 205, 16] and m.items[3].alt == 25.0


def test_a_version_1_fence_with_content_is_refused_not_dropped():
    doc = copy.deepcopy(OLD)
    doc["geoFence"]["polygon"] = [[47.63, -122.09], [47.64, -122.09], [47.64, -122.08]]
    with pytest.raises(InputError, match="geoFence: a version-1 geofence"):
        qgc.from_plan(doc, "old.plan")


def test_mixed_layouts_in_one_item_are_refused():
    doc = copy.deepcopy(OLD)
    doc["mission"]["items"][0]["params"] = [0, 0, 0, None, 47.6331, -122.0908, 20]
    with pytest.raises(InputError, match=r"mission.items\[0\]"):
        qgc.from_plan(doc)


def test_a_waypoints_file_home_is_above_mean_sea_level():
    text = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t46.874319\t102.448729\t1500.0\t1\n"
    m = qgc.from_wpl(text)
    assert m.home.alt == pytest.approx(1500.0 - 43.575, abs=0.1)          # NGA's undulation there
    assert qgc.to_wpl(m).splitlines()[1].split("\t")[10] == "1500.0"


# ------------------------------------------------------------------ round trip over generated missions

_lat, _lon = st.floats(-60, 60), st.floats(-179, 179)
_p = st.floats(-1e3, 1e3, allow_nan=False, width=64)


@st.composite
def missions(draw):
    n = draw(st.integers(1, 10))
    items = []
    for i in range(n):
        kind = draw(st.sampled_from(["relative", "amsl", "speed", "delay", "jump", "rtl"]))
        if kind in ("relative", "amsl"):
            items.append(mi.MissionItem(draw(st.sampled_from([16, 19, 21, 22])),
                                        (draw(_p), draw(_p), draw(_p), draw(st.one_of(_p, st.just(math.nan)))),
                                        draw(_lat), draw(_lon), draw(st.floats(-400, 8000)),
                                        mi.Frame.GLOBAL_RELATIVE_ALT if kind == "relative" else mi.Frame.GLOBAL,
                                        draw(st.booleans())))
        elif kind == "speed":
            items.append(mi.change_speed(draw(st.floats(0.5, 20))))
        elif kind == "delay":
            items.append(mi.delay(draw(st.floats(0, 600))))
        elif kind == "jump":
            target, repeat = draw(st.integers(0, n - 1)), draw(st.integers(0, 5))
            items.append(mi.MissionItem(mi.Cmd.DO_JUMP, (float(target), float(repeat), 0.0, 0.0),
                                        frame=mi.Frame.MISSION))
        else:
            items.append(mi.return_to_launch())
    vertex = st.tuples(_lat, _lon)
    fence = mi.Geofence(tuple(mi.FencePolygon(tuple(v), inc) for v, inc in draw(st.lists(
                            st.tuples(st.lists(vertex, min_size=3, max_size=6), st.booleans()), max_size=2))),
                        tuple(mi.FenceCircle(c, r, inc) for c, r, inc in draw(st.lists(
                            st.tuples(vertex, st.floats(1, 5000), st.booleans()), max_size=2))))
    rally = tuple(mi.RallyPoint(a, b, c)
                  for a, b, c in draw(st.lists(st.tuples(_lat, _lon, st.floats(0, 500)), max_size=3)))
    home = GeoPoint.from_amsl(draw(_lat), draw(_lon), draw(st.floats(-400, 5000)))
    return mi.WaypointMission(tuple(items), home, fence, rally, draw(st.floats(0.5, 25)), draw(st.floats(0.5, 25)))


def same(a: mi.MissionItem, b: mi.MissionItem) -> bool:
    x = np.array([*a.params, a.lat, a.lon, a.alt])
    y = np.array([*b.params, b.lat, b.lon, b.alt])
    return (a.command, a.frame, a.autocontinue) == (b.command, b.frame, b.autocontinue) and \
        bool(np.all((x == y) | (np.isnan(x) & np.isnan(y))))


@settings(max_examples=80, deadline=None)
@given(missions())
def test_any_mission_round_trips_through_a_plan_file(m):
    doc = json.loads(json.dumps(qgc.to_plan(m), allow_nan=False))      # QGC's JSON has no NaN
    frames = {it.frame for it in m.items if it.positional}
    assert doc["mission"]["globalPlanAltitudeMode"] == (
        qgc.AltMode.MIXED if len(frames) == 2 else qgc.AltMode.AMSL if frames == {0} else qgc.AltMode.RELATIVE)
    back = qgc.from_plan(doc)
    assert len(back.items) == len(m.items) and all(map(same, m.items, back.items))
    assert back.geofence == m.geofence and back.rally == m.rally
    assert (back.home.lat, back.home.lon) == (m.home.lat, m.home.lon)
    assert back.home.alt == pytest.approx(m.home.alt, abs=1e-9)
    assert (back.cruise_speed, back.hover_speed) == (m.cruise_speed, m.hover_speed)
