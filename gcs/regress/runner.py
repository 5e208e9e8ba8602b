"""A suite from file to result: plan and compile each mission once (here), fan the seeded
flights out to an engine, collect one outcome per flight, judge the cases."""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Callable

from .flights import Outcome, Task
from .prepare import Prepared, prepare
from .results import SuiteResult, cases
from .suite import Suite


def tasks_of(suite: Suite, prepared: list[Prepared]) -> list[Task]:
    """Every flight of every mission that has something to fly, mission by mission."""
    return [Task(mi, ci, seed) for mi, p in enumerate(prepared) if p.error is None
            for ci in range(len(suite.cells)) for seed in suite.seeds]


class _Progress:
    """A bar on stderr when it is a terminal (tqdm), nothing otherwise: stdout stays one JSON object."""

    def __init__(self, total: int, enabled: bool):
        self.bar = None
        if enabled and total:
            from tqdm import tqdm
            self.bar = tqdm(total=total, unit="flight", file=sys.stderr, dynamic_ncols=True, disable=None)
        self.failed = 0

    def done(self, o: Outcome) -> None:
        self.failed += not o.passed
        if self.bar is not None:
            self.bar.set_postfix_str(f"{self.failed} failed", refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_suite(suite: Suite, engine, out: Path | None = None, mcap: bool = False, progress: bool = True,
              time_limit: float = 120.0, say: Callable[[str], None] = lambda s: None) -> SuiteResult:
    """Prepare every mission once, fly every task on the engine, and gather the cases (MCAPs under ``out`` when
    asked)."""
    t0 = time.perf_counter()
    with engine:        # a local Ray instance comes up while the missions are planned
        prepared = []
        for entry in suite.missions:
            p = prepare(entry, time_limit)
            say(f"{entry.name}: " + (p.error or f"planned and compiled ({len(p.compiled.mission.items)} items, "
                                     f"predicted robustness {p.compiled.robustness:+.2f} m)"
                                     + (f", repaired to {p.repaired_stl}" if p.repaired_stl else "")))
            prepared.append(p)
        tasks = tasks_of(suite, prepared)
        outcomes: list[Outcome] = []
        bar = _Progress(len(tasks), progress)

        def done(o: Outcome) -> None:
            if o.flight is not None and out is not None:
                write_mcap(out, suite, prepared[o.task.mission], o)
            outcomes.append(o.without_flight())
            bar.done(o)

        try:
            engine.run(prepared, list(suite.cells), tasks, mcap and out is not None, done)
        finally:
            bar.close()
    missing = set(tasks) - {o.task for o in outcomes}
    if missing:      # an engine that loses a flight is a bug: say so rather than report a partial suite
        raise RuntimeError(f"{len(missing)} flights were not accounted for by the {engine.kind} engine")
    return SuiteResult(suite, tuple(prepared), cases(suite, prepared, outcomes), engine.describe(),
                       time.perf_counter() - t0)


def mcap_path(out: Path, mission: str, cell: int, seed: int) -> Path:
    """Where a flight's MCAP goes in the output folder."""
    return out / "flights" / mission / f"cell{cell:03d}-seed{seed}.mcap"


def write_mcap(out: Path, suite: Suite, p: Prepared, o: Outcome) -> None:
    """Write one recorded flight to its MCAP: the world, the mission, the telemetry, its verdict."""
    from ..logbook import Logbook
    path = mcap_path(out, p.name, o.task.cell, o.task.seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    world = p.spec.world
    with Logbook(path) as log:
        log.stl(p.stl, p.repaired_stl, p.spec.paper)
        log.mission(p.compiled.mission)
        log.scene(world, p.compiled.mission)
        log.telemetry(o.flight, world)
        log.verification({"suite": suite.name, "mission": p.name, "cell": suite.cells[o.task.cell].to_dict(),
                          **o.to_dict()})
