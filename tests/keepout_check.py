"""Every plan the test suite makes, checked between its samples (issue 18's property test).

conftest wraps ``skyspec.planner.plan`` (and every module's binding of it) so that each Plan
solved with continuous-time safety (``PlanOptions.continuous``, the default) is resampled at
FACTOR points per step by this module's own integration, independent of the planner and of
Trajectory.between: the chord between the samples (what a waypoint vehicle flies) and, with exact
dynamics, the double integrator's parabola. No point of a segment that a top-level
``G[a:b](~R)`` covers (steps a..b) may enter R.
"""
from __future__ import annotations

import functools
import sys

import numpy as np

FACTOR = 100
TOLERANCE_M = 1e-3     # the solver's feasibility tolerance on a face, with room to spare


def resampled(traj, k0: int, k1: int, parabola: bool) -> np.ndarray:
    """Points of the flight over steps k0..k1, FACTOR per step."""
    s = np.arange(FACTOR) / FACTOR
    pts = [traj.p[k1][None]]
    for k in range(k0, k1):
        if parabola:
            tau = s[:, None] * (traj.t[k + 1] - traj.t[k])
            pts.append(traj.p[k] + traj.v[k] * tau + 0.5 * traj.u[k] * tau * tau)
        else:
            pts.append(traj.p[k] + (traj.p[k + 1] - traj.p[k]) * s[:, None])
    return np.concatenate(pts)


def keep_outs(formula) -> list[tuple[str, int, int]]:
    """(region, a, b) of each top-level conjunct G[a:b](~R) (or G over a conjunction of them)."""
    from skyspec.missions import stl
    out, parts = [], list(formula.children) if isinstance(formula, stl.And) else [formula]
    for f in parts:
        if not isinstance(f, stl.Always):
            continue
        inner = list(f.child.children) if isinstance(f.child, stl.And) else [f.child]
        out += [(c.child.name, f.a, f.b) for c in inner if isinstance(c, stl.Not) and isinstance(c.child, stl.Atom)]
    return out


def intrusions(world, plan, exact: bool) -> list[str]:
    """What enters a keep-out region between the samples: 'region steps a..b: depth (m)'."""
    from skyspec.missions import stl
    traj, out = plan.trajectory, []
    last = len(traj.t) - 1
    for name, a, b in keep_outs(stl.parse(plan.spec_text)):
        region = world.region(name) if hasattr(world, "region") else next(r for r in world.regions if r.name == name)
        k1 = min(b, last)
        if k1 <= a:
            continue
        for parabola in ((False, True) if exact and traj.u is not None else (False,)):
            depth = float(region.shape.depth(resampled(traj, a, k1, parabola), world.dims).max())
            if depth > TOLERANCE_M:
                out.append(f"{name} steps {a}..{k1} ({'parabola' if parabola else 'chord'}): {depth:.4f} m inside")
    return out


class KeepOutEntered(AssertionError):
    pass


def checking(plan_fn):
    """``plan_fn`` that also fails when a continuous-time plan enters a keep-out between samples."""
    from skyspec.missions.trajectory import Plan
    from skyspec.planner import PlanOptions

    @functools.wraps(plan_fn)
    def plan(world, spec, options=None, *args, **kwargs):
        r = plan_fn(world, spec, options, *args, **kwargs)
        o = options or PlanOptions()
        if isinstance(r, Plan) and o.continuous:
            bad = intrusions(world, r, o.dynamics == "exact")
            if bad:
                raise KeepOutEntered(f"plan for {r.spec_text} enters between samples: " + "; ".join(bad))
        return r
    plan.checks_keep_outs = True
    return plan


def install() -> None:
    """Wrap planner.plan wherever a loaded skyspec module bound it (repair, the station, ...)."""
    from skyspec.planner import solve
    original = solve.plan
    if getattr(original, "checks_keep_outs", False):
        return
    wrapped = checking(original)
    for name, mod in list(sys.modules.items()):
        if name.startswith("skyspec") and getattr(mod, "plan", None) is original:
            mod.plan = wrapped
