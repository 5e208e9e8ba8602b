"""Statuses are closed sets (Literal types the type checker reads): a value outside its set is
refused when the result is made, not discovered by whoever reads it later."""
import dataclasses

import numpy as np
import pytest

from skyspec.missions.trajectory import Infeasible, Plan, Trajectory
from skyspec.planner.diagnosis import geometric_diagnosis
from skyspec.planner.repair_cases import unrepairable_cases


def plan_with(status: str) -> Plan:
    t = np.arange(3.0)
    traj = Trajectory(t, np.zeros((3, 3)), np.zeros((3, 3)))
    return Plan(traj, "F[0:2](A)", 0.0, 0.0, status, 0.0, None, 0, None, 0, 0, "compact")  # type: ignore[arg-type]


@pytest.mark.parametrize("status", ["optimal", "feasible", "timeout"])
def test_a_plan_takes_its_statuses(status):
    assert plan_with(status).status == status


@pytest.mark.parametrize("status", ["infeasible", "Optimal", "done", ""])
def test_a_plan_refuses_any_other_status(status):
    with pytest.raises(ValueError, match="expected one of optimal, feasible, timeout"):
        plan_with(status)


def test_no_plan_statuses_include_what_verify_passes_on_from_a_repair():
    # gcs.cli.verify wraps an unrepairable repair's status in an Infeasible
    assert Infeasible("F[0:2](A)", "unrepairable", 0.0, "no repair").status == "unrepairable"
    with pytest.raises(ValueError, match="no-plan status 'optimal'"):
        Infeasible("F[0:2](A)", "optimal", 0.0, "?")  # type: ignore[arg-type]


def test_the_geometric_diagnosis_is_a_documented_method():
    d = geometric_diagnosis(unrepairable_cases()[0].spec)
    assert d is not None and d.method == "geometry"
    with pytest.raises(ValueError, match="expected one of geometry, deadline, iis, filter"):
        dataclasses.replace(d, method="guess")

