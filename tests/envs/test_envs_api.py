# Test docstrings are the questions the tests answer, so they end in '?'.
# ruff: noqa: D400
"""Properties every course environment shares: gymnasium's API, seeding and a valid model."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs
from envs import COURSE_ENV_IDS, MODEL_ENV_IDS, TABULAR_ENV_IDS, TabularMDP


@pytest.mark.parametrize("env_id", COURSE_ENV_IDS)
def test_check_env_passes(env_id: str) -> None:
    """Does every course environment pass gymnasium's check_env, without a warning?"""
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Only a recommendation, made for neural policies: the LQ system's u is a velocity.
        warnings.filterwarnings("ignore", message=".*symmetric and normalized")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def _rollout(env: gym.Env, seed: int, actions: np.ndarray) -> list[tuple]:
    trajectory = []
    observation, _ = env.reset(seed=seed)
    for action in actions:
        next_observation, reward, terminated, truncated, _ = env.step(int(action))
        trajectory.append(
            (observation, int(action), reward, next_observation, terminated, truncated)
        )
        observation = next_observation
        if terminated or truncated:
            observation, _ = env.reset()
    return trajectory


@pytest.mark.parametrize("env_id", TABULAR_ENV_IDS)
def test_same_seed_same_trajectory(env_id: str) -> None:
    """Do two environments reset with the same seed and fed the same actions agree exactly?"""
    first, second = gym.make(env_id), gym.make(env_id)
    actions = np.random.default_rng(0).integers(first.action_space.n, size=300)
    trajectory = _rollout(first, 123, actions)
    assert trajectory == _rollout(second, 123, actions)
    assert any(step[4] or step[5] for step in trajectory), "the rollout should end an episode"


@pytest.mark.parametrize("env_id", MODEL_ENV_IDS)
def test_model_is_exposed_and_valid(env_id: str) -> None:
    """Does env.unwrapped.mdp match the spaces, with every row of P a distribution?"""
    env = gym.make(env_id)
    mdp = env.unwrapped.mdp
    assert isinstance(mdp, TabularMDP)
    assert (mdp.n_states, mdp.n_actions) == (env.observation_space.n, env.action_space.n)
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0, atol=1e-12)
    assert np.all(mdp.P >= 0)
    assert not mdp.P.flags.writeable and not mdp.R.flags.writeable


@pytest.mark.parametrize("env_id", MODEL_ENV_IDS)
def test_steps_follow_the_model(env_id: str) -> None:
    """Is every sampled x' possible under P, rewarded R[x, u, x'], terminated iff terminal?"""
    env = gym.make(env_id)
    mdp = env.unwrapped.mdp
    rng = np.random.default_rng(1)
    x, _ = env.reset(seed=7)
    for _ in range(500):
        u = int(rng.integers(mdp.n_actions))
        x_next, reward, terminated, truncated, info = env.step(u)
        assert env.observation_space.contains(x_next)
        assert mdp.P[x, u, x_next] > 0
        assert reward == mdp.R[x, u, x_next]
        assert terminated == mdp.terminal[x_next]
        assert info == {}
        x = x_next
        if terminated or truncated:
            x, _ = env.reset()


def test_time_limits_come_from_the_registration() -> None:
    """Does each registration set the time limit (100, 200, 1000, 500 steps)?"""
    limits = {env_id: gym.spec(env_id).max_episode_steps for env_id in TABULAR_ENV_IDS}
    assert limits == {
        "rlcourse/CleaningRobot-v0": 100,
        "rlcourse/RecyclingRobot-v0": 200,
        "rlcourse/RandomWalk-v0": 1000,
        "rlcourse/UnknownMDP-v0": 500,
    }


def test_continuing_task_is_truncated_not_terminated() -> None:
    """Does the recycling robot, which never terminates, end by truncation at 200 steps?"""
    env = gym.make("rlcourse/RecyclingRobot-v0")
    env.reset(seed=0)
    for k in range(1, 201):
        _, _, terminated, truncated, _ = env.step(0)
        assert not terminated
        assert truncated == (k == 200)


def test_reimport_does_not_warn() -> None:
    """Can envs be reloaded (as notebooks' autoreload does) without re-registering?"""
    import importlib

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.reload(envs)
    assert all(env_id in gym.registry for env_id in envs.COURSE_ENV_IDS)


def test_step_before_reset_is_an_error() -> None:
    """Does stepping before reset fail loudly instead of inventing a state?"""
    env = gym.make("rlcourse/CleaningRobot-v0", disable_env_checker=True)
    with pytest.raises(gym.error.ResetNeeded):
        env.unwrapped.step(0)


def test_invalid_action_is_an_error() -> None:
    """Does an action outside the action space raise ValueError?"""
    env = gym.make("rlcourse/CleaningRobot-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(2)
