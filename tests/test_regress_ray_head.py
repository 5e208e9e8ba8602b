"""`--ray local`'s own Ray instance leaves no process behind: after an error inside the suite, after
Ctrl-C at the station, and after the station itself is killed. The independent answer is the
process tree: every descendant of the station seen while the instance ran (GCS, raylet, workers)
must be gone afterwards."""
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from skyspec.gcs.regress.engines import RayEngine

from locations import EXAMPLES, ROOT

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
GONE_S = 60.0      # Ray's own shutdown takes 1-2 s here; a loaded CI machine may take longer


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent) of a process, None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return fields[0], int(fields[1])


def _cmd(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def descendants(root: int) -> dict[int, str]:
    """Every live process below ``root`` in the process tree, with its command line."""
    children: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit() and (s := _stat(int(d))) is not None and s[0] != "Z":
            children.setdefault(s[1], []).append(int(d))
    found, todo = {}, [root]
    while todo:
        for c in children.get(todo.pop(), []):
            found[c] = _cmd(c)
            todo.append(c)
    return found


def alive(pids) -> list[int]:
    return [p for p in pids if (s := _stat(p)) is not None and s[0] != "Z"]


def wait_gone(pids, timeout: float = GONE_S) -> list[int]:
    deadline = time.monotonic() + timeout
    while (left := alive(pids)) and time.monotonic() < deadline:
        time.sleep(0.2)
    return left


def ray_daemons(procs: dict[int, str]) -> bool:
    return any("gcs_server" in c for c in procs.values()) and any("raylet" in c for c in procs.values())


def test_an_error_inside_the_suite_stops_the_local_instance_and_all_its_processes():
    engine = RayEngine("local", cpus=1)
    before = descendants(os.getpid())                # earlier tests' (multiprocessing's resource tracker)
    with pytest.raises(RuntimeError, match="planning failed"):
        with engine:
            head = engine._head
            head.address()                           # up: its daemons run
            seen = {p: c for p, c in descendants(os.getpid()).items() if p not in before}
            assert ray_daemons(seen), seen
            raise RuntimeError("planning failed")
    assert alive(seen) == [], {p: seen[p] for p in alive(seen)}     # stopped before ``with`` was left
    assert not head.temp_dir.exists()


SUITE = f"""
name: interrupted
missions: [{{mission: {EXAMPLES}/task1.mission.yaml}}]
grid:
  wind: [{{speed: 0}}, {{speed: 3, from: 90}}]
runs: 20
seed: 1
"""


def _as_foreground_job():
    """In the child: Ctrl-C delivered as to a terminal's foreground job. A test run started in the background
    (`pytest &`, nohup) hands its children SIGINT ignored, which a station would then rightly keep ignoring."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _station_flying_on_ray(tmp_path):
    """`skyspec regress --ray local` in a process group of its own (as a terminal's foreground job), once its
    Ray workers fly; with every descendant seen by then."""
    suite = tmp_path / "s.suite.yaml"
    suite.write_text(SUITE)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "skyspec.gcs", "regress", str(suite), "--ray", "local", "--ray-cpus",
                             "2", "--no-progress", "--time-limit", "600"], env=env, start_new_session=True,
                            preexec_fn=_as_foreground_job,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen: dict[int, str] = {}
    deadline = time.monotonic() + 300
    while not any(c.startswith("ray::_fly_indexed") for c in seen.values()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no Ray worker was seen flying"
        time.sleep(0.2)
        seen.update(descendants(proc.pid))
    assert ray_daemons(seen), seen
    return proc, seen


def test_ctrl_c_at_the_station_stops_its_ray_instance_and_all_its_processes(tmp_path):
    proc, seen = _station_flying_on_ray(tmp_path)
    os.killpg(proc.pid, signal.SIGINT)               # what a terminal's Ctrl-C does: the foreground group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1 and b"interrupted" in err, err
    assert alive(seen) == [], {p: seen[p] for p in alive(seen)}


def test_a_killed_station_takes_its_ray_instance_with_it(tmp_path):
    proc, seen = _station_flying_on_ray(tmp_path)
    proc.kill()                                      # no finally runs: the kernel tells ray start (PDEATHSIG)
    proc.communicate()
    left = wait_gone(seen)
    assert left == [], {p: seen[p] for p in left}
    # what a killed station cannot do itself: remove the head's temp dir (its logs)
    start = next(c.split() for c in seen.values() if " start --head " in c)
    shutil.rmtree(start[start.index("--temp-dir") + 1])
