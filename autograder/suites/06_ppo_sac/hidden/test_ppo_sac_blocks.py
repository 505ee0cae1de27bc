"""Hidden tests of 06's building blocks: each compared with the reference, value and gradient.

The inputs are fixed (seeded) random batches: rollouts whose episodes end by termination and
by truncation inside the batch, one environment (T,) or several side by side (T, N); ratios on
both sides of the clip range with advantages of both signs; pre-tanh actions with |u| ≤ 3.
Tolerances allow float32 arithmetic and the common log(1 − tanh(u)² + 1e-6) form.
"""

import numpy as np
import pytest

from autograder.boundary import Tensor
from autograder.feedback import Mistake, as_sequence, expect_close, fail
from autograder.suites.hidden_lib import ppo_sac as lib

pytestmark = pytest.mark.timeout(30)

RTOL, ATOL = 1e-4, 1e-5


def at_t(where: tuple) -> str:
    return f"t = {where[0]}" + (f", environment {where[1]}" if len(where) > 1 else "")


def at_b(where: tuple) -> str:
    return f"sample {where[0]}" + (f", action dimension {where[1]}" if len(where) > 1 else "")


# --------------------------------------------------------------------------------------------
# compute_gae


def rollouts() -> list[lib.Rollout]:
    rng = np.random.default_rng(6)
    return [
        lib.rollout(rng, "one environment, T = 10, terminated at t = 3, truncated at t = 6",
                    (10,), 0.99, 0.95, terminated_at=[3], truncated_at=[6]),
        lib.rollout(rng, "one environment, T = 8, truncated at t = 2 and at the last step",
                    (8,), 0.9, 0.8, truncated_at=[2, 7]),
        lib.rollout(rng, "one environment, T = 8, terminated at t = 1 and at the last step",
                    (8,), 0.9, 0.8, terminated_at=[1, 7]),
        lib.rollout(rng, "one environment, T = 6, no episode ends", (6,), 0.95, 0.9),
        lib.rollout(rng, "one environment, T = 9, λ = 1 (Monte Carlo minus V), two ends",
                    (9,), 0.9, 1.0, terminated_at=[4], truncated_at=[7]),
        lib.rollout(rng, "one environment, T = 9, λ = 0 (one-step TD errors), two ends",
                    (9,), 0.9, 0.0, terminated_at=[2], truncated_at=[5]),
        lib.rollout(rng, "N = 4 environments side by side, T = 12, random ends",
                    (12, 4), 0.99, 0.95, p_end=0.25),
        lib.rollout(rng, "N = 3 environments side by side, T = 7, terminated and truncated "
                    "at the same step in different environments", (7, 3), 0.8, 0.7,
                    terminated_at=[(3, 0)], truncated_at=[(3, 1), (5, 2)]),
    ]


def _describe(r: lib.Rollout) -> str:
    return f"{r.label}, γ = {r.gamma}, λ = {r.gae_lambda}"


@pytest.mark.function("compute_gae")
@pytest.mark.points(2)
def test_compute_gae_rollouts_with_terminations_and_truncations(student, reference, each):
    """On rollouts ending by termination and by truncation mid-batch, one environment or
    several, are the advantages and returns those of the reference?"""

    def check(r: lib.Rollout) -> None:
        case = f"a rollout: {_describe(r)}"
        expected = reference.compute_gae(*r.args())
        got = student.compute_gae(*r.args())
        parts = as_sequence(got, function="compute_gae", case=case,
                            what="a pair (advantages, returns)")
        if len(parts) != 2:
            raise fail("compute_gae", case, f"returned {len(parts)} values, expected a pair "
                       "(advantages, returns)")
        mistakes = lib.gae_mistakes(r)
        for k, name in enumerate(("advantages", "returns")):
            expect_close(parts[k], expected[k], function="compute_gae", case=case,
                         what=f"{name} of shape {r.rewards.shape}", labels=at_t, rtol=RTOL,
                         atol=ATOL, mistakes=[Mistake(text, value[k])
                                              for text, value in mistakes])

    each(rollouts(), check)


# --------------------------------------------------------------------------------------------
# PPO losses


def ppo_batches() -> list[dict]:
    rng = np.random.default_rng(16)
    batches = []
    for B, clip_eps, scale in ((16, 0.2, 0.4), (32, 0.1, 0.3), (8, 0.3, 0.6), (24, 0.2, 0.05)):
        old = rng.normal(-1.0, 0.5, size=B)
        batches.append({
            "B": B, "clip_eps": clip_eps,
            "log_probs": old + rng.normal(0.0, scale, size=B),
            "old_log_probs": old,
            "advantages": rng.normal(0.5, 2.0, size=B),
            "values": rng.normal(1.0, 2.0, size=B),
            "returns": rng.normal(1.5, 2.0, size=B),
            "entropy": rng.normal(1.2, 0.3, size=B),
        })
    return batches


def _grads_close(function: str, case: str, got: dict, expected: dict, rtol: float = RTOL,
                 atol: float = ATOL) -> None:
    for name, value in expected.items():
        if got.get(name) is None:
            if value is None or np.allclose(value, 0.0):
                continue
            raise fail(function, case, f"the loss does not depend on {name} through autograd: "
                       "keep the computation in torch, without .detach(), .item() or numpy")
        expect_close(got[name], np.zeros_like(value) if value is None else value,
                     function=function, case=case, what=f"the gradient w.r.t. {name}",
                     labels=at_b, rtol=rtol, atol=atol)


@pytest.mark.function("ppo_clip_objective")
@pytest.mark.points(2)
def test_ppo_clip_objective_value_and_gradient(student, reference, each):
    """Are L^CLIP and its gradient w.r.t. log_probs those of the reference, with ratios on both
    sides of the clip range and advantages of both signs?"""

    def check(batch: dict) -> None:
        case = (f"a batch of B = {batch['B']} with ratios r_t in "
                f"[{np.exp(batch['log_probs'] - batch['old_log_probs']).min():.2f}, "
                f"{np.exp(batch['log_probs'] - batch['old_log_probs']).max():.2f}], "
                f"ε = {batch['clip_eps']}")
        kwargs = {"log_probs": Tensor(batch["log_probs"], requires_grad=True),
                  "old_log_probs": Tensor(batch["old_log_probs"]),
                  "advantages": Tensor(batch["advantages"]), "clip_eps": batch["clip_eps"]}
        value, grads = reference.call_with_grad("ppo_clip_objective", wrt=["log_probs"],
                                                **kwargs)
        got, got_grads = student.call_with_grad("ppo_clip_objective", wrt=["log_probs"],
                                                **kwargs)
        mistakes = lib.clip_objective_mistakes(batch["log_probs"], batch["old_log_probs"],
                                               batch["advantages"], batch["clip_eps"])
        expect_close(got, value, function="ppo_clip_objective", case=case,
                     what="L^CLIP, a scalar", rtol=RTOL, atol=ATOL,
                     mistakes=[Mistake(text, v) for text, v in mistakes])
        _grads_close("ppo_clip_objective", case, got_grads, grads)

    each(ppo_batches(), check)


@pytest.mark.function("ppo_loss")
@pytest.mark.points(1)
def test_ppo_loss_value_and_gradients(student, reference, each):
    """Is the full loss, and its gradient w.r.t. log_probs, values and entropy, that of the
    reference, with the default coefficients and with others?"""
    wrt = ["log_probs", "values", "entropy"]

    def check(case_args: tuple) -> None:
        batch, coefficients = case_args
        shown = ", ".join(f"{k} = {v}" for k, v in coefficients.items()) or "the defaults"
        case = f"a batch of B = {batch['B']}, {shown}"
        kwargs = {name: Tensor(batch[name], requires_grad=name in wrt)
                  for name in ("log_probs", "old_log_probs", "advantages", "values", "returns",
                               "entropy")}
        value, grads = reference.call_with_grad("ppo_loss", wrt=wrt, **kwargs, **coefficients)
        got, got_grads = student.call_with_grad("ppo_loss", wrt=wrt, **kwargs, **coefficients)
        full = {"clip_eps": 0.2, "c1": 0.5, "c2": 0.01, **coefficients}
        mistakes = lib.ppo_loss_mistakes(*(batch[n] for n in (
            "log_probs", "old_log_probs", "advantages", "values", "returns", "entropy")),
            full["clip_eps"], full["c1"], full["c2"])
        expect_close(got, value, function="ppo_loss", case=case, what="𝓛, a scalar",
                     rtol=RTOL, atol=ATOL, mistakes=[Mistake(t, v) for t, v in mistakes])
        _grads_close("ppo_loss", case, got_grads, grads)

    batches = ppo_batches()
    each([(batches[0], {}), (batches[1], {"clip_eps": 0.1, "c1": 1.0, "c2": 0.1}),
          (batches[2], {"clip_eps": 0.3, "c1": 0.25, "c2": 0.0}),
          (batches[3], {"c2": 0.5})], check)


# --------------------------------------------------------------------------------------------
# SAC targets and policy loss


def sac_batches() -> list[dict]:
    rng = np.random.default_rng(26)
    batches = []
    for B, alpha, gamma in ((16, 0.2, 0.99), (9, 0.05, 0.9), (12, 1.0, 0.5)):
        q1 = rng.normal(5.0, 3.0, size=B)
        batches.append({
            "B": B, "alpha": alpha, "gamma": gamma,
            "q1": q1, "q2": q1 + rng.normal(0.0, 2.0, size=B),
            "log_probs": rng.normal(-1.0, 1.5, size=B),
            "rewards": rng.normal(0.0, 1.0, size=B),
            "terminated": (rng.random(B) < 0.35).astype(float),
            "next_values": rng.normal(4.0, 3.0, size=B),
        })
    batches[0]["terminated"][:2] = [1.0, 0.0]
    return batches


@pytest.mark.function("sac_value_target")
@pytest.mark.points(1)
def test_sac_value_target_twin_minimum(student, reference, each):
    """Is the target of J_V min(q1, q2) − α log π, as the reference computes it?"""

    def check(b: dict) -> None:
        case = f"a batch of B = {b['B']}, α = {b['alpha']}"
        args = (Tensor(b["q1"]), Tensor(b["q2"]), Tensor(b["log_probs"]), b["alpha"])
        expected = reference.sac_value_target(*args)
        got = student.sac_value_target(*args)
        q_max, q_mean = np.maximum(b["q1"], b["q2"]), 0.5 * (b["q1"] + b["q2"])
        expect_close(got, expected, function="sac_value_target", case=case,
                     what="the targets (B,)", labels=at_b, rtol=RTOL, atol=ATOL, mistakes=[
                         Mistake("the twin Qs are combined by their minimum, not the maximum "
                                 "(the minimum counters Q's overestimation)",
                                 q_max - b["alpha"] * b["log_probs"]),
                         Mistake("the twin Qs are combined by their minimum, not their mean",
                                 q_mean - b["alpha"] * b["log_probs"]),
                         Mistake("the entropy term is − α log π",
                                 np.minimum(b["q1"], b["q2"]) + b["alpha"] * b["log_probs"]),
                     ])

    each(sac_batches(), check)


@pytest.mark.function("sac_q_target")
@pytest.mark.points(1)
def test_sac_q_target_masks_terminal_states(student, reference, each):
    """Is Q̂ = r + γ(1 − term)V_ψ̄(s') that of the reference, with terminal transitions in the
    batch?"""

    def check(b: dict) -> None:
        case = (f"a batch of B = {b['B']} with {int(b['terminated'].sum())} terminal "
                f"transitions, γ = {b['gamma']}")
        args = (Tensor(b["rewards"]), Tensor(b["terminated"]), Tensor(b["next_values"]),
                b["gamma"])
        expected = reference.sac_q_target(*args)
        got = student.sac_q_target(*args)
        r, term, v, gamma = b["rewards"], b["terminated"], b["next_values"], b["gamma"]
        expect_close(got, expected, function="sac_q_target", case=case, what="Q̂ (B,)",
                     labels=at_b, rtol=RTOL, atol=ATOL, mistakes=[
                         Mistake("a terminal s' is worth 0: the bootstrap term needs the mask "
                                 "(1 − term)", r + gamma * v),
                         Mistake("only the bootstrap term is masked: r counts even on the "
                                 "last transition", (1 - term) * (r + gamma * v)),
                         Mistake("the mask is (1 − term), not term", r + gamma * term * v),
                         Mistake("the bootstrap term is discounted by γ", r + (1 - term) * v),
                     ])

    each(sac_batches(), check)


@pytest.mark.function("sac_policy_loss")
@pytest.mark.points(1)
def test_sac_policy_loss_value_and_gradients(student, reference, each):
    """Are J_π and its gradients w.r.t. log_probs, q1 and q2 those of the reference?"""
    wrt = ["log_probs", "q1", "q2"]

    def check(b: dict) -> None:
        case = f"a batch of B = {b['B']}, α = {b['alpha']}"
        kwargs = {"log_probs": Tensor(b["log_probs"], requires_grad=True),
                  "q1": Tensor(b["q1"], requires_grad=True),
                  "q2": Tensor(b["q2"], requires_grad=True), "alpha": b["alpha"]}
        value, grads = reference.call_with_grad("sac_policy_loss", wrt=wrt, **kwargs)
        got, got_grads = student.call_with_grad("sac_policy_loss", wrt=wrt, **kwargs)
        a, lp = b["alpha"], b["log_probs"]
        expect_close(got, value, function="sac_policy_loss", case=case, what="J_π, a scalar",
                     rtol=RTOL, atol=ATOL, mistakes=[
                         Mistake("the twin Qs are combined by their minimum, not the maximum",
                                 np.mean(a * lp - np.maximum(b["q1"], b["q2"]))),
                         Mistake("J_π is minimised: mean(α log π − min Q), not its negative",
                                 np.mean(np.minimum(b["q1"], b["q2"]) - a * lp)),
                         Mistake("log π is weighted by α",
                                 np.mean(lp - np.minimum(b["q1"], b["q2"]))),
                     ])
        _grads_close("sac_policy_loss", case, got_grads, grads)

    each(sac_batches(), check)


# --------------------------------------------------------------------------------------------
# The squashed Gaussian and Polyak averaging


def squashed_batches() -> list[dict]:
    rng = np.random.default_rng(36)
    batches = []
    for B, d in ((8, 3), (5, 1), (6, 17)):
        mean = rng.normal(0.0, 1.0, size=(B, d))
        log_std = rng.uniform(-2.0, 0.7, size=(B, d))
        pre_tanh = np.clip(mean + np.exp(log_std) * rng.normal(size=(B, d)), -3.0, 3.0)
        pre_tanh[0, 0] = 3.0 if d > 1 else -3.0  # the edge of the range the contract promises
        batches.append({"B": B, "d": d, "mean": mean, "log_std": log_std,
                        "pre_tanh": pre_tanh})
    return batches


@pytest.mark.function("tanh_gaussian_log_prob")
@pytest.mark.points(2)
def test_tanh_gaussian_log_prob_value_and_gradients(student, reference, each):
    """Are log π(a|s) of the tanh-squashed Gaussian and its gradients w.r.t. mean, log_std and
    pre_tanh those of the reference, for d = 1, 3 and 17 (the Humanoid's) action dimensions?"""
    wrt = ["mean", "log_std", "pre_tanh"]

    def check(b: dict) -> None:
        case = f"a batch of B = {b['B']} pre-tanh actions u ∈ [−3, 3] of d = {b['d']}"
        kwargs = {name: Tensor(b[name], requires_grad=True) for name in wrt}
        expected = reference.tanh_gaussian_log_prob(**kwargs)
        got = student.tanh_gaussian_log_prob(**kwargs)
        mistakes = lib.tanh_gaussian_mistakes(b["mean"], b["log_std"], b["pre_tanh"])
        expect_close(got, expected, function="tanh_gaussian_log_prob", case=case,
                     what="log π (B,), summed over the action dimensions", labels=at_b,
                     rtol=1e-4, atol=1e-3, mistakes=[Mistake(t, v) for t, v in mistakes])
        for row in range(min(b["B"], 3)):  # a batch of one sample gives a scalar
            one = {name: Tensor(b[name][row:row + 1], requires_grad=True) for name in wrt}
            _, grads = reference.call_with_grad("tanh_gaussian_log_prob", wrt=wrt, **one)
            _, got_grads = student.call_with_grad("tanh_gaussian_log_prob", wrt=wrt, **one)
            _grads_close("tanh_gaussian_log_prob", f"{case}: sample {row} alone", got_grads,
                         grads, rtol=1e-4, atol=1e-3)

    each(squashed_batches(), check)


@pytest.mark.function("polyak_update")
@pytest.mark.points(0.5)
def test_polyak_update_arrays_and_tensors(student, each):
    """Is the soft update τ·source + (1 − τ)·target, for numpy arrays and torch tensors of
    several shapes?"""
    rng = np.random.default_rng(46)
    cases = []
    for shape, tau, as_tensor in (((5,), 0.005, False), ((3, 4), 0.1, False),
                                  ((64, 3), 0.01, True), ((7,), 0.5, True), ((2, 2), 1.0, False)):
        target, source = rng.normal(size=shape), rng.normal(size=shape) + 3.0
        cases.append((shape, tau, as_tensor, target, source))

    def check(c) -> None:
        shape, tau, as_tensor, target, source = c
        kind = "torch tensors" if as_tensor else "numpy arrays"
        case = f"{kind} of shape {shape}, τ = {tau}"
        wrap = Tensor if as_tensor else np.asarray
        got = student.polyak_update(wrap(target), wrap(source), tau)
        expect_close(got, tau * source + (1 - tau) * target, function="polyak_update",
                     case=case, what=f"the updated target, shape {shape}", rtol=1e-5,
                     atol=1e-6, mistakes=[Mistake("τ weighs the source (the online network): "
                                                  "τ·source + (1 − τ)·target",
                                                  tau * target + (1 - tau) * source)])

    each(cases, check)
