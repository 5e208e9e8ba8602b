"""Benchmark (not a test): how long the station window's GUI event loop stalls during the whole
operator flow on the SAR mission (translate, plan, verify 1 run, connect the embedded SITL,
upload, arm + start, until the mission ends).

A 10 ms QTimer stamps every tick; a stall is the gap between two ticks beyond the 10 ms period.
The window's way (every stage through ``Station.submit``, off the GUI thread) is measured side
by side with a baseline that calls the same stages on the GUI thread, in one run:

    QT_QPA_PLATFORM=offscreen python -m gcs.window.stall_bench [--sitl-speed 10]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication

from missions.world import load_mission

from ..station import Station, VerifySettings
from .main_window import StationWindow
from .screenshots import wait_until

EXAMPLES = Path(__file__).resolve().parents[2] / "missions" / "examples"
PERIOD_MS = 10


class StallMeter:
    def __init__(self):
        self.stamps: list[float] = []
        self.timer = QTimer()
        self.timer.setInterval(PERIOD_MS)
        self.timer.timeout.connect(lambda: self.stamps.append(time.perf_counter()))

    def __enter__(self):
        self.timer.start()
        return self

    def __exit__(self, *exc):
        self.timer.stop()

    def stats(self) -> dict:
        gaps = np.diff(self.stamps) * 1e3 - PERIOD_MS
        return {"ticks": len(self.stamps), "max_stall_ms": float(gaps.max()), "p99_stall_ms": float(np.percentile(gaps, 99)),
                "stalls_over_100ms": int((gaps > 100).sum())}


def flow(app: QApplication, off_thread: bool, sitl_speed: float) -> dict:
    sar = load_mission(EXAMPLES / "sar.mission.yaml")
    win = StationWindow(Station(sar.world, sitl_speed=sitl_speed))
    win.resize(1600, 1000)
    win.show()
    steps = [("translate", (sar.instruction,)), ("plan", ()), ("verify", (VerifySettings(1),)), ("connect", (None,)),
             ("upload", ()), ("arm_and_start", ())]
    t0 = time.perf_counter()
    with StallMeter() as meter:
        for job, args in steps:
            if off_thread:
                win.submit(job, *args)
                wait_until(app, lambda: not win.busy, job)
            else:                      # the baseline: the stage runs inside a GUI-thread slot
                done = []
                QTimer.singleShot(0, lambda: done.append(getattr(win.station, job)(*args)))
                wait_until(app, lambda: bool(done), job)
        wait_until(app, lambda: win.station.flight_outcome is not None, "the end of the mission")
    out = meter.stats()
    out["wall_s"] = time.perf_counter() - t0
    out["outcome"] = win.station.flight_outcome
    win.close()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m gcs.window.stall_bench")
    ap.add_argument("--sitl-speed", type=float, default=10.0)
    args = ap.parse_args(argv)
    app = QApplication.instance() or QApplication(sys.argv[:1])
    flow(app, True, args.sitl_speed)             # warm-up: the translator model loads once per process
    window = flow(app, True, args.sitl_speed)
    baseline = flow(app, False, args.sitl_speed)
    print("| way | max stall (ms) | p99 stall (ms) | stalls > 100 ms | flow wall (s) |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, r in (("station window (stages off the GUI thread)", window),
                    ("baseline: the same stages on the GUI thread", baseline)):
        print(f"| {name} | {r['max_stall_ms']:.0f} | {r['p99_stall_ms']:.1f} | {r['stalls_over_100ms']} | "
              f"{r['wall_s']:.1f} |")
    print(f"\nratio of max stalls, baseline / window: {baseline['max_stall_ms'] / max(window['max_stall_ms'], 1e-9):.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
