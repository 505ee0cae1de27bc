"""rlcourse/LinearQuadratic-v0: the lecture's ẋ = u with cost x² + 0.1u², Euler-discretised."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.suites.hidden_lib import lqr


def test_steps_are_euler_steps_with_the_lecture_cost():
    """Is x' = x + Δt u and the reward −(x² + 0.1u²)Δt, computed from the state before?"""
    env = gym.make("rlcourse/LinearQuadratic-v0", dt=0.1, horizon=3, x0=2.0)
    x, _ = env.reset(seed=0)
    assert x.shape == (1,) and x.dtype == np.float64 and x[0] == 2.0
    x1, r, terminated, truncated, _ = env.step(np.array([-1.5]))
    assert x1[0] == pytest.approx(2.0 - 0.15)
    assert r == pytest.approx(-(4.0 + 0.1 * 2.25) * 0.1)
    assert not terminated and not truncated


def test_episodes_are_truncated_after_the_horizon():
    """Does an episode end by truncation after exactly `horizon` steps, never terminating?"""
    env = gym.make("rlcourse/LinearQuadratic-v0", horizon=7)
    env.reset(seed=1)
    ends = [env.step(np.array([0.3]))[2:4] for _ in range(7)]
    assert [t for t, _ in ends] == [False] * 7
    assert [t for _, t in ends] == [False] * 6 + [True]


def test_a_pair_of_start_states_is_a_seeded_uniform_draw():
    """With x0 = (low, high), is x₀ uniform in the interval and fixed by the seed?"""
    env = gym.make("rlcourse/LinearQuadratic-v0", x0=(-1.0, 1.0))
    starts = [env.reset(seed=s)[0][0] for s in range(200)]
    assert min(starts) >= -1.0 and max(starts) <= 1.0 and np.std(starts) > 0.4
    assert env.reset(seed=5)[0][0] == starts[5]


def test_expected_return_matches_simulation():
    """Does the grader's closed-form E[return] of N(θx, σ²) match 20000 simulated episodes?

    The standard error of the simulated mean is below 0.002 here, so 0.01 is 5 of them.
    """
    theta, sigma, dt, horizon = -1.7, 0.5, 0.2, 5
    rng = np.random.default_rng(0)
    x = np.ones(20000)
    total = np.zeros_like(x)
    for _ in range(horizon):
        u = theta * x + sigma * rng.standard_normal(x.size)
        total -= (x**2 + 0.1 * u**2) * dt
        x = x + dt * u
    assert total.mean() == pytest.approx(lqr.expected_return(theta, sigma, dt, horizon),
                                         abs=0.01)


def test_best_gain_tends_to_minus_sqrt_10():
    """Does the best gain approach the lecture's θ* = −√10 as Δt → 0 over a long horizon?"""
    assert lqr.best_gain(0.0, dt=0.001, horizon=20_000) == pytest.approx(-np.sqrt(10), abs=0.01)
    default = lqr.best_gain(0.5)
    grid = np.linspace(-6, 0, 6001)
    values = [lqr.expected_return(t, 0.5) for t in grid]
    assert default == pytest.approx(grid[int(np.argmax(values))], abs=2e-3)
