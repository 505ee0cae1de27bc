# Test docstrings are the questions the tests answer, so they end in '?'.
# ruff: noqa: D400
"""The random walk against Sutton & Barto's Example 6.2."""

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from envs import random_walk_mdp


def test_chain_structure() -> None:
    """Are there 7 states, 0 and 6 terminal, deterministic steps and reward 1 only at 6?"""
    mdp = random_walk_mdp()
    assert (mdp.n_states, mdp.n_actions) == (7, 2)
    np.testing.assert_array_equal(mdp.terminal, [True] + [False] * 5 + [True])
    for x in range(1, 6):
        assert mdp.P[x, 0, x - 1] == 1.0 and mdp.P[x, 1, x + 1] == 1.0
    expected_rho = np.zeros((7, 2))
    expected_rho[5, 1] = 1.0
    np.testing.assert_array_equal(mdp.rho, expected_rho)


def test_true_values_under_equiprobable_policy() -> None:
    """Are the undiscounted values of the equiprobable policy 1/6, 2/6, ..., 5/6?"""
    mdp = random_walk_mdp()
    pi = np.full((mdp.n_states, mdp.n_actions), 0.5)
    P_pi = np.einsum("xu,xuy->xy", pi, mdp.P)
    r_pi = np.einsum("xu,xu->x", pi, mdp.rho)
    inner = ~mdp.terminal  # terminal values are 0, so solve for the non-terminal ones
    A = np.eye(inner.sum()) - P_pi[np.ix_(inner, inner)]
    v = np.linalg.solve(A, r_pi[inner])
    np.testing.assert_allclose(v, np.arange(1, 6) / 6, atol=1e-12)


def test_episodes_start_in_the_centre() -> None:
    """Does every episode start in state 3 (C)?"""
    env = gym.make("rlcourse/RandomWalk-v0")
    assert {env.reset(seed=seed)[0] for seed in range(20)} == {3}


def test_walking_right_reaches_reward() -> None:
    """Does stepping right three times from the centre earn 1 and terminate at 6?"""
    env = gym.make("rlcourse/RandomWalk-v0")
    env.reset(seed=0)
    steps = [env.step(1) for _ in range(3)]
    assert [s[0] for s in steps] == [4, 5, 6]
    assert [s[1] for s in steps] == [0.0, 0.0, 1.0]
    assert [s[2] for s in steps] == [False, False, True]
