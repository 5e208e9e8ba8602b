"""`skyspec sitl` and sitl.serve.spawn: a vehicle in a subprocess that MAVSDK can fly."""
import asyncio
import csv
import json
import socket
import subprocess
import sys

import pytest
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.telemetry import TelemetryAsync

from skyspec.sitl.serve import spawn, system_address

pytestmark = pytest.mark.sitl


def skyspec(*args):
    return subprocess.run([sys.executable, "-m", "skyspec.gcs", *args], capture_output=True, text=True, timeout=120)


def test_runs_for_a_duration_and_writes_a_telemetry_log(tmp_path):
    log = tmp_path / "telemetry.csv"
    r = skyspec("sitl", "--speed", "max", "--duration", "5", "--wind", "3,1", "--log", str(log), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)                       # exactly one JSON object
    assert out["sim_time_s"] >= 5 and out["system_address"] == "udpin://0.0.0.0:14540" and out["error"] is None
    rows = list(csv.DictReader(log.open()))
    assert len(rows) >= 50 and rows[0]["mode"] == "HOLD" and float(rows[-1]["t"]) >= 5


@pytest.mark.parametrize("args", [["--wind", "3"], ["--speed", "-1"], ["--listen", "tcp:1.2.3.4:5"],
                                  ["--world", "no/such/world.yaml"], ["--aircraft", "f450"]])
def test_bad_arguments_exit_2_with_a_message(args):
    r = skyspec("sitl", "--duration", "1", *args)
    assert r.returncode == 2 and "error" in r.stderr and "Traceback" not in r.stderr


def test_system_address_for_each_listen_form():
    assert system_address("udpout:127.0.0.1:14540") == "udpin://0.0.0.0:14540"
    assert system_address("udpin:0.0.0.0:14550") == "udpout://0.0.0.0:14550"


def test_a_spawned_vehicle_is_found_by_mavsdk_and_stops_on_terminate():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = spawn(listen=f"udpout:127.0.0.1:{port}", speed=5)

    async def body():
        async with Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION)) as m:
            await m.add_any_connection(system_address(f"udpout:127.0.0.1:{port}"))
            system = await m.first_autopilot(timeout_s=30.0)
            assert system is not None
            async for pos in TelemetryAsync(system).subscribe_position():
                if pos.relative_altitude_m == pos.relative_altitude_m:      # first real fix, not NaN
                    return pos.relative_altitude_m
    try:
        assert abs(asyncio.run(asyncio.wait_for(body(), 60))) < 0.05
    finally:
        proc.terminate()
        assert proc.wait(timeout=20) == 0
