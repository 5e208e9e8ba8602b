"""The planning benchmark instances of shared/benchmarks/planning.md, built in code.

Each instance is (name, World, STL text, PlanOptions overrides). Part A is the paper's UAV
setting (exact double integrator, Euclidean limits); part B is stlpy's scenarios with its
unit-step double integrator and per-axis limits.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skyspec.missions.geodesy import GeoPoint
from skyspec.missions.regions import Prism, Region
from skyspec.missions.world import PROFILES, State, VehicleProfile, World, load_mission, load_world

EXAMPLES = Path(__file__).resolve().parent.parent / "missions" / "examples"
ORIGIN = GeoPoint(22.5886, 113.9706, 30.0)
NFZ = [(20, 35, 10, 40), (45, 60, 30, 55), (70, 85, 5, 25), (25, 45, 60, 80), (65, 80, 65, 90)]


@dataclass(frozen=True)
class Instance:
    name: str
    world: World
    stl: str
    options: dict = field(default_factory=dict)
    group: str = "A"


def box(name: str, kind: str, b, z=(0.0, 50.0)) -> Region:
    """A box region [b0, b1] x [b2, b3] x z."""
    return Region(name, kind, Prism.box(b[0], b[1], b[2], b[3], *z))


def uav_world(name: str, regions, start=(5.0, 5.0)) -> World:
    """Part A: 100 m x 100 m at a fixed 10 m altitude, dt 1 s, m300_sim (5 m/s, 1 m/s^2)."""
    return World(name, ORIGIN, (0.0, 0.0, 0.0), (100.0, 100.0, 50.0), 1.0, State((start[0], start[1], 10.0)),
                 PROFILES["m300_sim"], tuple(regions), planar_altitude=10.0, source=f"<{name}>")


def avoid(names, T: int) -> str:
    """STL that avoids each named region up to step T."""
    return "&".join(f"G[0:{T}](~{n})" for n in names)


def sar3(T: int = 60) -> Instance:
    """Part A: visit the three targets of sar3 by step T, avoiding its five no-fly zones."""
    w = load_world(EXAMPLES / "sar3.world.yaml")
    stl = "&".join(f"F[0:{T}](T{i})" for i in (1, 2, 3)) + "&" + avoid([f"NFZ{i}" for i in range(1, 6)], T)
    return Instance(f"sar3_T{T}" if T != 60 else "sar3", w, stl)


def nfz(count: int = 5) -> list[Region]:
    """The first ``count`` no-fly zones of Part A."""
    return [box(f"NFZ{i + 1}", "no_fly", b) for i, b in enumerate(NFZ[:count])]


def reach_avoid_disj() -> Instance:
    """Part A: reach goal A or goal B by step 40 around the five no-fly zones."""
    w = uav_world("reach_avoid_disj", nfz() + [box("A", "goal", (88, 96, 88, 96)), box("B", "goal", (88, 96, 45, 53))])
    return Instance("reach_avoid_disj", w, "F[0:40](A|B)&" + avoid([f"NFZ{i}" for i in range(1, 6)], 40))


def until_auth() -> Instance:
    """Part A: stay out of R until authorized at Auth, and reach the goal."""
    regs = nfz(3) + [box("R", "restricted", (60, 100, 60, 100)), box("Auth", "authorization", (5, 11, 50, 56)),
                     box("Goal", "goal", (88, 96, 88, 96))]
    w = uav_world("until_auth", regs)
    return Instance("until_auth", w, "((~R)U[0:50](Auth))&F[0:50](Goal)&" + avoid(["NFZ1", "NFZ2", "NFZ3"], 50))


def deadline(d: int) -> Instance:
    """Part A: reach x >= 90 from x = 0 by step d (infeasible below 21 at 5 m/s, 1 m/s^2)."""
    w = uav_world(f"deadline_{d}", [], start=(0.0, 50.0))
    return Instance(f"deadline_{d}", w, f"F[0:{d}](x >= 90)")


def random_family(targets: int, zones: int, seed: int = 0) -> Instance:
    """Random non-overlapping 6 m targets and 10-15 m no-fly zones (fixed seed); horizon grows with
    the number of targets so that every instance is feasible."""
    rng = np.random.default_rng(seed)
    placed: list[tuple] = [(0, 12, 0, 12)]   # keep the start corner free

    def free(b, gap=4.0):
        return all(b[1] + gap <= q[0] or q[1] + gap <= b[0] or b[3] + gap <= q[2] or q[3] + gap <= b[2] for q in placed)

    def draw(size_lo, size_hi):
        while True:
            sx, sy = rng.uniform(size_lo, size_hi, 2)
            x, y = rng.uniform(0, 100 - sx), rng.uniform(0, 100 - sy)
            b = (round(x, 1), round(x + sx, 1), round(y, 1), round(y + sy, 1))
            if free(b):
                placed.append(b)
                return b

    zs = [box(f"NFZ{i + 1}", "no_fly", draw(10, 15)) for i in range(zones)]
    ts = [box(f"T{i + 1}", "target", draw(6, 6)) for i in range(targets)]
    T = 30 + 8 * targets
    stl = "&".join(f"F[0:{T}]({t.name})" for t in ts) + "&" + avoid([z.name for z in zs], T)
    return Instance(f"random_{targets}t_{zones}z", uav_world(f"random_{targets}t_{zones}z", zs + ts), stl)


def example_missions() -> list[Instance]:
    """The example missions (task1-3, sar) as instances."""
    out = []
    for name in ("task1", "task2", "task3", "sar"):
        m = load_mission(EXAMPLES / f"{name}.mission.yaml")
        if m.stl is None:
            raise ValueError(f"example {name} has no STL")
        out.append(Instance(name, m.world, m.stl, group="examples"))
    return out


# --------------------------------------------------------------------------- part B (stlpy)

STLPY = {"dynamics": "euler", "limits": "box"}


def stlpy_world(name: str, regions, start, size=(10.0, 10.0), v_max: float = 1.0) -> World:
    """Part B: stlpy's 10 m x 10 m planar workspace for a slow vehicle."""
    veh = VehicleProfile(f"stlpy_v{v_max:g}", v_max=v_max, a_max=0.5, v_up_max=1.0, v_down_max=1.0, a_z_max=0.5)
    return World(name, ORIGIN, (0.0, 0.0, 0.0), (size[0], size[1], 1.0), 1.0, State((start[0], start[1], 0.0)),
                 veh, tuple(regions), planar_altitude=0.0, source=f"<{name}>")


def reach_avoid_b() -> Instance:
    """Part B: stlpy's reach-avoid scenario."""
    w = stlpy_world("ReachAvoid", [box("goal", "goal", (7, 8, 8, 9), (0, 1)),
                                   box("obs", "obstacle", (3, 5, 4, 6), (0, 1))], (1, 2))
    return Instance("ReachAvoid", w, "F[0:10](goal)&G[0:10](~obs)", STLPY, "B")


def either_or() -> Instance:
    """Part B: stlpy's either-or scenario (hold T1 or T2 for tau steps, then the goal)."""
    regs = [box("T1", "target", (1, 2, 6, 7), (0, 1)), box("T2", "target", (7, 8, 4.5, 5.5), (0, 1)),
            box("goal", "goal", (7, 8, 8, 9), (0, 1)), box("obs", "obstacle", (3, 5, 4, 6), (0, 1))]
    T, tau = 20, 5
    stl = f"F[0:{T - tau}]((G[0:{tau}](T1))|(G[0:{tau}](T2)))&F[0:{T}](goal)&G[0:{T}](~obs)"
    return Instance("EitherOr", stlpy_world("EitherOr", regs, (2, 2)), stl, STLPY, "B")


def narrow_passage() -> Instance:
    """Part B: stlpy's narrow passage (either goal through four obstacles)."""
    obs = [(2, 5, 4, 6), (5.5, 9, 3.8, 5.7), (4.6, 8, 0.5, 3.5), (2.2, 4.4, 6.4, 11)]
    regs = [box(f"O{i + 1}", "obstacle", b, (0, 1)) for i, b in enumerate(obs)]
    regs += [box("G1", "goal", (7, 8, 8, 9), (0, 1)), box("G2", "goal", (9.5, 10.5, 1.5, 2.5), (0, 1))]
    T = 25
    stl = f"(F[0:{T}](G1)|F[0:{T}](G2))&" + avoid([r.name for r in regs[:4]], T)
    return Instance("NarrowPassage", stlpy_world("NarrowPassage", regs, (3, 3.6), size=(12, 12)), stl, STLPY, "B")


def random_multitarget(seed: int = 0) -> Instance:
    """stlpy's geometry: numpy's legacy generator seeded, obstacles then targets, corners
    uniform in [0, 9]."""
    rs = np.random.RandomState(seed)
    obs = []
    for _ in range(1):
        x, y = rs.uniform(0, 9), rs.uniform(0, 9)
        obs.append((x, x + 2, y, y + 2))
    groups = []
    for _ in range(5):
        g = []
        for _ in range(2):
            x, y = rs.uniform(0, 9), rs.uniform(0, 9)
            g.append((x, x + 1, y, y + 1))
        groups.append(g)
    regs = [box(f"O{i + 1}", "obstacle", b, (0, 1)) for i, b in enumerate(obs)]
    parts = []
    for i, g in enumerate(groups):
        names = [f"T{i + 1}{chr(97 + j)}" for j in range(len(g))]
        regs += [box(n, "target", b, (0, 1)) for n, b in zip(names, g)]
        parts.append("F[0:25](" + "|".join(names) + ")")
    stl = "&".join(parts) + "&" + avoid([r.name for r in regs[:1]], 25)
    return Instance("RandomMultitarget", stlpy_world("RandomMultitarget", regs, (5, 2)), stl, STLPY, "B")


def door_puzzle() -> Instance:
    """Two key/door pairs in a 15 x 10 room divided by walls (our layout after stlpy's
    DoorPuzzle: a door may be crossed only after its key), |v| <= 2."""
    walls = [(0, 8.5, 9.3, 10), (0, 8.5, 5, 5.7), (8.5, 9.5, 0, 10), (10.5, 15, 5, 5.7), (2, 4, 1, 3)]
    regs = [box(f"W{i + 1}", "obstacle", b, (0, 1)) for i, b in enumerate(walls)]
    regs += [box("door1", "restricted", (8.5, 9.5, 5.7, 9.3), (0, 1)), box("key1", "target", (1, 2, 4, 5), (0, 1)),
             box("door2", "restricted", (8.5, 9.5, 0, 5), (0, 1)), box("key2", "target", (12, 13, 1, 2), (0, 1)),
             box("goal", "goal", (13, 14, 7, 8), (0, 1))]
    T = 25
    stl = (f"((~door1)U[0:{T}](key1))&((~door2)U[0:{T}](key2))&F[0:{T}](goal)&"
           + avoid([f"W{i + 1}" for i in range(len(walls))], T))
    w = stlpy_world("DoorPuzzle", regs, (6, 1), size=(15, 10), v_max=2.0)
    return Instance("DoorPuzzle", w, stl, STLPY, "B")


def stepping_stones(seed: int = 1) -> Instance:
    """15 random 1 x 1 stones (numpy's legacy generator, corners uniform in [0, 9]); the last
    one is the goal; the vehicle must always stand on a stone."""
    rs = np.random.RandomState(seed)
    stones = []
    for _ in range(15):
        x, y = rs.uniform(0, 9), rs.uniform(0, 9)
        stones.append((x, x + 1, y, y + 1))
    regs = [box(f"S{i + 1}", "waypoint", b, (0, 1)) for i, b in enumerate(stones)]
    T = 15
    stl = f"G[0:{T}](" + "|".join(r.name for r in regs) + f")&F[0:{T}]({regs[-1].name})"
    return Instance("SteppingStones", stlpy_world("SteppingStones", regs, (2, 1.3)), stl, STLPY, "B")


def part_a() -> list[Instance]:
    """The Part A instances (UAV missions)."""
    return [sar3(), reach_avoid_disj(), until_auth(), deadline(20), deadline(21)]


def part_b() -> list[Instance]:
    """The Part B instances (stlpy's scenarios)."""
    return [reach_avoid_b(), either_or(), narrow_passage(), random_multitarget(), door_puzzle(), stepping_stones()]


def scaling() -> list[Instance]:
    """The scaling instances: longer sar3 horizons and random target/no-fly families."""
    return [sar3(90), sar3(120)] + [random_family(n, z) for z in (5, 10) for n in (5, 10, 20)]
