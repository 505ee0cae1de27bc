"""The grader's own Monte Carlo pieces for 02_monte_carlo: inputs, expected values, statistics.

The hidden suites and ``benchmarks/false_fail_02.py`` share this module, so a test and the
measurement of its false-fail rate use the same statistic and the same thresholds.

An episode is ``(states, actions, rewards)``: x₀ … x_K, u₀ … u_{K−1}, r₁ … r_K.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from autograder.suites.hidden_lib.tabular import Model, epsilon_greedy_fixed_point

# --------------------------------------------------------------------------------------------
# Exact quantities on fixed episodes (and the classic mistakes, for the feedback)
# --------------------------------------------------------------------------------------------


def discounted_returns(rewards, gamma: float) -> np.ndarray:
    """G_k = Σ_{j≥k} γ^{j−k} r_{j+1}, by the backward recursion G_k = r_{k+1} + γ G_{k+1}."""
    rewards = np.asarray(rewards, dtype=float)
    G = np.zeros(len(rewards))
    running = 0.0
    for k in range(len(rewards) - 1, -1, -1):
        running = rewards[k] + gamma * running
        G[k] = running
    return G


def mc_q(episodes, n_states: int, n_actions: int, gamma: float, *, first_visit: bool = False,
         returns=discounted_returns) -> np.ndarray:
    """Average of the returns after each (x, u): every visit (or only the first one)."""
    total = np.zeros((n_states, n_actions))
    count = np.zeros((n_states, n_actions))
    for states, actions, rewards in episodes:
        G = returns(rewards, gamma)
        seen = set()
        for k, (x, u) in enumerate(zip(states[:-1], actions, strict=True)):
            if first_visit and (x, u) in seen:
                continue
            seen.add((x, u))
            total[x, u] += G[k]
            count[x, u] += 1
    return np.divide(total, count, out=np.zeros_like(total), where=count > 0)


def off_policy_q(episodes, target_probs, behavior_probs, gamma: float, alpha: float,
                 n_states: int, n_actions: int, *, ratio: str = "future",
                 reverse: bool = False) -> np.ndarray:
    """The tutorial's constant-α off-policy MC; ``ratio``/``reverse`` give classic mistakes.

    ``ratio``: "future" (the tutorial's Π_{τ=t+1}^{T−1}), "including_t" (Π_{τ=t}^{T−1}),
    "past" (Π_{τ=0}^{t−1}, accumulated from the start), "inverted" (b/π), "none" (ρ = 1).
    ``reverse`` updates t = T−1 … 0 instead of t = 0 … T−1.
    """
    pi = np.asarray(target_probs, dtype=float)
    b = np.asarray(behavior_probs, dtype=float)
    Q = np.zeros((n_states, n_actions))
    for states, actions, rewards in episodes:
        T = len(actions)
        G = discounted_returns(rewards, gamma)
        w = pi[states[:-1], actions] / b[states[:-1], actions]
        if ratio == "inverted":
            w = 1.0 / w
        steps = range(T - 1, -1, -1) if reverse else range(T)
        for t in steps:
            if ratio in ("future", "inverted"):
                rho = np.prod(w[t + 1:])
            elif ratio == "including_t":
                rho = np.prod(w[t:])
            elif ratio == "past":
                rho = np.prod(w[:t])
            else:
                rho = 1.0
            x, u = states[t], actions[t]
            Q[x, u] += alpha * (rho * G[t] - Q[x, u])
    return Q


def random_episodes(rng: np.random.Generator, n_states: int, n_actions: int, n_episodes: int,
                    max_len: int = 12) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Episodes that revisit state-action pairs and end in the terminal state S − 1.

    States 0 … S − 2 are visited (few of them, so pairs repeat); the last transition enters
    S − 1, which never appears before it. Some episodes have a single step.
    """
    episodes = []
    for i in range(n_episodes):
        K = 1 if i % 5 == 0 else int(rng.integers(2, max_len + 1))
        states = np.append(rng.integers(0, n_states - 1, size=K), n_states - 1)
        actions = rng.integers(0, n_actions, size=K)
        rewards = np.round(rng.uniform(-1.0, 2.0, size=K), 3)
        episodes.append((states.astype(np.int64), actions.astype(np.int64), rewards))
    return episodes


def cleaning_robot_episodes() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Trials of the cleaning robot (states 0..5; 0 = left, 1 = right), as in the lecture.

    From x₀ = 2 or 3, with wandering that revisits pairs, ending in the terminal 0 or 5.
    """
    def trial(x0, actions):
        states, rewards = [x0], []
        for u in actions:
            x = states[-1]
            rewards.append(1.0 if (x, u) == (1, 0) else 5.0 if (x, u) == (4, 1) else 0.0)
            states.append(x - 1 if u == 0 else x + 1)
        return (np.array(states, dtype=np.int64), np.array(actions, dtype=np.int64),
                np.array(rewards))

    return [trial(3, [1, 1]), trial(2, [0, 0]), trial(2, [1, 0, 1, 1, 1]),
            trial(3, [0, 1, 0, 0, 0]), trial(3, [1, 0, 1, 0, 0, 1, 1, 1])]


# --------------------------------------------------------------------------------------------
# Binomial and normal bounds
# --------------------------------------------------------------------------------------------


def binomial_interval(n: int, p: float, delta: float) -> tuple[int, int]:
    """[lo, hi] with P(X < lo) ≤ δ and P(X > hi) ≤ δ for X ~ Binomial(n, p) (exact)."""
    return int(stats.binom.ppf(delta, n, p)), int(stats.binom.isf(delta, n, p))


EPSILON_GREEDY_DELTA = 5e-5
"""Each tail of each action's count in the ε-greedy frequency tests."""


@dataclass(frozen=True)
class FrequencyCase:
    label: str
    q_values: np.ndarray
    epsilon: float
    n_calls: int
    first_seed: int

    @property
    def probs(self) -> np.ndarray:
        A = len(self.q_values)
        probs = np.full(A, self.epsilon / A)
        probs[int(np.argmax(self.q_values))] += 1.0 - self.epsilon
        return probs

    def intervals(self) -> list[tuple[int, int]]:
        return [binomial_interval(self.n_calls, float(p), EPSILON_GREEDY_DELTA)
                for p in self.probs]


FREQUENCY_CASES = (
    FrequencyCase("Q(x, ·) = (0.1, 0.5, −0.2, 0.3) (greedy action 1), ε = 0.5",
                  np.array([0.1, 0.5, -0.2, 0.3]), 0.5, 1000, 10_000),
    FrequencyCase("Q(x, ·) = (−1, −2, −0.5) (greedy action 2), ε = 1",
                  np.array([-1.0, -2.0, -0.5]), 1.0, 600, 20_000),
)

BANDIT_MEAN_Z = float(stats.norm.isf(1e-4))
"""|mean residual| ≤ z/√n: P(false fail) = 2·10⁻⁴ for n iid N(0, 1) residuals."""


def residual_bounds(n: int) -> tuple[float, float, float]:
    """(|mean| bound, lower and upper bound on Σ residual²) for n iid N(0, 1) residuals.

    Σ residual² ~ χ²_n exactly; each bound has a tail of 10⁻⁴, so the three fail a correct
    implementation with probability ≤ 4·10⁻⁴.
    """
    return (BANDIT_MEAN_Z / np.sqrt(n), float(stats.chi2.ppf(1e-4, n)),
            float(stats.chi2.isf(1e-4, n)))


# --------------------------------------------------------------------------------------------
# The learners' tests: mc_control and run_bandit
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ControlCase:
    label: str
    model: Model
    x0: tuple[int, ...]
    gamma: float
    epsilon: float
    n_episodes: int
    tolerance: float
    compared: np.ndarray  # bool (S, A): the entries compared (non-terminal states)

    @property
    def target(self) -> np.ndarray:
        return epsilon_greedy_fixed_point(self.model, self.gamma, self.epsilon)


def _model_non_absorbing() -> Model:
    """3 states, 2 actions; every transition ends the episode w.p. 0.25, into any state.

    Action 0 pays about +0.5, action 1 about +1.5: a learner that never explores keeps the
    first action it tried (Q = 0 elsewhere). γ = 0.6 with episodes of 4 steps on average
    tells a learner that ignores γ apart.
    """
    rng = np.random.default_rng(2024)
    S, A = 3, 2
    P = rng.dirichlet(np.ones(S), size=(S, A))
    R = np.empty((S, A, S))
    R[:, 0] = 0.5 + rng.uniform(-0.3, 0.3, size=(S, S))
    R[:, 1] = 1.5 + rng.uniform(-0.5, 0.5, size=(S, S))
    end = np.full((S, A, S), 0.25)
    return Model(P, R, end)


def _model_absorbing() -> Model:
    """4 states, 2 actions, state 3 terminal: entering it ends the episode.

    From x = 0 … 2, action 0 pays 0.1 + 0.15 x and goes on w.p. 0.85; action 1 pays nothing
    unless it reaches the terminal state (w.p. 0.4), which pays 2.
    """
    rng = np.random.default_rng(7)
    S, A = 4, 2
    P = np.zeros((S, A, S))
    P[:3, 0, :3] = rng.dirichlet(np.ones(3), size=3) * 0.85
    P[:3, 0, 3] = 0.15
    P[:3, 1, :3] = rng.dirichlet(np.ones(3), size=3) * 0.6
    P[:3, 1, 3] = 0.4
    P[3, :, 3] = 1.0
    R = np.zeros((S, A, S))
    R[:3, 0, :] = (0.1 + 0.15 * np.arange(3))[:, None]
    R[:3, 1, 3] = 2.0
    end = np.zeros((S, A, S))
    end[:, :, 3] = 1.0
    return Model(P, R, end)


def control_cases(alpha: float | None) -> tuple[ControlCase, ...]:
    """The UnknownMDP models mc_control is judged on (with averaging or constant α)."""
    tol = 0.5 if alpha is None else 0.65
    non_terminal = np.ones((4, 2), dtype=bool)
    non_terminal[3] = False
    return (
        ControlCase("an unknown 3-state MDP whose episodes end w.p. 0.25 on every transition "
                    "(into ordinary states), x₀ uniform over all states, γ = 0.6, ε = 0.3",
                    _model_non_absorbing(), (0, 1, 2), 0.6, 0.3, 1000, tol,
                    np.ones((3, 2), dtype=bool)),
        ControlCase("an unknown 4-state MDP with a terminal state 3, x₀ uniform over 0, 1, 2, "
                    "γ = 0.9, ε = 0.3", _model_absorbing(), (0, 1, 2), 0.9, 0.3, 1000, tol,
                    non_terminal),
    )


CONTROL_ALPHA = 0.02
"""The constant step size of the constant-α mc_control test."""


def control_error(Q, case: ControlCase) -> tuple[float, tuple[int, int]]:
    """max |Q − Q_ε| over the compared entries, and where it is largest."""
    diff = np.where(case.compared, np.abs(np.asarray(Q, dtype=float) - case.target), 0.0)
    where = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return float(diff[where]), (int(where[0]), int(where[1]))


def control_passes(Q, case: ControlCase) -> bool:
    return control_error(Q, case)[0] <= case.tolerance


BANDIT_BEST_ARM = {
    "true_means": np.array([0.2, -0.8, 0.5, 1.5, -0.3, 0.0, 0.4, -1.2, 0.1, -0.5]),
    "n_steps": 1000, "epsilon": 0.1, "n_runs": 10, "first_seed": 4242,
    "min_fraction": 0.75,
}
"""ε-greedy on a 10-armed bandit whose best arm (3) leads by 1: the fraction of optimal
actions in the last 500 steps of each run, pooled over n_runs runs, must reach min_fraction
(any correct ε-greedy reaches about 0.91 = 1 − ε + ε/10)."""


def best_arm_fraction(runs) -> float:
    """Pooled fraction of optimal actions in the second half of each run's actions."""
    best = int(np.argmax(BANDIT_BEST_ARM["true_means"]))
    half = BANDIT_BEST_ARM["n_steps"] // 2
    hits = [np.mean(np.asarray(actions)[half:] == best) for actions in runs]
    return float(np.mean(hits))
