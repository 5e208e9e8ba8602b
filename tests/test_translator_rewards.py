"""The GRPO reward terms, each on its own (paper Sec. IV-C)."""
import pytest

from skyspec.translator import rewards as R

GOOD = "<think> reach a by 10 </think><answer>F[0:10](a)&G[0:10](~b)</answer>"


def test_format_reward_three_cases():
    got = R.format_reward([GOOD, "<answer>F[0:10](a)</answer>", "<think> x </think>", "F[0:10](a)"])
    assert got == [R.K1, R.K2, R.K2, R.K3]


def test_length_reward_is_capped():
    short = "<think> one two three </think><answer>a</answer>"
    long = "<think> " + "w " * (R.L_MAX + 30) + "</think><answer>a</answer>"
    assert R.length_reward([short, long, "<answer>a</answer>"]) == pytest.approx([3 * R.K4, R.L_MAX * R.K4, 0.0])


def test_syntax_reward_checks_parse_and_atoms():
    allowed = [{"a", "b"}] * 4
    got = R.syntax_reward([GOOD, "<answer>F[0:10](a</answer>", "<answer>F[0:10](zzz)</answer>", "no tags"],
                          allowed_atoms=allowed)
    assert got == [R.K5, -R.K5, -R.K5, -R.K5]


def test_syntax_reward_rejects_incomplete_operator():
    assert R.syntax_reward(["<answer>F[0:](a)</answer>", "<answer>(a)U(b)</answer>"]) == [-R.K5, -R.K5]


def test_bleu_reward_orders_by_similarity():
    ref = "F[0:10](red mailbox)&G[0:10](~blue sofa)"
    exact, close, far = R.bleu_reward([f"<answer>{ref}</answer>",
                                       "<answer>F[0:10](red mailbox)&G[0:20](~blue sofa)</answer>",
                                       "<answer>G[0:3](x)</answer>"], reference=[ref] * 3)
    assert exact == pytest.approx(R.K6)
    assert exact > close > far >= 0.0


def test_total_reward_is_the_sum():
    batch = {"reference": ["F[0:10](a)&G[0:10](~b)"], "allowed_atoms": [{"a", "b"}]}
    parts = [fn([GOOD], **batch)[0] for fn in R.REWARDS]
    assert R.total_reward([GOOD], **batch) == [pytest.approx(sum(parts))]


def test_spans_of_instruction():
    s = R.spans_of("Reach the red mailbox within 80 steps.")
    assert {"red mailbox", "red", "mailbox", "80"} <= s and "blue sofa" not in s
