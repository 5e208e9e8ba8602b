"""`skyspec ui` is the station window now: the operator overrides the advisor's repair choice in
the diagnosis table (real planner and repair behind real Qt widgets, offscreen)."""
import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox

from skyspec.gcs.cli import build_parser
from skyspec.gcs.station import Station
from skyspec.gcs.window.main_window import StationWindow
from skyspec.missions.world import load_mission

from locations import EXAMPLES


def click_and_wait(qtbot, win, button, timeout_s=600):
    # only a guard against a hung worker: a forced slack repair of Task 3 took 100-170 s on a loaded 2-core machine
    qtbot.mouseClick(button, Qt.LeftButton)
    qtbot.waitUntil(lambda: not win.busy, timeout=timeout_s * 1000)


def test_operator_overrides_the_advised_repair(qtbot):
    m = load_mission(EXAMPLES / "task3.mission.yaml")
    win = StationWindow(Station(m.world))
    qtbot.addWidget(win)
    win.station.set_instruction(m.instruction)
    qtbot.keyClicks(win.mission.stl, m.stl)
    click_and_wait(qtbot, win, win.mission.plan_button)
    panel = win.mission
    rows = {panel.choices.item(r, 0).text(): r for r in range(panel.choices.rowCount())}
    goal_row = next(r for t, r in rows.items() if "R_g" in t)
    box = panel.choices.cellWidget(goal_row, 2)
    assert isinstance(box, QComboBox) and box.currentText() == "temporal"
    box.setCurrentText("predicate")
    node = win.station.proposal.diagnosis.conflicts[goal_row].node_id
    assert panel.overrides() == {node: "predicate"}
    click_and_wait(qtbot, win, panel.apply_button)
    assert any(c.source == "operator" and c.mode == "predicate" for c in win.station.applied.choices)
    assert "F[0:20]" in panel.stl.text() and win.station.plan_result is not None    # the deadline stayed
    win.close()


def test_ui_is_the_station_verb():
    p = build_parser()
    a, b = p.parse_args(["ui", "--mission", "m.yaml"]), p.parse_args(["station", "m.yaml"])
    assert a.handler is b.handler and a.mission == "m.yaml" and b.file == "m.yaml"
