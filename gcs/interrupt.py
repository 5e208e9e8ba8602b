"""SIGINT and SIGTERM during a flight: the station must not leave the vehicle flying alone.

``signals_raise()`` turns the first of them into ``Interrupted`` in the main thread, where the
flight code commands the vehicle (hold, or return) before the station closes its log and exits
1; a second signal while that runs is ignored rather than cutting the safe stop short."""
from __future__ import annotations

import signal
from contextlib import contextmanager

from skyspec.missions.errors import SkyspecError

ACTIONS = ("auto", "hold", "return")   # auto: return when flying a mission, else hold


class Interrupted(SkyspecError):
    """Ctrl+C or SIGTERM during a command (exit 1); ``action`` says what the vehicle was then commanded."""
    exit_code = 1

    def __init__(self, signame: str):
        self.signal = signame
        self.action: str | None = None     # what the vehicle was commanded, once it was
        super().__init__(f"interrupted by {signame}", where="station")


_holding = [0]     # inside held(): a signal waits for the block's end
_waiting: list[str] = []


@contextmanager
def held():
    """A block a signal may not cut half-way (MAVSDK aborts the process when a connect is cut
    short); the signal is raised once the block ends."""
    _holding[0] += 1
    try:
        yield
    finally:
        _holding[0] -= 1
        if not _holding[0] and _waiting:
            raise Interrupted(_waiting.pop())


@contextmanager
def signals_raise():
    """Within the block, SIGINT and SIGTERM raise Interrupted (deferred inside ``held``), once."""
    fired = []

    def handler(signum, _frame):
        if not fired:
            fired.append(signum)
            if _holding[0]:
                _waiting.append(signal.Signals(signum).name)
                return
            raise Interrupted(signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def safe_stop(link, choice: str, flying_mission: bool, on_event=None) -> str:
    """Command the vehicle after an interrupt; returns what was commanded (or why not)."""
    action = ("return" if flying_mission else "hold") if choice == "auto" else choice
    try:
        if action == "return":
            link.return_to_launch()
        else:
            link.hold()
    except Exception as e:   # noqa: BLE001 - the station is going down; say what failed, never hide it
        action = f"{action} failed: {e}"
    if on_event:
        on_event(f"interrupted: commanded {action}")
    return action
