"""Each suite mission planned and compiled once by the station model (gcs.station), as `skyspec
fly` and the window plan it: translated when it is an instruction, planned inside the fence
margin, repaired when the suite allows it, re-planned time-robust when the PX4 model's deadline
margin is short, checked as PX4 checks an upload. The flights then only fly the compiled mission."""
from __future__ import annotations

from dataclasses import dataclass

from skyspec.missions.compile import Compiled
from skyspec.missions.spec import Spec, bind
from skyspec.missions.world import load_mission, load_world

from ..pipeline import translate
from .suite import MissionEntry, Repair


@dataclass(frozen=True)
class Prepared:
    """A suite mission planned once (repaired when allowed), compiled, ready to fly in every cell; or why not."""
    name: str
    stl: str                          # what was asked (the STL, or the instruction's translation)
    spec: Spec | None = None          # what is flown against (repaired when it was)
    compiled: Compiled | None = None
    repaired_stl: str | None = None
    error: str | None = None          # why there is nothing to fly (infeasible, unrepairable)
    plan_s: float = 0.0

    def to_dict(self) -> dict:
        """The mission as the JSON report lists it (STL, repair, predicted robustness, items)."""
        c = self.compiled
        return {"name": self.name, "stl": self.stl, "repaired_stl": self.repaired_stl, "error": self.error,
                "predicted_robustness": None if c is None else float(c.robustness),
                "mission_items": None if c is None else len(c.mission.items), "plan_s": round(self.plan_s, 2)}


def prepare(entry: MissionEntry, time_limit: float = 120.0) -> Prepared:
    """Raises InputError (located) for a bad mission, world or STL; an infeasible mission is
    a Prepared with an error, so that the rest of the suite still flies."""
    import time

    from ..station import Station
    t0 = time.perf_counter()
    mission = load_mission(entry.mission) if entry.mission else None
    world = mission.world if mission else load_world(entry.world)
    text, source = entry.stl, f"{entry.stl_where}: stl"
    if text is None and entry.instruction is None and mission is not None:
        text, source = mission.stl, f"{mission.source}:stl"
    instruction = entry.instruction or (mission.instruction if mission else None)
    if text is None:
        if instruction is None:
            from skyspec.missions.errors import InputError
            raise InputError(f"mission {entry.name!r} has no STL and no instruction", where=entry.where,
                             expected="stl: TEXT or instruction: TEXT")
        text = translate(instruction, world)["stl"]
        source = f"{entry.where}: translation of the instruction"
    spec = bind(text, world, source=source)            # a bad STL is located in the suite file
    station = Station(world, time_limit=time_limit, inline=True, instruction=instruction)
    try:
        station.set_stl(spec.dataset)
        if station.plan(infeasible="stop") is None:
            why = station.infeasible
            if entry.repair is Repair.NEVER:
                hint = ("skyspec regress --time-limit raises the limit" if why.status == "timeout"
                        else "the suite does not repair it (repair: auto would)")
                return Prepared(entry.name, spec.dataset, error=f"infeasible ({why.status}): {why.reason}; {hint}",
                                plan_s=time.perf_counter() - t0)
            rep = station.propose_repair()
            if rep.status != "repaired":
                msg = rep.message or "no repair keeps every safety constraint"
                return Prepared(entry.name, spec.dataset, error=f"infeasible and not repaired: {msg}",
                                plan_s=time.perf_counter() - t0)
            station.apply_repair()        # the suite widens a repair without asking, as `fly --repair auto` does
        repaired_stl = station.stl_text if station.repaired_from is not None else None
        return Prepared(entry.name, spec.dataset, station.spec, station.compiled, repaired_stl,
                        plan_s=time.perf_counter() - t0)
    finally:
        station.close()
