"""skyspec doctor names the Debian package of every library the Qt window cannot load."""
import json
import shutil
import subprocess
import sys

import pytest

from skyspec.gcs import doctor

from locations import ROOT


def test_doctor_on_this_machine_is_one_json_object():
    p = subprocess.run([sys.executable, "-m", "skyspec.gcs", "doctor", "--json"], capture_output=True, text=True,
                       cwd=ROOT)
    d = json.loads(p.stdout)
    assert p.returncode == (0 if d["ok"] else 1) and "Traceback" not in p.stderr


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
    f = doctor.check()
    assert not f.ok and f.missing == ("libskyspec-absent.so.4",) and f.packages == ("libskyspec-absent4",)
    assert "apt-get install libskyspec-absent4" in f.text()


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
