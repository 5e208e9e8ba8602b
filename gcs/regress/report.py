"""The suite's report for a reviewer: margins.png (every run's margin, per mission and cell,
against the rule's minimum), pass_fraction.png (mission x disturbance, the fraction of runs that
met the rule) and report.md that shows both and lists what failed."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import Status, SuiteResult

_OK, _BAD, _ERR = "#2ca02c", "#d62728", "#7f7f7f"


def write(result: SuiteResult, out: Path) -> Path:
    """Write the report folder (margins.png, pass_fraction.png, report.md); the markdown's path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    missions = [p.name for p in result.prepared]
    cells, shared = result.suite.short_labels()
    _margins(plt, result, missions, cells, shared, out / "margins.png")
    _fractions(plt, result, missions, cells, shared, out / "pass_fraction.png")
    path = out / "report.md"
    path.write_text(_markdown(result))
    return path


def _margins(plt, result: SuiteResult, missions: list[str], cells: list[str], shared: str, path: Path) -> None:
    """One panel per mission: the margin of every run, grouped by cell (a box over the seeds),
    the rule's minimum dashed; runs that did not meet the rule in red."""
    n = len(missions)
    fig, axes = plt.subplots(n, 1, figsize=(max(6.0, 1.2 * len(cells) + 3), 2.4 * n + 0.6), squeeze=False)
    for ax, name in zip(axes[:, 0], missions):
        mine = [c for c in result.cases if c.mission == name]
        ax.set_title(name + (f": not flown ({mine[0].error})" if mine and mine[0].error else ""), fontsize=9,
                     loc="left")
        data = [[o.margin for o in c.outcomes if o.margin is not None] for c in mine]
        if any(data):
            ax.boxplot([d if d else [np.nan] for d in data], positions=range(len(mine)), widths=0.5,
                       showfliers=False)
        for i, c in enumerate(mine):
            xs = i + np.linspace(-0.15, 0.15, max(len(c.outcomes), 1))
            for x, o in zip(xs, c.outcomes):
                if o.margin is None:
                    ax.plot(x, 0, "x", color=_BAD, ms=7)
                else:
                    ax.plot(x, o.margin, "o", ms=4, color=_OK if c.rule.met(o.passed, o.margin) else _BAD)
        if mine:
            ax.axhline(mine[0].rule.min_margin, color="k", ls="--", lw=0.8)
        ax.set_xticks(range(len(mine)))
        ax.set_xticklabels(cells, fontsize=7, rotation=15, ha="right")
        ax.set_ylabel("margin (m)", fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"{result.suite.name}: STL robustness of every flight" + (f" (every cell: {shared})" if shared else "")
                 + "\ndashed: the rule's minimum; red: rule not met; x: nothing to judge", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _fractions(plt, result: SuiteResult, missions: list[str], cells: list[str], shared: str, path: Path) -> None:
    grid = np.full((len(missions), len(cells)), np.nan)
    status = {}
    index = {cell: j for j, cell in enumerate(result.suite.cells)}
    for c in result.cases:
        i, j = missions.index(c.mission), index[c.cell]
        status[i, j] = c.status
        if c.status is not Status.ERROR:
            grid[i, j] = c.fraction
    fig, ax = plt.subplots(figsize=(max(5.0, 1.3 * len(cells) + 2.5), 0.55 * len(missions) + 1.8))
    ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    for (i, j), s in status.items():
        text = "not flown" if s is Status.ERROR else f"{grid[i, j]:.0%}" + (" FAIL" if s is Status.FAILED else "")
        ax.text(j, i, text, ha="center", va="center", fontsize=8, color="k" if s is not Status.ERROR else _ERR)
    ax.set_xticks(range(len(cells)))
    ax.set_xticklabels(cells, fontsize=7, rotation=15, ha="right")
    ax.set_yticks(range(len(missions)))
    ax.set_yticklabels(missions, fontsize=8)
    ax.set_title(f"{result.suite.name}: fraction of runs that met the rule, per disturbance"
                 + (f"\n(every cell: {shared})" if shared else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _markdown(result: SuiteResult) -> str:
    d = result.to_dict()
    e = result.engine
    where = f"{e.get('workers')} local workers" if e["kind"] == "local" else f"Ray at {e.get('address')}"
    lines = [f"# Regression suite {result.suite.name}: {d['verdict']}", "",
             f"{d['flights']} flights ({len(result.prepared)} missions x {len(result.suite.cells)} cells x "
             f"{len(result.suite.seeds)} seeds) on {where} in {d['wall_s']:.0f} s; {d['passed']} of {d['cases']} "
             f"cases passed, {d['failed']} failed, {d['errors']} not flown"
             + (f"; {d['retried_flights']} flights were flown again after their worker died" if d['retried_flights']
                else "") + ".", "",
             "![pass fraction per disturbance](pass_fraction.png)", "", "![margins](margins.png)", ""]
    bad = [c for c in result.cases if c.status is not Status.PASSED]
    if bad:
        lines += ["## Not passed", ""] + [f"- {c.message()}" for c in bad] + [""]
    lines += ["## Missions", "", "| mission | STL flown | predicted robustness m | worst flown margin m |", "|---|---|---|---|"]
    for p in result.prepared:
        margins = [o.margin for c in result.cases if c.mission == p.name for o in c.outcomes if o.margin is not None]
        pred = "-" if p.compiled is None else f"{p.compiled.robustness:+.2f}"
        worst = f"{min(margins):+.2f}" if margins else "-"
        flown = (p.repaired_stl or p.stl).replace("|", "\\|")          # a table cell: | escaped
        lines.append(f"| {p.name}{' (repaired)' if p.repaired_stl else ''} | `{flown}` | {pred} | {worst} |")
    return "\n".join(lines) + "\n"
