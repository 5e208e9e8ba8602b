"""Operator input checks, done before anything is built (bad input: exit code 2)."""
from __future__ import annotations

import math

import numpy as np

from missions import stl
from missions.errors import HorizonError, InputError
from missions.spec import Spec, bind
from missions.world import World

from .options import PlanOptions

MAX_STEPS = 5000          # longer horizons are refused as unbounded


def as_spec(world: World, spec, o: PlanOptions) -> Spec:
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
    for r in world.of_kind("obstacle", "no_fly"):
        if float(r.shape.depth(p0, d)) > 1e-9:
            raise InputError(f"start {p0[:d].tolist()} is inside {r.kind} region {r.name!r}",
                             where="world.start.position", expected="a start outside every obstacle and no-fly zone")
