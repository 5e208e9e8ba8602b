"""Operator input checks, done before anything is built (bad input: exit code 2)."""
from __future__ import annotations

import math

import numpy as np

from skyspec.missions import stl
from skyspec.missions.errors import HorizonError, InputError
from skyspec.missions.spec import Spec, bind
from skyspec.missions.world import World

from .options import PlanOptions

MAX_STEPS = 5000          # longer horizons are refused as unbounded
MAX_ROWS = 2_000_000      # estimated solver rows; a bigger model does not fit a station's memory budget
BUILD_ROWS_PER_S = 10_000  # rows PySCIPOpt adds per second, measured on the 2-core CI machine (9-14k)
MIN_REFUSED_ROWS = 50_000  # a model that builds in seconds is never refused for its size


def as_spec(world: World, spec, o: PlanOptions) -> Spec:
    """``spec`` (a Spec, STL text or formula) bound to ``world`` at the options' horizon."""
    if isinstance(spec, Spec):
        if spec.world != world:
            raise InputError("the specification is bound to another world", where="spec",
                             expected=f"a Spec bound to world {world.name!r}")
        if o.horizon is not None and o.horizon > spec.horizon:
            spec = Spec(spec.formula, spec.world, spec.text, o.horizon)
        return spec
    if not isinstance(spec, (str, *_FORMULA_TYPES)):
        raise InputError(f"specification of type {type(spec).__name__}", where="spec",
                         expected="STL text, a missions.stl formula or a missions.spec.Spec")
    if not isinstance(spec, str):
        _check_bounds(spec)
    return bind(spec, world, horizon=o.horizon)


_FORMULA_TYPES = (stl.TrueF, stl.Atom, stl.Linear, stl.Not, stl.And, stl.Or, stl.Always, stl.Eventually, stl.Until)


def _check_bounds(f: stl.Formula) -> None:
    for nid, node in stl.walk(f):
        if isinstance(node, stl.Temporal):
            ok = all(isinstance(x, int) and not isinstance(x, bool) for x in (node.a, node.b))
            if not ok or not 0 <= node.a <= node.b or node.b > MAX_STEPS:
                raise HorizonError(f"node {nid} has the unbounded or invalid interval [{node.a}, {node.b}]",
                                   where=f"stl node {nid}", expected=f"integer steps 0 <= a <= b <= {MAX_STEPS}")


def validate_input(world: World, spec: Spec, o: PlanOptions) -> None:
    """Everything that would make the model meaningless, reported before any solve (exit 2)."""
    _check_bounds(spec.formula)
    need = stl.horizon(spec.formula)
    if need > spec.horizon:
        raise HorizonError(f"the formula needs {need} steps but the horizon is {spec.horizon}", where="spec",
                           expected=f"bounds within [0, {spec.horizon}]")
    if spec.horizon + o.tau_max > MAX_STEPS:
        raise HorizonError(f"horizon {spec.horizon} steps is longer than {MAX_STEPS}", where="spec")
    veh = world.vehicle
    for name in ("v_max", "a_max", "v_up_max", "v_down_max", "a_z_max"):
        val = getattr(veh, name)
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise InputError(f"vehicle {veh.name!r} has {name} = {val!r}", where=f"vehicle.{name}",
                             expected="a positive finite limit")
    if not world.dt > 0:
        raise InputError(f"dt = {world.dt}", where="world.dt", expected="a positive step in seconds")
    d = world.dims
    p0, v0 = np.asarray(world.start.p, float), np.asarray(world.start.v, float)
    if np.any(p0[:d] < np.asarray(world.lo[:d])) or np.any(p0[:d] > np.asarray(world.hi[:d])):
        raise InputError(f"start {p0.tolist()} is outside the workspace {list(world.lo)}..{list(world.hi)}",
                         where="world.start.position", expected="a start inside the workspace")
    if np.linalg.norm(v0[:2]) > veh.v_max + 1e-9:
        raise InputError(f"start speed {np.linalg.norm(v0[:2]):.3f} m/s exceeds v_max = {veh.v_max}",
                         where="world.start.velocity", expected=f"a horizontal speed <= {veh.v_max} m/s")
    check_size(world, spec, o)
    for r in world.of_kind("obstacle", "no_fly"):
        if float(r.shape.depth(p0, d)) > 1e-9:
            raise InputError(f"start {p0[:d].tolist()} is inside {r.kind} region {r.name!r}",
                             where="world.start.position", expected="a start outside every obstacle and no-fly zone")


def estimate_rows(world: World, spec: Spec, o: PlanOptions) -> int:
    """About how many rows the model of ``spec`` gets: each predicate's half-spaces (plus its
    choice row) at every step it is evaluated, a row per temporal operator and step, and the
    vehicle model's rows per step. Counted from the formula alone, before anything is built."""
    steps = spec.horizon + o.tau_max
    d = world.dims
    faces: dict[str, int] = {}

    # a keep-out under G holds on each whole segment (the continuous-time rows): each face's
    # alternative is the segment's two ends, and its control point with exact dynamics
    per_face = (3 if o.dynamics == "exact" else 2) if getattr(o, "continuous", False) else 1

    def rows(node: stl.Formula, lo: int, hi: int, kept_out: bool = False) -> int:
        times = min(hi, steps) - min(lo, steps) + 1
        if isinstance(node, stl.Atom):
            if node.name not in faces:
                faces[node.name] = len(world.region(node.name).shape.halfspaces(d)[1])
            return times * (faces[node.name] * (per_face if kept_out else 1) + 1)
        if isinstance(node, stl.Linear):
            return times
        if isinstance(node, stl.Not):
            return rows(node.child, lo, hi, kept_out)
        if isinstance(node, (stl.Always, stl.Eventually, stl.Until)):
            under_g = isinstance(node, stl.Always)
            return times + sum(rows(c, lo + node.a, hi + node.b, under_g) for c in stl.children(node))
        return sum(rows(c, lo, hi) for c in stl.children(node))

    vehicle = (steps + 1) * (2 * d + 2 * (o.facets + 2))
    return rows(spec.formula, 0, 0) + vehicle


def check_size(world: World, spec: Spec, o: PlanOptions) -> None:
    """Refuse, before building, a model too large to build within the time limit or to hold."""
    est = estimate_rows(world, spec, o)
    if est > MAX_ROWS:
        raise InputError(f"the formula needs about {est} solver rows, more than {MAX_ROWS}", where="spec",
                         expected="fewer conjuncts or shorter windows")
    if o.time_limit is not None and est > MIN_REFUSED_ROWS and est / BUILD_ROWS_PER_S > o.time_limit:
        raise InputError(f"the formula needs about {est} solver rows: building them alone takes about "
                         f"{est / BUILD_ROWS_PER_S:.0f} s, longer than the time limit of {o.time_limit:g} s",
                         where="spec", expected="fewer conjuncts or shorter windows, or a longer --time-limit")
