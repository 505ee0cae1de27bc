"""Hidden tests of part 2: returns, the REINFORCE loss, train_reinforce and the LQR learner.

The loss is compared with the theorem's formula, value and gradient, on random episodes.
train_reinforce is judged by the grader's own play of its ``act``, after a check that a budget
of one episode plays like random. train_lqr_reinforce is judged against the gain that
maximises the environment's expected return, which the grader computes from the model
(:mod:`autograder.suites.hidden_lib.lqr`); the environment itself exposes no model.
"""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Tensor
from autograder.feedback import Mistake, as_array, expect_close, fail
from autograder.suites.hidden_lib import lqr
from autograder.training import (
    REINFORCE_BUDGET,
    REINFORCE_MILESTONES,
    curve,
    evaluate,
    milestone_message,
    require_learning,
    train,
)

pytestmark = pytest.mark.timeout(300)


def returns_of(rewards: np.ndarray, gamma: float) -> np.ndarray:
    out, g = np.zeros(len(rewards)), 0.0
    for k in reversed(range(len(rewards))):
        g = rewards[k] + gamma * g
        out[k] = g
    return out


@pytest.mark.function("discounted_returns")
@pytest.mark.points(0.5)
def test_discounted_returns_random_episodes(student):
    """Are the returns of random episodes (lengths 1, 7 and 200) right, for γ = 0.9 and 1?"""
    rng = np.random.default_rng(8)
    for length, gamma in ((1, 0.9), (7, 0.9), (200, 1.0)):
        rewards = rng.normal(size=length)
        expect_close(student.discounted_returns(rewards, gamma), returns_of(rewards, gamma),
                     function="discounted_returns", case=f"{length} random rewards, γ = {gamma}",
                     what=f"G ({length},)", atol=1e-8, rtol=1e-8,
                     mistakes=[Mistake("γ is missing", returns_of(rewards, 1.0))])


def loss_terms(log_probs, rewards, gamma, *, discount=True, returns=True):
    G = returns_of(rewards, gamma) if returns else rewards
    weights = (gamma ** np.arange(len(rewards)) if discount else 1.0) * G
    return float(-(weights * log_probs).sum()), -weights


@pytest.mark.function("reinforce_loss")
@pytest.mark.points(2)
def test_reinforce_loss_random_episodes(student, each):
    """On random episodes, are the value and the gradient −γ^t G_t those of the theorem's
    −Σ_t γ^t G_t log π(a_t|s_t)? A wrong sign, a missing γ^t, or rewards in place of the
    returns each lose these points."""
    rng = np.random.default_rng(9)
    cases = []
    for length, gamma in ((12, 0.9), (40, 0.99), (5, 0.5)):
        log_probs = np.log(rng.uniform(0.05, 1.0, size=length))
        cases.append((length, gamma, log_probs, rng.normal(1.0, 0.5, size=length)))

    def check(case):
        length, gamma, log_probs, rewards = case
        text = f"a random episode of {length} steps, γ = {gamma}"
        value, grads = student.call_with_grad(
            "reinforce_loss", wrt=["log_probs"],
            log_probs=Tensor(log_probs, requires_grad=True), rewards=Tensor(rewards),
            gamma=gamma)
        expected, gradient = loss_terms(log_probs, rewards, gamma)
        expect_close(value, expected, function="reinforce_loss", case=text, what="the loss",
                     atol=1e-5, rtol=1e-5,
                     mistakes=[Mistake("the sign: the loss is −Σ γ^t G_t log π", -expected),
                               Mistake("the γ^t factor is missing",
                                       loss_terms(log_probs, rewards, gamma, discount=False)[0]),
                               Mistake("rewards in place of the returns G_t",
                                       loss_terms(log_probs, rewards, gamma, returns=False)[0])])
        if grads["log_probs"] is None:
            raise fail("reinforce_loss", text, "the loss does not depend on log_probs")
        expect_close(as_array(grads["log_probs"], function="reinforce_loss", case=text),
                     gradient, function="reinforce_loss", case=text,
                     what=f"∂loss/∂log_probs ({length},)", atol=1e-5, rtol=1e-5)

    each(cases, check)


SEEDS_ONE_EPISODE = (201, 202, 203, 204, 205)


@pytest.mark.function("train_reinforce")
@pytest.mark.points(5)
def test_train_reinforce_milestones(student, credit, figure):
    """train_reinforce(env, 1000, 0.99, 0.01, seed) on CartPole-v1, judged by 100 evaluation
    episodes of the grader's own: a point per milestone (averages of 50, 100, 200, 400, 475).

    First, with a budget of one episode, the policy must play like an untrained one on at least
    one of 5 seeds (an average below 100), or no milestone counts: a hand-coded controller earns
    nothing.

    Margin (the reference, 20 training seeds, benchmarks/false_fail_05.py margins): median
    500, worst 500, so every milestone up to 475 is below the worst; the reference used a
    median of 244 episodes (106 to 911) of its 1000. The false-fail rate of the one-episode
    check is at most p⁵, where p is the chance that a network after one update averages 100;
    for the reference p = 0.027 over 300 seeds, so p⁵ ≈ 1.4e-8.
    """
    require_learning(student, "train_reinforce", SEEDS_ONE_EPISODE)
    act, returns, case = train(student, "train_reinforce", 11, REINFORCE_BUDGET)
    score = float(evaluate(act, "train_reinforce", 40_000).mean())
    figure(curve("train_reinforce", returns, REINFORCE_MILESTONES, score))
    reached = sum(score >= m for m in REINFORCE_MILESTONES)
    if reached < len(REINFORCE_MILESTONES):
        credit.award(reached, len(REINFORCE_MILESTONES))
        raise fail("train_reinforce", case, milestone_message(
            "train_reinforce", case, score, REINFORCE_MILESTONES))


LQR = "rlcourse/LinearQuadratic-v0"
LQR_EPISODES, LQR_SIGMA, LQR_LR = 10_000, 0.5, 0.005
FINAL_TOLERANCE = 0.6
PACE = (-1.6, -0.45)


def run_lqr(student, seed: int) -> tuple[np.ndarray, str]:
    case = (f"{LQR} (Δt = 0.2, 5 steps, x₀ = 1), {LQR_EPISODES} episodes, σ = {LQR_SIGMA}, "
            f"lr = {LQR_LR}, seed = {seed}")
    thetas = as_array(student.train_lqr_reinforce(Env(LQR, seed=seed), LQR_EPISODES, LQR_SIGMA,
                                                  LQR_LR, seed),
                      function="train_lqr_reinforce", case=case, shape=(LQR_EPISODES,),
                      what=f"the list of θ after each update ({LQR_EPISODES},)")
    if not np.all(np.isfinite(thetas)):
        raise fail("train_lqr_reinforce", case, "θ became infinite or NaN: the updates "
                   "diverge. Likely mistake: the sign of the step (gradient ascent on the "
                   "return, which is minus the cost)")
    return thetas, case


@pytest.mark.function("train_lqr_reinforce")
@pytest.mark.points(2)
def test_train_lqr_reinforce_reaches_the_best_gain(student, figure):
    """Is the average θ of the last tenth within 0.6 of the gain that maximises the expected
    return of N(θx, σ²) on the environment (−2.266 for σ = 0.5)?

    False-fail rate: the contract's update, simulated over 3000 seeds
    (benchmarks/false_fail_05.py), ends at most 0.553 from the best gain (the 99.9th
    percentile is 0.496), so no seed of 3000 fails: under 0.1% (95% upper bound, 3/3000).
    """
    thetas, case = run_lqr(student, 3)
    best = lqr.best_gain(LQR_SIGMA)
    final = float(np.mean(thetas[-LQR_EPISODES // 10:]))
    figure({"kind": "curve", "title": "train_lqr_reinforce: θ after each update",
            "xlabel": "episode", "ylabel": "θ", "series": [{"label": "yours", "y": thetas}],
            "milestones": [{"y": best, "label": "best gain"},
                           {"y": -np.sqrt(10), "label": "−√10"}]})
    if abs(final - best) > FINAL_TOLERANCE:
        hint = ""
        if abs(final) < 0.3:
            hint = (" Likely mistake: θ hardly moves; the step is lr Σ_t (u_t − θx_t) x_t / σ² "
                    "G_t, with the sampled u_t (explore with σ), and G_t the return from t on")
        elif final > best:
            hint = (" Likely mistake: the steps are too small or biased: G_t is the sum of the "
                    "rewards from t to the end (not r_t alone), and the score is divided by σ²")
        raise fail("train_lqr_reinforce", case, f"the average θ of the last tenth is "
                   f"{final:.3f}, expected {best:.3f} ± {FINAL_TOLERANCE}.{hint}")


@pytest.mark.function("train_lqr_reinforce")
@pytest.mark.points(1)
def test_train_lqr_reinforce_learns_at_the_pace_of_its_step(student):
    """Does θ start from 0 and move at the pace lr gives: is the average θ of the first tenth
    between −1.6 and −0.45? A hard-coded answer, or a step of the wrong size, fails.

    False-fail rate: over 3000 simulated seeds the first tenth's average lies in
    [−1.211, −0.554] (benchmarks/false_fail_05.py): no seed fails, under 0.1%.
    """
    thetas, case = run_lqr(student, 4)
    first = float(np.mean(thetas[:LQR_EPISODES // 10]))
    if not PACE[0] <= first <= PACE[1]:
        raise fail("train_lqr_reinforce", case, f"the average θ of the first tenth is "
                   f"{first:.3f}, expected between {PACE[0]} and {PACE[1]} for this lr: θ "
                   "starts at 0 and takes one plain step θ ← θ + lr Σ_t ∇_θ log π G_t per "
                   "episode. Likely mistake: the score (u − θx)x/σ² is missing 1/σ², or the "
                   "list does not hold θ after each update")
