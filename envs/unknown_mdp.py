"""A finite MDP that an agent can only learn by interacting with it."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class UnknownMDPEnv(gym.Env):
    """A finite MDP whose model the agent does not get to read.

    ## Description

    The grader hands this environment to learning algorithms (Monte Carlo control, SARSA,
    Q-learning) so that they must learn from sampled transitions: unlike the course's other
    tabular environments it has no ``mdp`` attribute. Its episodes may also end on a
    transition into an ordinary, non-absorbing state, which is how a learner that bootstraps
    from the state where an episode terminated gets caught.

    ## Action Space

    ``Discrete(A)``: the action index u.

    ## Observation Space

    | Num | Observation | Min | Max   |
    |-----|-------------|-----|-------|
    | 0   | the state x | 0   | S − 1 |

    ## Rewards

    ``R[x, u, x']`` for the transition from x to x' under u.

    ## Starting State

    Drawn uniformly from ``x0``.

    ## Episode End

    - Termination: a transition from x to x' under u ends the episode with probability
      ``end[x, u, x']``. The state x' need not be absorbing.
    - Truncation: the registration's time limit (500 steps).

    ## Arguments

    - ``P``: (S, A, S) transition probabilities, each row summing to 1.
    - ``R``: (S, A, S) rewards of the transitions.
    - ``end``: (S, A, S) probabilities that a transition ends the episode (default: never).
    - ``x0``: a start state or a sequence of start states drawn uniformly (default 0).

    Without ``P`` and ``R``, the model is a three-state chain whose last transition ends the
    episode.

    ## Version History

    - v0: initial version.
    """

    metadata = {"render_modes": []}

    def __init__(self, P: Any = None, R: Any = None, end: Any = None,
                 x0: int | Sequence[int] = 0):
        """Store the model where a learner is not meant to look."""
        if P is None or R is None:
            P, R, end = _chain()
        P = np.array(P, dtype=np.float64)
        R = np.array(R, dtype=np.float64)
        end = np.zeros_like(P) if end is None else np.array(end, dtype=np.float64)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or R.shape != P.shape or end.shape != P.shape:
            raise ValueError("UnknownMDPEnv: P, R and end must all have shape (S, A, S)")
        if np.any(P < 0) or not np.allclose(P.sum(axis=2), 1.0, atol=1e-9):
            raise ValueError("UnknownMDPEnv: each row P[x, u] must be a probability distribution")
        if np.any((end < 0) | (end > 1)):
            raise ValueError("UnknownMDPEnv: end holds probabilities, in [0, 1]")
        starts = (x0,) if np.isscalar(x0) else tuple(x0)
        if not starts or not all(0 <= int(x) < P.shape[0] for x in starts):
            raise ValueError(f"UnknownMDPEnv: start states must lie in 0..{P.shape[0] - 1}")
        self._model = (P, R, end)
        self._starts = tuple(int(x) for x in starts)
        self.observation_space = spaces.Discrete(P.shape[0])
        self.action_space = spaces.Discrete(P.shape[1])
        self._x: int | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode in one of the start states."""
        super().reset(seed=seed)
        self._x = self._starts[int(self.np_random.integers(len(self._starts)))]
        return self._x, {}

    def step(self, action: int) -> tuple[int, SupportsFloat, bool, bool, dict]:
        """Sample x' ~ P[x, u], the reward R[x, u, x'], and whether the episode ends."""
        if self._x is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        P, R, end = self._model
        x, u = self._x, int(action)
        x_next = int(self.np_random.choice(P.shape[2], p=P[x, u]))
        terminated = bool(self.np_random.random() < end[x, u, x_next])
        self._x = None if terminated else x_next
        return x_next, float(R[x, u, x_next]), terminated, False, {}


def _chain() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    P = np.zeros((3, 2, 3))
    R = np.zeros((3, 2, 3))
    end = np.zeros((3, 2, 3))
    for x in range(3):
        P[x, 0, max(x - 1, 0)] = 1.0
        P[x, 1, min(x + 1, 2)] = 1.0
    R[1, 1, 2] = 1.0
    end[1, 1, 2] = 1.0
    return P, R, end
