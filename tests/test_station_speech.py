"""Push-to-talk in the station window, offscreen: a recorded instruction fed in place of the
microphone fills the instruction box, marks what the recogniser was unsure of, and goes through
the same Translate as typed text (the real pocketsphinx and translator)."""
import os
import subprocess

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from PySide6.QtCore import Qt

from skyspec.gcs.station import Station
from skyspec.gcs.window.main_window import StationWindow
from skyspec.missions.world import load_world

from locations import EXAMPLES

SPOKEN = "Search rescue area 1, rescue area 2 and rescue area 3 within 60 seconds, avoiding all no-fly zones."


@pytest.fixture
def recording(tmp_path):
    wav = tmp_path / "sar.wav"
    subprocess.run(["espeak-ng", "-v", "en-us+f2", "-s", "175", "-g", "3", "-w", str(wav), SPOKEN], check=True)
    return wav


def test_a_spoken_mission_fills_the_box_and_translates_as_typed(qtbot, recording):
    win = StationWindow(Station(load_world(EXAMPLES / "sar.world.yaml")))
    qtbot.addWidget(win)
    win.show()
    assert win.talk is not None and win.talk.parent() is not None   # in the mission panel
    win.talk.use_file(recording)
    with qtbot.waitSignal(win.talk.heard, timeout=300_000) as got:
        qtbot.mousePress(win.talk.button, Qt.LeftButton)
        qtbot.mouseRelease(win.talk.button, Qt.LeftButton)
    text, unsure = got.args
    assert win.mission.instruction.text() == text.strip()
    assert sorted(win.mission.instruction.marked_words()) == sorted(w for w in unsure
                                                                   if w in text) or not unsure
    qtbot.mouseClick(win.mission.translate_button, Qt.LeftButton)
    qtbot.waitUntil(lambda: not win.busy and bool(win.mission.stl.text()), timeout=300_000)
    for region in ("R_s1", "R_s2", "R_s3", "R_nf1"):
        assert region in win.mission.stl.text()
