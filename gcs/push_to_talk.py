"""Push-to-talk (Qt): hold the button, or space, and speak; on release the recording is transcribed
off the GUI thread and ``heard(text, uncertain_words)`` is emitted for the instruction box, where
the operator reads it before Translate. A level meter shows the microphone is live. Without a
usable microphone the button is disabled and says why. ``use_file`` puts a recording in place
of the microphone (tests, or a message recorded elsewhere)."""
from __future__ import annotations

import threading
import traceback

import numpy as np
from PySide6.QtCore import QEvent, QObject, QRunnable, Qt, QThreadPool, QTimer, Signal
from PySide6.QtWidgets import (
    QApplication,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPlainTextEdit,
    QProgressBar,
    QPushButton,
    QTextEdit,
    QVBoxLayout,
    QWidget,
)

from skyspec.missions.errors import SkyspecError
from skyspec.missions.world import World

from . import speech

FLOOR_DBFS = -60.0              # the meter's empty end
CHUNK = 1600                    # 0.1 s of 16 kHz samples


def microphone_problem(device=None) -> str | None:
    """Why the default (or given) input device cannot record 16 kHz mono, or None."""
    try:
        import sounddevice
    except OSError as e:            # PortAudio itself is missing
        return f"no microphone: PortAudio is not installed ({e})"
    try:
        sounddevice.check_input_settings(device=device, channels=1, samplerate=speech.SAMPLE_RATE, dtype="float32")
    except Exception as e:          # sounddevice raises ValueError or PortAudioError, both say why
        return f"no microphone: {e}"
    return None


class _Microphone:
    def __init__(self, device=None):
        self.device = device
        self._stream = None

    def start(self, on_chunk) -> None:
        import sounddevice
        self._stream = sounddevice.InputStream(device=self.device, channels=1, samplerate=speech.SAMPLE_RATE,
                                               dtype="float32", callback=lambda data, *_: on_chunk(data[:, 0].copy()))
        self._stream.start()

    def stop(self) -> None:
        if self._stream is not None:
            self._stream.stop()
            self._stream.close()
            self._stream = None


class _File:
    """A recording played in place of the microphone: all of it arrives as soon as talking starts."""

    def __init__(self, path):
        self.samples = speech.load_audio(path)

    def start(self, on_chunk) -> None:
        for i in range(0, len(self.samples), CHUNK):
            on_chunk(self.samples[i:i + CHUNK])

    def stop(self) -> None:
        pass


class _Signals(QObject):
    done = Signal(object)
    failed = Signal(str)


class _Job(QRunnable):
    def __init__(self, fn):
        super().__init__()
        self.fn = fn
        self.signals = _Signals()
        self.setAutoDelete(False)   # the widget keeps it until its signal arrived

    def run(self) -> None:
        try:
            self.signals.done.emit(self.fn())
        except SkyspecError as e:
            self.signals.failed.emit(str(e))
        except Exception:           # a bug reaches the operator, it does not kill the window
            self.signals.failed.emit(traceback.format_exc())


class PushToTalk(QWidget):
    """The push-to-talk widget: a button (or space) held records, a level meter shows the input, release transcribes."""
    heard = Signal(str, list)       # the transcript, the words heard below the confidence threshold
    failed = Signal(str)
    busy_changed = Signal(bool)

    def __init__(self, world: World, parent: QWidget | None = None, device=None):
        super().__init__(parent)
        self.world = world
        self.last: speech.Transcript | None = None
        self.busy = False
        self.button = QPushButton("Hold to talk (space)")
        self.meter = QProgressBar()
        self.meter.setRange(0, 100)
        self.meter.setTextVisible(False)
        self.meter.setMaximumHeight(10)
        self.status = QLabel()
        self.status.setWordWrap(True)
        row = QHBoxLayout()
        row.addWidget(self.button)
        row.addWidget(self.meter, 1)
        box = QVBoxLayout(self)
        box.setContentsMargins(0, 0, 0, 0)
        box.addLayout(row)
        box.addWidget(self.status)
        self.button.pressed.connect(self.start)
        self.button.released.connect(self.stop)
        self.setFocusPolicy(Qt.StrongFocus)
        self._chunks: list[np.ndarray] = []
        self._level = FLOOR_DBFS
        self.peak_dbfs = FLOOR_DBFS     # the loudest 30 ms of the last recording
        self._lock = threading.Lock()
        self._recording = False
        self._job: _Job | None = None
        self._host: QWidget | None = None
        self._timer = QTimer(self)
        self._timer.setInterval(50)
        self._timer.timeout.connect(self._show_level)
        problem = microphone_problem(device)
        self._source = None if problem else _Microphone(device)
        self._set_ready(problem)

    # ----------------------------------------------------------------- sources
    def use_file(self, path) -> None:
        """Take ``path`` in place of the microphone: the next press 'records' it. Refused files
        (unreadable, silent) raise InputError here, as they would from the command line."""
        self._source = _File(path)
        self._set_ready(None)

    def set_world(self, world: World) -> None:
        """The world whose region names the recognizer listens for from now on."""
        self.world = world

    def bind_space(self, host: QWidget) -> None:
        """Space held anywhere in ``host`` (the station window) talks, except while typing in a text field."""
        self._host = host
        # A filter on the host and on the widget that has the focus (key events go there first),
        # not on the whole application: an application-wide Python filter is called for every
        # event of every object, paint and layout included (a sixth more GUI-thread time for
        # a plot's redraw; docs/benchmarks.md, the station's event loop).
        host.installEventFilter(self)
        QApplication.instance().focusChanged.connect(self._follow_focus)

    def _follow_focus(self, old, new) -> None:
        if old is not None and old is not self._host:
            old.removeEventFilter(self)
        if new is not None and new is not self._host and self._host.isAncestorOf(new):
            new.installEventFilter(self)

    # ----------------------------------------------------------------- recording
    def start(self) -> None:
        """Start recording (nothing while a recording or a transcription is under way, or with no audio source)."""
        if self._source is None or self._recording or self.busy:
            return
        self._chunks, self._level, self.peak_dbfs, self._recording = [], FLOOR_DBFS, FLOOR_DBFS, True
        self.status.setText("listening...")
        self._timer.start()
        self._source.start(self._take)

    def stop(self) -> None:
        """Stop recording and transcribe what was recorded."""
        if not self._recording:
            return
        self._recording = False
        self._source.stop()
        self._timer.stop()
        self._show_level()
        with self._lock:
            samples = np.concatenate(self._chunks) if self._chunks else np.zeros(0, np.float32)
        self._transcribe(samples)

    def _take(self, chunk: np.ndarray) -> None:      # the audio thread
        level = speech.loudest_dbfs(chunk) if len(chunk) else FLOOR_DBFS
        with self._lock:
            self._chunks.append(chunk)
            self._level = level
            self.peak_dbfs = max(self.peak_dbfs, level)

    def _show_level(self) -> None:
        with self._lock:
            level = self._level
        self.meter.setValue(int(round(100 * min(1.0, max(0.0, (level - FLOOR_DBFS) / -FLOOR_DBFS)))))

    def _transcribe(self, samples: np.ndarray) -> None:
        world = self.world

        def work():
            if len(samples) == 0:
                raise SkyspecError("nothing was recorded: hold the button (or space) while you speak")
            t = speech.recognizer(world).transcribe(speech.check_speech(samples, "the recording"))
            if not t.words:
                raise SkyspecError("no words were recognized: speak closer to the microphone, or type the mission")
            return t
        self._set_busy(True)
        self.status.setText("recognizing...")
        self._job = _Job(work)
        self._job.signals.done.connect(self._done)
        self._job.signals.failed.connect(self._failed)
        QThreadPool.globalInstance().start(self._job)

    def _done(self, t: speech.Transcript) -> None:
        self.last = t
        self._set_busy(False)
        unsure = [w.text for w in t.uncertain]
        check = unsure + ([f"{t.doubt.heard or 'nothing'} or {t.doubt.other or 'nothing'}?"] if t.doubt else [])
        self.status.setText(f"heard: {t.text}" + (f"  (check: {', '.join(check)})" if check else ""))
        self.heard.emit(t.text, unsure)

    def _failed(self, message: str) -> None:
        self._set_busy(False)
        self.status.setText(message)
        self.failed.emit(message)

    def _set_busy(self, busy: bool) -> None:
        self.busy = busy
        self.button.setEnabled(not busy and self._source is not None)
        self.busy_changed.emit(busy)

    def _set_ready(self, problem: str | None) -> None:
        self.button.setEnabled(problem is None)
        self.button.setToolTip(problem or "hold to talk, or hold space; release to transcribe")
        self.status.setText(problem or "")

    # ----------------------------------------------------------------- space while held
    def keyPressEvent(self, event) -> None:
        """Space pressed on the widget talks; other keys go on to Qt."""
        if not self._space(event, QEvent.KeyPress):
            super().keyPressEvent(event)

    def keyReleaseEvent(self, event) -> None:
        """Space released on the widget stops talking; other keys go on to Qt."""
        if not self._space(event, QEvent.KeyRelease):
            super().keyReleaseEvent(event)

    def eventFilter(self, obj, event) -> bool:
        """Space anywhere in the host window talks, except in a text field, where it types."""
        if (event.type() in (QEvent.KeyPress, QEvent.KeyRelease) and isinstance(obj, QWidget)
                and self._host is not None and (obj is self._host or self._host.isAncestorOf(obj))
                and not isinstance(obj, (QLineEdit, QTextEdit, QPlainTextEdit))):
            return self._space(event, event.type())
        return False

    def _space(self, event, kind) -> bool:
        if event.key() != Qt.Key_Space:
            return False
        if not event.isAutoRepeat():
            (self.start if kind == QEvent.KeyPress else self.stop)()
        return True
