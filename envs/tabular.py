"""Finite MDPs given by their model, and a gymnasium environment that samples from one.

A :class:`TabularMDP` holds the model a dynamic-programming algorithm needs: the transition
probabilities ``P[x, u, x']`` and the reward of each transition ``R[x, u, x']`` (the lecture's
ρ̃(x, u, x')). Terminal states loop on themselves with probability 1 and reward 0, so an
algorithm can back values up through them without a special case. A deterministic MDP
(x' = f(x, u), r = ρ(x, u)) is the special case where every row ``P[x, u]`` is one-hot.

A :class:`TabularEnv` turns such a model into an environment that a model-free (RL) algorithm
interacts with, one sampled transition at a time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

ROW_SUM_TOLERANCE = 1e-9
"""How far a row ``P[x, u]`` may sum from 1 and still count as a probability distribution."""


def _read_only_copy(values: Any, dtype: type, name: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=dtype, copy=True)
    except (TypeError, ValueError) as error:
        raise ValueError(
            f"TabularMDP: {name} must be convertible to a {dtype.__name__} array: {error}"
        ) from error
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class TabularMDP:
    """The model of a finite Markov decision process, with S states and A actions.

    - ``P``, (S, A, S): transition probabilities, ``P[x, u, x']`` = Pr(x_{k+1} = x' | x_k = x,
      u_k = u); each row ``P[x, u]`` sums to 1.
    - ``R``, (S, A, S): the reward of each transition, ``R[x, u, x']`` = ρ̃(x, u, x'), the
      reward r_{k+1} received when applying u in x leads to x'.
    - ``terminal``, (S,) bool: True where x is terminal. A terminal state cannot be left and
      earns nothing: ``P[x, u, x] == 1`` and ``R[x, u, x] == 0`` for every action u.

    The arrays are stored as read-only float64 (bool for ``terminal``) copies, so a model can be
    shared between algorithms without one of them changing it for the others. Invalid models
    raise ``ValueError`` on construction.
    """

    P: np.ndarray
    R: np.ndarray
    terminal: np.ndarray

    def __post_init__(self) -> None:
        """Copy the arrays, make them read-only and check that they form a valid MDP."""
        P = _read_only_copy(self.P, np.float64, "P")
        R = _read_only_copy(self.R, np.float64, "R")
        terminal_given = np.asarray(self.terminal)
        if terminal_given.dtype != np.bool_:
            raise ValueError(
                f"TabularMDP: terminal must be a bool array (True for terminal states), got "
                f"dtype {terminal_given.dtype}; use e.g. np.array([True, False, ...])"
            )
        terminal = _read_only_copy(terminal_given, np.bool_, "terminal")
        _validate(P, R, terminal)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "terminal", terminal)

    @property
    def n_states(self) -> int:
        """S, the number of states."""
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        """A, the number of actions."""
        return self.P.shape[1]

    @cached_property
    def rho(self) -> np.ndarray:
        """(S, A) expected reward ρ(x, u) = Σ_x' P[x, u, x'] R[x, u, x'] (read-only).

        For a deterministic MDP this is the lecture's reward function ρ(x, u).
        """
        rho = np.einsum("xuy,xuy->xu", self.P, self.R)
        rho.setflags(write=False)
        return rho


def _validate(P: np.ndarray, R: np.ndarray, terminal: np.ndarray) -> None:
    if P.ndim != 3 or P.shape[0] != P.shape[2] or P.shape[0] == 0 or P.shape[1] == 0:
        raise ValueError(
            f"TabularMDP: P has shape {P.shape}, expected (S, A, S) with S, A >= 1: "
            "P[x, u, x'] is the probability of reaching x' when applying u in x"
        )
    n_states, n_actions, _ = P.shape
    if R.shape != P.shape:
        raise ValueError(
            f"TabularMDP: R has shape {R.shape}, expected {P.shape} like P: "
            "one reward R[x, u, x'] per transition"
        )
    if terminal.shape != (n_states,):
        raise ValueError(
            f"TabularMDP: terminal has shape {terminal.shape}, expected ({n_states},): "
            "one flag per state"
        )
    if not np.all(np.isfinite(P)) or not np.all(np.isfinite(R)):
        raise ValueError("TabularMDP: P and R must be finite (no nan or inf entries)")
    if np.any(P < 0):
        x, u, y = np.argwhere(P < 0)[0]
        raise ValueError(
            f"TabularMDP: P[{x}, {u}, {y}] = {P[x, u, y]} is negative; "
            "transition probabilities must be >= 0"
        )
    row_sums = P.sum(axis=2)
    bad_rows = np.argwhere(np.abs(row_sums - 1.0) > ROW_SUM_TOLERANCE)
    if bad_rows.size:
        x, u = bad_rows[0]
        raise ValueError(
            f"TabularMDP: row P[{x}, {u}] sums to {float(row_sums[x, u])!r}, expected 1 (within "
            f"{ROW_SUM_TOLERANCE}): the next state after applying action {u} in state {x} "
            f"must have a probability distribution ({len(bad_rows)} bad row(s) in all)"
        )
    for x in np.flatnonzero(terminal):
        for u in range(n_actions):
            if abs(P[x, u, x] - 1.0) > ROW_SUM_TOLERANCE:
                raise ValueError(
                    f"TabularMDP: state {x} is terminal but P[{x}, {u}, {x}] = {P[x, u, x]}; "
                    "a terminal state must loop on itself with probability 1 under every action"
                )
            if R[x, u, x] != 0.0:
                raise ValueError(
                    f"TabularMDP: state {x} is terminal but R[{x}, {u}, {x}] = {R[x, u, x]}; "
                    "a terminal state earns reward 0, so that its value is 0"
                )


def _as_start_states(x0: int | Sequence[int], mdp: TabularMDP) -> tuple[int, ...]:
    """Turn a start state or a sequence of start states into a validated tuple of ints."""
    raw = (x0,) if isinstance(x0, int | np.integer) else tuple(x0)
    if not raw:
        raise ValueError("x0 is empty: give a start state or a non-empty tuple of start states")
    start_states = []
    for x in raw:
        if not isinstance(x, int | np.integer) or isinstance(x, bool):
            raise ValueError(f"x0 contains {x!r}; start states are integers 0..{mdp.n_states - 1}")
        if not 0 <= x < mdp.n_states:
            raise ValueError(
                f"x0 contains {x}, which is not a state: states are 0..{mdp.n_states - 1}"
            )
        if mdp.terminal[x]:
            raise ValueError(
                f"x0 contains the terminal state {x}; an episode starting there would have "
                "nothing to learn, so start from non-terminal states"
            )
        start_states.append(int(x))
    return tuple(start_states)


class TabularEnv(gym.Env[int, int]):
    """An environment that samples transitions from a :class:`TabularMDP`.

    Observations are states x ∈ {0, …, S − 1} and actions are u ∈ {0, …, A − 1}, both
    ``Discrete``. ``reset`` draws x_0 uniformly from the start states, ``step(u)`` samples
    x_{k+1} ~ P[x_k, u] and returns r_{k+1} = R[x_k, u, x_{k+1}]; ``terminated`` is True when
    x_{k+1} is terminal. Episodes are never truncated here: time limits come from the
    registration (``max_episode_steps``).

    The model is exposed as ``env.unwrapped.mdp`` for educational purposes, so that
    dynamic-programming solutions can be checked against what an RL agent learns.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, mdp: TabularMDP, x0: int | Sequence[int]) -> None:
        """Wrap ``mdp``; each episode starts in a state drawn uniformly from ``x0``."""
        self.mdp = mdp
        self.start_states = _as_start_states(x0, mdp)
        self.observation_space = spaces.Discrete(mdp.n_states)
        self.action_space = spaces.Discrete(mdp.n_actions)
        self._state: int | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        """Start an episode in x_0, drawn uniformly from the start states with ``np_random``."""
        super().reset(seed=seed)
        index = int(self.np_random.integers(len(self.start_states)))
        self._state = self.start_states[index]
        return self._state, {}

    def step(self, action: int) -> tuple[int, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply u in x_k: sample x_{k+1} ~ P[x_k, u] and receive r_{k+1} = R[x_k, u, x_{k+1}]."""
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before step(): there is no current state")
        if not self.action_space.contains(action):
            raise ValueError(
                f"action {action!r} is not in {self.action_space}: "
                f"actions are integers 0..{self.mdp.n_actions - 1}"
            )
        x, u = self._state, int(action)
        x_next = int(self.np_random.choice(self.mdp.n_states, p=self.mdp.P[x, u]))
        reward = float(self.mdp.R[x, u, x_next])
        terminated = bool(self.mdp.terminal[x_next])
        self._state = x_next
        return x_next, reward, terminated, False, {}
