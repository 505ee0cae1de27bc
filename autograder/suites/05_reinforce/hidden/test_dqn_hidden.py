"""Hidden tests of part 1: the Q-learning targets, the semi-gradient loss, and train_dqn.

The targets and the loss are compared with the formulas, computed here, on random batches
where some transitions end the episode. The trainer is judged by the grader's own play of its
``act`` (see :mod:`autograder.training`), after a check that a budget of 100 steps plays like
random: a hand-coded controller earns nothing.
"""

import numpy as np
import pytest

from autograder.boundary import Tensor
from autograder.feedback import Mistake, expect_close, fail
from autograder.training import (
    DQN_BUDGET,
    DQN_MILESTONES,
    curve,
    evaluate,
    milestone_message,
    require_learning,
    train,
)

pytestmark = pytest.mark.timeout(300)

TERMINAL = "terminal states must not bootstrap: y = r where terminated"


def batch(seed: int, size: int = 16, n_actions: int = 3) -> dict:
    rng = np.random.default_rng(seed)
    return {"rewards": rng.normal(size=size), "next_q_values": rng.normal(size=(size, n_actions)),
            "terminated": (rng.random(size) < 0.3).astype(np.float64),
            "q_values": rng.normal(size=(size, n_actions)),
            "actions": rng.integers(n_actions, size=size)}


def targets(b: dict, gamma: float, *, bootstrap_terminal=False, taken=False, no_gamma=False):
    next_q = b["next_q_values"]
    best = next_q[np.arange(len(next_q)), b["actions"]] if taken else next_q.max(axis=1)
    mask = 1.0 if bootstrap_terminal else 1.0 - b["terminated"]
    return b["rewards"] + (1.0 if no_gamma else gamma) * mask * best


def describe(seed: int, gamma: float) -> str:
    return (f"a random batch of 16 transitions with 3 actions (seed {seed}), 30% of them "
            f"terminated, γ = {gamma}")


@pytest.mark.function("td_target")
@pytest.mark.points(1)
def test_td_target_random_batches(student):
    """On random batches, are the targets r + γ(1 − term) max_a' Q(s', a')?"""
    for seed, gamma in ((1, 0.99), (2, 0.5)):
        b = batch(seed)
        got = student.td_target(Tensor(b["rewards"]), Tensor(b["next_q_values"]),
                                Tensor(b["terminated"]), gamma)
        expect_close(got, targets(b, gamma), function="td_target", case=describe(seed, gamma),
                     what="y (16,)", atol=1e-5, rtol=1e-5, mistakes=[
                         Mistake(TERMINAL, targets(b, gamma, bootstrap_terminal=True)),
                         Mistake("γ is missing", targets(b, gamma, no_gamma=True)),
                         Mistake("the mean over actions in place of the max",
                                 b["rewards"] + gamma * (1 - b["terminated"])
                                 * b["next_q_values"].mean(axis=1))])


def loss_and_gradient(b: dict, y: np.ndarray) -> tuple[float, np.ndarray]:
    taken = b["q_values"][np.arange(len(y)), b["actions"]]
    grad = np.zeros_like(b["q_values"])
    grad[np.arange(len(y)), b["actions"]] = 2 * (taken - y) / len(y)
    return float(np.mean((taken - y) ** 2)), grad


def call_loss(student, b: dict, gamma: float, next_requires_grad: bool = False):
    wrt = ["q_values", "next_q_values"] if next_requires_grad else ["q_values"]
    return student.call_with_grad(
        "dqn_loss", wrt=wrt, q_values=Tensor(b["q_values"], requires_grad=True),
        actions=b["actions"], rewards=Tensor(b["rewards"]),
        next_q_values=Tensor(b["next_q_values"], requires_grad=next_requires_grad),
        terminated=Tensor(b["terminated"]), gamma=gamma)


@pytest.mark.function("dqn_loss")
@pytest.mark.points(1)
def test_dqn_loss_random_batches(student):
    """On random batches, are the loss and its gradient in q_values those of
    mean (Q(s, a) − y)², with y from the max over a'?"""
    for seed, gamma in ((3, 0.99), (4, 0.7)):
        b = batch(seed)
        case = describe(seed, gamma) + ", actions drawn uniformly"
        value, grads = call_loss(student, b, gamma)
        expected, gradient = loss_and_gradient(b, targets(b, gamma))
        expect_close(value, expected, function="dqn_loss", case=case, what="the loss",
                     atol=1e-5, rtol=1e-5,
                     mistakes=[
                         Mistake("the target uses the taken action a instead of the max over "
                                 "a'", loss_and_gradient(b, targets(b, gamma, taken=True))[0]),
                         Mistake(TERMINAL, loss_and_gradient(
                             b, targets(b, gamma, bootstrap_terminal=True))[0]),
                         Mistake("the sum over the batch, not the mean",
                                 expected * len(b["rewards"]))])
        if grads["q_values"] is None:
            raise fail("dqn_loss", case, "the loss does not depend on q_values")
        expect_close(grads["q_values"], gradient, function="dqn_loss", case=case,
                     what="∂loss/∂q_values (16, 3): nonzero only at the taken actions",
                     atol=1e-5, rtol=1e-5)


@pytest.mark.function("dqn_loss")
@pytest.mark.points(1)
def test_dqn_loss_target_is_a_constant(student):
    """When next_q_values requires grad (as it does when the online network gives it), does
    no gradient reach it, and is the gradient in q_values still the semi-gradient?"""
    b = batch(5)
    case = describe(5, 0.9) + ", with next_q_values requiring grad"
    value, grads = call_loss(student, b, 0.9, next_requires_grad=True)
    leaked = grads["next_q_values"]
    if leaked is not None and np.any(np.abs(leaked) > 1e-12):
        raise fail("dqn_loss", case, "a gradient flows into next_q_values through the target "
                   f"(largest |∂loss/∂next_q_values| = {np.abs(leaked).max():.3g}). Likely "
                   "mistake: y must be held constant (the semi-gradient): compute it under "
                   "torch.no_grad(), or .detach() it")
    expected, gradient = loss_and_gradient(b, targets(b, 0.9))
    expect_close(value, expected, function="dqn_loss", case=case, what="the loss")
    expect_close(grads["q_values"], gradient, function="dqn_loss", case=case,
                 what="∂loss/∂q_values (16, 3)", atol=1e-5, rtol=1e-5)


SEEDS_NEAR_ZERO = (101, 102, 103, 104, 105)


@pytest.mark.function("train_dqn")
@pytest.mark.points(3)
def test_train_dqn_milestones(student, credit, figure):
    """train_dqn(env, 10 000, seed) on CartPole-v1, judged by 100 evaluation episodes of the
    grader's own: 1.5 points per milestone (averages of 50 and 100).

    First, with a budget of 100 steps (too few to learn anything), the policy must play like
    an untrained one on at least one of 5 seeds (an average below 60), or no milestone counts:
    a hand-coded controller earns nothing.

    Margin (the reference, 40 training seeds, benchmarks/false_fail_05.py margins 40
    train_dqn): median 226.0, worst 161.5; the highest milestone, 100, is 0.62 of the worst.
    The false-fail rate of the near-zero check is at most p⁵, where p is the chance that an
    untrained network averages 60; for the reference p = 0.010 over 300 seeds, so
    p⁵ = 1e-10.
    """
    require_learning(student, "train_dqn", SEEDS_NEAR_ZERO)
    act, returns, case = train(student, "train_dqn", 7, DQN_BUDGET)
    score = float(evaluate(act, "train_dqn", 40_000).mean())
    figure(curve("train_dqn", returns, DQN_MILESTONES, score))
    reached = sum(score >= m for m in DQN_MILESTONES)
    if reached < len(DQN_MILESTONES):
        credit.award(reached, len(DQN_MILESTONES))
        raise fail("train_dqn", case, milestone_message("train_dqn", case, score,
                                                        DQN_MILESTONES))
