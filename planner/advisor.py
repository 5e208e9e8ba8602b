"""Repair advisors: for each infeasible task event, choose temporal or predicate relaxation.

An advisor sees what the paper gives the language model (Sec. V-D): the instruction, the
unrepaired STL and the conflict tuples (mu, sigma, O, R). It never sees solver variables and
never proposes magnitudes; the optimisation decides how much. Safety events are not offered.

Backends behind one face, ``choose(request) -> list[Choice]``:
  * RuleAdvisor    reads instruction cues and region kinds, and says why (the default);
  * ModelAdvisor   asks any ``generate(prompt) -> text`` callable (the gcs wires the
                   translator's model) and falls back to the rules on an unusable answer;
  * OverrideAdvisor  the operator's per-node choice on top of another advisor.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Callable, Protocol

from skyspec.missions.errors import InputError

from .diagnosis import Conflict

MODES = ("temporal", "predicate")


@dataclass(frozen=True)
class Choice:
    """One repair dimension for one atomic event.

    ``targets``: the nodes the relaxation acts on (PlanOptions.relax keys): the temporal
    operators for 'temporal', the atom itself for 'predicate'."""

    node_id: str
    mode: str
    targets: tuple[str, ...]
    reason: str
    source: str          # "rules" | "model" | "operator" | "rules (model answer unusable)"

    def to_dict(self) -> dict:
        """The choice as plain JSON values."""
        return {"node_id": self.node_id, "mode": self.mode, "targets": list(self.targets),
                "reason": self.reason, "source": self.source}


@dataclass(frozen=True)
class AdviceRequest:
    instruction: str | None
    stl: str                          # the unrepaired specification, dataset notation
    conflicts: tuple[Conflict, ...]   # task events only (safety is never offered)


class Advisor(Protocol):
    name: str

    def choose(self, request: AdviceRequest) -> list[Choice]:
        """One choice (temporal or predicate relaxation) per infeasible task event of the request."""
        ...


def temporal_targets(c: Conflict, keep_holds: bool) -> tuple[str, ...]:
    """Which enclosing operators a temporal repair moves: the deadlines (F, U) first; a hold
    (G) is shortened only when it is the sole temporal operator and holds are not firm."""
    deadlines = tuple(nid for nid, op in c.enclosing if op in ("F", "U"))
    if deadlines:
        return deadlines[:1]
    holds = tuple(nid for nid, op in c.enclosing if op == "G")
    return () if keep_holds or not holds else holds[:1]


# --------------------------------------------------------------------------- rules

_DEADLINE = re.compile(r"\b(within|in|by|before|under|after|for)\s+(\d+(?:\.\d+)?)\s*"
                       r"(s|sec|secs|seconds?|min|mins|minutes?)\b", re.I)
_FIRM_TIME = re.compile(r"\b(no later than|at the latest|strict(ly)?|sharp|hard deadline|firm deadline|"
                        r"not a second later|without fail|exactly)\b", re.I)
_SOFT_TIME = re.compile(r"\b(as soon as possible|asap|as quickly as possible|when(ever)? possible|if possible|"
                        r"roughly|approximately|about \d|around \d|eventually|at some point)\b", re.I)
_MUST = re.compile(r"\b(must|has to|have to|required to|need to|needs to|shall)\b", re.I)
_FIRM_HOLD = re.compile(r"\b(at least|no less than|a minimum of|minimum|a full|the whole|the entire)\b", re.I)
_HOLD = re.compile(r"\b(stay|stays|hold|holds|remain|remains|loiter|loiters|hover|hovers)\b", re.I)
_PLACES = {"goal", "target", "home", "landing", "waypoint", "authorization"}  # reached, not resized


def clause_about(instruction: str | None, names: tuple[str, ...]) -> str | None:
    """The clause of the instruction that mentions the event (its region name or an alias):
    cues are read there, so 'must always avoid R_o and reach R_g within 20 s' gives the
    goal the clause 'reach R_g within 20 s'."""
    if not instruction:
        return None
    clauses = re.split(r"[.;,]\s+|\s+(?:and|then|but|while|after that)\s+", instruction)
    for cl in clauses:
        for n in names:
            # short names ('A', 'T') only in their own case: 'a' is an article
            flags = re.I if len(n) > 2 else 0
            if n and re.search(r"(?<![\w])" + re.escape(n) + r"(?![\w])", cl, flags):
                return cl.strip()
    return None


class RuleAdvisor:
    """Deterministic choice from the instruction's cues and the region's kind, with reasons."""

    name = "rules"

    def choose(self, request: AdviceRequest) -> list[Choice]:
        """The rules' choice for each infeasible task event."""
        return [self.choose_one(request.instruction, c) for c in request.conflicts]

    def choose_one(self, instruction: str | None, c: Conflict) -> Choice:
        """The rules' choice for one event, read from the clause of the instruction that names it."""
        clause = clause_about(instruction, c.names)
        said = f" ('{clause}')" if clause else ""
        text = clause or ""
        deadline = _DEADLINE.search(text)
        hold_cue = _FIRM_HOLD.search(text)
        firm_hold = bool(hold_cue)
        holds = firm_hold or bool(_HOLD.search(text))

        def temporal(why: str, keep_holds: bool = holds) -> Choice | None:
            targets = temporal_targets(c, keep_holds=keep_holds)
            if not targets:
                return None
            return Choice(c.node_id, "temporal", targets, why, "rules")

        def predicate(why: str) -> Choice:
            return Choice(c.node_id, "predicate", (c.node_id,), why, "rules")

        firm = _FIRM_TIME.search(text) or (_MUST.search(text) if deadline else None)
        if firm:
            cue = firm.group(0)
            bound = ", " + deadline.group(0) if deadline else ""
            return predicate(f"the instruction makes the time bound firm ('{cue}'{bound})"
                             f"{said}; the time is kept and the boundary of {c.predicate} is relaxed")
        if hold_cue and not temporal_targets(c, keep_holds=True):
            return predicate(f"the hold is a minimum ('{hold_cue.group(0)}'){said}; "
                             f"its duration is kept and the boundary of {c.predicate} is relaxed")
        soft = _SOFT_TIME.search(text)
        if soft:
            ch = temporal(f"the instruction treats the timing as soft ('{soft.group(0)}'){said}; "
                          f"{c.predicate} is kept as it is and the time bound moves", keep_holds=firm_hold)
            if ch:
                return ch
        keep = "; the hold duration is kept" if holds else ""
        what = (f"a {c.kind} region, a place to be reached" if c.kind in _PLACES else
                "a threshold to be reached" if c.kind == "linear" else f"a {c.kind} area to be reached")
        if any(op in ("F", "U") for _, op in c.enclosing):
            ch = temporal(f"{c.predicate} is {what} by a deadline{said}: its geometry is kept and the time bound "
                          f"{c.operator or ''} is relaxed{keep}")
            if ch:
                return ch
        return predicate(f"{c.predicate} must hold throughout {c.operator or 'the mission'} and no time bound is "
                         f"soft{said}; its boundary is relaxed and the timing kept")


# --------------------------------------------------------------------------- language model

def model_prompt(request: AdviceRequest) -> str:
    """What the model sees: the paper's structured input, and the answer format asked for."""
    lines = ["You repair an infeasible UAV mission written in Signal Temporal Logic.",
             "For each infeasible atomic event choose exactly one repair dimension:",
             "  temporal  - keep the region or threshold, move the time bound;",
             "  predicate - keep the time bound, relax the region boundary or threshold.",
             "Safety constraints (obstacles, no-fly zones, geofence, vehicle limits) are never relaxed "
             "and are not listed.",
             f"Instruction: {request.instruction or '(none given)'}",
             f"STL: {request.stl}",
             "Events (mu, sigma, O, R):"]
    for i, c in enumerate(request.conflicts, 1):
        mu, sigma, op, role = c.tuple
        steps = f"[{sigma[0]},{sigma[1]}]" if sigma else "-"
        lines.append(f"  E{i}: mu={mu}; sigma={steps}; O={op}; R={role}")
    lines.append('Answer with one JSON object only, e.g. {"E1": {"mode": "temporal", "reason": "..."}}.')
    return "\n".join(lines)


def parse_model_answer(text: str, n: int) -> dict[int, tuple[str, str]] | None:
    """{event index: (mode, reason)} from a JSON object (possibly inside prose or a code
    block) or from 'E1: temporal' lines; None when nothing usable is found."""
    if not isinstance(text, str):
        return None
    out: dict[int, tuple[str, str]] = {}
    for m in re.finditer(r"\{.*\}", text, re.S):
        try:
            obj = json.loads(m.group(0))
        except ValueError:
            continue
        if isinstance(obj, dict):
            for k, v in obj.items():
                km = re.fullmatch(r"E?(\d+)", str(k).strip(), re.I)
                mode, reason = (v.get("mode"), v.get("reason", "")) if isinstance(v, dict) else (v, "")
                if km and isinstance(mode, str) and mode.strip().lower() in MODES:
                    out[int(km.group(1))] = (mode.strip().lower(), str(reason or ""))
            break
    if not out:
        for m in re.finditer(r"\bE(\d+)\s*[:=-]\s*(temporal|predicate)\b[ \t]*[-:,]?[ \t]*([^\n]*)", text, re.I):
            out[int(m.group(1))] = (m.group(2).lower(), m.group(3).strip())
    out = {i: v for i, v in out.items() if 1 <= i <= n}
    return out or None


class ModelAdvisor:
    """A language model's choice through any ``generate(prompt) -> text`` callable."""

    name = "model"

    def __init__(self, generate: Callable[[str], str], fallback: RuleAdvisor | None = None):
        self.generate = generate
        self.fallback = fallback or RuleAdvisor()

    def choose(self, request: AdviceRequest) -> list[Choice]:
        """The model's choices, each checked; the rules decide any event the answer leaves unusable."""
        try:
            answer = self.generate(model_prompt(request))
            why_not = "no event could be read from the answer"
        except Exception as e:  # a failing model must not stop the repair: the rules answer
            answer, why_not = None, f"the model failed ({type(e).__name__}: {e})"
        parsed = parse_model_answer(answer, len(request.conflicts)) if answer is not None else None
        out = []
        for i, c in enumerate(request.conflicts, 1):
            rule = self.fallback.choose_one(request.instruction, c)
            got = (parsed or {}).get(i)
            if got is None:
                missing = why_not if parsed is None else f"the answer did not cover E{i}"
                out.append(Choice(c.node_id, rule.mode, rule.targets, f"{rule.reason} [{missing}]",
                                  "rules (model answer unusable)"))
                continue
            mode, reason = got
            targets = temporal_targets(c, keep_holds=False) if mode == "temporal" else (c.node_id,)
            if not targets:
                out.append(Choice(c.node_id, rule.mode, rule.targets,
                                  f"{rule.reason} "
                                  f"[the model chose temporal but {c.predicate} has no time bound to move]",
                                  "rules (model answer unusable)"))
                continue
            out.append(Choice(c.node_id, mode, targets, reason or "chosen by the language model", "model"))
        return out


# --------------------------------------------------------------------------- operator

def parse_overrides(text: str) -> dict[str, str]:
    """'0.1.0=predicate,R_g=temporal' -> {key: mode}; keys are node ids or region names."""
    out: dict[str, str] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        key, eq, mode = part.partition("=")
        mode = mode.strip().lower()
        if not eq or not key.strip() or mode not in MODES:
            raise InputError(f"bad advisor override {part!r}", where="--advisor",
                             expected="rules, model, or NODE=temporal|predicate[,NODE=...]")
        out[key.strip()] = mode
    if not out:
        raise InputError("empty advisor override", where="--advisor", expected="NODE=temporal|predicate")
    return out


class OverrideAdvisor:
    """The operator's choice for named events; the base advisor for the rest.

    A key matches an event by its node id, any enclosing node id, or its region name /
    alias (case-insensitive). Keys that match no offered event are refused, naming the
    safety constraints when that is what they point at: nothing is silently dropped."""

    name = "operator"

    def __init__(self, overrides: dict[str, str], base: Advisor | None = None,
                 safety: tuple[Conflict, ...] = (), task: tuple[Conflict, ...] | None = None):
        """``safety`` / ``task``: the spec's events, when known, so that a key naming only a
        safety constraint is refused before anything is solved."""
        for mode in overrides.values():
            if mode not in MODES:
                raise InputError(f"unknown repair mode {mode!r}", where="--advisor", expected="temporal or predicate")
        self.overrides = overrides
        self.base = base or RuleAdvisor()
        self.safety = safety
        if task is not None:
            for key in overrides:
                hit = [c for c in safety if self._matches(key, c)]
                if hit and not any(self._matches(key, c) for c in task):
                    raise InputError(f"{key!r} is the safety constraint {hit[0].predicate} ({hit[0].kind}); "
                                     f"safety constraints are never relaxed", where="--advisor",
                                     expected="a task event: " + ", ".join(_event_names(task)))

    @staticmethod
    def _matches(key: str, c: Conflict) -> bool:
        k = key.strip().lower()
        return (k == c.node_id or c.node_id.startswith(k + ".") or any(k == n.lower() for n in c.names))

    def choose(self, request: AdviceRequest) -> list[Choice]:
        """The operator's overrides where they name an event (InputError for a safety or unknown one), the
        base advisor's choices elsewhere."""
        for key in self.overrides:
            hit_safety = [c for c in self.safety if self._matches(key, c)]
            if not any(self._matches(key, c) for c in request.conflicts):
                if hit_safety:
                    raise InputError(f"{key!r} is the safety constraint {hit_safety[0].predicate} "
                                     f"({hit_safety[0].kind}); safety constraints are never relaxed", where="--advisor",
                                     expected="a task event: " + ", ".join(_event_names(request.conflicts)))
                raise InputError(f"{key!r} names no infeasible task event", where="--advisor",
                                 expected="one of " + ", ".join(_event_names(request.conflicts)))
        base = {ch.node_id: ch for ch in self.base.choose(request)}
        out = []
        for c in request.conflicts:
            match = next((k for k in self.overrides if self._matches(k, c)), None)
            if match is None:
                out.append(base[c.node_id])
                continue
            mode = self.overrides[match]
            targets = temporal_targets(c, keep_holds=False) if mode == "temporal" else (c.node_id,)
            if not targets:
                raise InputError(f"{c.predicate} (node {c.node_id}) has no time bound to relax", where="--advisor",
                                 expected=f"{match}=predicate")
            out.append(Choice(c.node_id, mode, targets, f"operator override {match}={mode}", "operator"))
        return out


def _event_names(conflicts) -> list[str]:
    return [f"{c.node_id} ({c.predicate})" for c in conflicts] or ["(none)"]
