"""Playing a trained policy on the grader's own environments.

A trainer returns ``act(obs) -> action``. The grader never trusts what a submission says about
its own returns: it builds and seeds the environments here, asks ``act`` only for actions,
checks every action, and adds up the rewards itself. ``act`` is either a handle to a callable
kept in the worker (the grader's case) or a plain callable (a public check in the student's
kernel). With a handle, the episodes run side by side and each step asks for the actions of
all running episodes in one exchange with the worker.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from autograder.boundary import Handle


class BadAction(Exception):
    """``act`` answered something that is not an action of the environment."""


def play(act: Callable | Handle, env_id: str, n_episodes: int, seed: int, *,
         kwargs: dict | None = None, function: str = "act",
         timeout: float | None = None) -> np.ndarray:
    """The undiscounted return of each of ``n_episodes`` episodes of ``act`` on ``env_id``.

    Episode i starts from ``env.reset(seed=seed + i)`` and ends at termination or truncation
    (the registered time limit). Box actions are clipped to the action space; anything that is
    not an action raises :class:`BadAction` naming the episode and step.
    """
    envs = [gym.make(env_id, **(kwargs or {})) for _ in range(n_episodes)]
    observations = [env.reset(seed=seed + i)[0] for i, env in enumerate(envs)]
    returns = np.zeros(n_episodes)
    running = list(range(n_episodes))
    step = 0
    try:
        while running:
            batch = [(np.asarray(observations[i]),) for i in running]  # as the env gives them
            if isinstance(act, Handle):
                actions = act.map(batch, timeout=timeout)
            else:
                actions = [act(*args) for args in batch]
            still = []
            for i, action in zip(running, actions, strict=True):
                action = _checked(action, envs[i].action_space, function, i, step)
                observation, reward, terminated, truncated, _ = envs[i].step(action)
                returns[i] += float(reward)
                observations[i] = observation
                if not (terminated or truncated):
                    still.append(i)
            running = still
            step += 1
    finally:
        for env in envs:
            env.close()
    return returns


def random_returns(env_id: str, n_episodes: int, seed: int, *,
                   kwargs: dict | None = None) -> np.ndarray:
    """The returns of uniformly random play, seeded like :func:`play`."""
    rng = np.random.default_rng(seed)
    space = gym.make(env_id, **(kwargs or {})).action_space
    space.seed(int(rng.integers(2**31)))
    return play(lambda obs: space.sample(), env_id, n_episodes, seed, kwargs=kwargs)


def _checked(action: Any, space: gym.Space, function: str, episode: int, step: int) -> Any:
    where = f"{function} on episode {episode + 1}, step {step + 1}"
    if isinstance(space, gym.spaces.Discrete):
        value = np.asarray(action)
        if value.size != 1 or value.dtype.kind not in "iub" and not (
                value.dtype.kind == "f" and float(value.reshape(-1)[0]).is_integer()):
            raise BadAction(f"{where} returned {action!r}; an action is one int in "
                            f"0 … {space.n - 1}")
        action = int(value.reshape(-1)[0])
        if not 0 <= action - int(space.start) < space.n:
            raise BadAction(f"{where} returned {action}; an action is one int in "
                            f"{space.start} … {space.start + space.n - 1}")
        return action
    if isinstance(space, gym.spaces.Box):
        value = np.asarray(action, dtype=np.float64)
        if value.size != int(np.prod(space.shape)):
            raise BadAction(f"{where} returned an action of shape {value.shape}; the action "
                            f"space is {space}")
        value = value.reshape(space.shape)
        if not np.all(np.isfinite(value)):
            raise BadAction(f"{where} returned a non-finite action {value}")
        return np.clip(value, space.low, space.high).astype(space.dtype)
    raise BadAction(f"{where}: the grader cannot check actions of {space}")
