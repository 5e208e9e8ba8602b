"""Where the flights run. Both engines take the same tasks and give back one Outcome per task,
in any order; a flight's result depends only on its task, so they give the same results.

- ``LocalEngine``: N worker processes ("spawn": nothing shared with the station), each flying
  one SITL at a time. A worker that dies mid-flight is replaced and its flight flown again, up
  to ``retries`` times; after that the flight is an error, never missing.
- ``RayEngine``: the same function as Ray tasks, on a cluster at an address or on a local one
  started for the run (``ray_head``). Ray retries a task whose worker died (``max_retries``).

An engine is a context manager: entered before the missions are planned (a local Ray instance
comes up meanwhile), left when the suite ends, however it ends.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections import deque
from dataclasses import dataclass, replace
from multiprocessing.connection import wait
from typing import Callable

from threadpoolctl import threadpool_limits

from .flights import Outcome, Task, fly_task, unflown
from .prepare import Prepared
from .ray_head import AUTH_ENV, RayHead
from .suite import Cell

RETRIES = 2          # flights flown again after their worker died


def _worker(conn, prepared: list[Prepared], cells: list[Cell], keep_flights: bool) -> None:
    """A worker process: fly each task sent, one at a time, until told to stop (None)."""
    # one CPU per worker, as Ray gives its workers (OMP_NUM_THREADS=1): numpy's OpenBLAS would otherwise
    # start a thread per core in every worker, and on a loaded machine they cost ~20% of the flights per minute
    threadpool_limits(1)
    while True:
        task = conn.recv()
        if task is None:
            return
        conn.send(("start", task, os.getpid()))
        try:
            out = fly_task(prepared[task.mission], cells[task.cell], task, keep_flights)
        except Exception as e:        # a bug in one flight is that flight's error, not the suite's end
            out = unflown(task, 1, f"the flight raised {type(e).__name__}: {e}")
        conn.send(("done", out, os.getpid()))


@dataclass
class _Slot:
    proc: mp.Process
    conn: object
    task: Task | None = None


class LocalEngine:
    """Flights on local worker processes ("spawn"), one SITL each; a flight whose worker died is flown again."""
    kind = "local"

    def __init__(self, workers: int, retries: int = RETRIES):
        self.workers = workers
        self.retries = retries
        self.startup_s: float | None = None     # the last run's: until the first flight began
        # test hook: called with (task, pid) when a worker starts a flight
        self.on_start: Callable[[Task, int], None] | None = None

    def __enter__(self) -> "LocalEngine":
        return self           # the workers start with the flights: a spawned worker is up in well under a second

    def __exit__(self, *exc) -> None:
        pass

    def describe(self) -> dict:
        """The engine as the report names it (kind, workers, retries)."""
        return {"kind": self.kind, "workers": self.workers, "retries": self.retries}

    def run(self, prepared: list[Prepared], cells: list[Cell], tasks: list[Task], keep_flights: bool,
            on_done: Callable[[Outcome], None]) -> None:
        """Fly every task on the workers, calling ``on_done`` with each outcome as it comes."""
        ctx = mp.get_context("spawn")
        t0 = time.perf_counter()
        self.startup_s = None
        todo = deque(tasks)
        attempts = {t: 0 for t in tasks}
        slots: list[_Slot] = []

        def spawn() -> _Slot:
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(child, prepared, cells, keep_flights), daemon=True)
            p.start()
            child.close()
            return _Slot(p, parent)

        def feed(slot: _Slot) -> None:
            slot.task = todo.popleft() if todo else None
            if slot.task is not None:
                attempts[slot.task] += 1
                slot.conn.send(slot.task)

        try:
            for _ in range(min(self.workers, len(tasks))):
                slots.append(spawn())
                feed(slots[-1])
            while any(s.task is not None for s in slots):
                busy = [s for s in slots if s.task is not None]
                ready = wait([s.conn for s in busy] + [s.proc.sentinel for s in busy])
                for s in busy:
                    if s.conn in ready:
                        try:
                            kind, payload, pid = s.conn.recv()
                        except (EOFError, OSError):     # the worker is gone: its sentinel follows
                            s.proc.join(timeout=5)
                            kind = "died"
                        if kind == "start":
                            if self.startup_s is None:
                                self.startup_s = time.perf_counter() - t0
                            if self.on_start is not None:
                                self.on_start(payload, pid)
                            continue
                        if kind == "done":
                            on_done(payload if attempts[s.task] == 1 else
                                    _with_attempts(payload, attempts[s.task]))
                            feed(s)
                            continue
                    if s.proc.sentinel in ready or not s.proc.is_alive():
                        self._died(s, attempts, todo, on_done)
                        slots[slots.index(s)] = fresh = spawn()
                        feed(fresh)
        finally:
            for s in slots:
                try:
                    s.conn.send(None)
                except OSError:
                    pass
            for s in slots:
                s.proc.join(timeout=5)
                if s.proc.is_alive():
                    s.proc.kill()
                    s.proc.join()

    def _died(self, slot: _Slot, attempts: dict, todo: deque, on_done) -> None:
        slot.proc.join(timeout=1)
        t = slot.task
        code = slot.proc.exitcode
        if attempts[t] <= self.retries:
            todo.appendleft(t)                   # flown again first, by the replacement
        else:
            on_done(unflown(t, attempts[t], f"not flown: its worker process died every time (last exit code {code})"))
        slot.task = None


def _with_attempts(out: Outcome, n: int) -> Outcome:
    return replace(out, attempts=n)


class RayEngine:
    """``address``: "local" starts a Ray instance for this run (``cpus`` CPUs) and stops it
    after; otherwise the address of a running cluster (``ray start --head`` prints it), whose
    nodes have skyspec installed."""

    kind = "ray"

    def __init__(self, address: str, cpus: int | None = None, retries: int = RETRIES):
        self.address = address
        self.cpus = cpus
        self.retries = retries
        self.startup_s: float | None = None     # the last run's: connecting to (or starting) Ray
        self.stop_s: float | None = None        # the last run's: stopping the local instance, all its processes
        self._head: RayHead | None = None

    def __enter__(self) -> "RayEngine":
        """With ``local``: start the instance now, in its own processes, so that it comes up while the caller plans."""
        if self.address == "local" and self._head is None:
            self._head = RayHead(self.cpus)
            self._head.start()
        return self

    def __exit__(self, *exc) -> None:
        """Stop the local instance, every process of it (on an error and on Ctrl-C too)."""
        head, self._head = self._head, None
        if head is not None:
            t0 = time.perf_counter()
            head.stop()
            self.stop_s = time.perf_counter() - t0

    def describe(self) -> dict:
        """The engine as the report names it (kind, address, CPUs, retries)."""
        return {"kind": self.kind, "address": self.address, "cpus": self.cpus, "retries": self.retries}

    def run(self, prepared: list[Prepared], cells: list[Cell], tasks: list[Task], keep_flights: bool,
            on_done: Callable[[Outcome], None]) -> None:
        """Fly every task as a Ray task, calling ``on_done`` with each outcome as it comes; the same outcomes as local
        workers."""
        import ray
        from ray.exceptions import RayError
        if not tasks:
            self.startup_s = 0.0
            return
        connected = not ray.is_initialized()
        own = connected and self._head is None and self.address == "local"     # run() alone, not inside ``with``
        if own:
            self.__enter__()
        t0 = time.perf_counter()
        saved = {k: os.environ.get(k) for k in AUTH_ENV}
        try:
            if connected:
                address = self._head.address() if self._head is not None else self.address
                if self._head is not None:      # our instance's token; a cluster of the operator's: theirs
                    os.environ.update(AUTH_ENV)
                ray.init(address=address, log_to_driver=False, configure_logging=False)
            self.startup_s = time.perf_counter() - t0
            remote = ray.remote(num_cpus=1, max_retries=self.retries)(_fly_indexed)
            p_ref, c_ref = ray.put(prepared), ray.put(cells)      # once to the object store, not per task
            pending = {remote.remote(p_ref, c_ref, t, keep_flights): t for t in tasks}
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    t = pending.pop(ref)
                    try:
                        on_done(ray.get(ref))
                    except RayError as e:
                        on_done(unflown(t, self.retries + 1,
                                        f"not flown: Ray: {type(e).__name__}: {str(e).splitlines()[0]}"))
        finally:
            if connected:
                ray.shutdown()
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
            if own:
                self.__exit__()


def _fly_indexed(prepared: list[Prepared], cells: list[Cell], task: Task, keep_flight: bool) -> Outcome:
    return fly_task(prepared[task.mission], cells[task.cell], task, keep_flight)
