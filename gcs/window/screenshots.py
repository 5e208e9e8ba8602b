"""Screenshots of the station window's main states, taken from the real window driven through
the whole flow (real translator, planner, SITL, MAVSDK):

    xvfb-run -a -s "-screen 0 1600x1000x24" python -m skyspec.gcs.window.screenshots docs/screenshots

(`make screenshots`). The README shows them; tests/test_station_screenshots.py regenerates them
offscreen and checks that none is blank."""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from PySide6.QtWidgets import QApplication

from skyspec.missions.world import load_mission

from ..station import LinkState, Station, VerifySettings
from .main_window import StationWindow

EXAMPLES = Path(__file__).resolve().parents[2] / "missions" / "examples"
SIZE = (1600, 1000)
LIMIT_S = 300.0        # a hung stage ends the run instead of waiting for ever


def wait_until(app: QApplication, pred, what: str, limit_s: float = LIMIT_S) -> None:
    """Run Qt's events until ``pred`` holds; TimeoutError naming ``what`` after ``limit_s``."""
    deadline = time.monotonic() + limit_s
    while not pred():
        if time.monotonic() > deadline:
            raise TimeoutError(f"screenshots: {what} did not happen within {limit_s:.0f} s")
        app.processEvents()
        time.sleep(0.02)
    for _ in range(5):
        app.processEvents()


def _window(world, **kw) -> StationWindow:
    win = StationWindow(Station(world, **kw))
    win.resize(*SIZE)
    win.show()
    return win


def _run(app, win: StationWindow, job: str, *args) -> None:
    win.submit(job, *args)
    wait_until(app, lambda: not win.busy, job)


def shoot(out: Path, sitl_speed: float = 5.0) -> list[Path]:
    """Drive a real window through translate, plan, verify and flight, saving a PNG of each state into ``out``."""
    app = QApplication.instance() or QApplication(sys.argv[:1])
    out.mkdir(parents=True, exist_ok=True)
    saved: list[Path] = []

    def save(win: StationWindow, name: str) -> None:
        app.processEvents()
        path = out / f"{name}.png"
        win.grab().save(str(path))
        saved.append(path)

    sar = load_mission(EXAMPLES / "sar.mission.yaml")
    log = Path(tempfile.mkdtemp(prefix="skyspec-shots-")) / "session.mcap"
    win = _window(sar.world, log=log, sitl_speed=sitl_speed)
    win.mission.instruction.set_instruction(sar.instruction)
    _run(app, win, "translate", sar.instruction)
    _run(app, win, "plan")
    save(win, "1-translated-and-planned")
    win.verify.started(1)
    _run(app, win, "verify", VerifySettings(1))
    save(win, "2-verified")
    _run(app, win, "connect", None)
    _run(app, win, "upload")
    _run(app, win, "arm_and_start")
    total = len(win.station.compiled.mission.items)
    wait_until(app, lambda: win.station.telemetry.item[0] >= total // 2, "half the mission")
    win.bottom_tabs.setCurrentIndex(1)
    save(win, "3-flying")
    wait_until(app, lambda: win.station.flight_outcome is not None, "the end of the mission")
    win.station.stop_sitl()
    wait_until(app, lambda: win.station.link_state is LinkState.LOST, "link loss")
    save(win, "4-link-lost")
    win.close()

    t3 = load_mission(EXAMPLES / "task3.mission.yaml")
    win = _window(t3.world)
    win.station.set_instruction(t3.instruction)
    win.mission.instruction.set_instruction(t3.instruction)
    win.mission.stl.setText(t3.stl)
    win.station.set_stl(t3.stl)
    _run(app, win, "plan")
    save(win, "5-task3-diagnosis")
    _run(app, win, "apply_repair", win.mission.overrides())
    save(win, "6-task3-repaired")
    win.close()

    win = _window(sar.world)
    r = win.open_log(log)
    win.replay_slider.setValue(len(r) * 2 // 3)
    win.bottom_tabs.setCurrentIndex(0)          # the plots replay too, the slider's time as a cursor
    save(win, "7-replay")
    win.close()
    return saved


if __name__ == "__main__":
    for p in shoot(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/screenshots")):
        print(p)
