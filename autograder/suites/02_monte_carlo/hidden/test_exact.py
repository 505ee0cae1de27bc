"""Hidden tests of the exact functions: returns, every-visit MC, off-policy MC."""

import numpy as np
import pytest

from autograder.feedback import Mistake, expect_close, state_action
from autograder.suites.hidden_lib import mc

pytestmark = pytest.mark.timeout(20)


def returns_cases():
    rng = np.random.default_rng(31)
    cases = []
    for i, gamma in enumerate((0.0, 0.5, 0.9, 0.99, 1.0, 0.8, 0.95, 0.3)):
        K = 1 if i == 2 else int(rng.integers(2, 30))
        rewards = np.round(rng.uniform(-2.0, 3.0, size=K), 3)
        cases.append((f"{K} random rewards r₁ … r_K = {np.round(rewards[:4], 3).tolist()}"
                      f"{' …' if K > 4 else ''}, γ = {gamma}", rewards, gamma))
    return cases


def returns_mistakes(rewards, gamma):
    K = len(rewards)
    G = mc.discounted_returns(rewards, gamma)
    forward = np.array([sum(gamma ** j * rewards[j] for j in range(k + 1)) for k in range(K)])
    return [Mistake("γ is missing: the returns are undiscounted", mc.discounted_returns(
                rewards, 1.0)),
            Mistake("one discount too many: G_k = Σ_j γ^(j−k+1) r_(j+1)", gamma * G),
            Mistake("off by one: G_k starts at r_(k+2) instead of r_(k+1)",
                    np.append(G[1:], 0.0)),
            Mistake("the sum runs forwards from the start (Σ_(j≤k)) instead of over the "
                    "rewards that follow", forward),
            Mistake("every return is discounted from the start of the trial: "
                    "Σ_(j≥k) γ^j r_(j+1) instead of γ^(j−k)",
                    G * gamma ** np.arange(K))]


@pytest.mark.function("discounted_returns")
@pytest.mark.points(1.5)
def test_discounted_returns_random_rewards(student, reference, each):
    """Are the returns right for random rewards, single-step trials and γ = 0 or 1 included?"""
    def check(case):
        label, rewards, gamma = case
        expected = reference.discounted_returns(rewards, gamma)
        got = student.discounted_returns(rewards, gamma)
        expect_close(got, expected, function="discounted_returns", case=label, atol=1e-6,
                     rtol=1e-5, what=f"G_k, one return per step ({len(rewards)},)",
                     labels=lambda w: f"k = {w[0]}",
                     mistakes=returns_mistakes(rewards, gamma))

    each(returns_cases(), check)


def episode_cases():
    """(label, episodes, S, A, γ): random episodes with revisits, and the lecture's trials."""
    rng = np.random.default_rng(47)
    cases = []
    for i in range(8):
        S, A = int(rng.integers(3, 7)), int(rng.integers(2, 4))
        gamma = float(rng.choice([0.5, 0.9, 1.0, 0.7]))
        n = int(rng.integers(1, 6))
        episodes = mc.random_episodes(rng, S, A, n)
        cases.append((f"random episodes #{i + 1}: {n} trials of lengths "
                      f"{[len(e[1]) for e in episodes]} over {S} states (state {S - 1} "
                      f"terminal) and {A} actions, with revisited pairs, γ = {gamma}",
                      episodes, S, A, gamma))
    cases.append(("the cleaning robot's trials x = 3→4→5; 2→1→0; 2→3→2→3→4→5; "
                  "3→2→3→2→1→0; 3→4→3→4→3→2→3→4→5, γ = 0.9", mc.cleaning_robot_episodes(),
                  6, 2, 0.9))
    return cases


@pytest.mark.function("mc_policy_evaluation")
@pytest.mark.points(2)
def test_mc_policy_evaluation_random_episodes(student, reference, each):
    """Is Q the every-visit average on random episodes with revisits, 0 where never visited?"""
    def check(case):
        label, episodes, S, A, gamma = case
        expected = reference.mc_policy_evaluation(episodes, S, A, gamma)
        got = student.mc_policy_evaluation(episodes, S, A, gamma)
        with_final = [(np.append(s, s[-1]), np.append(u, 0), np.append(r, 0.0))
                      for s, u, r in episodes]
        expect_close(got, expected, function="mc_policy_evaluation", case=label, atol=1e-6,
                     rtol=1e-5, what="Q(x, u), shape (S, A)", labels=state_action,
                     mistakes=[
                         Mistake("first-visit averages: every visit of (x, u) in a trial "
                                 "counts, not only the first", mc.mc_q(episodes, S, A, gamma,
                                                                       first_visit=True)),
                         Mistake("γ is missing from the returns", mc.mc_q(episodes, S, A, 1.0)),
                         Mistake("the returns are sums, not averages (divide by C(x, u))",
                                 mc.mc_q(episodes, S, A, gamma) * _counts(episodes, S, A)),
                         Mistake("the final state x_K is counted as a visit",
                                 mc.mc_q(with_final, S, A, gamma))])

    each(episode_cases(), check)


def _counts(episodes, S, A):
    count = np.zeros((S, A))
    for states, actions, _ in episodes:
        np.add.at(count, (states[:-1], actions), 1)
    return np.maximum(count, 1)


def off_policy_cases():
    rng = np.random.default_rng(59)
    cases = []
    for label, episodes, S, A, gamma in episode_cases():
        target = rng.dirichlet(np.ones(A), size=S)
        behavior = rng.dirichlet(np.full(A, 3.0), size=S)
        alpha = float(rng.choice([0.1, 0.3, 0.5, 1.0]))
        cases.append((f"{label}, random π and b, α = {alpha}", episodes, target, behavior,
                      gamma, alpha, S, A))
    return cases


@pytest.mark.function("off_policy_mc")
@pytest.mark.points(2)
def test_off_policy_mc_random_episodes(student, reference, each):
    """On random episodes with revisits and random π, b: the ratio and the update order?"""
    def check(case):
        label, episodes, target, behavior, gamma, alpha, S, A = case
        expected = reference.off_policy_mc(episodes, target, behavior, gamma, alpha, S, A)
        got = student.off_policy_mc(episodes, target, behavior, gamma, alpha, S, A)

        def wrong(**kwargs):
            return mc.off_policy_q(episodes, target, behavior, gamma, alpha, S, A, **kwargs)

        expect_close(got, expected, function="off_policy_mc", case=label, atol=1e-6,
                     rtol=1e-5, what="Q(x, u), shape (S, A)", labels=state_action,
                     mistakes=[
                         Mistake("the ratio includes π/b at step t itself: ρ_t = "
                                 "Π_(τ=t+1)^(T−1), starting after t", wrong(ratio="including_t")),
                         Mistake("the ratio is accumulated over the steps before t "
                                 "(Π_(τ<t)) instead of those after it", wrong(ratio="past")),
                         Mistake("the ratio is b/π instead of π/b", wrong(ratio="inverted")),
                         Mistake("no importance ratio (ρ_t = 1)", wrong(ratio="none")),
                         Mistake("the steps are updated from t = T−1 back to 0; the tutorial "
                                 "takes t = 0 … T−1 in order", wrong(reverse=True))])

    each(off_policy_cases(), check)
