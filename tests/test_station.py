"""The ground station window, offscreen, over the real station: the real translator, SCIP,
the JSBSim SITL and MAVSDK behind real Qt widgets (pytest-qt)."""
import os

import numpy as np
import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QApplication, QComboBox, QMessageBox

from skyspec.gcs.logbook import validate
from skyspec.gcs.station import LinkState, Station
from skyspec.gcs.window.main_window import StationWindow
from skyspec.gcs.window.mission_panel import LOCKED
from skyspec.missions.world import load_mission

from locations import EXAMPLES
from mcap_check import assert_clean

# Only guards against a hung worker or vehicle; a loaded 2-core machine is slow, never this slow.
WORK_S = 300
FLIGHT_S = 240


@pytest.fixture
def sar():
    return load_mission(EXAMPLES / "sar.mission.yaml")


def window(qtbot, world, **kw) -> StationWindow:
    win = StationWindow(Station(world, **kw))
    qtbot.addWidget(win)
    win.resize(1400, 900)
    win.show()
    return win


def click_and_wait(qtbot, win, button, timeout_s=WORK_S):
    assert button.isEnabled(), button.text()
    qtbot.mouseClick(button, Qt.LeftButton)
    qtbot.waitUntil(lambda: not win.busy, timeout=timeout_s * 1000)


def answer_confirmation(yes: bool, seen: list):
    """Answer the next confirmation dialog as the operator would, and keep its text."""
    def poll():
        box = QApplication.activeModalWidget()
        if isinstance(box, QMessageBox):
            seen.append(box.text())
            box.button(QMessageBox.Yes if yes else QMessageBox.No).click()
        else:
            QTimer.singleShot(20, poll)
    QTimer.singleShot(0, poll)


def connect(qtbot, win):
    qtbot.mouseClick(win.vehicle.connect_button, Qt.LeftButton)
    qtbot.waitUntil(lambda: win.station.link_state is LinkState.CONNECTED and not win.busy, timeout=WORK_S * 1000)
    assert "connected" in win.vehicle.link.text()


@pytest.mark.sitl
def test_operator_flow_from_the_sentence_to_a_flown_mission(qtbot, sar, tmp_path):
    log = tmp_path / "session.mcap"
    win = window(qtbot, sar.world, log=log, sitl_speed=10.0)
    m, v = win.mission, win.vehicle
    qtbot.keyClicks(m.instruction, sar.instruction)
    click_and_wait(qtbot, win, m.translate_button)
    assert m.stl.text() == ("F[0:60](R_s1)&F[0:60](R_s2)&F[0:60](R_s3)&G[0:60](~R_nf1)&G[0:60](~R_nf2)&"
                            "G[0:60](~R_nf3)&G[0:60](~R_nf4)&G[0:60](~R_nf5)")
    assert "◇" in m.paper.text() or "F_[0,60]" in m.paper.text()
    grounded = {m.atoms.item(r, 1).text() for r in range(m.atoms.rowCount())}
    assert "R_nf1, R_nf2, R_nf3, R_nf4, R_nf5" in grounded                 # "all no-fly zones"
    assert {"R_s1", "R_s2", "R_s3", "R_nf5"} <= win.map.highlighted
    assert not v.upload_button.isEnabled()

    click_and_wait(qtbot, win, m.plan_button)
    assert "robustness margin" in m.plan_result.text(), win.session_log.toPlainText()
    assert len(win.map.planned.getData()[0]) > 10 and len(win.map.waypoints.data) > 3

    click_and_wait(qtbot, win, win.verify.verify_button)                  # 1 run, no wind
    assert "PASS" in win.verify.verdict.text(), win.verify.verdict.text()
    assert win.verify.table.rowCount() == 8 and win.verify.progress.value() == 1
    assert len(win.verify.rho_plot.listDataItems()) == 8

    assert not v.upload_button.isEnabled()                                # verified, but no vehicle yet
    connect(qtbot, win)
    qtbot.waitUntil(lambda: v.fields["GPS"].text().startswith("FIX_3D"), timeout=WORK_S * 1000)
    assert v.upload_button.isEnabled() and not v.start_button.isEnabled()
    click_and_wait(qtbot, win, v.upload_button)
    assert v.start_button.isEnabled(), win.session_log.toPlainText()[-1500:]

    seen = []
    answer_confirmation(True, seen)
    qtbot.mouseClick(v.start_button, Qt.LeftButton)
    assert m.stl.text() in seen[0] and "worst margin +" in seen[0]       # the confirmation says what flies
    qtbot.waitUntil(lambda: win.station.flight_outcome is not None, timeout=FLIGHT_S * 1000)
    assert win.station.flight_outcome in ("disarmed", "finished"), win.station.flight_outcome
    flown = win.station.real_flight                                       # judged as a verification run is
    assert flown is not None and flown.passed, (flown and flown.to_dict(), win.session_log.toPlainText()[-1500:])
    qtbot.waitUntil(lambda: "flown against the STL: PASS" in win.session_log.toPlainText(), timeout=5000)
    assert len(win.map.trail) > 20
    trail_east = [x for x, _ in win.map.trail]
    assert max(trail_east) - min(trail_east) > 30                         # it went somewhere
    win.close()

    counts = validate(log)["messages"]
    for topic in ("/instruction", "/stl", "/plan", "/verification", "/mission/items", "/telemetry/location"):
        assert counts.get(topic, 0) > 0, topic
    assert_clean(log)
    viewer = window(qtbot, sar.world)
    r = viewer.open_log(log)
    assert r is not None and len(r) > 20 and viewer.replay_bar.isVisible()
    assert r.stl == m.stl.text() and r.verification["verdict"] == "PASS" and r.real_flight["verdict"] == "PASS"
    # the verification flight (20x, logged on vehicle time) and the flight overlap on the log's
    # clock: the replay is the last flight alone, not the two interleaved
    assert r.flights == 2 and float(np.linalg.norm(np.diff(r.p, axis=0), axis=1).max()) < 10.0
    assert len(viewer.verify.rho_plot.listDataItems()) == 8                 # the plots replay too
    altitude = viewer.verify._kin["altitude (m)"].getData()[1]
    assert altitude.max() == pytest.approx(r.p[:, 2].max(), abs=1.0)       # resampled every dt from the track
    viewer.replay_slider.setValue(len(r) // 2)
    assert "t = " in viewer.replay_label.text()
    assert all(c.isVisible() and c.value() == pytest.approx(r.t[len(r) // 2]) for c in viewer.verify.cursors)
    viewer.close()


@pytest.mark.slow
def test_task3_repaired_as_the_cli_repairs_it_verified_and_accepted_for_a_signed_vehicle(qtbot, tmp_path):
    """Plan -> infeasible -> Apply gives what `skyspec fly --repair auto` would fly (the same STL,
    margins and mission items); the 'real' vehicle is a separate signing `skyspec sitl` at a URL,
    and the repaired STL goes to it only once the operator accepted it, seeing the diff."""
    import subprocess
    import sys

    from skyspec.gcs.pipeline import Request, prepare
    from skyspec.gcs.station import fingerprint
    from skyspec.gcs.verify import free_udp_port
    t3 = load_mission(EXAMPLES / "task3.mission.yaml")
    cli = prepare(Request(t3.world, t3.instruction, t3.stl))        # fly's own path up to the flight
    assert cli.exit_code == 0 and cli.repaired_stl

    log = tmp_path / "t3.mcap"
    win = window(qtbot, t3.world, sitl_speed=10.0, log=log)
    m, v = win.mission, win.vehicle
    win.station.set_instruction(t3.instruction)
    qtbot.keyClicks(m.stl, t3.stl)
    assert "checked" in m.check.text()
    click_and_wait(qtbot, win, m.plan_button)
    rows = {m.choices.item(r, 0).text(): r for r in range(m.choices.rowCount())}
    assert any("R_g" in t for t in rows), win.session_log.toPlainText()
    for text, r in rows.items():
        if "R_o" in text:
            assert m.choices.item(r, 2).text() == LOCKED                  # safety: locked
    goal = next(r for t, r in rows.items() if "R_g" in t)
    box = m.choices.cellWidget(goal, 2)
    assert isinstance(box, QComboBox) and box.currentText() == "temporal"  # "within 20 s": a deadline
    assert m.apply_button.isEnabled()

    click_and_wait(qtbot, win, m.apply_button)
    s = win.station
    assert m.stl.text() == s.stl_text == cli.repaired_stl, win.session_log.toPlainText()
    assert "G[0:40](~R_o)" in m.stl.text() and "line-through" in m.diff.text() and "extended" in m.diff.text()
    assert s.plan_result.robustness == pytest.approx(cli.plan.robustness, abs=1e-6)
    assert s.compiled.robustness == pytest.approx(cli.compiled.robustness, abs=1e-6) and s.compiled.robustness > 0
    assert fingerprint(s.compiled.mission, s.spec) == fingerprint(cli.compiled.mission, cli.spec)
    assert f"predicted margin {cli.compiled.robustness:.2f} m" in m.plan_result.text()
    click_and_wait(qtbot, win, win.verify.verify_button)
    assert "PASS" in win.verify.verdict.text(), win.verify.verdict.text()
    assert s.verified

    key = tmp_path / "link.key"
    key.write_text("5a" * 32)
    port = free_udp_port()
    vehicle = subprocess.Popen([sys.executable, "-m", "skyspec.gcs", "sitl",
                                "--world", str(EXAMPLES / "task3.mission.yaml"),
                                "--listen", f"udpout:127.0.0.1:{port}", "--speed", "5", "--duration", "300",
                                "--signing-key", str(key)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=EXAMPLES.parent.parent)
    try:
        qtbot.keyClicks(v.url, f"udpin://127.0.0.1:{port}")
        qtbot.keyClicks(v.signing_key, str(key))
        connect(qtbot, win)                                                  # only a signed link hears it
        assert "(signed)" in v.link.text() and s.real_vehicle and s.needs_acceptance
        assert v.upload_button.isEnabled() and "accept the repaired STL" in v.guard.text()

        seen = []
        answer_confirmation(False, seen)                                      # declined: nothing goes up
        qtbot.mouseClick(v.upload_button, Qt.LeftButton)
        assert seen and "line-through" in seen[0] and "repaired" in seen[0]
        assert not win.busy and not v.start_button.isEnabled() and s.needs_acceptance

        answer_confirmation(True, seen)
        click_and_wait(qtbot, win, v.upload_button)
        assert len(seen) == 2 and not s.needs_acceptance
        assert v.start_button.isEnabled(), win.session_log.toPlainText()[-1500:]

        answer_confirmation(True, seen)
        qtbot.mouseClick(v.start_button, Qt.LeftButton)
        qtbot.waitUntil(lambda: s.telemetry.mode == "MISSION" and s.telemetry.item[0] >= 2, timeout=FLIGHT_S * 1000)
        win.close()                       # the operator quits mid-flight: the vehicle is sent home first
    finally:
        win.close()
        vehicle.terminate()
        vehicle.wait(timeout=10)
    counts = validate(log)["messages"]
    assert counts.get("/station/repair_accepted") == 1 and counts.get("/preflight") == 1
    assert [r["action"] for r in records(log, "/station/interrupted")] == ["return"]
    assert_clean(log)


def records(log, topic: str) -> list[dict]:
    import json

    from mcap.reader import make_reader
    with open(log, "rb") as f:
        return [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=[topic])]


@pytest.mark.sitl
def test_guards_decline_return_and_link_loss(qtbot, sar):
    win = window(qtbot, sar.world, sitl_speed=4.0)
    m, v = win.mission, win.vehicle
    qtbot.keyClicks(m.stl, sar.stl)
    connect(qtbot, win)
    assert not v.upload_button.isEnabled() and v.return_button.isEnabled()   # connected, nothing verified
    click_and_wait(qtbot, win, m.plan_button)
    assert not v.upload_button.isEnabled()                                    # planned, not verified
    click_and_wait(qtbot, win, win.verify.verify_button)
    assert v.upload_button.isEnabled()

    qtbot.keyClicks(m.stl, " ")                                               # edited: another mission
    qtbot.keyClick(m.stl, Qt.Key_Backspace)
    qtbot.keyClicks(m.stl, "&G[0:60](~R_nf1)")
    assert not v.upload_button.isEnabled() and v.guard.text() == "no mission planned"
    m.stl.clear()
    qtbot.keyClicks(m.stl, sar.stl)                                            # the same text again: plan anew
    assert not v.upload_button.isEnabled()
    click_and_wait(qtbot, win, m.plan_button)
    click_and_wait(qtbot, win, win.verify.verify_button)
    click_and_wait(qtbot, win, v.upload_button)

    seen = []
    answer_confirmation(False, seen)                                           # declined: nothing flies
    qtbot.mouseClick(v.start_button, Qt.LeftButton)
    assert seen and not win.busy
    qtbot.wait(300)
    assert not win.station.telemetry.armed and win.station.telemetry.mode != "MISSION"

    answer_confirmation(True, seen)
    qtbot.mouseClick(v.start_button, Qt.LeftButton)
    qtbot.waitUntil(lambda: win.station.telemetry.mode == "MISSION" and win.station.telemetry.item[0] >= 3,
                    timeout=FLIGHT_S * 1000)
    answer_confirmation(True, seen)
    qtbot.mouseClick(v.return_button, Qt.LeftButton)
    assert "home" in seen[-1]
    # the station's telemetry is written on the link thread; the panel shows it when the GUI thread takes the event
    qtbot.waitUntil(lambda: v.fields["mode"].text() == "RETURN_TO_LAUNCH", timeout=WORK_S * 1000)
    assert win.station.telemetry.mode == "RETURN_TO_LAUNCH"

    win.station.stop_sitl()                                                    # the vehicle falls silent
    qtbot.waitUntil(lambda: "LINK LOST" in v.link.text(), timeout=WORK_S * 1000)
    assert not any(b.isEnabled() for b in v.controls)
    assert "LINK LOST" in v.guard.text()
    win.close()


def test_instruction_box_marks_uncertain_words_and_hosts_an_input_widget(qtbot):
    from PySide6.QtWidgets import QPushButton
    win = window(qtbot, load_mission(EXAMPLES / "sar.mission.yaml").world)
    box = win.mission.instruction
    box.set_instruction("search area one and area 2 within 60 seconds", uncertain=("one", "60"))
    assert box.text() == "search area one and area 2 within 60 seconds"
    assert box.marked_words() == ["one", "60"]
    qtbot.keyClicks(box, "!")                                                  # the operator's own edit
    assert box.marked_words() == []
    talk = QPushButton("Push to talk")
    win.mission.add_input_widget(talk)
    qtbot.waitUntil(talk.isVisible)                                            # shown beside the box
    assert talk.parent() is win.mission.instruction.parent()


def test_bad_stl_is_shown_as_typed_and_plan_refuses(qtbot):
    t3 = load_mission(EXAMPLES / "task3.mission.yaml")
    win = window(qtbot, t3.world)
    qtbot.keyClicks(win.mission.stl, "F[0:20](nowhere)")
    assert "unknown region 'nowhere'" in win.mission.check.text()
    click_and_wait(qtbot, win, win.mission.plan_button)
    assert "unknown region" in win.session_log.toPlainText()
    assert win.station.plan_result is None


@pytest.mark.sitl
def test_cancel_ends_the_verification_after_the_run_in_flight_and_nothing_is_verified(qtbot, sar):
    win = window(qtbot, sar.world)
    qtbot.keyClicks(win.mission.stl, sar.stl)
    click_and_wait(qtbot, win, win.mission.plan_button)
    win.verify.runs.setValue(3)
    win.verify.wind.setValue(2.0)
    qtbot.mouseClick(win.verify.verify_button, Qt.LeftButton)
    qtbot.waitUntil(lambda: win.verify.progress.value() >= 1, timeout=WORK_S * 1000)
    assert win.verify.cancel_button.isEnabled()
    qtbot.mouseClick(win.verify.cancel_button, Qt.LeftButton)
    qtbot.waitUntil(lambda: not win.busy, timeout=WORK_S * 1000)
    assert "CANCELLED" in win.verify.verdict.text(), win.verify.verdict.text()
    assert win.verify.progress.value() < 3 and not win.station.verified
    win.close()


@pytest.mark.sitl
def test_connect_to_a_vehicle_by_its_mavlink_url(qtbot, sar):
    """Not the embedded SITL: a separate `skyspec sitl` process, reached at the URL typed in."""
    import subprocess
    import sys

    from skyspec.gcs.verify import free_udp_port
    port = free_udp_port()
    vehicle = subprocess.Popen([sys.executable, "-m", "skyspec.gcs", "sitl",
                                "--world", str(EXAMPLES / "sar.world.yaml"),
                                "--listen", f"udpout:127.0.0.1:{port}", "--speed", "5", "--duration", "300"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=EXAMPLES.parent.parent)
    try:
        win = window(qtbot, sar.world)
        qtbot.keyClicks(win.vehicle.url, f"udpin://127.0.0.1:{port}")
        connect(qtbot, win)
        qtbot.waitUntil(lambda: win.vehicle.fields["GPS"].text().startswith("FIX_3D"), timeout=WORK_S * 1000)
        assert f"127.0.0.1:{port}" in win.vehicle.link.text() and win.vehicle.land_button.isEnabled()
        assert not win.vehicle.upload_button.isEnabled()                       # nothing verified
        qtbot.mouseClick(win.vehicle.disconnect_button, Qt.LeftButton)
        qtbot.waitUntil(lambda: win.station.link_state is LinkState.DISCONNECTED and not win.busy,
                        timeout=WORK_S * 1000)
        assert not any(b.isEnabled() for b in win.vehicle.controls)
        win.close()
    finally:
        vehicle.terminate()
        vehicle.wait(timeout=10)
