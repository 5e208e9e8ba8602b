"""skyspec repair --world FILE (--spec TEXT | --mission FILE) [--instruction TEXT]
                 [--advisor rules|model|NODE=MODE,...] [--json]

Diagnoses an infeasible mission and repairs it without touching a safety constraint. Exit
codes: 0 feasible or repaired, 2 bad input, 3 unrepairable."""
from __future__ import annotations

import inspect

from skyspec.missions import stl
from skyspec.missions.errors import InputError

from . import emit, spec_inputs
from .numbers import TIME_LIMIT


def register(sub) -> None:
    """Add `skyspec repair`: the mission or world and STL, the instruction and the advisor that reads it."""
    p = sub.add_parser("repair", help="diagnose an infeasible mission and repair it (safety is never relaxed)")
    p.add_argument("--world", help="world file (or a mission file's world); overrides the mission's world")
    p.add_argument("--spec", help="STL specification (paper or dataset notation); overrides the mission's")
    p.add_argument("--mission", help="mission file: world, instruction and STL")
    p.add_argument("--instruction", help="the operator's instruction (read by the advisor)")
    p.add_argument("--advisor", default="rules",
                   help="rules (default), model (the translator's language model, rules as fallback), or the "
                        "operator's choice per event: NODE=temporal|predicate[,...] (NODE: node id or region name)")
    p.add_argument("--diagnosis", choices=("auto", "iis", "filter"), default="auto",
                   help="auto races SCIP's IIS against the STL deletion filter (default)")
    p.add_argument("--time-limit", type=TIME_LIMIT, default=60.0, help="seconds per solve")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run)


def make_advisor(value: str, spec=None, generate=None):
    """rules | model | NODE=MODE,... (the operator's choice on top of the rules)."""
    from skyspec.planner.advisor import ModelAdvisor, OverrideAdvisor, RuleAdvisor, parse_overrides
    from skyspec.planner.diagnosis import events
    v = (value or "rules").strip()
    if v == "rules":
        return RuleAdvisor()
    if v == "model":
        return ModelAdvisor(generate or translator_generate())
    evs = list(events(spec).values()) if spec is not None else []
    return OverrideAdvisor(parse_overrides(v), RuleAdvisor(), safety=tuple(e for e in evs if e.role == "safety"),
                           task=tuple(e for e in evs if e.role == "task") if spec is not None else None)


def translator_generate():
    """The translator room's text generator; if it is not there, a generator that says so
    (the model advisor then falls back to the rules and records why)."""
    try:
        from skyspec import translator
        gen = getattr(translator, "chat", None) or getattr(translator, "generate", None)
    except ImportError as e:
        gen, why = None, str(e)
    else:
        why = "translator exposes no chat/generate"
    if callable(gen):
        try:   # room for one JSON object per event (the translator's default is 64 tokens)
            takes_budget = "max_new_tokens" in inspect.signature(gen).parameters
        except (TypeError, ValueError):
            takes_budget = False
        return (lambda prompt: gen(prompt, max_new_tokens=256)) if takes_budget else gen

    def unavailable(prompt: str) -> str:
        raise RuntimeError(f"language model unavailable: {why}")
    return unavailable


def run(args) -> int:
    """Diagnose the infeasible STL and repair it (never a safety constraint); exit 3 when no repair plans."""
    from skyspec.planner.options import PlanOptions
    from skyspec.planner.repair import repair
    mission, world, spec = spec_inputs(args, "repair")
    instruction = args.instruction or (mission.instruction if mission else None)
    advisor = make_advisor(args.advisor, spec)
    if args.time_limit <= 0:
        raise InputError(f"time limit {args.time_limit}", where="--time-limit", expected="seconds > 0")
    res = repair(spec, instruction=instruction, advisor=advisor, method=args.diagnosis,
                 options=PlanOptions(time_limit=args.time_limit), time_limit=args.time_limit)
    emit(args, res.to_dict(), _text(res))
    return res.exit_code


def _text(res) -> str:
    lines = [f"status: {res.status}", f"original: {res.original.dataset}"]
    d = res.diagnosis
    if d:
        lines.append(f"diagnosis ({d.method}, {d.seconds:.3f} s; {', '.join(f'{k}: {v}' for k, v in d.timings.items())}):")
        for c in d.conflicts:
            mu, sigma, op, role = c.tuple
            lines.append(f"  {c.node_id:10s} mu={mu}  sigma={list(sigma) if sigma else '-'}  O={op or '-'}  R={role}")
        lines.append("  " + d.explanation)
    for ch in res.choices:
        lines.append(f"choice {ch.node_id}: {ch.mode} on {', '.join(ch.targets)} [{ch.source}] {ch.reason}")
    if res.repaired is not None and res.status == "repaired":
        lines.append(f"repaired: {res.repaired.dataset}")
        for c in res.changes:
            lines.append(f"  change {c.node_id}: {c.text}")
        for m in res.minimality:
            state = {False: "infeasible: minimal", True: "FEASIBLE", None: "not needed"}[m.probe_feasible]
            if m.bound is not None:
                tighter = m.bound - 1 if m.bound > stl.node_at(res.original.formula, m.node_id).b else m.bound + 1
                how = {"relaxed optimum": " (proven by the relaxed solve's optimum)",
                       "deadline proof": " (proven by the deadline's reach argument)",
                       "deadline proof and probes": " (proven by the diagnosis' solves)"}.get(m.answered_by, "")
                lines.append(f"  minimality {m.node_id}: bound {m.bound} steps; {tighter} is {state}{how}")
            else:
                lines.append(f"  minimality {m.node_id}: slack {m.value:g}; {m.probe:g} is {state}")
    if res.plan is not None and res.check is not None:
        lines.append(f"plan: {res.plan.status}, robustness vs repaired spec {res.check.robustness:.4f} "
                     f"({'satisfied' if res.check.satisfied else 'VIOLATED'})")
    lines.append(res.message)
    return "\n".join(lines)
