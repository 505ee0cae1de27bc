"""Hidden smoke tests of the trainers on the lecture's Humanoid-v5.

A short run of each trainer (too short to learn anything) must still give an act whose actions,
on the Humanoid's own observations, are finite, of shape (17,) and within the action space
Box(−0.4, 0.4, (17,)): the grader plays them as they are.
"""

import gymnasium as gym
import numpy as np
import pytest

from autograder.boundary import Env, Handle
from autograder.feedback import fail
from autograder.rollout import play

HUMANOID = "Humanoid-v5"
SHORT_RUN = {"train_ppo": 1_000, "train_sac": 600}


def humanoid_observations(n_episodes: int = 3, steps: int = 20) -> list[np.ndarray]:
    """Observations of seeded episodes under random torques: upright and falling states."""
    env = gym.make(HUMANOID)
    env.action_space.seed(5)
    observations = []
    for i in range(n_episodes):
        obs, _ = env.reset(seed=500 + i)
        for _ in range(steps):
            observations.append(np.asarray(obs, dtype=np.float64))
            obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                break
    env.close()
    return observations


def _check_humanoid_actions(student, function: str) -> None:
    budget = SHORT_RUN[function]
    case = f"{HUMANOID}, a short run of {budget} steps"
    act = getattr(student, function)(Env(HUMANOID, seed=3), budget, 3)
    observations = humanoid_observations()
    batch = [(obs,) for obs in observations]
    actions = act.map(batch, timeout=30) if isinstance(act, Handle) else [act(*b) for b in batch]
    for k, action in enumerate(actions):
        try:
            value = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise fail(function, case, f"act returned {type(action).__name__}, expected an "
                       "array of 17 torques") from None
        if value.shape != (17,):
            raise fail(function, case, f"act returned an action of shape {value.shape} for "
                       f"observation {k}, expected (17,)")
        if not np.all(np.isfinite(value)):
            raise fail(function, case, f"act returned a non-finite action for observation {k}")
        if np.any(np.abs(value) > 0.4 + 1e-6):
            raise fail(function, case, f"act returned torques up to {np.abs(value).max():.3g} "
                       f"for observation {k}, outside the action space Box(−0.4, 0.4, (17,)): "
                       "clip, or squash and scale, to the bounds")
    play(act, HUMANOID, 2, 900, function=f"{function}'s act", timeout=30)


@pytest.mark.function("train_ppo")
@pytest.mark.points(1)
@pytest.mark.timeout(120)
def test_train_ppo_humanoid_short_run(student):
    """After a short PPO run on Humanoid-v5, are the actions finite, (17,), within ±0.4?"""
    _check_humanoid_actions(student, "train_ppo")


@pytest.mark.function("train_sac")
@pytest.mark.points(1)
@pytest.mark.timeout(120)
def test_train_sac_humanoid_short_run(student):
    """After a short SAC run on Humanoid-v5, are the actions finite, (17,), within ±0.4?"""
    _check_humanoid_actions(student, "train_sac")
