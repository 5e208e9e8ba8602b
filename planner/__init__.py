"""STL + world -> MILP (SCIP) -> plan.

``plan(world, spec, options)`` solves problem (P1) of the paper; ``build`` gives the SCIP model
with traceability records without solving (for diagnosis). ``diagnose`` and ``repair`` live in
planner.diagnosis / planner.repair.
"""
from __future__ import annotations

from .encoding import Built, TraceRecord, build
from .options import PlanOptions
from .solve import PlanCheckError, plan

__all__ = ["plan", "build", "Built", "TraceRecord", "PlanOptions", "PlanCheckError", "diagnose", "repair"]


# Imported last and eagerly: the functions shadow their submodules' names on the package, so
# ``planner.repair(...)`` stays the function however often planner.repair is imported.
from .diagnosis import diagnose
from .repair import repair
