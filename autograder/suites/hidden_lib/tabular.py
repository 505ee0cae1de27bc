"""The grader's own tabular dynamic programming, for the expected values of hidden tests.

A :class:`Model` is a finite MDP in which a transition may end the episode:
``end[x, u, x']`` is the probability that the transition x → x' under u terminates it. A
``TabularMDP`` is the special case where episodes end on entering a terminal state (which is
absorbing, so it makes no difference there). Values bootstrap only through transitions that
go on: Q(x, u) = Σ_x' P (R + γ (1 − end) V(x')).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Model:
    P: np.ndarray
    R: np.ndarray
    end: np.ndarray

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]

    def env_kwargs(self, x0) -> dict:
        """Keyword arguments for ``gym.make("rlcourse/UnknownMDP-v0", ...)``."""
        return {"P": self.P, "R": self.R, "end": self.end, "x0": x0}


def from_mdp(mdp) -> Model:
    """The model of a ``TabularMDP``: episodes end on entering a terminal state."""
    P = np.asarray(mdp.P)
    end = np.broadcast_to(np.asarray(mdp.terminal, dtype=float), P.shape).copy()
    return Model(P, np.asarray(mdp.R), end)


def as_model(model) -> Model:
    return model if isinstance(model, Model) else from_mdp(model)


def backup(model, next_values: np.ndarray, gamma: float) -> np.ndarray:
    """Σ_x' P[x, u, x'] (R[x, u, x'] + γ (1 − end[x, u, x']) next_values[x']), shape (S, A)."""
    m = as_model(model)
    return np.einsum("xuy,xuy->xu", m.P, m.R + gamma * (1.0 - m.end) * np.asarray(next_values))


def q_of_policy(model, policy: np.ndarray, gamma: float) -> np.ndarray:
    """Q^π exactly, for a deterministic policy h (S,) or a stochastic one π (S, A)."""
    m = as_model(model)
    S, A = m.n_states, m.n_actions
    policy = np.asarray(policy)
    probs = np.eye(A)[policy.astype(int)] if policy.ndim == 1 else policy
    # V(x) = Σ_u π(u|x) Q(x, u) solves V = ρ_π + γ C_π V, with C the continuing transitions.
    rho = np.einsum("xuy,xuy->xu", m.P, m.R)
    cont = m.P * (1.0 - m.end)
    rho_pi = np.einsum("xu,xu->x", probs, rho)
    cont_pi = np.einsum("xu,xuy->xy", probs, cont)
    V = np.linalg.solve(np.eye(S) - gamma * cont_pi, rho_pi)
    return backup(m, V, gamma)


def q_star(model, gamma: float) -> np.ndarray:
    """Q* by policy iteration with exact evaluation."""
    m = as_model(model)
    S = m.n_states
    h = np.zeros(S, dtype=int)
    for _ in range(1000):
        Q = q_of_policy(m, h, gamma)
        h_next = np.argmax(Q, axis=1)
        keep = Q[np.arange(S), h] >= Q.max(axis=1) - 1e-12
        h_next[keep] = h[keep]
        if np.array_equal(h_next, h):
            return Q
        h = h_next
    raise RuntimeError("policy iteration did not converge")


def epsilon_greedy_probs(Q: np.ndarray, epsilon: float) -> np.ndarray:
    """π(u|x) of the ε-greedy policy of Q: 1 − ε + ε/A on the greedy action, ε/A elsewhere."""
    Q = np.asarray(Q)
    S, A = Q.shape
    probs = np.full((S, A), epsilon / A)
    probs[np.arange(S), np.argmax(Q, axis=1)] += 1.0 - epsilon
    return probs


def epsilon_greedy_fixed_point(model, gamma: float, epsilon: float) -> np.ndarray:
    """The Q that SARSA (and ε-greedy Monte Carlo control) approach with ε fixed.

    It is the Q-function of the ε-greedy policy of itself, Q = Q^{ε-greedy(Q)}: the optimal
    ε-soft policy's (Sutton & Barto, §5.4), found by ε-soft policy iteration.
    """
    m = as_model(model)
    Q = q_of_policy(m, np.zeros(m.n_states, dtype=int), gamma)
    for _ in range(1000):
        Q_next = q_of_policy(m, epsilon_greedy_probs(Q, epsilon), gamma)
        if np.array_equal(np.argmax(Q_next, axis=1), np.argmax(Q, axis=1)):
            return Q_next
        Q = Q_next
    raise RuntimeError("ε-soft policy iteration did not converge")
