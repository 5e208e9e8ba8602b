"""Benchmark (not a test): how long the station window's GUI event loop stalls during the whole
operator flow on the SAR mission (translate, plan, verify 1 run, connect the embedded SITL,
upload, arm + start, until the mission ends).

A 10 ms QTimer stamps every tick of Qt's event loop; a stall is the gap between two ticks
beyond the 10 ms period. The window's first second on screen (layout, first paint) is measured
apart, before the flow starts. The window's way (every stage through ``Station.submit``, off the
GUI thread) is measured side by side with a baseline that calls the same stages on the GUI
thread, in one run; ``--trace`` samples every thread's stack while a tick is late and prints
those of the worst stalls:

    QT_QPA_PLATFORM=offscreen python -m skyspec.gcs.window.stall_bench [--sitl-speed 10] [--trace]
"""
from __future__ import annotations

import argparse
import sys
import threading
import time
import traceback
from pathlib import Path

import numpy as np
from PySide6.QtCore import QEventLoop, QTimer
from PySide6.QtWidgets import QApplication

from skyspec.missions.world import load_mission

from ..station import Station, VerifySettings
from .main_window import StationWindow

EXAMPLES = Path(__file__).resolve().parents[2] / "missions" / "examples"
PERIOD_MS = 10


class StallMeter:
    """``trace``: a watchdog thread samples what the GUI thread and the process's other threads
    are doing whenever a tick is more than TRACE_MS late (a sampling profile of the stalls)."""

    TRACE_MS = 50

    def __init__(self, trace: bool = False):
        self.stamps: list[float] = []
        self.timer = QTimer()
        self.timer.setInterval(PERIOD_MS)
        self.timer.timeout.connect(lambda: self.stamps.append(time.perf_counter()))
        self.samples: list[tuple[float, str]] = []     # (time, stacks) taken inside a stall
        self.stage = "-"                                # what the flow was waiting for
        self._trace = trace
        self._stop = threading.Event()
        self._gui = threading.get_ident()

    def __enter__(self):
        self.timer.start()
        if self._trace:
            threading.Thread(target=self._watch, name="stall-watchdog", daemon=True).start()
        return self

    def __exit__(self, *exc):
        self.timer.stop()
        self._stop.set()

    def _watch(self) -> None:
        while not self._stop.wait(0.02):
            if self.stamps and (time.perf_counter() - self.stamps[-1]) * 1e3 > PERIOD_MS + self.TRACE_MS:
                frames = sys._current_frames()
                names = {t.ident: t.name for t in threading.enumerate()}
                text = []
                for ident, frame in frames.items():
                    if ident == threading.get_ident():
                        continue
                    who = "GUI" if ident == self._gui else names.get(ident, str(ident))
                    stack = traceback.extract_stack(frame)[-4:]
                    text.append(f"  [{who}] " + " <- ".join(f"{Path(f.filename).name}:{f.lineno} {f.name}"
                                                           for f in reversed(stack)))
                self.samples.append((time.perf_counter(), f"  during {self.stage}:\n" + "\n".join(text)))

    def worst(self, n: int = 3) -> list[tuple[float, list[str]]]:
        """The n longest stalls (ms) with the samples taken during each."""
        t = np.array(self.stamps)
        gaps = np.diff(t) * 1e3 - PERIOD_MS
        out = []
        for i in np.argsort(gaps)[::-1][:n]:
            out.append((float(gaps[i]), [s for ts, s in self.samples if t[i] <= ts <= t[i + 1]]))
        return out

    def stats(self) -> dict:
        """The event loop's ticks and its stalls beyond the timer's period: max, p99, how many over 100 ms."""
        gaps = np.diff(self.stamps) * 1e3 - PERIOD_MS
        return {"ticks": len(self.stamps), "max_stall_ms": float(gaps.max()), "p99_stall_ms": float(np.percentile(gaps, 99)),
                "stalls_over_100ms": int((gaps > 100).sum())}


def run_until(pred, what: str, limit_s: float = 600.0) -> None:
    """Qt's own event loop (as app.exec runs it) until ``pred()``, asked every 20 ms."""
    loop, check = QEventLoop(), QTimer()
    deadline = time.monotonic() + limit_s
    check.setInterval(20)
    check.timeout.connect(lambda: (pred() or time.monotonic() > deadline) and loop.quit())
    check.start()
    loop.exec()
    check.stop()
    if not pred():
        raise TimeoutError(f"stall_bench: {what} did not happen within {limit_s:.0f} s")


def flow(app: QApplication, off_thread: bool, sitl_speed: float, trace: bool = False) -> dict:
    """Run the whole station flow in a window, the work off the GUI thread or (baseline) in a GUI slot; its stalls."""
    sar = load_mission(EXAMPLES / "sar.mission.yaml")
    win = StationWindow(Station(sar.world, sitl_speed=sitl_speed))
    win.resize(1600, 1000)
    with StallMeter() as opening:      # the window's first layout and paint, before the operator can act
        win.show()
        shown = time.perf_counter()
        run_until(lambda: time.perf_counter() > shown + 1.0, "the window's first second")
    steps = [("translate", (sar.instruction,)), ("plan", ()), ("verify", (VerifySettings(1),)), ("connect", (None,)),
             ("upload", ()), ("arm_and_start", ())]
    t0 = time.perf_counter()
    with StallMeter(trace) as meter:
        for job, args in steps:
            meter.stage = job
            if off_thread:
                win.submit(job, *args)
                run_until(lambda: not win.busy, job)
            else:                      # the baseline: the stage runs inside a GUI-thread slot
                done = []
                QTimer.singleShot(0, lambda: done.append(getattr(win.station, job)(*args)))
                run_until(lambda: bool(done), job)
        meter.stage = "the flight"
        run_until(lambda: win.station.flight_outcome is not None, "the end of the mission")
    out = meter.stats()
    out["opening_ms"] = opening.stats()["max_stall_ms"]
    out["wall_s"] = time.perf_counter() - t0
    out["outcome"] = win.station.flight_outcome
    out["worst"] = meter.worst() if trace else []
    win.close()
    return out


def main(argv=None) -> int:
    """Measure the flow both ways (after a warm-up flow) and print the markdown table and the ratio of max stalls."""
    ap = argparse.ArgumentParser(prog="python -m skyspec.gcs.window.stall_bench")
    ap.add_argument("--sitl-speed", type=float, default=10.0)
    ap.add_argument("--trace", action="store_true", help="print what the threads did during the worst stalls")
    args = ap.parse_args(argv)
    app = QApplication.instance() or QApplication(sys.argv[:1])
    flow(app, True, args.sitl_speed)             # warm-up: the translator model loads once per process
    window = flow(app, True, args.sitl_speed, args.trace)
    for ms, samples in window["worst"]:
        print(f"stall of {ms:.0f} ms; {len(samples)} samples of the threads during it:")
        for sample in samples[:2]:
            print(sample)
    baseline = flow(app, False, args.sitl_speed)
    print("| way | max stall (ms) | p99 stall (ms) | stalls > 100 ms | flow wall (s) | window opening, max stall (ms) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, r in (("station window (stages off the GUI thread)", window),
                    ("baseline: the same stages on the GUI thread", baseline)):
        print(f"| {name} | {r['max_stall_ms']:.0f} | {r['p99_stall_ms']:.1f} | {r['stalls_over_100ms']} | "
              f"{r['wall_s']:.1f} | {r['opening_ms']:.0f} |")
    print(f"\nratio of max stalls, baseline / window: {baseline['max_stall_ms'] / max(window['max_stall_ms'], 1e-9):.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
