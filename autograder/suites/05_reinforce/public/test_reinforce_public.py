"""Public checks of 05_reinforce: small worked examples, and the trainers' budgets.

These ship to students and run in their kernel with ``check("td_target")``. The training
checks run the same budget as the grader on a seed of their own, and say which milestones the
grader's evaluation reached.
"""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Tensor
from autograder.feedback import Mistake, as_array, expect_close, fail
from autograder.training import (
    DQN_BUDGET,
    DQN_MILESTONES,
    REINFORCE_BUDGET,
    REINFORCE_MILESTONES,
    curve,
    evaluate,
    milestone_message,
    require_learning,
    train,
)

pytestmark = pytest.mark.timeout(300)

# One small batch: two transitions, the second ending the episode (s' terminal).
REWARDS = np.array([1.0, 1.0])
NEXT_Q = np.array([[2.0, 3.0], [4.0, 1.0]])
TERMINATED = np.array([0.0, 1.0])
BATCH = "a batch of 2: r = (1, 1), Q(s', ·) = ((2, 3), (4, 1)), terminated = (0, 1), γ = 0.9"


@pytest.mark.function("discounted_returns")
@pytest.mark.points(0.5)
def test_discounted_returns_small_episode(student):
    """Are the returns of r = (1, 0, 2) with γ = 0.5 equal to (1.5, 1, 2)?"""
    got = student.discounted_returns(np.array([1.0, 0.0, 2.0]), 0.5)
    expect_close(got, np.array([1.5, 1.0, 2.0]), function="discounted_returns",
                 case="rewards (1, 0, 2), γ = 0.5", what="G (3,)",
                 mistakes=[Mistake("γ is missing", np.array([3.0, 2.0, 2.0]))])


@pytest.mark.function("td_target")
@pytest.mark.points(1)
def test_td_target_small_batch(student):
    """Are the targets of the small batch y = (1 + 0.9·3, 1): the max, and no bootstrap from
    a terminal s'?"""
    got = student.td_target(Tensor(REWARDS), Tensor(NEXT_Q), Tensor(TERMINATED), 0.9)
    expect_close(got, np.array([3.7, 1.0]), function="td_target", case=BATCH, what="y (2,)",
                 mistakes=[Mistake("terminal states must not bootstrap: y = r when s' is "
                                   "terminal", np.array([3.7, 4.6]))])


@pytest.mark.function("dqn_loss")
@pytest.mark.points(1)
def test_dqn_loss_small_batch(student):
    """On the small batch with Q(s, ·) = ((3, 0), (0, 2)) and actions (0, 1), is the loss
    ((3 − 3.7)² + (2 − 1)²)/2 = 0.745, with gradient (Q(s, a) − y) on the taken actions?"""
    q_values = np.array([[3.0, 0.0], [0.0, 2.0]])
    value, grads = student.call_with_grad(
        "dqn_loss", wrt=["q_values"], q_values=Tensor(q_values, requires_grad=True),
        actions=np.array([0, 1]), rewards=Tensor(REWARDS), next_q_values=Tensor(NEXT_Q),
        terminated=Tensor(TERMINATED), gamma=0.9)
    case = BATCH + ", Q(s, ·) = ((3, 0), (0, 2)), actions = (0, 1)"
    expect_close(value, 0.745, function="dqn_loss", case=case, what="the loss",
                 mistakes=[Mistake("the sum over the batch, not the mean", 1.49)])
    if grads["q_values"] is None:
        raise fail("dqn_loss", case, "the loss does not depend on q_values")
    expect_close(grads["q_values"], np.array([[-0.7, 0.0], [0.0, 1.0]]), function="dqn_loss",
                 case=case, what="∂loss/∂q_values (2, 2)")


@pytest.mark.function("reinforce_loss")
@pytest.mark.points(1)
def test_reinforce_loss_three_steps(student):
    """For log π = (−0.5, −1, −2), r = (1, 1, 1), γ = 0.5: G = (1.75, 1.5, 1), so the loss is
    −(1.75·(−0.5) + 0.5·1.5·(−1) + 0.25·1·(−2)) = 2.125, and its gradient −γ^t G_t?"""
    log_probs = np.array([-0.5, -1.0, -2.0])
    value, grads = student.call_with_grad(
        "reinforce_loss", wrt=["log_probs"], log_probs=Tensor(log_probs, requires_grad=True),
        rewards=Tensor(np.ones(3)), gamma=0.5)
    case = "log π(a_t|s_t) = (−0.5, −1, −2), rewards (1, 1, 1), γ = 0.5"
    expect_close(value, 2.125, function="reinforce_loss", case=case, what="the loss",
                 mistakes=[Mistake("the γ^t factor is missing", 4.375),
                           Mistake("the sign: the loss is −Σ γ^t G_t log π", -2.125),
                           Mistake("rewards in place of the returns G_t", 1.5)])
    expect_close(as_array(grads["log_probs"], function="reinforce_loss", case=case),
                 np.array([-1.75, -0.75, -0.25]), function="reinforce_loss", case=case,
                 what="∂loss/∂log_probs (3,)")


@pytest.mark.function("train_reinforce")
@pytest.mark.points(1)
def test_train_reinforce_budget(student, figure):
    """The grader's budget: 1000 episodes (γ = 0.99, lr = 0.01), then 100 evaluation episodes
    of the grader's own; the milestones are averages of 50, 100, 200, 400 and 475. This check
    earns its point at 475, on a seed of its own, if a budget of one episode plays like an
    untrained policy (an average below 100) on one of 3 seeds (for the reference, a false
    fail of p³ ≈ 2e-5, p = 0.027)."""
    require_learning(student, "train_reinforce", (301, 302, 303))
    act, returns, case = train(student, "train_reinforce", 0, REINFORCE_BUDGET)
    score = float(evaluate(act, "train_reinforce", 20_000).mean())
    figure(curve("train_reinforce", returns, REINFORCE_MILESTONES, score))
    if score < REINFORCE_MILESTONES[-1]:
        raise fail("train_reinforce", case, milestone_message(
            "train_reinforce", case, score, REINFORCE_MILESTONES))


@pytest.mark.function("train_dqn")
@pytest.mark.points(1)
def test_train_dqn_budget(student, figure):
    """The grader's budget: 10 000 steps, then 100 evaluation episodes of the grader's own;
    the milestones are averages of 50 and 100. This check earns its point at 100, on a seed
    of its own, if a budget of 100 steps plays like an untrained policy (an average below 60)
    on one of 3 seeds (for the reference, a false fail of p³ = 1e-6, p = 0.010)."""
    require_learning(student, "train_dqn", (301, 302, 303))
    act, returns, case = train(student, "train_dqn", 0, DQN_BUDGET)
    score = float(evaluate(act, "train_dqn", 20_000).mean())
    figure(curve("train_dqn", returns, DQN_MILESTONES, score))
    if score < DQN_MILESTONES[-1]:
        raise fail("train_dqn", case, milestone_message("train_dqn", case, score,
                                                        DQN_MILESTONES))


@pytest.mark.function("train_lqr_reinforce")
@pytest.mark.points(1)
def test_train_lqr_reinforce_budget(student, figure):
    """The grader's budget: 10 000 episodes, σ = 0.5, lr = 0.005, on the default
    rlcourse/LinearQuadratic-v0 (Δt = 0.2, 5 steps, x₀ = 1). Does θ start at the first update,
    stay finite, and end (the average of the last tenth) between −2.9 and −1.6?"""
    n = 10_000
    case = "rlcourse/LinearQuadratic-v0, 10 000 episodes, σ = 0.5, lr = 0.005, seed = 0"
    thetas = as_array(student.train_lqr_reinforce(Env("rlcourse/LinearQuadratic-v0", seed=0),
                                                  n, 0.5, 0.005, 0),
                      function="train_lqr_reinforce", case=case, shape=(n,),
                      what="the list of θ after each update (10000,)")
    final = float(np.mean(thetas[-n // 10:]))
    figure({"kind": "curve", "title": "θ after each update", "xlabel": "episode",
            "ylabel": "θ", "series": [{"label": "yours", "y": thetas}],
            "milestones": [{"y": -np.sqrt(10), "label": "−√10"}]})
    if not np.all(np.isfinite(thetas)) or not -2.9 <= final <= -1.6:
        raise fail("train_lqr_reinforce", case, f"the average θ of the last tenth is "
                   f"{final:.3f}, expected between −2.9 and −1.6. Likely mistake: the sign of "
                   "the step (gradient ascent on the return), or the score "
                   "(u − θx)x/σ² of the Gaussian policy")
