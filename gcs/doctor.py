"""What the station window needs from the system: Qt's xcb platform plugin (the desktop window
on X11) and QtGui link against system libraries that a fresh Debian machine lacks (without
libxcb-cursor0, libxcb-icccm4 and libxcb-keysyms1 the window aborts with exit 134). ``check``
asks the dynamic linker (ldd) which of them are missing and names the Debian package of each.
``make system-deps`` installs the same list."""
from __future__ import annotations

import importlib.util
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

# soname -> Debian 12 package (found with `dpkg -S` on the libraries ldd resolves)
PACKAGES = {
    "libEGL.so.1": "libegl1", "libGL.so.1": "libgl1", "libGLX.so.0": "libglx0", "libOpenGL.so.0": "libopengl0",
    "libGLdispatch.so.0": "libglvnd0", "libfontconfig.so.1": "libfontconfig1", "libfreetype.so.6": "libfreetype6",
    "libglib-2.0.so.0": "libglib2.0-0", "libgthread-2.0.so.0": "libglib2.0-0", "libdbus-1.so.3": "libdbus-1-3",
    "libX11.so.6": "libx11-6", "libX11-xcb.so.1": "libx11-xcb1", "libxcb.so.1": "libxcb1",
    "libxcb-cursor.so.0": "libxcb-cursor0", "libxcb-icccm.so.4": "libxcb-icccm4", "libxcb-image.so.0": "libxcb-image0",
    "libxcb-keysyms.so.1": "libxcb-keysyms1", "libxcb-randr.so.0": "libxcb-randr0",
    "libxcb-render-util.so.0": "libxcb-render-util0", "libxcb-render.so.0": "libxcb-render0",
    "libxcb-shape.so.0": "libxcb-shape0", "libxcb-shm.so.0": "libxcb-shm0", "libxcb-sync.so.1": "libxcb-sync1",
    "libxcb-util.so.1": "libxcb-util1", "libxcb-xfixes.so.0": "libxcb-xfixes0", "libxcb-xkb.so.1": "libxcb-xkb1",
    "libxkbcommon-x11.so.0": "libxkbcommon-x11-0", "libxkbcommon.so.0": "libxkbcommon0",
}
# the Qt libraries whose dependencies matter: the X11 platform plugin, its QPA library, QtGui/Widgets
QT_FILES = ("plugins/platforms/libqxcb.so", "lib/libQt6XcbQpa.so.6", "lib/libQt6Gui.so.6", "lib/libQt6Widgets.so.6")


@dataclass(frozen=True)
class Finding:
    ok: bool
    missing: tuple[str, ...] = ()        # sonames the dynamic linker cannot find
    packages: tuple[str, ...] = ()       # the Debian packages that provide them
    problem: str = ""

    def to_dict(self) -> dict:
        return {"ok": self.ok, "missing_libraries": list(self.missing), "debian_packages": list(self.packages),
                "problem": self.problem}

    def text(self) -> str:
        if self.ok:
            return "the station window's system libraries are all present"
        if self.problem:
            return self.problem
        return (f"the station window cannot start: missing {', '.join(self.missing)}\n"
                f"install them with: sudo apt-get install {' '.join(self.packages)}   (or: make system-deps)")


def qt_dir() -> Path | None:
    spec = importlib.util.find_spec("PySide6")
    return Path(spec.origin).parent / "Qt" if spec and spec.origin else None


def check() -> Finding:
    qt = qt_dir()
    if qt is None:
        return Finding(False, problem="PySide6 is not installed (pip install -e '.[gcs]')")
    if shutil.which("ldd") is None:
        return Finding(False, problem="ldd is not available: cannot check the Qt libraries")
    missing: list[str] = []
    for rel in QT_FILES:
        f = qt / rel
        if not f.exists():
            continue
        out = subprocess.run(["ldd", str(f)], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if "not found" in line:
                so = line.split("=>")[0].strip()
                if so not in missing:
                    missing.append(so)
    packages = tuple(dict.fromkeys(PACKAGES.get(so, f"(the package providing {so})") for so in missing))
    return Finding(not missing, tuple(missing), packages)
