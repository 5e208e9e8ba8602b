"""The station's desktop entry: valid by freedesktop.org's own validator, its icon an SVG that Qt
renders, and `make install-desktop` puts both where the desktop's menu looks, naming this
environment's skyspec."""
import configparser
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ENTRY = ROOT / "packaging" / "skyspec-station.desktop"
ICON = ROOT / "packaging" / "skyspec-station.svg"


def entry(path: Path) -> configparser.SectionProxy:
    cp = configparser.ConfigParser(interpolation=None, delimiters=("=",))
    cp.optionxform = str      # keys are case-sensitive
    cp.read(path, encoding="utf-8")
    return cp["Desktop Entry"]


@pytest.mark.skipif(shutil.which("desktop-file-validate") is None,
                    reason="desktop-file-validate (Debian desktop-file-utils, `make system-deps`) is not installed")
def test_the_desktop_entry_passes_desktop_file_validate():
    p = subprocess.run(["desktop-file-validate", str(ENTRY)], capture_output=True, text=True)
    assert p.returncode == 0 and not p.stdout.strip(), p.stdout + p.stderr


def test_the_entry_launches_the_station_window_with_its_icon():
    e = entry(ENTRY)
    for key in ("Type", "Name", "Exec", "Icon"):      # required for an Application, or what a menu shows
        assert e.get(key), key
    assert e["Type"] == "Application" and e["Terminal"] == "false"
    assert e["Exec"].split()[:2] == ["skyspec", "station"]
    assert e["Icon"] == ICON.stem


def test_the_icon_is_an_svg_that_qt_renders():
    pytest.importorskip("PySide6.QtSvg")
    from PySide6.QtSvg import QSvgRenderer
    r = QSvgRenderer(str(ICON))
    assert r.isValid() and r.defaultSize().width() == r.defaultSize().height() == 64


def test_make_install_desktop_installs_entry_and_icon(tmp_path):
    bin_dir = Path(sys.executable).parent
    if shutil.which("make") is None or not (bin_dir / "skyspec").exists():
        pytest.skip("needs make and the skyspec console script")
    apps, icons = tmp_path / "applications", tmp_path / "icons"
    p = subprocess.run(["make", "-s", "install-desktop", f"BIN={bin_dir}", f"DESKTOP_DIR={apps}",
                        f"ICON_DIR={icons}"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    installed = apps / ENTRY.name
    assert (icons / ICON.name).read_bytes() == ICON.read_bytes()
    program, verb = entry(installed)["Exec"].split()[:2]
    assert Path(program) == bin_dir / "skyspec" and Path(program).exists() and verb == "station"
    if shutil.which("desktop-file-validate"):
        v = subprocess.run(["desktop-file-validate", str(installed)], capture_output=True, text=True)
        assert v.returncode == 0, v.stdout
