"""Regression suites flown: the local and Ray engines against flights flown in the test's own
process (the independent answer: a flight's result depends only on mission, cell and seed), a
worker killed mid-flight, and the CLI's exit code, JUnit, report and logs for a failing suite."""
import json
import os
import signal
import threading
import time
import xml.etree.ElementTree as ET

import pytest

from skyspec.gcs.cli import main
from skyspec.gcs.regress.engines import LocalEngine, RayEngine
from skyspec.gcs.regress.flights import fly_task
from skyspec.gcs.regress.prepare import prepare
from skyspec.gcs.regress.runner import tasks_of
from skyspec.gcs.regress.suite import load_suite

from locations import EXAMPLES

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
PLAN_S = 600.0      # SCIP solves task1 in seconds; a loaded CI machine must not turn that into a time-out

SUITE = f"""
name: small
missions: [{{mission: {EXAMPLES}/task1.mission.yaml}}]
grid:
  wind: [{{speed: 0}}, {{speed: 4, from: 90}}]
  gps_noise: 0.3
  fault: [none, {{link_drop: {{at: 12, for: 30}}}}]
runs: 1
seed: 3
"""


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = tmp_path_factory.mktemp("suite") / "small.suite.yaml"
    path.write_text(SUITE)
    suite = load_suite(path)
    prepared = [prepare(m, time_limit=PLAN_S) for m in suite.missions]
    assert prepared[0].error is None, prepared[0].error
    tasks = tasks_of(suite, prepared)
    # flown here, one after another, in this process
    reference = {t: fly_task(prepared[t.mission], suite.cells[t.cell], t) for t in tasks}
    return path, suite, prepared, tasks, reference


def run(engine, suite, prepared, tasks):
    got = []
    engine.run(prepared, list(suite.cells), tasks, False, got.append)
    return got


def test_local_and_ray_engines_give_the_flights_flown_here_exactly(small):
    _, suite, prepared, tasks, reference = small
    assert len(tasks) == 4
    # the link drop makes the vehicle return (NAV_DLL_ACT) before the goal: the suite sees both verdicts
    assert {o.passed for o in reference.values()} == {True, False}
    local = run(LocalEngine(2), suite, prepared, tasks)
    ray = run(RayEngine("local", cpus=2), suite, prepared, tasks)
    for got in (local, ray):
        assert sorted(o.task for o in got) == sorted(tasks)
        for o in got:
            assert o.result() == reference[o.task].result() and o.attempts == 1


def test_a_worker_killed_mid_flight_is_replaced_and_its_flight_flown_again(small):
    _, suite, prepared, tasks, reference = small
    engine = LocalEngine(2)
    killed = []

    def kill_the_first(task, pid):
        if not killed:
            killed.append(task)
            threading.Timer(0.3, os.kill, (pid, signal.SIGKILL)).start()   # while it flies
    engine.on_start = kill_the_first
    got = run(engine, suite, prepared, tasks)
    assert sorted(o.task for o in got) == sorted(tasks), "every flight accounted for"
    again = {o.task: o for o in got}[killed[0]]
    assert again.attempts == 2 and again.error is None
    assert all(o.result() == reference[o.task].result() for o in got)


def _parent(pid: int) -> int:
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[1])


def _ours(pid: int) -> bool:
    """A descendant of this test process (the local Ray instance's worker), nobody else's."""
    while pid > 1:
        pid = _parent(pid)
        if pid == os.getpid():
            return True
    return False


def _ray_flying_worker() -> int | None:
    """The pid of one of our Ray workers running a flight (Ray names the process after its task)."""
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/cmdline", "rb") as f:
                    if f.read().startswith(b"ray::_fly_indexed") and _ours(int(d)):
                        return int(d)
            except (OSError, ValueError, IndexError):
                pass
    return None


def test_a_ray_worker_killed_mid_flight_is_retried_by_ray(small):
    _, suite, prepared, tasks, reference = small
    killed, stop = [], threading.Event()

    def killer():
        while not stop.wait(0.05):
            pid = _ray_flying_worker()
            if pid is not None:
                time.sleep(0.3)                      # while it flies
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                return
    t = threading.Thread(target=killer, daemon=True)
    t.start()
    try:
        got = run(RayEngine("local", cpus=2), suite, prepared, tasks)
    finally:
        stop.set()
        t.join()
    assert killed, "no Ray worker was seen flying"
    assert sorted(o.task for o in got) == sorted(tasks), "every flight accounted for"
    assert all(o.result() == reference[o.task].result() for o in got)


def test_a_mission_that_fails_its_rule_exits_4_with_a_junit_failure_naming_it(small, tmp_path, capsys):
    path, suite, _, _, reference = small
    junit, out = tmp_path / "r.xml", tmp_path / "report"
    code = main(["regress", str(path), "--workers", "2", "--junit", str(junit), "--out", str(out), "--mcap",
                 "--json", "--no-progress", "--time-limit", str(PLAN_S)])
    stdout = capsys.readouterr().out.strip().splitlines()
    assert code == 4 and len(stdout) == 1
    d = json.loads(stdout[0])
    assert d["exit_code"] == 4 and d["flights"] == 4 and d["failed"] == 2 and d["passed"] == 2
    cases = ET.parse(junit).getroot().findall(".//testcase")
    assert len(cases) == 4
    failures = {c.get("name"): c.find("failure") for c in cases if c.find("failure") is not None}
    assert set(failures) == {c.label() for c in suite.cells if c.fault.link_drop}
    for f in failures.values():
        assert f.get("message").startswith("task1 in ") and "F[0:50](R_g) violated, margin" in f.get("message")
    # the margins in the JSON are the flights flown here
    flown = {(c["cell"]["label"], f["seed"]): f["margin"]
             for m in d["missions"] for c in m["cases"] for f in c["flights"]}
    assert flown == {(suite.cells[t.cell].label(), t.seed): o.margin for t, o in reference.items()}
    assert {p.name for p in out.iterdir()} >= {"report.md", "margins.png", "pass_fraction.png", "flights"}
    assert len(list((out / "flights" / "task1").glob("*.mcap"))) == 4
    assert "F[0:50](R_g) violated" in (out / "report.md").read_text()


def test_the_lockstep_upload_is_what_the_mavlink_endpoint_stores(small):
    from types import SimpleNamespace

    from skyspec.gcs.regress import lockstep
    from skyspec.gcs.verify import free_udp_port
    from skyspec.missions import mission_items as mi
    from skyspec.sitl.vehicle import Vehicle
    p = small[2][0]
    m = p.compiled.mission
    assert m.geofence.polygons, "the example's workspace is a fence"
    v = Vehicle(p.spec.world, listen=f"udpout:127.0.0.1:{free_udp_port()}")    # its endpoint, never started
    try:
        raw = [SimpleNamespace(**it.to_mavlink(i)) for i, it in enumerate(m.items)]
        fence = [SimpleNamespace(**it.to_mavlink(i, mi.MissionType.FENCE)) for i, it in enumerate(m.geofence.items())]
        assert list(map(repr, lockstep.sitl_items(v, m))) == [repr(v.endpoint._item(r)) for r in raw]   # NaN == NaN
        assert lockstep.sitl_fence(v, m.geofence) == v.endpoint._fence(fence)
    finally:
        v.stop()


def test_a_repaired_mission_is_prepared_as_fly_repair_auto_prepares_it():
    # Task 3 is infeasible as written: repaired, then re-planned (or the repair widened) for the
    # waypoint vehicle's timing, by the pipeline's own stages
    from skyspec.gcs import pipeline
    from skyspec.missions.world import load_mission
    entry = next(e for e in load_suite(f"{EXAMPLES}/examples.suite.yaml").missions if e.name == "task3")
    got = prepare(entry)
    m = load_mission(f"{EXAMPLES}/task3.mission.yaml")
    want = pipeline.prepare(pipeline.Request(m.world, stl=m.stl, repair="auto"))
    assert got.error is None and got.repaired_stl == want.repaired_stl
    assert got.compiled.robustness == pytest.approx(want.compiled.robustness)
