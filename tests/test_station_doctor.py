"""skyspec doctor names the Debian package (or pip extra) of every piece the station lacks. A missing piece is
made real for the doctor's own code: a PATH without the programs, a Qt plugin linked to a library that is gone,
and, on PYTHONPATH ahead of the installed ones, packages broken the way a bad installation breaks them."""
import json
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from skyspec.gcs import doctor

from locations import ROOT


def test_doctor_on_this_machine_is_one_json_object():
    p = subprocess.run([sys.executable, "-m", "skyspec.gcs", "doctor", "--json"], capture_output=True, text=True,
                       cwd=ROOT)
    d = json.loads(p.stdout)
    assert p.returncode == (0 if d["ok"] else 4) and "Traceback" not in p.stderr
    assert [c["name"] for c in d["checks"]] == ["qt", "audio", "microphone", "scip", "mavsdk", "translator",
                                                "speech-tools"]


def _doctor(env: dict) -> tuple[int, dict]:
    p = subprocess.run([sys.executable, "-m", "skyspec.gcs", "doctor", "--json"], capture_output=True, text=True,
                       cwd=ROOT, env=env, timeout=120)
    assert "Traceback" not in p.stderr, p.stderr
    return p.returncode, json.loads(p.stdout)


def test_programs_missing_from_path_are_named_with_their_packages(tmp_path):
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    (bin_ / "ldd").symlink_to(shutil.which("ldd"))   # the Qt and MAVSDK checks still ask the linker
    rc, d = _doctor(dict(os.environ, PATH=str(bin_)))
    tools = {c["name"]: c for c in d["checks"]}["speech-tools"]
    assert rc == 4 and not d["ok"]
    assert tools["missing"] == ["espeak-ng", "sox"] and tools["debian_packages"] == ["espeak-ng", "sox"]
    assert {"espeak-ng", "sox"} <= set(d["debian_packages"])


def test_broken_python_packages_are_named_with_what_to_install(tmp_path):
    shadow = tmp_path / "site"
    for name, init in {
        # what the real extension raises when the SCIP library its wheel carries is gone
        "pyscipopt": "raise ImportError('libscip-d031042e.so.10.0: cannot open shared object file')",
        "sounddevice": "raise OSError('PortAudio library not found')",   # sounddevice's own error
        "mavsdk": "",                                                    # the package without its lib/libcmavsdk.so
        "all_minilm_l6_v2": "",
    }.items():
        (shadow / name).mkdir(parents=True)
        (shadow / name / "__init__.py").write_text(init + "\n")
    with zipfile.ZipFile(shadow / "all_minilm_l6_v2" / "model.zip", "w") as zf:   # a base without its weights
        zf.writestr("config.json", "{}")
    rc, d = _doctor(dict(os.environ, PYTHONPATH=f"{shadow}{os.pathsep}{ROOT}"))
    by = {c["name"]: c for c in d["checks"]}
    assert rc == 4 and not d["ok"]
    assert not by["scip"]["ok"] and by["scip"]["pip"] == "pip install 'skyspec[planner]'"
    assert not by["audio"]["ok"] and by["audio"]["debian_packages"] == ["libportaudio2"]
    assert not by["mavsdk"]["ok"] and by["mavsdk"]["missing"][0].endswith("mavsdk/lib/libcmavsdk.so")
    assert not by["translator"]["ok"] and by["translator"]["missing"] == ["model.safetensors", "tokenizer.json"]
    assert by["qt"]["ok"] and by["speech-tools"]["ok"]   # what is present still says so
    assert "libportaudio2" in d["debian_packages"] and "pip install 'skyspec[planner]'" in d["pip"]


@pytest.mark.skipif(shutil.which("cc") is None,
                    reason="needs a C compiler to build a library with a missing dependency")
def test_a_missing_library_is_named_with_its_package(tmp_path, monkeypatch):
    # A stand-in platform plugin linked against a library that then disappears: what ldd reports
    # for the real plugin on a fresh Debian machine (this one has the real libraries installed).
    (tmp_path / "stub.c").write_text("int icccm_stub(void) { return 1; }\n")
    (tmp_path / "plugin.c").write_text("int icccm_stub(void); int plugin(void) { return icccm_stub(); }\n")
    subprocess.run(["cc", "-shared", "-fPIC", "-o", tmp_path / "libskyspec-absent.so.4", tmp_path / "stub.c",
                    "-Wl,-soname,libskyspec-absent.so.4"], check=True)
    qt = tmp_path / "Qt"
    (qt / "plugins" / "platforms").mkdir(parents=True)
    subprocess.run(["cc", "-shared", "-fPIC", "-o", qt / "plugins" / "platforms" / "libqxcb.so", tmp_path / "plugin.c",
                    "-Wl,--no-as-needed", tmp_path / "libskyspec-absent.so.4"], check=True)
    (tmp_path / "libskyspec-absent.so.4").unlink()
    monkeypatch.setattr(doctor, "qt_dir", lambda: qt)
    monkeypatch.setitem(doctor.PACKAGES, "libskyspec-absent.so.4", "libskyspec-absent4")
    f = doctor.qt_libraries()
    assert not f.ok and f.missing == ("libskyspec-absent.so.4",) and f.packages == ("libskyspec-absent4",)
    assert "apt-get install libskyspec-absent4" in f.text()
    report = doctor.check()
    assert not report.ok and report.to_dict()["debian_packages"][0] == "libskyspec-absent4"


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("dpkg") is None, reason="dpkg names the packages")
def test_the_package_table_agrees_with_dpkg():
    """Every library the real Qt plugin links is resolved here; dpkg says which package owns it."""
    qt = doctor.qt_dir()
    out = subprocess.run(["ldd", str(qt / "plugins/platforms/libqxcb.so")], capture_output=True, text=True).stdout
    checked = 0
    for line in out.splitlines():
        so, _, rest = line.strip().partition(" => ")
        if so in doctor.PACKAGES and rest.startswith("/"):
            real = subprocess.run(["readlink", "-f", rest.split()[0]], capture_output=True, text=True).stdout.strip()
            owner = subprocess.run(["dpkg", "-S", real.replace("/usr/lib/", "/lib/", 1)], capture_output=True,
                                   text=True).stdout or subprocess.run(["dpkg", "-S", real], capture_output=True,
                                                                       text=True).stdout
            assert owner.split(":")[0] == doctor.PACKAGES[so], (so, owner)
            checked += 1
    assert checked >= 10
