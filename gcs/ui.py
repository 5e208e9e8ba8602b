"""Mission review window (Qt): the operator sees the STL, the plan and, for an infeasible
mission, the diagnosis with the advisor's repair choice per event, and may change a choice
before the repair is applied. Safety events are listed but cannot be relaxed.

Solver work runs on a worker thread so the window stays responsive; results come back
through a Qt signal.
"""
from __future__ import annotations

import sys
import traceback
from typing import Callable

from PySide6.QtCore import QObject, QRunnable, Qt, QThreadPool, Signal
from PySide6.QtWidgets import (QApplication, QComboBox, QHBoxLayout, QLabel, QLineEdit, QMainWindow,
                               QPlainTextEdit, QPushButton, QSplitter, QTableWidget, QTableWidgetItem,
                               QVBoxLayout, QWidget)

from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
from matplotlib.figure import Figure

import planner
from missions.errors import SkyspecError
from missions.spec import Spec, bind
from missions.trajectory import Infeasible, Plan
from missions.world import World
from planner.advisor import MODES, OverrideAdvisor, RuleAdvisor
from planner.plot import draw_world

LOCKED = "never relaxed (safety)"


class _Signals(QObject):
    done = Signal(object)
    failed = Signal(str)


class _Job(QRunnable):
    def __init__(self, fn: Callable[[], object]):
        super().__init__()
        self.fn = fn
        self.signals = _Signals()
        self.setAutoDelete(False)  # the window owns it

    def run(self) -> None:
        try:
            self.signals.done.emit(self.fn())
        except SkyspecError as e:
            self.signals.failed.emit(str(e))
        except Exception:  # a bug must reach the operator's log, not kill the window
            self.signals.failed.emit(traceback.format_exc())


class MissionReview(QMainWindow):
    busy_changed = Signal(bool)

    def __init__(self, world: World, stl_text: str = "", instruction: str = ""):
        super().__init__()
        self.world = world
        self.spec: Spec | None = None
        self.plan: Plan | None = None
        self.repair_result = None
        self.conflicts = ()
        self.pool = QThreadPool.globalInstance()
        self.busy = False
        self._job: _Job | None = None
        self._on_done: Callable[[object], None] = lambda r: None
        self.setWindowTitle(f"skyspec - {world.name}")

        self.instruction = QLineEdit(instruction)
        self.instruction.setPlaceholderText("operator instruction")
        self.stl = QLineEdit(stl_text)
        self.stl.setPlaceholderText("STL, e.g. F_[0,60] R_s1 & G_[0,60] !R_nf1")
        self.plan_button = QPushButton("Plan")
        self.repair_button = QPushButton("Diagnose and repair")
        self.status = QLabel("ready")
        self.choices = QTableWidget(0, 4)
        self.choices.setHorizontalHeaderLabels(["event", "(mu, sigma, O, R)", "repair", "why"])
        self.log = QPlainTextEdit()
        self.log.setReadOnly(True)
        self.figure = Figure(figsize=(6, 6))
        self.canvas = FigureCanvasQTAgg(self.figure)

        top = QVBoxLayout()
        for label, w in (("Instruction", self.instruction), ("STL", self.stl)):
            row = QHBoxLayout()
            row.addWidget(QLabel(label))
            row.addWidget(w)
            top.addLayout(row)
        buttons = QHBoxLayout()
        buttons.addWidget(self.plan_button)
        buttons.addWidget(self.repair_button)
        buttons.addWidget(self.status, 1)
        top.addLayout(buttons)
        side = QSplitter()
        side.addWidget(self.canvas)
        right = QSplitter(Qt.Vertical)
        right.addWidget(self.choices)
        right.addWidget(self.log)
        side.addWidget(right)
        top.addWidget(side, 1)
        central = QWidget()
        central.setLayout(top)
        self.setCentralWidget(central)

        self.plan_button.clicked.connect(self.start_plan)
        self.repair_button.clicked.connect(self.start_repair)
        self.draw()

    # ------------------------------------------------------------------ actions
    def _bind(self) -> Spec | None:
        try:
            return bind(self.stl.text(), self.world)
        except SkyspecError as e:
            self.say(f"bad specification: {e}")
            self.status.setText("bad specification")
            return None

    def start_plan(self) -> None:
        spec = self._bind()
        if spec is not None:
            self.spec = spec
            self._run(lambda: planner.plan(self.world, spec), self._planned, "planning")

    def start_repair(self) -> None:
        spec = self._bind()
        if spec is None:
            return
        self.spec = spec
        overrides = self.operator_overrides()
        advisor = OverrideAdvisor(overrides, RuleAdvisor(), safety=self._safety()) if overrides else RuleAdvisor()
        text = self.instruction.text() or None
        self._run(lambda: planner.repair(spec, instruction=text, advisor=advisor), self._repaired, "repairing")

    def operator_overrides(self) -> dict[str, str]:
        """Choices the operator changed from the advisor's, keyed by event node id."""
        out = {}
        for row, c in enumerate(self.conflicts):
            box = self.choices.cellWidget(row, 2)
            if isinstance(box, QComboBox) and box.currentText() != box.property("advised"):
                out[c.node_id] = box.currentText()
        return out

    def _safety(self):
        diag = getattr(self.repair_result, "diagnosis", None)
        return diag.safety if diag is not None else ()

    def _run(self, fn, on_done, what: str) -> None:
        if self.busy:
            return
        self._set_busy(True, what)
        # The window keeps the job (and its signals) alive, and receives the results through
        # its own slots, so Qt queues them to the GUI thread.
        self._job = _Job(fn)
        self._on_done = on_done
        self._job.signals.done.connect(self._job_done)
        self._job.signals.failed.connect(self._job_failed)
        self.pool.start(self._job)

    def _job_done(self, result) -> None:
        self._set_busy(False, "done")
        self._on_done(result)

    def _job_failed(self, message: str) -> None:
        self._set_busy(False, "failed")
        self.say(message)

    def _set_busy(self, busy: bool, what: str) -> None:
        self.busy = busy
        self.plan_button.setEnabled(not busy)
        self.repair_button.setEnabled(not busy)
        self.status.setText(what + ("..." if busy else ""))
        self.busy_changed.emit(busy)

    # ------------------------------------------------------------------ results
    def _planned(self, result) -> None:
        if isinstance(result, Infeasible):
            self.plan = None
            self.status.setText(f"{result.status}: press 'Diagnose and repair'")
            self.say(f"{result.status}: {result.reason}")
        else:
            self.plan = result
            self.status.setText(f"{result.status}: robustness {result.robustness:.2f} m")
            self.say(f"plan {result.status} in {result.solve_time_s:.2f} s, gamma {result.gamma:.2f} m, "
                     f"robustness {result.robustness:.2f} m")
        self.draw()

    def _repaired(self, result) -> None:
        self.repair_result = result
        diag = result.diagnosis
        self.conflicts = diag.conflicts if diag is not None else ()
        chosen = {c.node_id: c for c in result.choices}
        self.choices.setRowCount(len(self.conflicts))
        for row, c in enumerate(self.conflicts):
            mu, sigma, op, role = c.tuple
            self.choices.setItem(row, 0, QTableWidgetItem(f"{c.node_id} {c.predicate}"))
            self.choices.setItem(row, 1, QTableWidgetItem(f"({mu}, {list(sigma) if sigma else '-'}, {op}, {role})"))
            if c.role == "safety":
                self.choices.setItem(row, 2, QTableWidgetItem(LOCKED))
                self.choices.setItem(row, 3, QTableWidgetItem("safety constraints are never relaxed"))
                continue
            box = QComboBox()
            box.addItems(list(MODES))
            ch = chosen.get(c.node_id)
            if ch is not None:
                box.setCurrentText(ch.mode)
                box.setProperty("advised", ch.mode)
                self.choices.setItem(row, 3, QTableWidgetItem(f"{ch.reason} [{ch.source}]"))
            self.choices.setCellWidget(row, 2, box)
        if result.status == "repaired":
            self.plan = result.plan
            self.stl.setText(result.repaired.dataset)
            for ch in result.changes:
                self.say(f"change: {ch.text}")
        self.status.setText(result.status)
        self.say(result.message)
        if diag is not None:
            self.say(diag.explanation)
        self.draw()

    def say(self, text: str) -> None:
        self.log.appendPlainText(text)

    def draw(self) -> None:
        self.figure.clear()
        ax = self.figure.add_subplot(111)
        draw_world(ax, self.world)
        if self.plan is not None:
            p = self.plan.trajectory.p
            ax.plot(p[:, 0], p[:, 1], "-o", ms=2, lw=1.2, color="#2c3e50")
        self.canvas.draw_idle()


def run(world: World, stl_text: str = "", instruction: str = "") -> int:
    app = QApplication.instance() or QApplication(sys.argv[:1])
    w = MissionReview(world, stl_text, instruction)
    w.resize(1200, 750)
    w.show()
    return app.exec()
