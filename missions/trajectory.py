"""Trajectory and plan values shared by planner, sitl and gcs (SI units, local ENU)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import numpy as np

PlanStatus = Literal["optimal", "feasible", "timeout"]            # timeout: the time ran out, an incumbent exists
# infeasible: proven (solver or deadline bound); timeout: no incumbent; unrepairable: a repair found none
NoPlanStatus = Literal["infeasible", "timeout", "unrepairable"]


def check_status(value: str, statuses: Any, what: str) -> None:
    """Raise ValueError unless ``value`` is one of the Literal ``statuses``."""
    allowed = get_args(statuses)
    if value not in allowed:
        raise ValueError(f"{what} status {value!r}: expected one of {', '.join(allowed)}")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled states: t (N,), p (N, 3), v (N, 3); u (N-1, 3) acceleration inputs or None."""

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    u: np.ndarray | None = None

    def __post_init__(self):
        n = len(self.t)
        if self.p.shape != (n, 3) or self.v.shape != (n, 3):
            raise ValueError(f"trajectory arrays disagree: t {self.t.shape}, p {self.p.shape}, v {self.v.shape}")
        if self.u is not None and self.u.shape != (max(n - 1, 0), 3):
            raise ValueError(f"u must be (N-1, 3), got {self.u.shape}")

    def __len__(self) -> int:
        return len(self.t)

    def sample(self, times: np.ndarray) -> "Trajectory":
        """Linear interpolation of p and v at ``times`` (clamped to the recorded span)."""
        times = np.asarray(times, dtype=float)
        p = np.stack([np.interp(times, self.t, self.p[:, i]) for i in range(3)], axis=1)
        v = np.stack([np.interp(times, self.t, self.v[:, i]) for i in range(3)], axis=1)
        return Trajectory(times, p, v)

    def between(self, factor: int, exact: bool = True) -> "Trajectory":
        """The flight between the samples at ``factor`` points per step: with ``exact`` and
        known inputs the double integrator's parabola (input u_k held over the step), else the
        straight chord between consecutive samples."""
        n = len(self.t)
        if n < 2:
            return self
        s = np.arange(factor) / factor
        dt = np.diff(self.t)[:, None]                       # (n-1, 1)
        tau = s[None, :] * dt                               # (n-1, f) seconds into each step
        if exact and self.u is not None:
            p = (self.p[:-1, None] + self.v[:-1, None] * tau[..., None]
                 + 0.5 * self.u[:, None] * tau[..., None] ** 2)
            v = self.v[:-1, None] + self.u[:, None] * tau[..., None]
        else:
            w = s[None, :, None]
            p = self.p[:-1, None] * (1 - w) + self.p[1:, None] * w
            v = self.v[:-1, None] * (1 - w) + self.v[1:, None] * w
        t = (self.t[:-1, None] + tau).ravel()
        return Trajectory(np.r_[t, self.t[-1]], np.r_[p.reshape(-1, 3), self.p[-1:]],
                          np.r_[v.reshape(-1, 3), self.v[-1:]])

    def to_dict(self) -> dict:
        """The samples as lists (JSON)."""
        d = {"t": self.t.tolist(), "p": self.p.tolist(), "v": self.v.tolist()}
        if self.u is not None:
            d["u"] = self.u.tolist()
        return d


@dataclass(frozen=True, eq=False)
class Plan:
    """A solved plan. ``robustness`` is computed by missions.robustness, never by the solver."""

    trajectory: Trajectory
    spec_text: str                 # the STL planned for, dataset notation
    gamma: float                   # the solver's margin
    robustness: float              # independent check on the trajectory
    status: PlanStatus
    solve_time_s: float
    first_feasible_s: float | None
    nodes: int
    gap: float | None                  # None when SCIP reports no finite gap
    binaries: int
    rows: int
    encoding: str
    objective: float | None = None
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_status(self.status, PlanStatus, "plan")

    def to_dict(self) -> dict:
        """The plan as plain JSON values (trajectory included)."""
        return {
            "status": self.status, "stl": self.spec_text, "gamma": self.gamma, "robustness": self.robustness,
            "solve_time_s": self.solve_time_s, "first_feasible_s": self.first_feasible_s, "nodes": self.nodes,
            "gap": self.gap, "binaries": self.binaries, "rows": self.rows, "encoding": self.encoding,
            "objective": self.objective, "trajectory": self.trajectory.to_dict(), **self.extra,
        }


@dataclass(frozen=True, eq=False)
class Infeasible:
    """No plan: ``status`` is "infeasible" (proven by the solver, or by the planner's deadline bound
    before any solve: ``proof``), "timeout" (no incumbent) or "unrepairable" (a repair found none)."""

    spec_text: str
    status: NoPlanStatus
    solve_time_s: float
    reason: str
    diagnosis: object | None = None    # planner.diagnose fills it; see planner/diagnosis.py
    proof: object | None = None        # planner.deadlines.DeadlineProof when no solve was needed

    def __post_init__(self) -> None:
        check_status(self.status, NoPlanStatus, "no-plan")

    def to_dict(self) -> dict:
        """The outcome as plain JSON values (with its proof or diagnosis when it has one)."""
        d = {"status": self.status, "stl": self.spec_text, "solve_time_s": self.solve_time_s, "reason": self.reason}
        if self.proof is not None and hasattr(self.proof, "to_dict"):
            d["proof"] = self.proof.to_dict()
        if self.diagnosis is not None and hasattr(self.diagnosis, "to_dict"):
            d["diagnosis"] = self.diagnosis.to_dict()
        return d
