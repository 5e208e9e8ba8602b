"""The real-vehicle gate and the station's crashes, with a second SITL as the "real" vehicle:
a killed station leaves a readable log, SIGTERM commands the vehicle home and still reports,
the wrong home is refused before anything is sent, an unaccepted repair flies nothing."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from skyspec.gcs.logbook import readable
from skyspec.gcs.verify import free_udp_port

from locations import EXAMPLES, ROOT

pytestmark = pytest.mark.sitl

# stage line on stderr -> the record the log holds once that stage has run
STAGE_RECORDS = {"stl": "/stl", "plan": "/plan", "compile": "/mission/items"}


def _station(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "skyspec.gcs", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True, **kw)


def _stages(proc, seen: list) -> threading.Thread:
    def read():
        for line in proc.stderr:
            s = line.strip()
            if s.startswith("[") and "]" in s:
                seen.append((time.monotonic(), s[1:s.index("]")].strip()))
    t = threading.Thread(target=read, daemon=True)
    t.start()
    return t


def test_kill_9_at_random_moments_leaves_a_log_with_every_record_but_the_last_second(tmp_path):
    rng = np.random.default_rng(22)
    for trial, delay in enumerate(rng.uniform(2.0, 13.0, 10)):
        log = tmp_path / f"run{trial}.mcap"
        seen: list = []
        proc = _station("fly", "--mission", f"{EXAMPLES}/task1.mission.yaml", "--log", str(log))
        reader = _stages(proc, seen)
        time.sleep(delay)
        killed_at = time.monotonic()
        proc.kill()                                          # SIGKILL: no handler, no close
        proc.wait(timeout=10)
        reader.join(timeout=5)
        if not log.exists():                                 # killed before the log was opened
            assert not seen
            continue
        msgs, complete = readable(log)
        topics = [m[0] for m in msgs]
        if topics:
            assert topics[0] == "/instruction"
        for at, stage in seen:
            if stage in STAGE_RECORDS and at < killed_at - 1.0:
                assert STAGE_RECORDS[stage] in topics, (trial, delay, stage, topics)
        live = [t for topic, t, _ in msgs if topic == "/telemetry/live"]
        flying = [at for at, stage in seen if stage == "vehicle"]
        if flying and flying[0] < killed_at - 2.5 and not any(s == "verify" for _, s in seen):
            # killed mid-flight: the live telemetry reaches to within about a second of the kill
            assert live and (time.time_ns() - live[-1]) / 1e9 < (time.monotonic() - killed_at) + 2.0, (trial, delay)


def test_sigterm_prints_the_json_with_the_reason_and_exits_1(tmp_path):
    log = tmp_path / "term.mcap"
    proc = _station("fly", "--mission", f"{EXAMPLES}/task1.mission.yaml", "--log", str(log), "--json")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (log.exists() and "/mission/items" in [m[0] for m in readable(log)[0]]):
        time.sleep(0.2)                                      # the log says when the flight starts
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err[-2000:]
    d = json.loads(out)
    assert d["interrupted"]["signal"] == "SIGTERM" and d["exit_code"] == 1 and "Interrupted" in d["summary"]
    msgs, complete = readable(log)
    assert complete and "/station/interrupted" in [m[0] for m in msgs]


def _real_vehicle(world, port, speed=20.0):
    from skyspec.sitl import Vehicle
    return Vehicle(world, listen=f"udpout:127.0.0.1:{port}", speed=speed, seed=5).start()


def test_sigterm_during_a_real_flight_sends_the_vehicle_home(tmp_path):
    from skyspec.gcs.interrupt import signals_raise
    from skyspec.gcs.pipeline import Request, run
    from skyspec.missions.world import load_mission
    m = load_mission(EXAMPLES / "task1.mission.yaml")
    port = free_udp_port()
    vehicle = _real_vehicle(m.world, port, speed=2.0)      # slow enough to be interrupted mid-mission
    timers = []

    def say(stage, text):
        if stage == "preflight" and not timers:          # the real flight is starting: interrupt it
            timers.append(threading.Timer(2.0, os.kill, (os.getpid(), signal.SIGTERM)))
            timers[0].start()

    try:
        with signals_raise():
            res = run(Request(m.world, stl=m.stl, connect=f"udpin://127.0.0.1:{port}", log=tmp_path / "r.mcap"), say)
        assert res.exit_code == 1 and res.interrupted["signal"] == "SIGTERM", res.summary
        assert res.interrupted["action"] == "return" and res.interrupted["stage"] in ("vehicle", "preflight", "fly")
        deadline = time.monotonic() + 10
        while not any(mode == "RTL" for *_, mode in list(vehicle.track)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert any(mode == "RTL" for *_, mode in list(vehicle.track))
        assert "/preflight" in [t for t, _, _ in readable(tmp_path / "r.mcap")[0]]
    finally:
        for t in timers:
            t.cancel()
        vehicle.stop()


def test_a_vehicle_away_from_the_verified_home_is_refused_before_anything_is_sent(tmp_path):
    """The "real" vehicle's world is the mission's moved 1.1 km east: same local plan, other home."""
    import dataclasses

    from skyspec.gcs.preflight import PreflightError, check_vehicle
    from skyspec.gcs.verify import fly
    from skyspec.missions.compile import compile_plan, home_of
    from skyspec.missions.geodesy import GeoPoint
    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_mission
    from skyspec.planner import plan
    m = load_mission(EXAMPLES / "task1.mission.yaml")
    spec = bind(m.stl, m.world)
    compiled = compile_plan(plan(m.world, spec), spec)
    o = m.world.origin
    moved = dataclasses.replace(m.world, origin=GeoPoint(o.lat, o.lon + 1100.0 / (111_320 * np.cos(np.radians(o.lat))),
                                                         o.alt))
    port = free_udp_port()
    url = f"udpin://127.0.0.1:{port}"
    vehicle = _real_vehicle(moved, port)
    try:
        with pytest.raises(PreflightError, match=r"1[01]\d\d\.\d m horizontally"):
            fly(m.world, compiled, float(compiled.mission.items[0].alt), url=url,
                check=lambda home, hb: check_vehicle(home, home_of(m.world), hb, url))
        assert not vehicle.armed and len(vehicle.commander.mission) == 0
    finally:
        vehicle.stop()


def test_an_unaccepted_repair_flies_nothing_on_the_real_vehicle():
    from skyspec.missions.world import load_mission
    m = load_mission(EXAMPLES / "task3.mission.yaml")
    port = free_udp_port()
    vehicle = _real_vehicle(m.world, port)
    try:
        proc = _station("fly", "--mission", f"{EXAMPLES}/task3.mission.yaml", "--connect",
                        f"udpin://127.0.0.1:{port}", "--time-limit", "15", "--json")   # --repair ask: the default
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 3, err[-2000:]
        d = json.loads(out)
        assert d["repair"]["status"] == "repaired" and d["repaired_stl"] is None and "declined" in d["summary"]
        assert vehicle.endpoint.received == 0 and not vehicle.armed       # the station never spoke to it
    finally:
        vehicle.stop()


def test_the_station_signs_through_mavsdk_and_an_unsigned_station_is_refused():
    """A signing "real" vehicle: MAVSDK (which cannot sign) flies it through the signing relay;
    the same station without the key gets nothing accepted, and the vehicle never arms."""
    from skyspec.gcs.link import LinkError, Timeouts
    from skyspec.gcs.verify import fly
    from skyspec.missions.compile import compile_plan
    from skyspec.missions.spec import bind
    from skyspec.missions.world import load_mission
    from skyspec.planner import plan
    from skyspec.sitl import Vehicle
    key = bytes(range(32))
    m = load_mission(EXAMPLES / "task1.mission.yaml")
    spec = bind(m.stl, m.world)
    compiled = compile_plan(plan(m.world, spec), spec)
    alt = float(compiled.mission.items[0].alt)
    for signed in (False, True):
        port = free_udp_port()
        vehicle = Vehicle(m.world, listen=f"udpout:127.0.0.1:{port}", speed=20.0, seed=3, signing_key=key).start()
        try:
            url = f"udpin://127.0.0.1:{port}"
            if signed:
                flight = fly(m.world, compiled, alt, url=url, signing_key=key)
                assert len(flight) > 50 and any(mode == "MISSION" for *_, mode in list(vehicle.track))
            else:
                with pytest.raises(LinkError):
                    fly(m.world, compiled, alt, url=url, timeouts=Timeouts(step=2.0, retries=0))
                assert not any(mode == "MISSION" for *_, mode in list(vehicle.track)) and not vehicle.armed
                assert vehicle.endpoint.rejected > 0
        finally:
            vehicle.stop()
