"""PNG of planned vs flown: the world's regions by kind, the plan, the mission's waypoints and
the flown trajectories (top view), and the distance between flown and planned over time."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from skyspec.missions.trajectory import Trajectory
from skyspec.missions.world import World


def planned_vs_flown(path: str | Path, world: World, planned: Trajectory, flown: list[Trajectory],
                     waypoints: np.ndarray | None = None, title: str = "") -> Path:
    """Write the PNG of plan against flights (top view, and distance to the plan over time); its path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyspec.planner.plot import draw_world

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.5), gridspec_kw={"width_ratios": [1.3, 1]})
    draw_world(ax, world)
    ax.plot(planned.p[:, 0], planned.p[:, 1], "-", color="k", lw=1.8, label="planned")
    for k in range(0, len(planned), max(1, len(planned) // 12)):
        ax.annotate(f"{planned.t[k]:.0f}s", planned.p[k, :2], fontsize=6, color="k",
                    xytext=(3, 3), textcoords="offset points")
    if waypoints is not None and len(waypoints):
        ax.plot(waypoints[:, 0], waypoints[:, 1], "s", color="#17becf", ms=5, label="mission waypoints")
    for i, f in enumerate(flown):
        ax.plot(f.p[:, 0], f.p[:, 1], "-", lw=1.0, alpha=0.8 if len(flown) == 1 else 0.4,
                color="#1f77b4", label="flown (SITL)" if i == 0 else None)
        err = np.linalg.norm(f.p - planned.sample(f.t).p, axis=1)
        ax2.plot(f.t, err, color="#1f77b4", alpha=0.8 if len(flown) == 1 else 0.4)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(title or world.name, fontsize=10)
    ax2.set_xlabel("plan time (s)")
    ax2.set_ylabel("|flown - planned| (m)")
    ax2.set_title("tracking error", fontsize=10)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def result_png(path: str | Path, res) -> Path:
    """The PNG for a ``gcs.pipeline.Result`` (what `skyspec fly --png` and the demo write)."""
    from skyspec.missions import mission_items as mi
    from skyspec.missions.compile import item_local
    m = res.compiled.mission
    wps = np.array([item_local(res.spec.world, m.home, it) for it in m.items
                    if it.command == mi.Cmd.NAV_WAYPOINT]).reshape(-1, 3)
    v = res.verification
    return planned_vs_flown(path, res.spec.world, res.plan.trajectory, [r.flown for r in v.runs if r.flown is not None],
                            wps if v.mode == "mission" else None,
                            title=f"{res.spec.world.name} ({v.mode}): {v.verdict}, margin {v.worst.robustness:+.2f} m")
