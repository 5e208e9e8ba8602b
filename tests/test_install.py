"""The built wheel installs one top-level package, skyspec, and its commands run from it alone (issue 20)."""
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROOMS = ("missions", "planner", "translator", "sitl", "gcs")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The wheel built from the files git keeps (not the ignored build outputs), installed into a fresh
    virtualenv whose third-party packages are the dev environment's (added as a plain path, so its editable
    skyspec finder is not activated)."""
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    tracked = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                             capture_output=True, check=True).stdout
    for name in tracked.decode().split("\0"):
        if name and (ROOT / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                    "-w", str(tmp), str(src)], check=True, capture_output=True)
    wheel, = tmp.glob("skyspec-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # from outside the checkout and with nothing of it on the path: its skyspec.egg-info would pass for this install
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps",
                    "--ignore-installed", str(wheel)], check=True, capture_output=True, cwd=tmp, env=clean)
    # after the install: with the dev packages in view, pip would take the editable skyspec for this one
    (Path(site) / "dev-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return wheel, venv, Path(site)


def test_the_wheel_holds_only_the_skyspec_package(installed):
    wheel, _, _ = installed
    tops = {n.split("/")[0] for n in zipfile.ZipFile(wheel).namelist()}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"skyspec"}
    names = zipfile.ZipFile(wheel).namelist()
    assert "skyspec/translator/model/model.safetensors" in names
    assert "skyspec/missions/examples/task3.mission.yaml" in names
    assert not any(n.endswith("metrics.csv") for n in names)


def test_commands_run_from_the_installed_package_alone(installed, tmp_path):
    _, venv, site = installed
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    def run(*a):
        return subprocess.run(a, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    probe = run(str(venv / "bin" / "python"), "-c",
                "import sys, skyspec.gcs.cli, skyspec.planner, skyspec.translator, skyspec.sitl, skyspec.missions;"
                "print(skyspec.planner.__file__);"
                f"print(sorted(m for m in sys.modules if m.split('.')[0] in {ROOMS!r}))")
    assert probe.returncode == 0, probe.stderr
    where, generic = probe.stdout.splitlines()
    assert where.startswith(str(site)) and generic == "[]"
    assert run(str(venv / "bin" / "skyspec"), "demo", "--help").returncode == 0
    mission = site / "skyspec" / "missions" / "examples" / "task1.mission.yaml"
    plan = run(str(venv / "bin" / "skyspec"), "plan", "--mission", str(mission), "--json")
    assert plan.returncode == 0, plan.stderr
    assert plan.stdout.startswith('{"status": "optimal"'), plan.stdout[:400]


def test_no_source_file_imports_a_room_by_its_generic_name():
    import re
    generic = re.compile(rf"^\s*(from|import) ({'|'.join(ROOMS)})(\.|\s|$)", re.M)
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "*.py"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    offenders = [f"{f}:{s.count(chr(10), 0, m.start()) + 1}" for f in files if (ROOT / f).is_file()
                 for s in [(ROOT / f).read_text()] for m in generic.finditer(s)]
    assert offenders == []
