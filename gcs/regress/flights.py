"""The unit of work: one seeded flight of one prepared mission in one grid cell, and what it
gives back. Plain, picklable values: they cross process and Ray boundaries."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..flight import Flight
from .prepare import Prepared
from .suite import Cell


@dataclass(frozen=True, order=True)
class Task:
    """One flight to fly: which mission, in which cell of the grid, with which seed."""
    mission: int      # index into the suite's missions
    cell: int         # index into the suite's cells
    seed: int


@dataclass(frozen=True)
class Node:
    """One top-level subformula's margin on a flight, and the step where it was decided."""
    node_id: str
    text: str
    margin: float
    step: int | None


@dataclass(frozen=True)
class Outcome:
    """One flight's result: its verdict, margin per subformula, breach or error, and cost."""
    task: Task
    passed: bool                    # robustness >= 0 and no keep-out breach (gcs.verify.Run.passed)
    margin: float | None            # robustness, the breach depth counted (None: nothing to judge)
    nodes: tuple[Node, ...] = ()    # the top-level subformulas
    breach: str | None = None
    error: str | None = None
    wall_s: float = 0.0
    attempts: int = 1               # 2 and more: the worker flying it died and it was flown again
    flight: Flight | None = None    # only when per-run logs were asked for

    def result(self) -> tuple:
        """What the flight decided: equal for equal mission, cell and seed, whatever the engine."""
        return (self.task, self.passed, self.margin, self.nodes, self.breach, self.error)

    def worst_node(self) -> Node | None:
        """The subformula with the smallest margin (None: nothing was judged)."""
        return min(self.nodes, key=lambda n: n.margin, default=None)

    def why(self) -> str:
        """The failing subformula and its margin, the breach, or the error."""
        if self.error:
            return self.error
        parts = []
        n = self.worst_node()
        if n is not None and n.margin < 0:
            at = f" at step {n.step}" if n.step is not None else ""
            parts.append(f"{n.text} violated, margin {n.margin:+.2f} m{at}")
        if self.breach:
            parts.append(self.breach)
        if not parts and n is not None:
            parts.append(f"least margin {n.margin:+.2f} m on {n.text}")
        return "; ".join(parts)

    def to_dict(self) -> dict:
        """The flight as the JSON report lists it."""
        return {"seed": self.task.seed, "verdict": "PASS" if self.passed else "FAIL", "margin": self.margin,
                "per_subformula": [{"id": n.node_id, "text": n.text, "margin": n.margin, "critical_step": n.step}
                                   for n in self.nodes],
                "breach": self.breach, "error": self.error, "wall_s": round(self.wall_s, 2),
                "attempts": self.attempts}

    def without_flight(self) -> "Outcome":
        """The same outcome without its recorded flight (kept only to write its MCAP)."""
        return replace(self, flight=None) if self.flight is not None else self


def fly_task(prepared: Prepared, cell: Cell, task: Task, keep_flight: bool = False) -> Outcome:
    """Fly one task in lockstep with the SITL under its cell's disturbances and judge it; depends only on mission, cell
    and seed."""
    from ..verify import Disturbance
    from . import lockstep
    d = Disturbance(cell.wind.toward, cell.turbulence, cell.gps_noise, task.seed)
    run = lockstep.run(prepared.spec, prepared.compiled, cell.environment(), d)
    nodes = ()
    if run.report is not None:
        # the top-level conjuncts (the root itself when it is not a conjunction)
        top = [n for n in run.report.nodes if n.node_id.count(".") == 1] or list(run.report.nodes[:1])
        nodes = tuple(Node(n.node_id, n.text, float(n.robustness), n.critical_step) for n in top)
    margin = run.robustness if run.report is not None else None
    return Outcome(task, run.passed, None if margin is None or not math.isfinite(margin) else float(margin), nodes,
                   run.breach.text if run.breach else None, run.error, run.wall_s,
                   flight=run.flight if keep_flight else None)


def unflown(task: Task, attempts: int, why: str) -> Outcome:
    """A flight that no worker could finish: accounted for, as an error."""
    return Outcome(task, False, None, error=f"{why} ({attempts} attempt{'s' * (attempts != 1)})", attempts=attempts)
