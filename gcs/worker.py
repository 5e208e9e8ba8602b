"""The station's long mission work (translation, planning, repair, compiling, SITL verification)
in a worker process of its own. Threads are not enough: SCIP's solve and parts of the
translator hold the GIL for hundreds of milliseconds, which a GUI thread in the same process
feels as a frozen window (measured: docs/benchmarks.md, the station's event loop).

One process per session, started on first use ("spawn": a fork of a process that runs Qt and
MAVSDK threads is not safe), so the translator model loads once. Verification progress comes
back through a queue; Cancel is an event the worker asks between runs. ``inline=True`` runs
everything in the caller's process instead (a script with no GUI to keep responsive)."""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import threading
from typing import Callable

_progress = None      # in the worker: the queue to the station
_cancel = None        # in the worker: the station's Cancel


def _init(progress, cancel) -> None:
    global _progress, _cancel
    _progress, _cancel = progress, cancel


# ---------------------------------------------------------------------------- run in the worker

def translate(instruction, world) -> dict:
    """In the worker: the translator's answer for the instruction."""
    from .pipeline import translate as _translate
    return _translate(instruction, world)


def plan(spec, time_limit: float):
    """In the worker: plan the spec on its world with SCIP."""
    from skyspec import planner
    return planner.plan(spec.world, spec, planner.PlanOptions(time_limit=time_limit))


def compile_checked(plan, spec):
    """In the worker: compile the plan into a mission and check it against the vehicle's speed limit."""
    from skyspec.missions.compile import CompileOptions, compile_plan
    from skyspec.missions.feasibility import Limits, require
    compiled = compile_plan(plan, spec, CompileOptions())
    require(compiled.mission, Limits(max_speed=spec.world.vehicle.v_max))
    return compiled


def compile_mission(plan, spec, asked, time_limit: float, repaired: bool, accept=None):
    """``gcs.pipeline.compile_mission``, and what it said as (stage, text). ``accept``: asked
    before a repair is widened (None: widened without asking); a callable only runs inline."""
    from skyspec import planner

    from .pipeline import compile_mission as _compile
    notes = []
    out = _compile(plan, spec, asked, planner.PlanOptions(time_limit=time_limit), repaired, accept,
                   lambda stage, text: notes.append((stage, text)))
    return (*out, notes)


def diagnose(spec, time_limit: float):
    """In the worker: why the spec is infeasible."""
    from skyspec import planner
    return planner.diagnose(spec, planner.PlanOptions(time_limit=time_limit))


def repair(spec, instruction, overrides: dict | None, safety, time_limit: float):
    """In the worker: repair the infeasible spec, the operator's overrides first, never a safety constraint."""
    from skyspec import planner
    from skyspec.planner.advisor import OverrideAdvisor, RuleAdvisor
    advisor = OverrideAdvisor(overrides, RuleAdvisor(), safety=safety) if overrides else RuleAdvisor()
    return planner.repair(spec, instruction, advisor=advisor, options=planner.PlanOptions(time_limit=time_limit),
                          time_limit=time_limit)


def verify(spec, compiled, stream, disturbances, speed, plan):
    """``gcs.verify.verify``; each run, the vehicle's words and every telemetry sample go back to
    the station as they come (tagged tuples on the progress queue: see ``Station._progress``)."""
    from .verify import verify as _verify

    def put(*item):
        if _progress is not None:
            _progress.put(item)

    def on_sample(kind, row, home):
        if kind == "rows":
            put("sample", kind, row, home)
    return _verify(spec, None if stream is not None else compiled, stream, disturbances, speed, plan=plan,
                   on_run=lambda i, r: put("run", i + 1, len(disturbances), r.passed, r.robustness, r.error or ""),
                   on_event=lambda text: put("event", text), on_sample=on_sample,
                   should_stop=_cancel.is_set if _cancel is not None else None)


def early_plan(strict, fenced_world, time_limit: float):
    """A plan for ``strict`` (the STL with earlier deadlines) inside the fence margin, compiled
    and checked against ``strict``; or (None, None)."""
    from skyspec.missions.spec import bind
    from skyspec.missions.trajectory import Plan
    p = plan(bind(strict.formula, fenced_world, strict.horizon), time_limit)
    return (p, compile_checked(p, strict)) if isinstance(p, Plan) else (None, None)


def offboard(plan, world):
    """In the worker: the plan as an offboard setpoint stream."""
    from skyspec.missions.compile import offboard_stream
    return offboard_stream(plan, world)


# ---------------------------------------------------------------------------- the station's side

class Worker:
    """The station's side of the worker process: calls run there, progress comes back on a reader thread."""
    def __init__(self, on_progress: Callable[[tuple], None], inline: bool = False):
        self.inline = inline
        self._on_progress = on_progress
        self._pool: cf.ProcessPoolExecutor | None = None
        self._lock = threading.Lock()
        ctx = mp.get_context("spawn")
        self._ctx = ctx
        self._cancel = threading.Event() if inline else ctx.Event()
        self._queue = None
        self._reader: threading.Thread | None = None

    def call(self, fn: Callable, *args):
        """``fn(*args)`` in the worker process; blocks the calling (non-GUI) thread until done."""
        if self.inline:
            _init(_InlineQueue(self._on_progress), self._cancel)
            return fn(*args)
        with self._lock:
            if self._pool is None:
                self._queue = self._ctx.Queue()
                self._pool = cf.ProcessPoolExecutor(1, mp_context=self._ctx, initializer=_init,
                                                    initargs=(self._queue, self._cancel))
                self._reader = threading.Thread(target=self._read, name="station-progress", daemon=True)
                self._reader.start()
            pool = self._pool
        return pool.submit(fn, *args).result()

    def _read(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            self._on_progress(item)

    def cancel(self) -> None:
        """Ask the running verification to stop after its current run."""
        self._cancel.set()

    def clear_cancel(self) -> None:
        """Forget an earlier Cancel before new work starts."""
        self._cancel.clear()

    def cancelled(self) -> bool:
        """Whether Cancel was asked."""
        return self._cancel.is_set()

    def close(self) -> None:
        """Cancel what runs and shut the worker process down."""
        self._cancel.set()
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
            self._queue.put(None)
            self._reader.join(2.0)


class _InlineQueue:
    def __init__(self, fn):
        self.put = fn
