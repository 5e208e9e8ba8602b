"""A suite's results: one case per mission x cell, judged by the pass rule; JUnit XML and the
JSON object CI reads."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from .flights import Outcome
from .prepare import Prepared
from .suite import Cell, PassRule, Suite

EXIT_OK, EXIT_INFEASIBLE, EXIT_FAILED = 0, 3, 4


class Status(str, Enum):
    """A case's result: passed, failed the pass rule, or error (not flown)."""
    PASSED = "passed"
    FAILED = "failed"     # flown, the pass rule not met
    ERROR = "error"       # not flown: the mission could not be planned


@dataclass(frozen=True)
class Case:
    """One mission in one cell of the grid, flown once per seed, judged by the mission's pass rule."""
    mission: str
    cell: Cell
    rule: PassRule
    outcomes: tuple[Outcome, ...]        # by seed
    error: str | None = None             # the mission's, when nothing was flown

    @property
    def met(self) -> int:
        """How many runs meet the rule."""
        return sum(self.rule.met(o.passed, o.margin) for o in self.outcomes)

    @property
    def fraction(self) -> float:
        """The fraction of runs that meet the rule."""
        return self.met / len(self.outcomes) if self.outcomes else 0.0

    @property
    def status(self) -> Status:
        """Passed when the fraction of runs meeting the rule reaches the rule's pass fraction."""
        if self.error is not None:
            return Status.ERROR
        return Status.PASSED if self.fraction >= self.rule.pass_fraction - 1e-12 else Status.FAILED

    @property
    def worst(self) -> Outcome | None:
        """The run with the smallest margin (one with none to judge counts as the worst)."""
        return min(self.outcomes, key=lambda o: -float("inf") if o.margin is None else o.margin, default=None)

    @property
    def name(self) -> str:
        """"mission | cell", as JUnit and the report name the case."""
        return f"{self.mission} | {self.cell.label()}"

    def message(self) -> str:
        """One line: how many runs met the rule, and the worst run's failing subformula, breach or error."""
        if self.error is not None:
            return f"{self.mission}: {self.error}"
        w = self.worst
        head = (f"{self.mission} in {self.cell.label()}: {self.met}/{len(self.outcomes)} runs met the rule "
                f"({self.rule.text()})")
        if w is None:
            return head
        margin = "no margin" if w.margin is None else f"margin {w.margin:+.2f} m"
        return f"{head}; worst run seed {w.task.seed}: {margin}: {w.why()}"

    def details(self) -> str:
        """Every run's verdict and margin, one line each (JUnit's failure text)."""
        lines = []
        for o in self.outcomes:
            ok = "meets the rule" if self.rule.met(o.passed, o.margin) else "does not meet the rule"
            margin = "-" if o.margin is None else f"{o.margin:+.3f} m"
            retried = f", flown {o.attempts} times (a worker died)" if o.attempts > 1 else ""
            lines.append(f"seed {o.task.seed}: {'PASS' if o.passed else 'FAIL'} {margin}, {ok}{retried}: {o.why()}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """The case as the JSON report lists it."""
        w = self.worst
        return {"mission": self.mission, "cell": self.cell.to_dict(), "status": self.status.value,
                "met": self.met, "runs": len(self.outcomes), "pass_fraction": self.fraction,
                "worst_margin": None if w is None else w.margin,
                "message": None if self.status is Status.PASSED else self.message(),
                "flights": [o.to_dict() for o in self.outcomes]}


@dataclass(frozen=True)
class SuiteResult:
    """The whole suite's result: its missions as prepared, every case, the engine and the wall time."""
    suite: Suite
    prepared: tuple[Prepared, ...]
    cases: tuple[Case, ...]
    engine: dict
    wall_s: float

    @property
    def exit_code(self) -> int:
        """3 when a mission could not be planned, 4 when a case failed, else 0."""
        if any(c.status is Status.ERROR for c in self.cases):
            return EXIT_INFEASIBLE
        return EXIT_FAILED if any(c.status is Status.FAILED for c in self.cases) else EXIT_OK

    def count(self, status: Status) -> int:
        """How many cases have this status."""
        return sum(c.status is status for c in self.cases)

    @property
    def flights(self) -> int:
        """How many flights were flown."""
        return sum(len(c.outcomes) for c in self.cases)

    @property
    def retried(self) -> int:
        """How many flights were flown again because a worker died."""
        return sum(o.attempts > 1 for c in self.cases for o in c.outcomes)

    def to_dict(self) -> dict:
        """The one JSON object `skyspec regress --json` prints."""
        return {"suite": self.suite.name, "source": self.suite.source, "engine": self.engine,
                "exit_code": self.exit_code, "verdict": "PASS" if self.exit_code == EXIT_OK else "FAIL",
                "cases": len(self.cases), "passed": self.count(Status.PASSED), "failed": self.count(Status.FAILED),
                "errors": self.count(Status.ERROR), "flights": self.flights, "retried_flights": self.retried,
                "wall_s": round(self.wall_s, 2),
                "flights_per_min": round(self.flights / self.wall_s * 60, 1) if self.wall_s > 0 else None,
                "rule": self.suite.rule.to_dict(),
                "missions": [{**p.to_dict(), "cases": [c.to_dict() for c in self.cases if c.mission == p.name]}
                             for p in self.prepared]}


def cases(suite: Suite, prepared: list[Prepared], outcomes: list[Outcome]) -> tuple[Case, ...]:
    """The cases of the grid, mission by cell, each with its outcomes in seed order."""
    by = {}
    for o in outcomes:
        by.setdefault((o.task.mission, o.task.cell), []).append(o)
    out = []
    for mi, (entry, p) in enumerate(zip(suite.missions, prepared)):
        for ci, cell in enumerate(suite.cells):
            got = tuple(sorted(by.get((mi, ci), []), key=lambda o: o.task.seed))
            out.append(Case(entry.name, cell, entry.rule, got, p.error))
    return tuple(out)


def junit(result: SuiteResult, path: Path) -> None:
    """One <testcase> per mission x cell (classname: suite.mission, name: the cell); a failure's
    message names the worst run's failing subformula and margin, its text every run."""
    root = ET.Element("testsuites", name=result.suite.name, tests=str(len(result.cases)),
                      failures=str(result.count(Status.FAILED)), errors=str(result.count(Status.ERROR)),
                      time=f"{result.wall_s:.2f}")
    for p in result.prepared:
        mine = [c for c in result.cases if c.mission == p.name]
        ts = ET.SubElement(root, "testsuite", name=f"{result.suite.name}.{p.name}", tests=str(len(mine)),
                           failures=str(sum(c.status is Status.FAILED for c in mine)),
                           errors=str(sum(c.status is Status.ERROR for c in mine)),
                           time=f"{sum(o.wall_s for c in mine for o in c.outcomes):.2f}")
        props = ET.SubElement(ts, "properties")
        ET.SubElement(props, "property", name="stl", value=p.stl)
        if p.repaired_stl:
            ET.SubElement(props, "property", name="repaired_stl", value=p.repaired_stl)
        for c in mine:
            tc = ET.SubElement(ts, "testcase", classname=f"{result.suite.name}.{p.name}", name=c.cell.label(),
                               time=f"{sum(o.wall_s for o in c.outcomes):.2f}")
            if c.status is Status.FAILED:
                ET.SubElement(tc, "failure", message=c.message(), type="RuleNotMet").text = c.details()
            elif c.status is Status.ERROR:
                ET.SubElement(tc, "error", message=c.message(), type="NotFlown").text = c.error
            else:
                ET.SubElement(tc, "system-out").text = c.details()
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
