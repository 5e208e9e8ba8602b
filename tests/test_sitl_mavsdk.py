"""The SITL vehicle through real MAVSDK over loopback (a free port per test), as a GCS sees it.

Each test starts its own vehicle at a speed factor, connects MAVSDK with
``udpin://0.0.0.0:PORT`` and drives it only through MAVSDK's public API.
"""
import asyncio
import math
import socket
import time

import numpy as np
import pytest
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.action import ActionAsync
from mavsdk.asyncio.plugins.geofence import GeofenceAsync
from mavsdk.asyncio.plugins.mission import MissionAsync
from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync
from mavsdk.asyncio.plugins.offboard import OffboardAsync
from mavsdk.asyncio.plugins.param import ParamAsync
from mavsdk.asyncio.plugins.telemetry import TelemetryAsync
from mavsdk.plugins.geofence import Circle, FenceType, GeofenceData, Point, Polygon
from mavsdk.plugins.mission import MissionItem, MissionPlan
from mavsdk.plugins.mission_raw import MissionItem as RawItem, MissionRawError, MissionRawResult
from mavsdk.plugins.offboard import AccelerationNed, PositionNedYaw, VelocityNedYaw
from mavsdk.plugins.telemetry import FlightMode

from skyspec.sitl import Vehicle
from skyspec.sitl.reference import SampledReference, demo_plan

pytestmark = pytest.mark.sitl


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Session:
    """A started vehicle and a MAVSDK connection to it."""

    def __init__(self, vehicle: Vehicle, port: int):
        self.vehicle, self.port = vehicle, port

    async def __aenter__(self):
        self.vehicle.start()
        cfg = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
        self.mavsdk = Mavsdk(cfg)
        await self.mavsdk.add_any_connection(f"udpin://0.0.0.0:{self.port}")
        system = await self.mavsdk.first_autopilot(timeout_s=15.0)
        assert system is not None, "MAVSDK did not discover the autopilot"
        self.system = system
        self.telemetry = TelemetryAsync(system)
        self.action = ActionAsync(system)
        self.mission = MissionAsync(system)
        self.raw = MissionRawAsync(system)
        self.geofence = GeofenceAsync(system)
        self.param = ParamAsync(system)
        self.offboard = OffboardAsync(system)
        return self

    async def __aexit__(self, *exc):
        self.mavsdk.destroy()
        self.vehicle.stop()

    def latlon(self, x: float, y: float):
        lat, lon, _ = self.vehicle.frame.from_enu(np.array([x, y, 0.0]))
        return float(lat), float(lon)

    async def until(self, predicate, timeout: float, what: str):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if await predicate():
                return
            await asyncio.sleep(0.05)
        raise AssertionError(f"timed out ({timeout} s wall) waiting for {what}; "
                             f"mode {self.vehicle.mode}, t_sim {self.vehicle.time:.1f} s, p {self.vehicle.truth.p}")

    async def flight_mode_is(self, mode: FlightMode, timeout: float = 10.0):
        async def ok():
            return await self.telemetry.flight_mode() == mode
        await self.until(ok, timeout, f"flight mode {mode.name}")

    async def ready(self):
        async def ok():
            h = await self.telemetry.health()
            return h.is_global_position_ok and h.is_home_position_ok and h.is_armable
        await self.until(ok, 10.0, "health all ok")

    async def airborne_at(self, altitude: float):
        await self.ready()
        await self.action.set_takeoff_altitude(altitude)
        await self.action.arm()
        await self.action.takeoff()
        await self.until(lambda: _true(self.vehicle.mode == "HOLD" and self.vehicle.truth.p[2] > altitude - 0.3),
                         20.0, f"take-off to {altitude} m")


async def _true(x):
    return x


def session(speed: float = 20.0, **kw) -> Session:
    port = free_port()
    return Session(Vehicle(listen=f"udpout:127.0.0.1:{port}", speed=speed, seed=1, **kw), port)


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, timeout=120))


def waypoints(s: Session, points, speed=5.0):
    items = []
    for x, y, z in points:
        lat, lon = s.latlon(x, y)
        items.append(MissionItem(latitude_deg=lat, longitude_deg=lon, relative_altitude_m=z, speed_m_s=speed,
                                 is_fly_through=False, acceptance_radius_m=1.0, loiter_time_s=0.0,
                                 yaw_deg=float("nan")))
    return MissionPlan(items)


# ----------------------------------------------------------------------------- tests
def test_connects_as_a_healthy_px4_quadrotor_with_home_at_the_world_start():
    async def body():
        async with session() as s:
            await s.ready()
            assert await s.telemetry.flight_mode() == FlightMode.HOLD
            assert not await s.telemetry.armed()
            home = await s.telemetry.home()
            lat, lon = s.latlon(*s.vehicle.world.start.p[:2])
            assert home.latitude_deg == pytest.approx(lat, abs=2e-7)
            assert home.longitude_deg == pytest.approx(lon, abs=2e-7)
            assert home.relative_altitude_m == pytest.approx(0.0, abs=0.01)
            bat = await s.telemetry.battery()
            assert bat.remaining_percent > 90 and 40 < bat.voltage_v < 53
            gps = await s.telemetry.gps_info()
            assert gps.num_satellites >= 10
            assert await s.param.get_param_float("MIS_TAKEOFF_ALT") == pytest.approx(2.5)
            assert await s.param.get_param_int("GF_ACTION") == 2
    run(body())


def test_mission_geofence_and_rally_upload_and_download_round_trip():
    async def body():
        async with session() as s:
            h = s.vehicle.home
            plan = waypoints(s, [(h[0] + 20, h[1], 10), (h[0] + 20, h[1] + 20, 12), (h[0], h[1] + 20, 10)])
            await s.mission.upload_mission(plan)
            got = await s.mission.download_mission()
            assert len(got.mission_items) == 3
            for a, b in zip(plan.mission_items, got.mission_items):
                assert b.latitude_deg == pytest.approx(a.latitude_deg, abs=1e-7)
                assert b.longitude_deg == pytest.approx(a.longitude_deg, abs=1e-7)
                assert b.relative_altitude_m == pytest.approx(a.relative_altitude_m, abs=1e-3)
            # the vehicle flies what it was sent: item 1 in ENU
            it = s.vehicle.commander.mission
            nav = [i for i in it if i.command == 16]
            assert (nav[1].x, nav[1].y, nav[1].z) == pytest.approx((h[0] + 20, h[1] + 20, 12), abs=0.012)  # 1e-7 deg

            square = [Point(*s.latlon(h[0] + dx, h[1] + dy)) for dx, dy in ((-30, -30), (30, -30), (30, 30), (-30, 30))]
            circle = Circle(Point(*s.latlon(h[0] + 15, h[1] + 15)), 5.0, FenceType.EXCLUSION)
            await s.geofence.upload_geofence(GeofenceData([Polygon(square, FenceType.INCLUSION)], [circle]))
            fence = await s.geofence.download_geofence()
            assert len(fence.polygons) == 1 and len(fence.circles) == 1
            assert fence.polygons[0].fence_type == FenceType.INCLUSION
            assert [c for p in fence.polygons[0].points for c in (p.latitude_deg, p.longitude_deg)] == pytest.approx(
                [c for p in square for c in (p.latitude_deg, p.longitude_deg)], abs=1e-7)
            assert fence.circles[0].radius == pytest.approx(5.0)
            f = s.vehicle.commander.fence
            assert f.breached(h[0] + 15, h[1] + 15) and f.breached(h[0] + 40, h[1]) and not f.breached(*h[:2])

            lat, lon = s.latlon(h[0] + 10, h[1] - 10)
            rally = [RawItem(0, 3, 5100, 0, 1, 0, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 15.0, 2)]
            await s.raw.upload_rally_points(rally)
            back = await s.raw.download_rallypoints()
            assert [(r.x, r.y, r.command) for r in back] == [(rally[0].x, rally[0].y, 5100)]
    run(body())


def test_flies_a_three_waypoint_mission_to_completion():
    async def body():
        async with session(speed=25.0) as s:
            h = s.vehicle.home
            pts = [(h[0] + 25, h[1], 10), (h[0] + 25, h[1] + 25, 10), (h[0], h[1] + 25, 10)]
            await s.mission.upload_mission(waypoints(s, pts))
            await s.ready()
            await s.action.arm()
            await s.mission.start_mission()
            await s.flight_mode_is(FlightMode.MISSION)
            seen = []

            async def finished():
                p = await s.mission.mission_progress()
                seen.append((p.current, p.total))
                # the progress stream and the query are separate calls: either may tell of the finish first
                return await s.mission.is_mission_finished() and seen[-1] == (3, 3)
            await s.until(finished, 30.0, "mission finished, progress 3 of 3")
            assert seen[-1] == (3, 3)
            assert any(0 < c < 3 for c, _ in seen)       # progress went through the items
            assert math.dist(s.vehicle.truth.p, pts[-1]) < 1.5
            pos = await s.telemetry.position()
            assert pos.relative_altitude_m == pytest.approx(10.0, abs=0.5)
    run(body())


def test_data_link_loss_triggers_return_to_launch():
    async def body():
        async with session() as s:
            await s.param.set_param_int("COM_DL_LOSS_T", 1)
            await s.param.set_param_int("NAV_DLL_ACT", 2)
            await s.airborne_at(5.0)
            s.vehicle.set_link(False)
            await s.until(lambda: _true(s.vehicle.mode == "RTL"), 5.0, "RTL after link loss")
            s.vehicle.set_link(True)
            await s.flight_mode_is(FlightMode.RETURN_TO_LAUNCH)
            await s.until(lambda: _true(not s.vehicle.armed), 60.0, "landed and disarmed at home")
            assert math.dist(s.vehicle.truth.p[:2], s.vehicle.home[:2]) < 1.0
    run(body())


def test_geofence_breach_triggers_the_configured_action():
    async def body():
        async with session(speed=25.0) as s:
            h = s.vehicle.home
            await s.param.set_param_int("GF_ACTION", 3)          # return
            square = [Point(*s.latlon(h[0] + dx, h[1] + dy)) for dx, dy in ((-15, -15), (15, -15), (15, 15), (-15, 15))]
            await s.geofence.upload_geofence(GeofenceData([Polygon(square, FenceType.INCLUSION)], []))
            await s.mission.upload_mission(waypoints(s, [(h[0] + 40, h[1], 8)]))
            await s.ready()
            await s.action.arm()
            await s.mission.start_mission()
            await s.flight_mode_is(FlightMode.RETURN_TO_LAUNCH, timeout=20.0)
            # where the vehicle was when it switched: at the fence (15 m), not at the waypoint (40 m)
            x = next(p[0] for _, p, _, mode in s.vehicle.track if mode == "RTL") - h[0]
            assert 14.0 < x < 20.0
            assert max(p[0] for _, p, _, _ in s.vehicle.track) - h[0] < 22.0
    run(body())


def test_offboard_follows_a_one_second_sampled_trajectory():
    async def body():
        async with session(speed=8.0) as s:
            await s.airborne_at(8.0)
            p0 = s.vehicle.truth.p
            plan = demo_plan((p0[0], p0[1], 8.0), seconds=20, seed=3)
            ref = SampledReference(plan)

            async def send(t):
                sp = ref.at(t)
                n, e, d = sp.p[1], sp.p[0], -sp.p[2]
                await s.offboard.set_position_velocity_acceleration_ned(
                    PositionNedYaw(n, e, d, 0.0), VelocityNedYaw(sp.v[1], sp.v[0], -sp.v[2], 0.0),
                    AccelerationNed(sp.a[1], sp.a[0], -sp.a[2]))
            await send(0.0)
            await s.offboard.start()
            await s.flight_mode_is(FlightMode.OFFBOARD)
            t0 = s.vehicle.time
            errors = []
            while (t := s.vehicle.time - t0) < ref.duration:
                await send(t + 0.05)      # the GCS streams the sampled plan, ~10 Hz of sim time
                want = ref.at(s.vehicle.time - t0).p
                got = s.vehicle.truth.p
                errors.append(math.hypot(got[0] - want[0], got[1] - want[1]))
                await asyncio.sleep(0.1 / 8.0)
            rms = math.sqrt(sum(e * e for e in errors) / len(errors))
            assert rms < 0.6, rms
            assert math.dist(s.vehicle.truth.p[:2], plan.p[-1][:2]) < 0.6
            await s.offboard.stop()
    run(body())


def test_a_mission_with_an_unsupported_command_is_rejected_and_the_old_one_kept():
    async def body():
        async with session() as s:
            h = s.vehicle.home
            await s.mission.upload_mission(waypoints(s, [(h[0] + 10, h[1], 10)]))
            lat, lon = s.latlon(h[0] + 5, h[1] + 5)
            bad = [RawItem(0, 6, 16, 1, 1, 0, 1, 0, float("nan"), int(lat * 1e7), int(lon * 1e7), 10.0, 0),
                   RawItem(1, 6, 31000, 0, 1, 0, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 10.0, 0)]   # MAV_CMD_USER_1
            with pytest.raises(MissionRawError) as e:
                await s.raw.upload_mission(bad)
            assert e.value.result == MissionRawResult.UNSUPPORTED
            negative = [RawItem(0, 6, 16, 1, 1, 0, -3.0, 0, float("nan"), int(lat * 1e7), int(lon * 1e7), 10.0, 0)]
            with pytest.raises(MissionRawError) as e:
                await s.raw.upload_mission(negative)
            assert e.value.result != MissionRawResult.SUCCESS
            kept = await s.mission.download_mission()
            assert len(kept.mission_items) == 1
            # MAVSDK sent the waypoint as NAV_WAYPOINT + DO_CHANGE_SPEED; the vehicle still flies exactly that
            assert [i.command for i in s.vehicle.commander.mission] == [16, 178]
    run(body())


def test_goto_location_repositions_in_hold_and_land_disarms():
    async def body():
        async with session(speed=20.0) as s:
            await s.airborne_at(5.0)
            h = s.vehicle.home
            lat, lon = s.latlon(h[0] - 20, h[1] + 15)
            home_amsl = (await s.telemetry.home()).absolute_altitude_m
            await s.action.goto_location(lat, lon, home_amsl + 12.0, float("nan"))
            await s.until(lambda: _true(math.dist(s.vehicle.truth.p, (h[0] - 20, h[1] + 15, 12.0)) < 0.5),
                          20.0, "arrival at the goto position")
            assert await s.telemetry.flight_mode() == FlightMode.HOLD
            await s.action.land()
            await s.until(lambda: _true(not s.vehicle.armed), 30.0, "landed and auto-disarmed")
            async def on_ground():
                return not await s.telemetry.armed() and not await s.telemetry.in_air()
            await s.until(on_ground, 5.0, "MAVSDK seeing it disarmed on the ground")
            assert math.dist(s.vehicle.truth.p[:2], (h[0] - 20, h[1] + 15)) < 0.5
    run(body())
