"""The self-contained station (`make bundle`, PyInstaller: packaging/README.md) starts its window offscreen, plans
an example it carries, and answers as the checkout does.

Building the bundle takes minutes (about ten on the shared 2-core machine), so `make test` does not build it:
the bundle's tests run only when dist/skyspec/skyspec exists (`make bundle` first) or SKYSPEC_BUNDLE names a
bundled `skyspec` (then a missing one fails rather than skips). The window's smoke command runs against the
checkout in every run, so that its flag cannot rot while no bundle is built."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from locations import EXAMPLES, ROOT

BUNDLE = Path(os.environ.get("SKYSPEC_BUNDLE") or ROOT / "dist" / "skyspec" / "skyspec")
needs_bundle = [pytest.mark.slow, pytest.mark.skipif(
    not BUNDLE.exists() and not os.environ.get("SKYSPEC_BUNDLE"),
    reason="no bundle: `make bundle` builds dist/skyspec (minutes), or SKYSPEC_BUNDLE=path/to/skyspec")]
CHECKOUT = [sys.executable, "-m", "skyspec.gcs"]


def _env() -> dict:
    """The bundle runs alone: no checkout on the path, no display, a private translator cache."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["QT_QPA_PLATFORM"] = "offscreen"
    return env


def _run(cmd: list, tmp_path: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = _env() if cmd[0] == str(BUNDLE) else dict(os.environ, PYTHONPATH=str(ROOT), QT_QPA_PLATFORM="offscreen")
    env["SKYSPEC_CACHE"] = str(tmp_path / "cache")
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=timeout)
    assert "Traceback" not in p.stderr, p.stderr
    return p


@pytest.mark.parametrize("skyspec", [pytest.param(CHECKOUT, id="checkout"),
                                     pytest.param([BUNDLE], id="bundle", marks=needs_bundle)])
def test_the_station_window_opens_offscreen_and_quits(skyspec, tmp_path):
    log = tmp_path / "session.mcap"
    p = _run([*skyspec, "ui", "--no-connect", "--log", log, "--quit-after", "2"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert log.stat().st_size > 0 and log.read_bytes()[:8] == b"\x89MCAP0\r\n"   # the session was recorded and closed


@pytest.mark.parametrize("flag", ["-1", "0"])
def test_quit_after_must_be_positive(flag, tmp_path):
    p = _run([*CHECKOUT, "ui", "--no-connect", "--quit-after", flag], tmp_path)
    assert p.returncode == 2 and f"--quit-after {float(flag)} is not positive" in p.stderr, p.stderr


def _carried(name: str) -> Path:
    """A file the bundle carries (PyInstaller's _internal folder), not the checkout's."""
    return BUNDLE.parent / "_internal" / "skyspec" / name


@pytest.mark.parametrize("skyspec", [pytest.param([BUNDLE], id="bundle", marks=needs_bundle)])
def test_the_bundle_plans_its_example_as_the_checkout_does(skyspec, tmp_path):
    example = _carried("missions/examples/sar.mission.yaml")
    assert example.read_text() == (EXAMPLES / "sar.mission.yaml").read_text()
    assert _run([*skyspec, "plan", "--help"], tmp_path).returncode == 0
    bundled = _run([*skyspec, "plan", "--mission", example, "--json"], tmp_path)
    checkout = _run([*CHECKOUT, "plan", "--mission", EXAMPLES / "sar.mission.yaml", "--json"], tmp_path)
    b, c = json.loads(bundled.stdout), json.loads(checkout.stdout)
    assert bundled.returncode == checkout.returncode == 0
    assert b["status"] == c["status"] == "optimal" and b["stl"] == c["stl"] and b["steps"] == c["steps"]
    assert abs(b["robustness"] - c["robustness"]) < 1e-3


@pytest.mark.parametrize("skyspec", [pytest.param([BUNDLE], id="bundle", marks=needs_bundle)])
def test_the_bundle_translates_or_names_the_install_it_lacks(skyspec, tmp_path):
    p = _run([*skyspec, "translate", "reach the goal within 20 s and avoid the obstacle", "--world",
              _carried("missions/examples/task3.mission.yaml"), "--json"], tmp_path)
    d = json.loads(p.stdout)
    if _carried("translator/model/model.safetensors").exists():   # built with the translator (the default)
        assert p.returncode == 0 and "F" in d["stl"] and "G" in d["stl"], d
    else:                                                          # SKYSPEC_BUNDLE_TRANSLATOR=0
        assert p.returncode == 1 and "this bundle was built without" in d["error"] and "make bundle" in d["expected"], d


@pytest.mark.parametrize("skyspec", [pytest.param([BUNDLE], id="bundle", marks=needs_bundle)])
def test_the_bundled_doctor_finds_what_it_carries(skyspec, tmp_path):
    p = _run([*skyspec, "doctor", "--json"], tmp_path)
    by = {c["name"]: c for c in json.loads(p.stdout)["checks"]}
    assert by["qt"]["ok"] and by["scip"]["ok"] and by["mavsdk"]["ok"], by
