"""`skyspec fly` and `skyspec verify` end to end: real planner, SITL, MAVSDK, MCAP."""
import json
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from skyspec.gcs.logbook import validate
from skyspec.missions import qgc
from skyspec.missions.compile import compile_plan

from locations import EXAMPLES
from mcap_check import assert_clean
from sample_plans import sar

pytestmark = pytest.mark.sitl


def skyspec(*args, timeout=300):
    p = subprocess.run([sys.executable, "-m", "skyspec.gcs", *args], capture_output=True, text=True, timeout=timeout,
                       cwd=EXAMPLES.parent.parent)
    return p.returncode, p.stdout, p.stderr


def test_fly_task3_repairs_flies_verifies_and_logs(tmp_path):
    log, png = tmp_path / "task3.mcap", tmp_path / "task3.png"
    code, out, err = skyspec("fly", "--mission", f"{EXAMPLES}/task3.mission.yaml", "--log", str(log),
                             "--png", str(png), "--json")
    assert code == 0, err[-2000:]
    d = json.loads(out)
    assert d["stl"] == "G[0:40](~R_o)&F[0:20](R_g)"
    assert d["repaired_stl"] and "F[0:20]" not in d["repaired_stl"] and "G[0:40](~R_o)" in d["repaired_stl"]
    assert d["plan"]["robustness"] > 0 and d["mission_items"] > 3
    v = d["verification"]
    assert v["verdict"] == "PASS" and v["robustness"] >= 0 and v["per_subformula"]
    assert d["log"] == str(log) and png.stat().st_size > 10_000
    counts = validate(log)["messages"]
    for topic in ("/instruction", "/stl", "/diagnosis", "/repair", "/plan", "/plan/trajectory", "/mission/items",
                  "/world/regions", "/world/geojson", "/telemetry/location", "/telemetry/pose", "/verification",
                  "/statustext"):
        assert counts.get(topic, 0) > 0, topic
    assert validate(log)["attachments"] == ["conventions.md", "task3.plan"]
    assert_clean(log)
    with open(log, "rb") as f:
        records = [(ch.topic, json.loads(m.data)) for _, ch, m in make_reader(f).iter_messages(
            topics=["/mission/items", "/mission/progress"])]
    items = [len(r["items"]) for t, r in records if t == "/mission/items"][-1]
    progress = [(r["current"], r["total"]) for t, r in records if t == "/mission/progress"]
    assert progress and {total for _, total in progress} == {items} and max(c for c, _ in progress) < items


def test_fly_never_repair_exits_3_with_the_diagnosis():
    code, out, err = skyspec("fly", "--mission", f"{EXAMPLES}/task3.mission.yaml", "--repair", "never", "--json")
    assert code == 3, err[-2000:]
    d = json.loads(out)
    assert d["verification"] is None and d["repair"]["status"] == "infeasible"
    assert "R_g" in json.dumps(d["repair"]["diagnosis"])


@pytest.mark.parametrize("args, where", [
    (["fly", "search area 1"], "fly"),
    (["fly", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--connect", "http://vehicle"], "--connect"),
    (["fly", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--stl", "F[0:10](atlantis)"], "stl"),
    (["fly", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--wind", "fast"], "--wind"),
    (["verify", "--world", f"{EXAMPLES}/sar.world.yaml"], "verify"),
    (["fly", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--log", "/nonexistent/dir/run.mcap"], "--log"),
    (["fly", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--runs", "0"], "--runs"),
])
def test_bad_input_is_exit_2_without_traceback(args, where):
    code, out, err = skyspec(*args, "--json", timeout=60)
    assert code == 2, err
    assert "Traceback" not in err
    assert where in json.loads(out)["where"]


def test_verify_a_qgroundcontrol_plan_file(tmp_path):
    spec, plan = sar()
    f = qgc.write_plan(compile_plan(plan, spec).mission, tmp_path / "sar.plan")
    code, out, err = skyspec("verify", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--qgc", str(f), "--json")
    assert code == 0, err[-2000:]
    d = json.loads(out)
    assert d["verdict"] == "PASS" and d["mode"] == "mission" and d["runs"] == 1


def test_fly_connect_verifies_in_sitl_first_then_flies_the_vehicle(tmp_path):
    """--connect: the 'real' vehicle here is a separate `skyspec sitl` process."""
    from skyspec.gcs.verify import free_udp_port
    port = free_udp_port()
    vehicle = subprocess.Popen([sys.executable, "-m", "skyspec.gcs", "sitl",
                                "--world", f"{EXAMPLES}/task3.mission.yaml",
                                "--listen", f"udpout:127.0.0.1:{port}", "--speed", "20", "--duration", "600"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=EXAMPLES.parent.parent)
    try:
        code, out, err = skyspec("fly", "--world", f"{EXAMPLES}/task3.mission.yaml",
                                 "--stl", "G[0,30](~R_o) & F[0,30](R_g)", "--connect", f"udpin://127.0.0.1:{port}",
                                 "--log", str(tmp_path / "real.mcap"), "--json")
        assert code == 0, err[-2000:]
        d = json.loads(out)
        assert d["verification"]["verdict"] == "PASS"
        real = d["real_flight"]
        assert real["verdict"] == "PASS" and real["robustness"] > 0
        assert_clean(tmp_path / "real.mcap")          # two flights, live samples and their records
    finally:
        vehicle.terminate()
        vehicle.wait(timeout=10)


def test_repair_ask_declined_flies_nothing(tmp_path):
    from skyspec.gcs.pipeline import Request, run
    from skyspec.missions.world import load_mission
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    asked = []
    res = run(Request(m.world, m.instruction, m.stl, repair="ask", log=tmp_path / "ask.mcap",
                      confirm=lambda q: asked.append(q) or False))
    assert res.exit_code == 3 and res.verification is None and res.compiled is None
    assert asked and "23 s" in asked[0]                     # the operator saw the proposed repair
    assert res.repair["status"] == "repaired" and res.repaired_stl is None
    assert "Not flown" in res.summary and "declined" in res.summary
    counts = validate(tmp_path / "ask.mcap")["messages"]
    assert counts["/repair"] == 1 and counts["/diagnosis"] == 1 and counts["/stl"] == 1
    assert_clean(tmp_path / "ask.mcap")


def test_verify_refuses_a_plan_file_without_takeoff_naming_the_item(tmp_path):
    spec, plan = sar()
    m = compile_plan(plan, spec).mission
    f = qgc.write_plan(m.with_items(m.items[1:]), tmp_path / "no_takeoff.plan")
    code, out, err = skyspec("verify", "--mission", f"{EXAMPLES}/sar.mission.yaml", "--qgc", str(f), "--json",
                             timeout=60)
    assert code == 2 and "Traceback" not in err
    assert json.loads(out)["where"].endswith("item 0")


def test_a_late_waypoint_mission_is_replanned_with_earlier_deadlines():
    from skyspec.gcs.pipeline import Request, run
    from skyspec.missions.world import load_mission
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    res = run(Request(m.world, stl="G[0,30](~R_o) & F[0,30](R_g)"))
    assert res.exit_code == 0 and res.verification.verdict == "PASS"
    assert res.verification.spec_text == "G[0:30](~R_o)&F[0:30](R_g)"      # verified against the STL as given
    if res.first_verification is not None:                                  # the usual case: 1-3 s late
        assert res.first_verification.diagnosis.cause == "timing"
        assert res.refinement.startswith("re-plan for") or res.refinement == "offboard stream"
