"""A speed or altitude limit the operator gave is part of the flight envelope: safety, never relaxed."""
import pytest

from skyspec.missions.errors import InputError
from skyspec.missions.spec import bind
from skyspec.missions.world import load_mission
from skyspec.planner import repair
from skyspec.planner.advisor import OverrideAdvisor
from skyspec.planner.diagnosis import events

from locations import EXAMPLES

SPEC = "G[0:30](vx <= 3) & F[0:25](x >= 85)"   # 80 m east at <= 3 m/s does not fit in 25 s


@pytest.fixture(scope="module")
def spec():
    return bind(SPEC, load_mission(EXAMPLES / "task3.mission.yaml").world)


def test_speed_limit_is_kept_and_the_deadline_moves(spec):
    r = repair(spec, instruction="Keep below 3 m/s and get east of x = 85 within 25 s.")
    assert r.status == "repaired"
    roles = {c.predicate: c.role for c in r.diagnosis.conflicts}
    assert roles["vx <= 3"] == "safety" and roles["x >= 85"] == "task"
    assert "G[0:30](vx <= 3)" in r.repaired.dataset and "F[0:25]" not in r.repaired.dataset
    assert r.check.satisfied


def test_operator_cannot_relax_the_speed_limit(spec):
    evs = list(events(spec).values())
    with pytest.raises(InputError, match="safety constraints are never relaxed"):
        OverrideAdvisor({"0.0.0": "predicate"}, safety=tuple(e for e in evs if e.role == "safety"),
                        task=tuple(e for e in evs if e.role == "task"))
