"""The vehicle: connect (a MAVLink URL, or the embedded SITL), telemetry at the window's edge,
the vehicle's status text, and the flight controls. Which controls are enabled is decided by
the station's guards, never here."""
from __future__ import annotations

import math

from PySide6.QtWidgets import (
    QFormLayout,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPlainTextEdit,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from ..station import Guards, LinkState, Telemetry

LOST_STYLE = "background:#c0392b;color:white;font-weight:bold;padding:4px"
OK_STYLE = "background:#1e8449;color:white;padding:4px"
IDLE_STYLE = "background:#7f8c8d;color:white;padding:4px"


class VehiclePanel(QWidget):
    """The vehicle's side: link URL and signing key, telemetry, and the guarded actions."""
    def __init__(self, parent=None):
        super().__init__(parent)
        self.url = QLineEdit()
        self.url.setPlaceholderText("empty: the embedded SITL; or udpin://0.0.0.0:14540, tcpout://HOST:PORT")
        self.signing_key = QLineEdit()
        self.signing_key.setPlaceholderText("signing key file (MAVLink 2), for a vehicle URL; optional")
        self.connect_button = QPushButton("Connect")
        self.disconnect_button = QPushButton("Disconnect")
        self.disconnect_button.setEnabled(False)
        self.link = QLabel("no vehicle")
        self.link.setStyleSheet(IDLE_STYLE)
        self.link.setWordWrap(True)
        self.fields: dict[str, QLabel] = {}
        form = QFormLayout()
        for name in ("mode", "armed", "battery", "GPS", "altitude", "ground speed", "heading", "mission item",
                     "last heard"):
            self.fields[name] = QLabel("-")
            form.addRow(name, self.fields[name])
        self.status = QPlainTextEdit()
        self.status.setReadOnly(True)
        self.status.setPlaceholderText("the vehicle's status text")
        self.status.setMaximumBlockCount(500)

        self.upload_button = QPushButton("Upload")
        self.start_button = QPushButton("Arm + Start")
        self.hold_button = QPushButton("Pause / Hold")
        self.return_button = QPushButton("Return")
        self.land_button = QPushButton("Land")
        self.controls = (self.upload_button, self.start_button, self.hold_button, self.return_button, self.land_button)
        self.guard = QLabel("")
        self.guard.setWordWrap(True)
        self.render_guards(Guards(False, False, False, "no vehicle link"))

        lay = QVBoxLayout(self)
        box = QGroupBox("Vehicle link")
        b = QVBoxLayout(box)
        b.addWidget(self.url)
        b.addWidget(self.signing_key)
        row = QHBoxLayout()
        row.addWidget(self.connect_button)
        row.addWidget(self.disconnect_button)
        b.addLayout(row)
        b.addWidget(self.link)
        lay.addWidget(box)
        box = QGroupBox("Telemetry")
        box.setLayout(form)
        lay.addWidget(box)
        box = QGroupBox("Flight controls")
        g = QGridLayout(box)
        g.addWidget(self.upload_button, 0, 0)
        g.addWidget(self.start_button, 0, 1)
        g.addWidget(self.hold_button, 1, 0)
        g.addWidget(self.return_button, 1, 1)
        g.addWidget(self.land_button, 2, 0)
        g.addWidget(self.guard, 3, 0, 1, 2)
        lay.addWidget(box)
        lay.addWidget(QLabel("Status text"))
        lay.addWidget(self.status, 1)

    def render_link(self, state: LinkState, url: str | None, message: str) -> None:
        """Show the link's state (LINK LOST in words when it fell silent)."""
        text = {LinkState.DISCONNECTED: "no vehicle", LinkState.CONNECTING: f"connecting to {url} ...",
                LinkState.CONNECTED: f"connected: {url}", LinkState.LOST: f"LINK LOST: {message}"}[state]
        if state is LinkState.CONNECTED and message:
            text += f" ({message})"
        self.link.setText(text)
        self.link.setStyleSheet({LinkState.CONNECTED: OK_STYLE, LinkState.LOST: LOST_STYLE}.get(state, IDLE_STYLE))
        linked = state in (LinkState.CONNECTED, LinkState.LOST, LinkState.CONNECTING)
        self.connect_button.setEnabled(not linked)
        self.disconnect_button.setEnabled(linked)
        self.url.setEnabled(not linked)
        self.signing_key.setEnabled(not linked)

    def render_telemetry(self, t: Telemetry) -> None:
        """Show the vehicle's telemetry ("-" for what was not heard)."""
        f = self.fields
        f["mode"].setText(t.mode)
        f["armed"].setText("ARMED" if t.armed else "disarmed")
        f["battery"].setText(_num(t.battery_pct, "{:.0f} %"))
        f["GPS"].setText(f"{t.gps_fix}, {t.satellites} satellites")
        f["altitude"].setText(_num(t.altitude_m, "{:.1f} m"))
        f["ground speed"].setText(_num(t.ground_speed, "{:.1f} m/s"))
        f["heading"].setText(_num(t.heading_deg, "{:03.0f} deg"))
        f["mission item"].setText(f"{t.item[0]} / {t.item[1]}" if t.item[1] else "-")
        f["last heard"].setText(_num(t.last_heard_s, "{:.1f} s ago"))

    def render_guards(self, g: Guards) -> None:
        """Enable only the actions the guards allow, and say why the others are off."""
        self.upload_button.setEnabled(g.upload)
        self.start_button.setEnabled(g.start)
        for b in (self.hold_button, self.return_button, self.land_button):
            b.setEnabled(g.command)
        self.guard.setText(g.why)

    def say(self, text: str) -> None:
        """Append a vehicle message to the panel's log."""
        self.status.appendPlainText(text)


def _num(x: float, fmt: str) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)
