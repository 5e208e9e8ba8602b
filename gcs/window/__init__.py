"""The ground station's desktop window (PySide6 + pyqtgraph) over the station model."""
from __future__ import annotations

import sys
from pathlib import Path


def run(world, instruction: str = "", stl: str = "", log: str | Path | None = None, connect: str | None = None,
        sitl_speed: float = 1.0) -> int:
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
        station.submit("connect", connect)
    return app.exec()
