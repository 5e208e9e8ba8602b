"""A Ray instance of our own on this machine, for ``--ray local``: ``ray start --head --block`` as a
child process in a process group of its own, with a temp dir of its own.

Started as soon as the suite is validated, it comes up (~4 s) while the station plans and
compiles the missions in the main thread; ``ray.init`` then only connects to it. (Starting
Ray with ``ray.init`` from a second thread instead is unsafe: it installs signal handlers.)

Nothing of it outlives the run: ``stop`` sends SIGTERM to ``ray start`` (which shuts its
daemons down), then kills whatever is left of it (every process of the head carries
``SKYSPEC_RAY_HEAD=<its temp dir>`` in its environment: Ray's workers make process groups of
their own, and an orphan loses its parent). Ctrl-C reaches only the station (the terminal
signals its foreground process group), whose ``finally`` calls ``stop``; and if the station
itself is killed, the kernel sends ``ray start`` SIGTERM (PR_SET_PDEATHSIG), and Ray's daemons
share its fate the same way. The head stays in the station's session: the kernel's autogroup
scheduler shares the CPUs between sessions, and a session of its own would give Ray's
workers a share beside the station's on a loaded machine, which local workers do not have.
"""
from __future__ import annotations

import ctypes
import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STOP_S = 15.0      # SIGTERM to SIGKILL: Ray drains for up to 30 s, but with no job left it takes 1-2 s
LINGER_S = 5.0     # for its daemons and workers to follow ray start, before they are killed


def _die_with_parent() -> None:
    """In the child, before exec: SIGTERM when the station's process dies, however it dies."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


MARKER = "SKYSPEC_RAY_HEAD"
# Ray >= 2.61 refuses to start a head without an authentication token (RAY_AUTH_MODE=token by default); our
# instance gets one, the same for the whole station process: Ray's driver reads the token once per process.
_TOKEN = secrets.token_hex(32)
AUTH_ENV = {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": _TOKEN}


def head_pids(temp_dir: Path | str) -> list[int]:
    """The live processes of the head with this temp dir (zombies excluded: gone, only not yet reaped)."""
    mark = f"{MARKER}={temp_dir}".encode()
    pids = []
    for d in os.listdir("/proc"):
        if d.isdigit() and int(d) != os.getpid():
            try:
                with open(f"/proc/{d}/environ", "rb") as f:
                    if mark not in f.read().split(b"\0"):
                        continue
                with open(f"/proc/{d}/stat") as f:
                    if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                        continue
            except OSError:          # gone meanwhile, or not ours to read
                continue
            pids.append(int(d))
    return pids


class RayHead:
    """``ray start --head`` with ``cpus`` CPUs, started by ``start``, its address by ``address``, gone after ``stop``."""

    def __init__(self, cpus: int | None = None):
        self.cpus = cpus
        self.proc: subprocess.Popen | None = None
        self.temp_dir: Path | None = None
        self.started_at = 0.0

    def start(self) -> None:
        """Launch the head and return at once: it comes up while the caller does other work."""
        self.temp_dir = Path(tempfile.mkdtemp(prefix="skyspec-ray-"))
        cmd = [str(Path(sys.executable).with_name("ray")), "start", "--head", "--block", "--port", "0",
               "--include-dashboard=false", "--disable-usage-stats", "--temp-dir", str(self.temp_dir),
               "--node-ip-address", "127.0.0.1"]     # loopback only: nothing of the run listens beyond this machine
        if self.cpus is not None:
            cmd += ["--num-cpus", str(self.cpus)]
        env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", **AUTH_ENV, **{MARKER: str(self.temp_dir)})   # CI reports nothing
        env.pop("RAY_ADDRESS", None)
        with open(self.temp_dir / "ray-start.log", "wb") as log:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=env,
                                         process_group=0, preexec_fn=_die_with_parent)
        self.started_at = time.perf_counter()

    def address(self, timeout: float = 180.0) -> str:
        """The head's GCS address, waiting until it is up (it writes the address file once its daemons run)."""
        f = self.temp_dir / "ray_current_cluster"
        deadline = time.monotonic() + timeout
        while not f.exists() or not f.read_text().strip():
            if self.proc.poll() is not None:
                raise RuntimeError(f"ray start exited with code {self.proc.returncode}: {self._log_tail()}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"ray start did not come up in {timeout:.0f} s: {self._log_tail()}")
            time.sleep(0.05)
        return f.read_text().strip()

    def _log_tail(self) -> str:
        lines = (self.temp_dir / "ray-start.log").read_text(errors="replace").strip().splitlines()
        return " | ".join(lines[-3:]) or "(no output)"

    def stop(self) -> None:
        """Shut the head down and make sure no process of it is left; remove its temp dir."""
        if self.proc is None:
            return
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(STOP_S)
            except subprocess.TimeoutExpired:
                pass
        # the daemons die with ray start (their PR_SET_PDEATHSIG); what has not yet, or ignored it, is killed
        deadline = time.monotonic() + LINGER_S
        while (left := head_pids(self.temp_dir)) and time.monotonic() < deadline:
            time.sleep(0.1)
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + LINGER_S      # SIGKILL is delivered asynchronously
        while head_pids(self.temp_dir) and time.monotonic() < deadline:
            time.sleep(0.05)
        if self.proc.poll() is None:
            self.proc.wait()
        self.proc = None
        shutil.rmtree(self.temp_dir, ignore_errors=True)
