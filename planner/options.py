"""Planner options: one frozen value, validated before anything is built."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from skyspec.missions.errors import InputError

ENCODINGS = ("standard", "compact")
OBJECTIVES = ("quadratic", "l1", "gamma")
LIMITS = ("polygon", "box")
DYNAMICS = ("exact", "euler")


@dataclass(frozen=True)
class PlanOptions:
    """How to build and solve problem (P1).

    encoding   'standard': a binary per predicate per step, both big-M directions (Raman et al.,
               the paper's eq. bigm_predicate) - the baseline. 'compact': only disjunctions get
               binaries, conjunctions and G pass their activation down (Kurtz & Lin), nested
               disjunctions are flattened into one choice.
    objective  'quadratic': -gamma + sum_k r|u_k|^2 + q_p|p_k|^2 + q_v|v_k|^2 (P1);
               'l1': the same with 1-norms; 'gamma': -gamma only.
    limits     'polygon': Euclidean speed/acceleration limits as inscribed polygons with
               `facets` sides (the real norm never exceeds the limit); 'box': per-axis limits.
    dynamics   'exact': p+ = p + v dt + u dt^2/2 (the paper); 'euler': p+ = p + v dt (stlpy's
               unit-step benchmark model).
    continuous True: safety holds between the samples too. Under a G window, each step k whose
               k+1 is in the window keeps a keep-out region (obstacle, no-fly) outside one of
               its faces at both ends of the segment and, with exact dynamics, at the middle
               control point p_k + v_k dt/2 of the step's quadratic Bezier curve, so neither the
               flown parabola nor the straight chord between the samples enters the region; a
               stay-in safety region holds that control point as well (a convex set with the
               three points holds the curve). A keep-out under a disjunction keeps the sampled
               meaning. False: the samples only (the paper's encoding).
    prune      reachability presolve: per-step position bounds from the vehicle envelope give
               tight per-step big-M values and drop disjuncts the vehicle cannot reach in time.
               Diagnosis should build with prune=False so an IIS shows dynamics rows.
    relax      {node_id: 'temporal' | 'predicate'} (ids of missions.stl.walk on spec.formula):
               repair relaxations, cost lambda_t per step of tau and lambda_p per metre of slack.
               'temporal' on F/U extends the upper bound by tau in [0, tau_max], on G it shortens
               the window by tau; 'predicate' adds one slack per atom (the atoms under a temporal
               node), Plan.extra['relaxation'] is keyed by those atom ids. Never on safety nodes.
    tau_min    {node_id: steps}: a temporal relaxation's least tau, a bound proven below it
               (diagnosis: every shorter deadline refuted); the solver then starts there.
    warm_start True: a visit-order tour (F-target conjunctions) or a solve on a 2*dt grid seeds
               SCIP's choices, and (P1) with an effort term is seeded by the -gamma solve first;
               'coarse' (the default): the tour / grid seed only; False: SCIP alone.
    fast_path  True: a deadline that the vehicle limits and the keep-outs make unreachable is
               proven infeasible before any model is built (planner.deadlines); False: SCIP alone.
    lazy_zones True: in a tour mission (planner.tour), a keep-out zone's rows are built only at
               the steps where the visit-order tour comes near it; a solution that breaks a left-out
               row adds the zones near it and the model is solved again (planner.lazy), so the plan
               is the full model's, with the gap SCIP certifies. False: every zone at every step.
    timed_tour True: the warm start of a tour mission with 5 or more targets is first the mission
               with each visit fixed at a step of an even-paced visit-order tour, planned with lazy
               zones (planner.warmstart); its plan is the full model's first solution. False: the
               stitched tour's choices only.
    time_limit seconds (None: no limit); at the limit the incumbent is returned with its gap. They are
               this process's CPU seconds (SCIP's timing/clocktype 1, unless scip_params says 2), so that
               a machine busy with other work gives the same answer, only later.
    mip_gap    relative gap at which a solution counts as optimal.
    """

    encoding: str = "compact"
    objective: str = "quadratic"
    r: float = 1e-3           # effort weight: robustness first, effort as the regulariser
    q_p: float = 0.0
    q_v: float = 0.0
    gamma_min: float = 0.0
    gamma_max: float | None = None
    limits: str = "polygon"
    facets: int = 16
    dynamics: str = "exact"
    continuous: bool = True
    prune: bool = True
    fast_path: bool = True
    lazy_zones: bool = False
    timed_tour: bool = True
    time_limit: float | None = 60.0
    mip_gap: float = 0.01
    seed: int = 0
    threads: int = 1
    horizon: int | None = None
    relax: dict = field(default_factory=dict)
    tau_min: dict = field(default_factory=dict)
    lambda_p: float = 10.0     # > 1 (and lambda_t > gamma's range) keeps repairs minimal: no slack or
    lambda_t: float = 10.0     # extra step pays for itself through a larger margin gamma
    tau_max: int = 10
    warm_start: bool | str = "coarse"   # faster to the (P1) optimum on the station's missions (docs/benchmarks.md)
    scip_params: dict = field(default_factory=dict)
    verbose: bool = False

    def validate(self) -> "PlanOptions":
        """The options themselves, or InputError naming the first invalid one."""
        def bad(name, value, expected):
            raise InputError(f"plan option {name} = {value!r} is not valid", where=f"options.{name}", expected=expected)

        for name, choices in (("encoding", ENCODINGS), ("objective", OBJECTIVES), ("limits", LIMITS),
                              ("dynamics", DYNAMICS)):
            if getattr(self, name) not in choices:
                bad(name, getattr(self, name), "one of " + ", ".join(choices))
        for name in ("r", "q_p", "q_v", "lambda_p", "lambda_t"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                bad(name, v, "a finite number >= 0")
        if not isinstance(self.gamma_min, (int, float)) or not math.isfinite(self.gamma_min) or self.gamma_min < 0:
            bad("gamma_min", self.gamma_min, "a finite number >= 0 (a negative margin would accept violations)")
        if self.gamma_max is not None and not (math.isfinite(self.gamma_max) and self.gamma_max >= self.gamma_min):
            bad("gamma_max", self.gamma_max, f"a finite number >= gamma_min = {self.gamma_min}")
        if not isinstance(self.facets, int) or self.facets < 4:
            bad("facets", self.facets, "an integer >= 4")
        if self.time_limit is not None and not (self.time_limit > 0):
            bad("time_limit", self.time_limit, "seconds > 0 or None")
        if not 0 <= self.mip_gap < 1:
            bad("mip_gap", self.mip_gap, "a relative gap in [0, 1)")
        if not isinstance(self.tau_max, int) or self.tau_max < 0:
            bad("tau_max", self.tau_max, "an integer >= 0")
        if self.horizon is not None and (not isinstance(self.horizon, int) or self.horizon < 1):
            bad("horizon", self.horizon, "an integer number of steps >= 1")
        for nid, mode in self.relax.items():
            if mode not in ("temporal", "predicate"):
                bad(f"relax[{nid!r}]", mode, "'temporal' or 'predicate'")
        for nid, t in self.tau_min.items():
            if self.relax.get(nid) != "temporal" or not isinstance(t, int) or not 0 <= t <= self.tau_max:
                bad(f"tau_min[{nid!r}]", t, "steps in [0, tau_max] of a node relaxed 'temporal'")
        if self.fast_path not in (True, False):
            bad("fast_path", self.fast_path, "True or False")
        for name in ("lazy_zones", "timed_tour"):
            if getattr(self, name) not in (True, False):
                bad(name, getattr(self, name), "True or False")
        if self.continuous not in (True, False):
            bad("continuous", self.continuous, "True or False")
        if self.warm_start not in (True, False, "coarse"):
            bad("warm_start", self.warm_start, "True, False or 'coarse'")
        if self.relax and self.encoding != "compact":
            bad("encoding", self.encoding, "'compact' when relaxations are requested")
        return self


def clock(o: "PlanOptions") -> float:
    """Now, on the clock the time limit counts (`PlanOptions.time_limit`): CPU seconds unless
    ``scip_params`` sets SCIP's wall clock."""
    return time.process_time() if cpu_clock(o) else time.perf_counter()


def cpu_clock(o: "PlanOptions") -> bool:
    """Whether the time limit counts CPU seconds (SCIP's timing/clocktype 1, the default)."""
    return o.scip_params.get("timing/clocktype", 1) == 1
