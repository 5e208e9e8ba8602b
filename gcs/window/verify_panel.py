"""Verification: N Monte-Carlo SITL runs (wind, gusts, GPS noise) with progress and Cancel; the
verdict per top-level subformula with its margin; plots of each subformula's robustness over
time and of altitude and ground speed against their bounds (also of a replayed log, with the
replay's time as a cursor)."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from skyspec.missions.world import World

from ..station import VerifySettings

PALETTE = ("#2980b9", "#c0392b", "#27ae60", "#8e44ad", "#d35400", "#16a085", "#7f8c8d", "#f1c40f", "#2c3e50")
# The result arrives in one GUI-thread slot: the curves are drawn without antialiasing (a third of
# its paint time for 600-sample signals), the robustness curves are named by their table row's
# colour instead of a legend entry each, and the kinematic curves exist once and only take data
# (docs/benchmarks.md, the station's event loop).


class VerifyPanel(QWidget):
    """Verification: Monte-Carlo settings, progress, verdict, per-subformula margins and plots of the worst run."""
    def __init__(self, world: World, parent=None):
        super().__init__(parent)
        self.world = world
        self.runs = QSpinBox()
        self.runs.setRange(1, 200)
        self.wind = QDoubleSpinBox()
        self.wind.setRange(0, 20)
        self.wind.setSuffix(" m/s")
        self.gusts = QSpinBox()
        self.gusts.setRange(0, 7)
        self.gusts.setToolTip("turbulence severity, MIL-F-8785C 0..7")
        self.gps = QDoubleSpinBox()
        self.gps.setRange(0, 10)
        self.gps.setSingleStep(0.1)
        self.gps.setSuffix(" m")
        self.verify_button = QPushButton("Verify")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.progress = QProgressBar()
        self.progress.setFormat("%v / %m runs")
        self.progress.setRange(0, 1)
        self.progress.setValue(0)
        self.verdict = QLabel("not verified")
        self.verdict.setWordWrap(True)
        self.table = QTableWidget(0, 3)
        self.table.setHorizontalHeaderLabels(["subformula", "margin (m)", ""])
        self.table.horizontalHeader().setStretchLastSection(True)
        self.rho_plot = pg.PlotWidget(background="w", title="robustness over time (worst run)")
        self.rho_plot.setLabel("bottom", "t", units="s")
        self.rho_plot.setLabel("left", "margin", units="m")
        self.rho_plot.addItem(pg.InfiniteLine(0, angle=0, pen=pg.mkPen("k", style=Qt.DashLine)))
        self.kin_plot = pg.PlotWidget(background="w", title="altitude and ground speed against their bounds")
        self.kin_plot.setLabel("bottom", "t", units="s")
        self.kin_plot.addLegend(offset=(5, 5))
        self.cursors = [pg.InfiniteLine(angle=90, pen=pg.mkPen("#8e44ad", width=1.5)) for _ in range(2)]
        for plot, line in zip((self.rho_plot, self.kin_plot), self.cursors):
            line.setVisible(False)
            plot.addItem(line, ignoreBounds=True)
        self._kin = {}
        for name, color, style in (("altitude (m)", "#2980b9", Qt.SolidLine), ("ground speed (m/s)", "#27ae60", Qt.SolidLine),
                                   ("ceiling", "#2980b9", Qt.DashLine), ("floor", "#2980b9", Qt.DashLine),
                                   ("v_max", "#27ae60", Qt.DashLine)):
            self._kin[name] = self.kin_plot.plot([], [], pen=pg.mkPen(color, width=1.5, style=style), name=name,
                                                 antialias=False)

        form = QFormLayout()
        form.addRow("runs", self.runs)
        form.addRow("wind", self.wind)
        form.addRow("gusts", self.gusts)
        form.addRow("GPS noise", self.gps)
        buttons = QHBoxLayout()
        buttons.addWidget(self.verify_button)
        buttons.addWidget(self.cancel_button)
        left = QVBoxLayout()
        left.addLayout(form)
        left.addLayout(buttons)
        left.addWidget(self.progress)
        left.addWidget(self.verdict)
        left.addWidget(self.table, 1)
        lay = QHBoxLayout(self)
        lay.addLayout(left, 2)
        lay.addWidget(self.rho_plot, 3)
        lay.addWidget(self.kin_plot, 3)

    def settings(self) -> VerifySettings:
        """The Monte-Carlo settings as set in the panel."""
        return VerifySettings(self.runs.value(), self.wind.value(), self.gusts.value(), self.gps.value())

    def started(self, total: int) -> None:
        """Reset the progress for a verification of ``total`` runs."""
        self.progress.setRange(0, total)
        self.progress.setValue(0)
        self.verdict.setText("verifying in the SITL ...")

    def progressed(self, done: int, total: int, passed: bool, robustness: float) -> None:
        """Show one more run's verdict and margin."""
        self.progress.setRange(0, total)
        self.progress.setValue(done)
        self.verdict.setText(f"run {done}/{total}: {'PASS' if passed else 'FAIL'}, margin {robustness:+.2f} m")

    def clear(self) -> None:
        """Forget the last verification (the mission changed)."""
        self.verdict.setText("not verified")
        self.progress.setValue(0)
        self.table.setRowCount(0)
        self._clear_plots()

    def _clear_plots(self) -> None:
        for item in list(self.rho_plot.listDataItems()):
            self.rho_plot.removeItem(item)
        for item in self._kin.values():
            item.setData([], [])

    def show_result(self, v, cancelled: bool, series: dict) -> None:
        """Show the verdict, why it failed, each subformula's margin and the worst run's plots."""
        self.set_cursor(None)
        if v is None:
            self.verdict.setText("cancelled before any run")
            return
        # the result is the last word: progress events travel on their own queue and may come after it
        self.progress.setRange(0, max(self.progress.maximum(), len(v.runs)))
        self.progress.setValue(len(v.runs))
        w = v.worst
        head = (f"<b style='color:{'#1e8449' if v.verdict == 'PASS' and not cancelled else '#c0392b'}'>"
                f"{'CANCELLED' if cancelled else v.verdict}</b>: {sum(r.passed for r in v.runs)}/{len(v.runs)} runs "
                f"passed, worst margin {w.robustness:+.2f} m")
        if w.error:
            head += f"<br>{w.error}"
        if v.diagnosis is not None:
            head += f"<br>why: {v.diagnosis.text}"
        if v.suggestion:
            head += f"<br>suggestion: {v.suggestion}"
        self.verdict.setText(head)
        nodes = [n for n in w.report.nodes if n.node_id.count(".") <= 1] if w.report else []
        top = [n for n in nodes if n.node_id != "0"] or nodes
        self.table.setRowCount(len(top))
        for i, n in enumerate(top):
            cell = QTableWidgetItem(n.text)
            k = _top_index(n.node_id)
            if series and k is not None and k < len(series["bodies"]):
                cell.setForeground(QColor(PALETTE[k % len(PALETTE)]))
                cell.setToolTip("its robustness curve has this colour")
            self.table.setItem(i, 0, cell)
            self.table.setItem(i, 1, QTableWidgetItem(f"{n.robustness:+.2f}"))
            self.table.setItem(i, 2, QTableWidgetItem("PASS" if n.robustness >= 0 else "FAIL"))
        self.table.resizeColumnsToContents()
        self.show_series(series)

    def show_series(self, series: dict, of: str = "worst run") -> None:
        """The robustness, altitude and speed curves (of the worst verification run, or of a
        replayed log)."""
        self.rho_plot.setTitle(f"robustness over time ({of})")
        self._clear_plots()
        if not series:
            return
        for i, (name, (t, rho)) in enumerate(series["bodies"].items()):
            self.rho_plot.plot(t, np.clip(rho, -50, 50), pen=pg.mkPen(PALETTE[i % len(PALETTE)], width=1.5),
                               antialias=False)
        t = series["t"]
        self._kin["altitude (m)"].setData(t, series["altitude"])
        self._kin["ground speed (m/s)"].setData(t, series["speed"])
        for name, value in (("ceiling", self.world.hi[2]), ("floor", self.world.lo[2]),
                            ("v_max", self.world.vehicle.v_max)):
            self._kin[name].setData([t[0], t[-1]], [value, value])

    def set_cursor(self, t: float | None) -> None:
        """A replay's time on both plots (None: no cursor)."""
        for line in self.cursors:
            line.setVisible(t is not None)
            if t is not None:
                line.setValue(t)

    def set_busy(self, busy: bool) -> None:
        """While verification runs, only Cancel is enabled."""
        self.verify_button.setEnabled(not busy)
        self.cancel_button.setEnabled(busy)


def _top_index(node_id: str) -> int | None:
    """Which top-level subformula a report node is ("0.k": the k-th conjunct; "0": the only one),
    in the order ``gcs.station.series`` draws their curves."""
    parts = node_id.split(".")
    if len(parts) == 1:
        return 0
    return int(parts[1]) if len(parts) == 2 and parts[1].isdigit() else None
