"""PNG of a plan: workspace, regions coloured by kind, trajectory with time labels, and
speed / acceleration against the vehicle limits."""
from __future__ import annotations

import numpy as np

from skyspec.missions.trajectory import Plan
from skyspec.missions.world import World

COLOURS = {"obstacle": "#c0392b", "no_fly": "#e74c3c", "geofence": "#8e44ad", "target": "#27ae60", "goal": "#2ecc71",
           "search": "#16a085", "authorization": "#2980b9", "corridor": "#f39c12", "home": "#7f8c8d"}


def draw_world(ax, world: World) -> None:
    """Top view of the workspace with its regions coloured by kind and named."""
    from matplotlib.patches import Polygon

    for r in world.regions:
        c = COLOURS.get(r.kind, "#95a5a6")
        ax.add_patch(Polygon(np.asarray(r.shape.vertices), closed=True, fc=c, ec=c, alpha=0.35))
        cx, cy = np.mean(np.asarray(r.shape.vertices), axis=0)
        ax.text(cx, cy, r.name, ha="center", va="center", fontsize=8)
    ax.set_xlim(world.lo[0], world.hi[0])
    ax.set_ylim(world.lo[1], world.hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("east x [m]")
    ax.set_ylabel("north y [m]")


def save_png(world: World, plan: Plan, path: str, title: str | None = None) -> None:
    """Save a PNG of the plan: the path over the world's regions, speed and acceleration over time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = plan.trajectory
    fig = plt.figure(figsize=(11, 6))
    ax = fig.add_axes((0.05, 0.08, 0.5, 0.84))
    draw_world(ax, world)
    ax.plot(tr.p[:, 0], tr.p[:, 1], "-o", ms=2.5, lw=1.2, color="#2c3e50")
    every = max(1, len(tr.t) // 12)
    for k in range(0, len(tr.t), every):
        ax.annotate(f"{tr.t[k]:g}s", (tr.p[k, 0], tr.p[k, 1]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_title(title or f"{world.name}: {plan.status}, gamma {plan.gamma:.2f} m, robustness {plan.robustness:.2f} m",
                 fontsize=9)
    veh = world.vehicle
    sp = fig.add_axes((0.62, 0.56, 0.35, 0.36))
    sp.plot(tr.t, np.linalg.norm(tr.v[:, :2], axis=1), label="|v| horizontal")
    sp.axhline(veh.v_max, color="r", ls="--", lw=1, label="v_max")
    sp.set_ylabel("m/s")
    sp.legend(fontsize=7)
    ac = fig.add_axes((0.62, 0.1, 0.35, 0.36))
    if tr.u is not None:
        ac.step(tr.t[:-1], np.linalg.norm(tr.u[:, :2], axis=1), where="post", label="|a| horizontal")
    ac.axhline(veh.a_max, color="r", ls="--", lw=1, label="a_max")
    ac.set_xlabel("t [s]")
    ac.set_ylabel("m/s^2")
    ac.legend(fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)
