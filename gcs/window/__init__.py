"""The ground station's desktop window (PySide6 + pyqtgraph) over the station model."""
from __future__ import annotations

import signal
import sys
from pathlib import Path


def run(world, instruction: str = "", stl: str = "", log: str | Path | None = None, connect: str | None = None,
        sitl_speed: float = 1.0, signing_key: bytes | None = None, quit_after: float | None = None) -> int:
    """Open the station window on ``world`` and run Qt's loop until it closes; its exit code."""
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication

    from ..station import Station
    from .main_window import StationWindow
    app = QApplication.instance() or QApplication(sys.argv[:1])
    station = Station(world, log=log, sitl_speed=sitl_speed)
    win = StationWindow(station)
    if instruction:
        win.mission.instruction.set_instruction(instruction)
    if stl:
        win.mission.stl.setText(stl)
        station.set_stl(stl)
    win.resize(1500, 950)
    win.show()
    if connect is not False:
        station.submit("connect", connect, signing_key)
    # Ctrl+C in the terminal closes the window as File > Quit does (the session log is closed,
    # the SITL stopped); the timer lets Python see the signal while Qt's loop runs.
    # A real vehicle still flying is commanded to return (or hold) first, as `skyspec fly` does.
    def closed_by(signum, _frame):
        win.close_reason = signal.Signals(signum).name
        win.close()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, closed_by)
    tick = QTimer()
    tick.timeout.connect(lambda: None)
    tick.start(200)
    if quit_after is not None:
        def quit_now():
            win.close_reason = f"--quit-after {quit_after:g}"
            win.close()
        QTimer.singleShot(int(quit_after * 1000), quit_now)
    return app.exec()
