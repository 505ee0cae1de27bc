"""The grader's models and statistics for 03_temporal_difference's hidden tests.

The learners' tests and ``benchmarks/false_fail_03.py`` both use what is here, so that the
false-fail rates the tests' docstrings state are measured on the tests' own statistics.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from autograder.suites.hidden_lib.tabular import (
    Model,
    epsilon_greedy_fixed_point,
    epsilon_greedy_probs,
    from_mdp,
    q_of_policy,
    q_star,
)

LEFT, RIGHT = 0, 1


def ring_model() -> Model:
    """A deterministic chain 0 … 4 whose ends are exits into NON-absorbing states.

    Left moves x → x − 1 and right x → x + 1, reward 0, except: at x = 2 left earns −6 (a
    "cliff" next to the path, which an ε-greedy learner respects and Q* ignores); left at x = 0
    ends the episode with reward +1, and right at x = 4 ends it with reward +4. Both exits land
    in the state at the other end (x' = 4 and x' = 0), which is NOT absorbing: a learner that
    bootstraps from x' after the episode terminated adds γ V(x') there.
    """
    S = 5
    P = np.zeros((S, 2, S))
    R = np.zeros((S, 2, S))
    end = np.zeros((S, 2, S))
    for x in range(S):
        P[x, LEFT, (x - 1) % S] = 1.0
        P[x, RIGHT, (x + 1) % S] = 1.0
    R[0, LEFT, 4] = 1.0
    end[0, LEFT, 4] = 1.0
    R[4, RIGHT, 0] = 4.0
    end[4, RIGHT, 0] = 1.0
    R[2, LEFT, 1] = -6.0
    return Model(P, R, end)


def random_walk_model() -> Model:
    """Sutton & Barto's 5-state random walk (Example 6.2), as the grader's Model."""
    import envs

    return from_mdp(envs.random_walk_mdp())


@dataclass(frozen=True)
class LearnerCase:
    """One input for a learner test: an environment, its model, and the learner's arguments.

    The tolerances are those of :func:`learner_passes`.
    """

    label: str
    env_id: str
    model: Model
    x0: tuple
    n_episodes: int
    alpha: float
    epsilon: float
    gamma: float
    q_atol: float
    bias_atol: float
    return_atol: float | None = None
    last_episodes: int = 200

    def env_kwargs(self) -> dict:
        if self.env_id == "rlcourse/UnknownMDP-v0":
            return self.model.env_kwargs(x0=self.x0)
        return {"x0": self.x0}


UNKNOWN = "rlcourse/UnknownMDP-v0"

LEARNER_CASES = (
    LearnerCase("a 5-state chain whose episodes end in NON-absorbing states (exits at both ends "
                "land at the other end), with a −6 cliff at x = 2, γ = 0.8, ε = 0.5, α = 0.1, "
                "300 episodes", UNKNOWN, ring_model(), (0, 1, 2, 3, 4), n_episodes=300,
                alpha=0.1, epsilon=0.5, gamma=0.8, q_atol=3.5, bias_atol=0.65, return_atol=2.0,
                last_episodes=150),
)

# n-step SARSA's Q wanders further on average (its targets sum n rewards), so its mean-error
# bound is wider; no wrong variant it must catch comes close to it (see variants_03).
N_STEP_CASES = tuple(replace(case, bias_atol=0.9) for case in LEARNER_CASES)


def cases_for(kind: str) -> tuple[LearnerCase, ...]:
    """The inputs of the convergence test of ``kind`` (sarsa, q_learning, n_step_sarsa)."""
    return N_STEP_CASES if kind == "n_step_sarsa" else LEARNER_CASES


def learner_target(kind: str, case: LearnerCase) -> np.ndarray:
    """The Q any correct learner approaches: Q* for Q-learning, else the ε-greedy fixed point."""
    if kind == "q_learning":
        return q_star(case.model, case.gamma)
    return epsilon_greedy_fixed_point(case.model, case.gamma, case.epsilon)


def expected_return(model: Model, probs: np.ndarray, x0: tuple) -> float:
    """The expected undiscounted return of the policy π (S, A) from x0 drawn uniformly."""
    Q = q_of_policy(model, probs, 1.0)
    V = np.einsum("xu,xu->x", probs, Q)
    return float(np.mean(V[list(x0)]))


def learner_statistic(Q, episode_returns, case: LearnerCase, target: np.ndarray) -> dict:
    """What a learner test checks, for one run.

    - ``q_error``: max over (x, u) of |Q(x, u) − target(x, u)|, which catches gross errors;
    - ``bias``: the mean over (x, u) of Q(x, u) − target(x, u), whose noise averages out, so
      that a learner with the wrong target (SARSA's fixed point for Q-learning or the other
      way round) shows;
    - ``return_error`` (where the case asks): |the mean of the last ``last_episodes`` episode
      returns − the expected undiscounted return of the ε-greedy policy of the returned Q from
      the start states|.
    """
    Q = np.asarray(Q, dtype=float)
    stats = {"q_error": float(np.abs(Q - target).max()), "bias": float(np.mean(Q - target)),
             "return_error": 0.0, "expected_return": float("nan"), "mean_return": float("nan")}
    if case.return_atol is not None:
        probs = epsilon_greedy_probs(Q, case.epsilon)
        expected = expected_return(case.model, probs, case.x0)
        mean = float(np.mean(np.asarray(episode_returns, dtype=float)[-case.last_episodes:]))
        stats.update(return_error=abs(mean - expected), expected_return=expected,
                     mean_return=mean)
    return stats


def learner_passes(stats: dict, case: LearnerCase) -> bool:
    ok = stats["q_error"] <= case.q_atol and abs(stats["bias"]) <= case.bias_atol
    if case.return_atol is not None:
        ok = ok and stats["return_error"] <= case.return_atol
    return ok


# ----------------------------------------------------------------------------------------
# TD(0) prediction


@dataclass(frozen=True)
class PredictionCase:
    """One input for a td0_prediction test, with the true values V^π it should approach."""

    label: str
    env_id: str
    model: Model
    x0: tuple
    policy_probs: np.ndarray
    n_episodes: int
    alpha: float
    gamma: float
    v_init: float
    v_atol: float

    def env_kwargs(self) -> dict:
        if self.env_id == "rlcourse/UnknownMDP-v0":
            return self.model.env_kwargs(x0=self.x0)
        return {}

    def true_values(self) -> np.ndarray:
        Q = q_of_policy(self.model, self.policy_probs, self.gamma)
        return np.einsum("xu,xu->x", self.policy_probs, Q)


PREDICTION_CASES = (
    PredictionCase("the random walk (Example 6.2), the equiprobable policy, γ = 1, α = 0.05, "
                   "v_init = 0.5, 100 episodes", "rlcourse/RandomWalk-v0", random_walk_model(),
                   (3,), np.full((7, 2), 0.5), n_episodes=100, alpha=0.05, gamma=1.0,
                   v_init=0.5, v_atol=0.3),
)


def prediction_error(V, case: PredictionCase) -> float:
    """max over the non-terminal states x of |V(x) − V^π(x)|."""
    V = np.asarray(V, dtype=float)
    live = ~terminal_states(case)
    return float(np.abs(V - case.true_values())[live].max())


def terminal_states(case) -> np.ndarray:
    """The absorbing terminal states of a model (none for the grader's UnknownMDP models)."""
    m = case.model
    S = m.n_states
    absorbing = np.array([np.all(m.P[x, :, x] == 1.0) and np.all(m.end[x, :, x] == 1.0)
                          for x in range(S)])
    return absorbing


N_STEP = 3
"""The n of n_step_sarsa's convergence test."""


def case_seed(seed: int, index: int) -> int:
    """The seed of the environment and of ``rng`` for input ``index`` of a test run ``seed``."""
    return 100 * seed + index


# ----------------------------------------------------------------------------------------
# Exact one-action chains


def chain_model(rewards):
    """A one-action chain 0 → 1 → … → K−1 → 0 with the given rewards; the last step ends it.

    The episode ends on the transition back into state 0, which is NOT absorbing: it is where
    every episode starts. With one action there is nothing to choose, so every correct learner
    computes the same Q, whatever its random draws.
    """
    K = len(rewards)
    P = np.zeros((K, 1, K))
    R = np.zeros((K, 1, K))
    end = np.zeros((K, 1, K))
    for x in range(K):
        P[x, 0, (x + 1) % K] = 1.0
        R[x, 0, (x + 1) % K] = rewards[x]
    end[K - 1, 0, 0] = 1.0
    return {"P": P, "R": R, "end": end, "x0": 0}


def chain_q(rewards, n, n_episodes, alpha, gamma, *, bootstrap_terminal=False, averaging=True,
            exponent_offset=0, reward_offset=0):
    """Q (K,) of n-step SARSA (n = 1: SARSA and Q-learning) on :func:`chain_model`, exactly.

    The pairs are updated in the order of the steps, each target using the current Q; the
    keyword arguments make the classic mistakes, for the feedback.
    """
    K = len(rewards)
    Q = np.zeros(K)
    for _ in range(n_episodes):
        for tau in range(K):
            last = min(tau + n, K)
            G = sum(gamma ** (i - tau - 1) * rewards[i - 1]
                    for i in range(tau + 1, last + 1 - reward_offset))
            if tau + n < K or bootstrap_terminal:
                G += gamma ** (last - tau - exponent_offset) * Q[last % K]
            Q[tau] = Q[tau] + alpha * (G - Q[tau]) if averaging else G
    return Q
