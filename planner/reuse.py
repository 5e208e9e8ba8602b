"""One SCIP model for the deletion filter's trials on one spec (issue 21).

The filter (planner.diagnosis.deletion_filter) asks, trial after trial, whether the spec without
some of its top-level conjuncts is feasible. Instead of a build per trial, the spec is built once
with each conjunct under its own activation (``encoding.build(switches=True)``); a trial frees
SCIP's transformed problem and fixes the activations of the dropped conjuncts at 0, which leaves
their rows satisfied by every reachable state: the model of the spec without them. A trial that
drops the vehicle limits changes the reachable sets (big-M values, pruned disjuncts), so it is
not asked here (``fits``); nor are relaxed, standard-encoding or lazy-zone options.

Off by default (diagnosis.REUSE_MODEL): with the filter's trials run without SCIP's presolve, the
builds it saves are won back by the larger model each trial solves (docs/benchmarks.md, issue 21).
"""
from __future__ import annotations

import dataclasses

from skyspec.missions.spec import Spec
from skyspec.missions.trajectory import Infeasible, Plan

from .deadlines import prove_unreachable
from .encoding import Built, build
from .options import PlanOptions, clock
from .solve import solve


class SwitchedModel:
    """Feasibility questions about ``spec`` with some top-level conjuncts dropped, on one model.
    ``options`` are feasibility options (diagnosis._feasibility_options); ``fixed``: groups a trial
    cannot drop on this model (the vehicle limits); the model is built at the first question."""

    def __init__(self, spec: Spec, options: PlanOptions, fixed: frozenset[str] = frozenset()):
        self.spec, self.options, self.fixed = spec, options, fixed
        self.built: Built | None = None
        self.builds = 0
        self.solves = 0

    def fits(self, drop: set[str]) -> bool:
        """Whether the trial dropping ``drop`` can be asked of the switched model."""
        o = self.options
        return (o.encoding == "compact" and not o.relax and not o.lazy_zones
                and not (drop & self.fixed))

    def feasible(self, trial: Spec, drop: set[str], time_limit: float | None) -> bool | None:
        """The answer of diagnosis.is_feasible for ``trial`` (the spec without ``drop``): True,
        False (proven infeasible) or None (no answer within ``time_limit``)."""
        o = dataclasses.replace(self.options, time_limit=time_limit).validate()
        t0 = clock(o)
        if o.fast_path and prove_unreachable(trial, o) is not None:   # as planner.plan does first
            return False
        if self.built is None:
            self.built = build(self.spec.world, self.spec, o, switches=True)
            self.builds += 1
        else:
            self.built.model.freeTransform()
        built = self.built
        m = built.model
        for nid, on in built.switches.items():
            value = 0.0 if nid in drop else 1.0
            m.chgVarLb(on, value)
            m.chgVarUb(on, value)
        built.spec, built.options = trial, o   # solve() checks the plan against the trial's spec
        self.solves += 1
        res = solve(built, clock(o) - t0)
        if isinstance(res, Plan):
            return True
        return False if isinstance(res, Infeasible) and res.status == "infeasible" else None
