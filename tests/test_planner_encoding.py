"""planner.build: traceability records for every row; repair relaxations (temporal, predicate)."""
import pytest

from skyspec.missions import stl
from skyspec.missions.errors import InputError
from skyspec.missions.trajectory import Infeasible, Plan
from skyspec.missions.world import load_mission
from skyspec.planner import PlanOptions, TraceRecord, build, instances as I, plan

from locations import EXAMPLES

STL_KINDS = {"bigm_upper", "bigm_lower", "segment", "and", "or", "until", "until_hold", "root", "unreachable",
             "tau_order", "tau_gate"}
VEHICLE_KINDS = {"dynamics", "speed_limit", "accel_limit", "workspace", "init", "effort"}


def task3():
    return load_mission(EXAMPLES / "task3.mission.yaml")


@pytest.mark.parametrize("encoding,prune", [("compact", True), ("compact", False), ("standard", False)])
def test_every_row_has_a_trace_record(encoding, prune):
    inst = I.until_auth()
    b = build(inst.world, inst.stl, PlanOptions(encoding=encoding, prune=prune))
    names = {c.name for c in b.model.getConss()}
    assert names == set(b.records)
    ids = {nid for nid, _ in stl.walk(b.spec.formula)}
    kinds = set()
    for name, rec in b.records.items():
        assert isinstance(rec, TraceRecord)
        kinds.add(rec.kind)
        if rec.kind in VEHICLE_KINDS:
            assert rec.node_id is None and rec.role == "vehicle"
        else:
            assert rec.kind in STL_KINDS and rec.node_id in ids, (name, rec)
            assert rec.role in ("safety", "task")
            assert rec.step is not None and 0 <= rec.step <= b.steps
    assert {"dynamics", "speed_limit", "accel_limit", "workspace", "init", "bigm_upper", "or", "until"} <= kinds
    assert "segment" in kinds          # continuous-time safety rows carry their G's keep-out atom too
    # role 'safety' exactly when a no-fly zone lies under the row's node
    f = b.spec.formula
    for rec in b.records.values():
        if rec.role in ("safety", "task"):
            under = stl.atoms(stl.node_at(f, rec.node_id))
            assert (rec.role == "safety") == any(a.startswith("NFZ") for a in under), rec
    if encoding == "standard":
        assert "bigm_lower" in kinds and "root" in kinds


def test_iis_of_a_missed_deadline_names_the_vehicle_and_the_deadline():
    """The diagnosis room calls SCIP's IIS on the unpruned model: it must contain rows that map
    back to the F node and to the vehicle model (limits are named rows, not bounds)."""
    w = I.uav_world("short", [], start=(0.0, 50.0))
    b = build(w, "F[0:5](x >= 30)", PlanOptions(prune=False, objective="gamma"))
    iis = b.model.generateIIS()
    names = [c.name for c in iis.getSubscip().getConss()]
    recs = [b.records[n] for n in names if n in b.records]
    assert {r.kind for r in recs} & {"speed_limit", "accel_limit"}
    assert any(r.node_id is not None and r.node_id.startswith("0") for r in recs)


def test_temporal_repair_of_task3_gives_the_least_feasible_bound():
    m = task3()
    r = plan(m.world, m.stl, PlanOptions(relax={"0.1": "temporal"}, objective="gamma"))
    assert isinstance(r, Plan), r
    rel = r.extra["relaxation"]["0.1"]
    tau, b = rel["tau"], rel["bound"]
    assert tau > 0 and b == 20 + tau
    ok = plan(m.world, f"G_[0,40] !R_o & F_[0,{b}] R_g", PlanOptions(objective="gamma"))
    short = plan(m.world, f"G_[0,40] !R_o & F_[0,{b - 1}] R_g", PlanOptions(objective="gamma"))
    assert isinstance(ok, Plan) and ok.robustness >= 0
    assert isinstance(short, Infeasible) and short.status == "infeasible"


def test_shortening_a_g_window():
    """G_[0,30] stay-in-home with F_[0,30] goal far away: the window shrinks to leave time."""
    w = I.uav_world("home", [I.box("home", "home", (0, 20, 0, 20)), I.box("goal", "goal", (70, 80, 70, 80))])
    text = "G[0:30](home)&F[0:40](goal)"
    assert isinstance(plan(w, text, PlanOptions(objective="gamma")), Infeasible)
    r = plan(w, text, PlanOptions(relax={"0.0": "temporal"}, tau_max=30, objective="gamma"))
    assert isinstance(r, Plan)
    rel = r.extra["relaxation"]["0.0"]
    assert rel["tau"] > 0 and rel["bound"] == 30 - rel["tau"]
    assert isinstance(plan(w, f"G[0:{rel['bound']}](home)&F[0:40](goal)", PlanOptions(objective="gamma")), Plan)


def test_predicate_repair_grows_the_goal_by_its_slack():
    m = task3()
    r = plan(m.world, m.stl, PlanOptions(relax={"0.1": "predicate"}, objective="gamma"))
    assert isinstance(r, Plan)
    rel = r.extra["relaxation"]
    assert set(rel) == {"0.1.0"} and rel["0.1.0"]["slack"] > 0
    # the trajectory misses the original goal but reaches it grown by the slack
    goal = m.world.region("R_g").shape
    depth = goal.depth(r.trajectory.p[:21], 2).max()
    assert depth < 0 and depth + rel["0.1.0"]["slack"] >= -1e-4


@pytest.mark.parametrize("relax", [{"0.0": "temporal"}, {"0.0": "predicate"}, {"0.0.0.0": "predicate"},
                                   {"0": "temporal"}])
def test_safety_is_never_relaxed(relax):
    m = task3()
    with pytest.raises(InputError) as e:
        plan(m.world, m.stl, PlanOptions(relax=relax))
    assert e.value.exit_code == 2


@pytest.mark.parametrize("relax", [{"0.7": "temporal"}, {"0.1.0": "temporal"}, {"0.1": "stretch"}])
def test_bad_relaxations_are_refused(relax):
    m = task3()
    with pytest.raises(InputError):
        plan(m.world, m.stl, PlanOptions(relax=relax))
