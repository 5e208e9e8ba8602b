"""STL + world -> MILP (SCIP) -> plan.

``plan(world, spec, options)`` solves problem (P1) of the paper; ``build`` gives the SCIP model
with traceability records without solving (for diagnosis). ``diagnose`` and ``repair`` live in
planner.diagnosis / planner.repair and are loaded on first use.
"""
from __future__ import annotations

from .encoding import Built, TraceRecord, build
from .options import PlanOptions
from .solve import PlanCheckError, plan

__all__ = ["plan", "build", "Built", "TraceRecord", "PlanOptions", "PlanCheckError", "diagnose", "repair"]


def __getattr__(name: str):
    # The diagnosis/repair modules are optional at import time of the planner itself.
    if name == "diagnose":
        from .diagnosis import diagnose
        return diagnose
    if name == "repair":
        from .repair import repair
        return repair
    raise AttributeError(name)
