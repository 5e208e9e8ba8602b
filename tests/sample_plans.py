"""Plans made without a solver (constant-speed polylines) for the compile, verify and log tests."""
import numpy as np

from skyspec.missions.robustness import robustness
from skyspec.missions.spec import bind
from skyspec.missions.trajectory import Plan, Trajectory
from skyspec.missions.world import load_mission

from locations import EXAMPLES


def polyline(points, speed, horizon, dt=1.0, waits=None):
    """Constant-speed flight through ``points`` sampled every dt, hovering at the end;
    ``waits`` = {point index: seconds} hovers at a point."""
    waits = waits or {}
    t_knots, p_knots, t = [0.0], [points[0]], 0.0
    for i in range(1, len(points)):
        t += np.linalg.norm(np.subtract(points[i], points[i - 1])) / speed
        t_knots.append(t), p_knots.append(points[i])
        if i in waits:
            t += waits[i]
            t_knots.append(t), p_knots.append(points[i])
    ts = np.arange(0.0, horizon + 1e-9, dt)
    pk = np.asarray(p_knots, float)
    p = np.stack([np.interp(ts, t_knots, pk[:, j]) for j in range(3)], axis=1)
    return Trajectory(ts, p, np.gradient(p, dt, axis=0))


def as_plan(spec, traj) -> Plan:
    return Plan(traj, spec.dataset, 0.0, robustness(spec, traj), "feasible", 0.0, 0.0, 0, 0.0, 0, 0, "test")


def sar():
    m = load_mission(f"{EXAMPLES}/sar.mission.yaml")
    spec = bind(m.stl, m.world)
    z = m.world.planar_altitude
    route = [(5, 5, z), (40, 5, z), (88, 43, z), (62, 58, z), (53, 88, z), (13, 88, z)]
    return spec, as_plan(spec, polyline(route, 4.0, 60))
