"""`skyspec station`: the ground station's main window. The map is the centre, the mission on the
left, the vehicle and its controls on the right, verification and the session log below.

The window holds no mission state: it renders the station model's events (delivered to the GUI
thread through a Qt signal) and calls its methods, long ones through ``Station.submit`` so that
nothing slow runs on the GUI thread.
"""
from __future__ import annotations

import html
from pathlib import Path

from PySide6.QtCore import QObject, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QDockWidget,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPlainTextEdit,
    QSlider,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from skyspec.missions.errors import SkyspecError
from skyspec.missions.spec import bind

from .. import replay as replay_log, station as st
from ..link import PROGRESS
from .map_view import MapView
from .mission_panel import MissionPanel, diff_html
from .vehicle_panel import VehiclePanel
from .verify_panel import VerifyPanel

WORK_JOBS = ("translate", "plan", "apply_repair", "propose_repair", "verify")


class _Bridge(QObject):
    """Station events, from whichever thread emitted them, to the GUI thread."""
    event = Signal(object)


class StationWindow(QMainWindow):
    """The station's main window: the map at the centre, the mission, verification and vehicle panels around it."""
    def __init__(self, station: st.Station):
        super().__init__()
        self.station = station
        self.jobs: set[str] = set()
        self.replay: replay_log.Replay | None = None
        self.setWindowTitle(f"skyspec station - {station.world.name}")
        self.map = MapView(station.world)
        self.mission = MissionPanel()
        self.talk = self._push_to_talk(station)
        self.vehicle = VehiclePanel()
        self.verify = VerifyPanel(station.world)
        self.session_log = QPlainTextEdit()
        self.session_log.setReadOnly(True)
        self.session_log.setMaximumBlockCount(5000)
        self.replay_slider = QSlider(Qt.Horizontal)
        self.replay_label = QLabel("")
        self.replay_bar = QWidget()
        row = QHBoxLayout(self.replay_bar)
        row.setContentsMargins(4, 0, 4, 0)
        row.addWidget(QLabel("Replay"))
        row.addWidget(self.replay_slider, 1)
        row.addWidget(self.replay_label)
        self.replay_bar.setVisible(False)

        centre = QWidget()
        c = QVBoxLayout(centre)
        c.setContentsMargins(0, 0, 0, 0)
        c.addWidget(self.map, 1)
        c.addWidget(self.replay_bar)
        self.setCentralWidget(centre)
        left = self._dock("Mission", self.mission, Qt.LeftDockWidgetArea)
        right = self._dock("Vehicle", self.vehicle, Qt.RightDockWidgetArea)
        tabs = QTabWidget()
        tabs.addTab(self.verify, "Verify")
        tabs.addTab(self.session_log, "Session log")
        self.bottom_tabs = tabs
        bottom = self._dock("Verification", tabs, Qt.BottomDockWidgetArea)
        self.resizeDocks([left, right], [520, 300], Qt.Horizontal)
        self.resizeDocks([bottom], [280], Qt.Vertical)
        self._menus()
        self.statusBar().showMessage("ready" + (f"; recording to {station.log_path}" if station.log_path else ""))

        self._bridge = _Bridge()
        self._bridge.event.connect(self.on_event)
        self._listener = self._bridge.event.emit
        station.subscribe(self._listener)
        self._handlers = {st.Busy: self._busy, st.Failed: self._failed, st.Translated: self._translated,
                          st.SpecChanged: self._spec_changed, st.Planned: self._planned,
                          st.RepairProposed: self._repair_proposed, st.RepairApplied: self._repair_applied,
                          st.VerifyProgress: self._verify_progress, st.Verified: self._verified,
                          st.LinkChanged: self._link_changed, st.Telemetry: self._telemetry,
                          st.StatusText: self._status_text, st.Note: self._note, st.Uploaded: self._uploaded,
                          st.FlightEnded: self._flight_ended, st.Guards: self.vehicle.render_guards}

        m, v = self.mission, self.vehicle
        m.translate_button.clicked.connect(self.translate)
        m.stl.textEdited.connect(self.station.set_stl)
        m.plan_button.clicked.connect(self.plan)
        m.apply_button.clicked.connect(self.apply_repair)
        self.verify.verify_button.clicked.connect(self.start_verify)
        self.verify.cancel_button.clicked.connect(self.station.cancel)
        v.connect_button.clicked.connect(self.connect_vehicle)
        v.disconnect_button.clicked.connect(lambda: self.submit("disconnect"))
        v.upload_button.clicked.connect(self.upload)
        v.start_button.clicked.connect(self.arm_and_start)
        v.hold_button.clicked.connect(lambda: self._command("hold", "Pause / Hold", "The vehicle stops and hovers "
                                                            "where it is (HOLD)."))
        v.return_button.clicked.connect(lambda: self._command("return_to_launch", "Return", "The vehicle leaves "
                                                              "the mission and flies home (RETURN TO LAUNCH)."))
        v.land_button.clicked.connect(lambda: self._command("land", "Land", "The vehicle lands where it is now."))
        self.replay_slider.valueChanged.connect(self._replay_at)
        self.vehicle.render_guards(station.guards())

    def _push_to_talk(self, station: st.Station):
        """Spoken missions fill the instruction box for the operator to read before Translate;
        words heard below the confidence threshold are marked there."""
        try:
            from skyspec.gcs.push_to_talk import PushToTalk
        except ImportError as e:       # the [speech] extra is not installed
            note = QLabel(f"speech input unavailable: {e.name or e} (pip install 'skyspec[speech]')")
            note.setWordWrap(True)
            self.mission.add_input_widget(note)
            return None
        talk = PushToTalk(station.world, self)
        talk.heard.connect(lambda text, unsure: self.mission.instruction.set_instruction(text, unsure))
        talk.failed.connect(self.say)
        talk.bind_space(self)
        self.mission.add_input_widget(talk)
        return talk

    def _dock(self, title: str, widget: QWidget, area) -> QDockWidget:
        d = QDockWidget(title, self)
        d.setObjectName(title)
        d.setWidget(widget)
        d.setFeatures(QDockWidget.DockWidgetMovable | QDockWidget.DockWidgetFloatable)
        self.addDockWidget(area, d)
        return d

    def _menus(self) -> None:
        file = self.menuBar().addMenu("&File")
        for text, slot, key in (("Open &log...", self.ask_open_log, QKeySequence.Open),
                                ("&Quit", self.close, QKeySequence.Quit)):
            a = QAction(text, self)
            a.setShortcut(key)
            a.triggered.connect(slot)
            file.addAction(a)

    # ------------------------------------------------------------------ operator actions

    @property
    def busy(self) -> bool:
        """Whether a submitted job is still running."""
        return bool(self.jobs)

    def submit(self, job: str, *args) -> None:
        """A station method on its worker; busy from now on (not only once its Busy event is here)."""
        self._busy(st.Busy(job, True))
        self.station.submit(job, *args)

    def translate(self) -> None:
        """Translate the typed instruction (asks for one when the box is empty)."""
        text = self.mission.instruction.text()
        if not text:
            self.say("type an instruction first")
            return
        self.submit("translate", text)

    def plan(self) -> None:
        """Plan the STL in the box as it reads now."""
        self.mission.clear_diagnosis()
        self.mission.diff.setText("")
        self.station.set_stl(self.mission.stl.text())
        self.submit("plan")

    def apply_repair(self) -> None:
        """Apply the proposed repair with the operator's choices from the table."""
        self.submit("apply_repair", self.mission.overrides())

    def start_verify(self) -> None:
        """Verify in the SITL with the panel's settings; settings out of range are said, not run."""
        try:
            settings = self.verify.settings()
            settings.disturbances()
        except SkyspecError as e:
            self.say(str(e))
            return
        self.verify.started(settings.runs)
        self.submit("verify", settings)

    def connect_vehicle(self) -> None:
        """The URL typed (empty: the embedded SITL), signed with the key file's key when one is named."""
        url, key_file = self.vehicle.url.text().strip() or None, self.vehicle.signing_key.text().strip()
        key = None
        if key_file:
            from skyspec.sitl.signing import load_key
            try:
                key = load_key(key_file)
            except SkyspecError as e:
                self.say(f"connect refused: {e}")
                return
        self.submit("connect", url, key)

    def upload(self) -> None:
        """A repaired STL goes to a real vehicle only once the operator accepted it, seeing what changed."""
        s = self.station
        if s.needs_acceptance:
            changes = "<br>".join(html.escape(c.text) for c in s.applied.changes)
            text = (f"The mission as given was infeasible; the station repaired it. Fly the <b>repaired</b> STL on "
                    f"the vehicle at {html.escape(s.link_name)}?<br><br><tt>{diff_html(s.repaired_from, s.stl_text)}"
                    f"</tt><br><br>{changes}")
            if not self.confirm("Accept the repaired STL", text):
                self.say("the repaired STL was declined by the operator: nothing uploaded")
                return
            s.accept_repair()
        self.submit("upload")

    def confirm(self, title: str, text: str) -> bool:
        """A guarded action's confirmation: says what will happen; No is the default."""
        box = QMessageBox(QMessageBox.Warning, title, text, QMessageBox.Yes | QMessageBox.No, self)
        box.setDefaultButton(QMessageBox.No)
        box.setObjectName("confirm")
        return box.exec() == QMessageBox.Yes

    def arm_and_start(self) -> None:
        """Arm and start after a confirmation that shows the verified STL and its verdict."""
        v = self.station.verification
        text = (f"Arm the vehicle and start the mission?\n\nVerified STL:\n{self.station.stl_text}\n\n"
                f"{self.station.spec.paper if self.station.spec else ''}\n\n"
                f"SITL verification: {v.verdict if v else '-'}, {len(v.runs) if v else 0} run(s), worst margin "
                f"{v.worst.robustness:+.2f} m" if v else "not verified")
        if self.confirm("Arm + Start", text):
            self.submit("arm_and_start")
        else:
            self.say("arm + start declined by the operator: nothing flies")

    def _command(self, job: str, title: str, what: str) -> None:
        if self.confirm(title, what):
            self.submit(job)

    def ask_open_log(self) -> None:
        """Choose an MCAP log to replay."""
        path, _ = QFileDialog.getOpenFileName(self, "Open log", "", "MCAP logs (*.mcap)")
        if path:
            self.open_log(path)

    def open_log(self, path: str | Path) -> replay_log.Replay | None:
        """Replay a session log on the map and plots (the slider scrubs its last flight); None when unreadable."""
        try:
            r = replay_log.load(path)
        except SkyspecError as e:
            self.say(str(e))
            return None
        self.replay = r
        try:
            self.map.highlight(st.regions_of(bind(r.stl, self.station.world)) if r.stl else ())
        except SkyspecError:       # a log of another world: its regions are not this map's
            self.map.highlight(())
        self.map.show_plan(r.planned, r.planned_t)
        self.map.set_track(r.p)
        self.verify.show_series(self._replay_series(r), "the replayed flight")
        self.replay_bar.setVisible(bool(len(r)))
        self.replay_slider.setRange(0, max(len(r) - 1, 0))
        self.replay_slider.setValue(max(len(r) - 1, 0))
        self._replay_at(self.replay_slider.value())
        verdict = (r.verification or {}).get("verdict", "-")
        flown = f", the flight {r.real_flight['verdict']}" if r.real_flight else ""
        self.say(f"replaying {r.path}: the last of {r.flights} flight(s), {len(r)} telemetry samples, STL {r.stl}, "
                 f"verification {verdict}{flown}")
        return r

    def _replay_series(self, r: replay_log.Replay) -> dict:
        """The plots of the replayed track against the log's STL (none for another world's log)."""
        try:
            return st.replay_series(bind(r.stl, self.station.world), r.t, r.p) if r.stl and len(r) else {}
        except SkyspecError:
            return {}

    def _replay_at(self, i: int) -> None:
        r = self.replay
        if r is None or not len(r):
            return
        self.map.move_vehicle(float(r.p[i, 0]), float(r.p[i, 1]), float("nan"), trail=False)
        self.verify.set_cursor(float(r.t[i]))
        self.replay_label.setText(f"t = {r.t[i]:6.1f} s   alt {r.p[i, 2]:5.1f} m   {r.mode_at(r.t[i])}")

    def say(self, text: str) -> None:
        """Show a message in the session log panel and the status bar."""
        self.session_log.appendPlainText(text)
        self.statusBar().showMessage(text.splitlines()[0] if text else "", 10000)

    close_reason = "window closed"      # or the signal that closed it (gcs.window.run)

    def closeEvent(self, event) -> None:  # noqa: N802 - Qt's name
        """Close the session (log, SITL, link) before the window goes."""
        self.station.close(self.close_reason)
        # A station thread that outlives the window (a flight watcher on a closed link) may hold
        # the last reference to the station: it must not hold this window's Qt objects too, or
        # they are destroyed on that thread (a deadlock with the GUI thread's own deletions).
        self.station.unsubscribe(self._listener)
        super().closeEvent(event)

    # ------------------------------------------------------------------ events

    def on_event(self, event) -> None:
        """Render one station event (on the GUI thread) with its handler."""
        handler = self._handlers.get(type(event))
        if handler is not None:
            handler(event)

    def _busy(self, e: st.Busy) -> None:
        (self.jobs.add if e.busy else self.jobs.discard)(e.job)
        work = any(j in WORK_JOBS for j in self.jobs)
        self.mission.set_busy(work)
        self.verify.set_busy("verify" in self.jobs)
        if "verify" not in self.jobs:
            self.verify.verify_button.setEnabled(not work)
        if e.busy:
            self.statusBar().showMessage(f"{e.job.replace('_', ' ')} ...")

    def _failed(self, e: st.Failed) -> None:
        self.say(f"{e.job} failed: {e.message}")
        if e.job == "translate":
            self.mission.check.setText(f"<span style='color:#c0392b'>translation failed: {html.escape(e.message)}</span>")
        elif e.job in ("plan", "apply_repair"):
            self.mission.plan_result.setText(f"{e.job.replace('_', ' ')} failed: {e.message}")

    def _translated(self, e: st.Translated) -> None:
        self.mission.show_translation(e.translation)
        self.say(f"translated: {e.translation.get('stl')}")

    def _spec_changed(self, e: st.SpecChanged) -> None:
        if self.mission.stl.text().strip() != e.text:
            self.mission.stl.setText(e.text)
        self.mission.show_check(e.spec.paper if e.spec else None, e.error)
        self.mission.apply_button.setEnabled(False)
        self.map.highlight(e.regions)
        self.map.show_plan(None)
        self.map.show_mission(None)
        self.map.show_flown(None)
        self.verify.clear()
        self.mission.plan_result.setText("")

    def _planned(self, e: st.Planned) -> None:
        if e.plan is None:
            self.mission.plan_result.setText(f"{e.status}: {e.reason}\ndiagnosing and proposing a repair "
                                             "(safety constraints are never relaxed) ...")
            self.say(f"plan {e.status}: {e.reason}")
            return
        p = e.plan
        text = (f"{p.status}: robustness margin {p.robustness:.2f} m, solved in {p.solve_time_s:.2f} s; "
                f"{len(e.compiled.mission.items)} mission items, predicted margin {e.compiled.robustness:.2f} m"
                + (f"; flies as {e.reason}" if e.reason else ""))
        self.mission.plan_result.setText(text)
        self.say(f"plan: {text}")
        self.map.show_plan(p.trajectory.p, p.trajectory.t)
        self.map.show_mission(e.compiled.mission)

    def _repair_proposed(self, e: st.RepairProposed) -> None:
        self.mission.show_diagnosis(e.result)
        self.say(f"repair proposal ({e.result.status}): {e.result.message}")
        if e.result.diagnosis is not None:
            self.say(e.result.diagnosis.explanation)

    def _repair_applied(self, e: st.RepairApplied) -> None:
        self.mission.show_diff(e.before, e.after, e.changes)
        self.say(f"repair applied: {e.before} -> {e.after}")

    def _verify_progress(self, e: st.VerifyProgress) -> None:
        self.verify.progressed(e.done, e.total, e.passed, e.robustness)

    def _verified(self, e: st.Verified) -> None:
        self.verify.show_result(e.verification, e.cancelled, e.series)
        if e.verification is not None:
            v = e.verification
            self.say(f"verification {v.verdict}: {sum(r.passed for r in v.runs)}/{len(v.runs)} runs, worst margin "
                     f"{v.worst.robustness:+.2f} m" + (" (cancelled)" if e.cancelled else ""))
            self.map.show_flown(v.worst.flown.p if v.worst.flown is not None else None)

    def _link_changed(self, e: st.LinkChanged) -> None:
        self.vehicle.render_link(e.state, e.url, e.message)
        self.say(f"link {e.state.value}" + (f": {e.url}" if e.url else "") + (f" ({e.message})" if e.message else ""))
        if e.state is st.LinkState.CONNECTED and not e.message:
            self.map.clear_trail()

    def _telemetry(self, t: st.Telemetry) -> None:
        self.vehicle.render_telemetry(t)
        if t.p_enu is not None:
            self.map.move_vehicle(t.p_enu[0], t.p_enu[1], t.heading_deg, trail=t.armed)

    def _status_text(self, e: st.StatusText) -> None:
        self.vehicle.say(e.text)

    def _uploaded(self, e: st.Uploaded) -> None:
        self.say(f"uploaded {e.items} mission items")

    def _note(self, e: st.Note) -> None:
        if e.text.startswith(PROGRESS):            # the vehicle panel shows the current item
            return
        # the verification SITL's words are not the connected vehicle's
        self.say(f"verification SITL, {e.text}" if e.stage == "vehicle" and "verify" in self.jobs else e.text)

    def _flight_ended(self, e: st.FlightEnded) -> None:
        judged = ""
        if e.run is not None:
            judged = (f"; flown against the STL: {'PASS' if e.run.passed else 'FAIL'}, margin {e.run.robustness:+.2f} m"
                      if e.run.report is not None else f"; not judged: {e.run.error}")
        self.say(f"flight ended: {e.outcome}{judged}")
        self.vehicle.say(f"[station] flight ended: {e.outcome}{judged}")
