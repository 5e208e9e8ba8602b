"""Repair advisors: rules from instruction cues and region kinds, a language-model backend with
fallback, and the operator's override. No solver needed: the events come from the spec."""
from __future__ import annotations

import json

import pytest

from skyspec.missions.errors import InputError
from skyspec.missions.spec import bind
from skyspec.planner.advisor import (
    AdviceRequest,
    ModelAdvisor,
    OverrideAdvisor,
    RuleAdvisor,
    model_prompt,
    parse_model_answer,
    parse_overrides,
)
from skyspec.planner.diagnosis import events
from skyspec.planner.repair_cases import world

W = world("adv", [("R_o", "obstacle", (35, 65, 25, 75)), ("R_g", "goal", (85, 95, 45, 55)),
                  ("S", "search", (20, 30, 45, 55))])
TASK3 = "G[0:40](~R_o) & F[0:20](R_g)"


def request(text: str, instruction: str | None) -> AdviceRequest:
    spec = bind(text, W)
    task = tuple(e for e in events(spec).values() if e.role == "task")
    return AdviceRequest(instruction, spec.dataset, task)


def one(text, instruction):
    (choice,) = RuleAdvisor().choose(request(text, instruction))
    return choice


def test_rules_relax_the_deadline_of_a_goal():
    c = one(TASK3, "The UAV must always avoid the obstacle region R_o and reach the goal region R_g within 20 s.")
    assert (c.node_id, c.mode, c.targets, c.source) == ("0.1.0", "temporal", ("0.1",), "rules")
    assert "goal" in c.reason and "reach the goal region R_g within 20 s" in c.reason


@pytest.mark.parametrize("cue", ["no later than 20 s", "within 20 s at the latest", "strictly within 20 s"])
def test_rules_keep_a_firm_deadline_and_relax_the_region(cue):
    c = one(TASK3, f"Avoid R_o and reach the goal R_g {cue}.")
    assert (c.mode, c.targets) == ("predicate", ("0.1.0",))
    assert "firm" in c.reason


def test_rules_must_with_a_deadline_is_firm_but_must_elsewhere_is_not():
    assert one(TASK3, "The UAV must reach R_g within 20 s.").mode == "predicate"
    assert one(TASK3, "The UAV must avoid R_o and reach R_g within 20 s.").mode == "temporal"


def test_rules_soft_timing_moves_time():
    c = one("G[0:30](R_g)", "Stay in R_g for about 30 s if possible.")
    assert (c.mode, c.targets) == ("temporal", ("0",))
    assert "soft" in c.reason


def test_rules_keep_a_minimum_hold_and_move_its_deadline():
    c = one("F[0:10](G[0:15](S))", "Stay in the search area S for at least 15 s, starting within 10 s.")
    assert (c.mode, c.targets) == ("temporal", ("0",))      # the F, not the hold G (0.0)
    c = one("G[5:20](S)", "Stay in S for at least 15 s.")
    assert c.mode == "predicate" and "minimum" in c.reason


def test_model_backend_uses_a_valid_answer():
    req = request(TASK3, "reach R_g within 20 s")
    prompts = []

    def generate(prompt: str) -> str:
        prompts.append(prompt)
        return 'Sure. {"E1": {"mode": "predicate", "reason": "the time matters more"}}'

    (c,) = ModelAdvisor(generate).choose(req)
    assert (c.mode, c.targets, c.source, c.reason) == ("predicate", ("0.1.0",), "model", "the time matters more")
    assert "R_g" in prompts[0] and "sigma=[0,20]" in prompts[0] and "obstacle" in prompts[0]
    assert "R_o" not in prompts[0].split("Events")[1], "safety events are never offered"


@pytest.mark.parametrize("answer", ["I think you should relax something.", '{"E7": "temporal"}', "",
                                    '{"E1": "both"}'])
def test_model_backend_falls_back_to_rules_on_an_unusable_answer(answer):
    req = request(TASK3, "reach R_g within 20 s")
    (c,) = ModelAdvisor(lambda prompt: answer).choose(req)
    assert c.source == "rules (model answer unusable)"
    assert c.mode == RuleAdvisor().choose(req)[0].mode


def test_model_backend_falls_back_when_the_model_fails():
    def broken(prompt: str) -> str:
        raise RuntimeError("no model loaded")

    (c,) = ModelAdvisor(broken).choose(request(TASK3, None))
    assert c.source.startswith("rules") and "no model loaded" in c.reason


def test_parse_model_answer_forms():
    assert parse_model_answer('```json\n{"E1": "temporal", "E2": {"mode": "Predicate"}}\n```', 2) == {
        1: ("temporal", ""), 2: ("predicate", "")}
    assert parse_model_answer("E1: predicate - keep the time\nE2 = temporal", 2) == {
        1: ("predicate", "keep the time"), 2: ("temporal", "")}
    assert parse_model_answer(json.dumps({"E3": "temporal"}), 2) is None


def test_operator_override_per_node_and_by_region_name():
    req = request(TASK3, "reach R_g within 20 s")
    for key in ("0.1.0", "R_g", "r_g", "0.1"):
        (c,) = OverrideAdvisor({key: "predicate"}).choose(req)
        assert (c.mode, c.source, c.targets) == ("predicate", "operator", ("0.1.0",))


def test_operator_override_never_reaches_safety():
    spec = bind(TASK3, W)
    safety = tuple(e for e in events(spec).values() if e.role == "safety")
    adv = OverrideAdvisor({"R_o": "predicate"}, safety=safety)
    with pytest.raises(InputError, match="safety"):
        adv.choose(request(TASK3, None))
    with pytest.raises(InputError, match="names no infeasible task event"):
        OverrideAdvisor({"nowhere": "temporal"}).choose(request(TASK3, None))


@pytest.mark.parametrize("text", ["R_g", "R_g=sideways", "=temporal", ","])
def test_parse_overrides_refuses_bad_text(text):
    with pytest.raises(InputError):
        parse_overrides(text)


def test_prompt_lists_tuples():
    p = model_prompt(request(TASK3, "go"))
    assert "E1: mu=R_g; sigma=[0,20]; O=F[0:20]; R=task (goal)" in p
