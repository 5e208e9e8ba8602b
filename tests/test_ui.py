"""The mission review window, offscreen: real planner and repair behind real Qt widgets."""
import os
import time

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from PySide6.QtCore import Qt  # noqa: E402
from PySide6.QtTest import QTest  # noqa: E402
from PySide6.QtWidgets import QApplication, QComboBox  # noqa: E402

from gcs.ui import LOCKED, MissionReview  # noqa: E402
from missions.world import load_mission  # noqa: E402

from conftest import EXAMPLES  # noqa: E402


@pytest.fixture(scope="module")
def app():
    return QApplication.instance() or QApplication([])


def click_and_wait(win, button, timeout_s=600):
    # only a guard against a hung worker: a forced slack repair of Task 3 took 100-170 s on a loaded 2-core machine
    QTest.mouseClick(button, Qt.LeftButton)
    deadline = time.monotonic() + timeout_s
    while win.busy and time.monotonic() < deadline:
        QTest.qWait(50)
    assert not win.busy, "the worker did not finish"


def test_infeasible_mission_is_repaired_and_operator_can_change_the_choice(app):
    m = load_mission(EXAMPLES / "task3.mission.yaml")
    win = MissionReview(m.world, m.stl, m.instruction)
    click_and_wait(win, win.plan_button)
    assert win.status.text().startswith("infeasible") and win.plan is None

    click_and_wait(win, win.repair_button)
    assert win.status.text() == "repaired", win.log.toPlainText()
    rows = {win.choices.item(r, 0).text(): r for r in range(win.choices.rowCount())}
    goal_row = next(r for t, r in rows.items() if "R_g" in t)
    box = win.choices.cellWidget(goal_row, 2)
    assert isinstance(box, QComboBox) and box.currentText() == "temporal"   # "within 20 s": a deadline
    assert "F[0:20](R_g)" not in win.stl.text() and win.plan is not None
    for r in range(win.choices.rowCount()):                                  # safety rows are locked
        if "R_o" in win.choices.item(r, 0).text():
            assert win.choices.item(r, 2).text() == LOCKED

    win.stl.setText(m.stl)
    box.setCurrentText("predicate")
    assert win.operator_overrides() == {win.conflicts[goal_row].node_id: "predicate"}
    click_and_wait(win, win.repair_button)
    assert win.status.text() == "repaired", win.log.toPlainText()
    assert any(c.source == "operator" and c.mode == "predicate" for c in win.repair_result.choices)
    assert "F[0:20]" in win.stl.text()                                       # the deadline stayed


def test_bad_stl_is_reported_in_the_window(app):
    m = load_mission(EXAMPLES / "task3.mission.yaml")
    win = MissionReview(m.world, "F[0:20](nowhere)")
    win.plan_button.click()
    assert win.status.text() == "bad specification" and "unknown region 'nowhere'" in win.log.toPlainText()
