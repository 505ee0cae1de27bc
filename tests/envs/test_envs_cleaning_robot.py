# Test docstrings are the questions the tests answer, so they end in '?'.
# ruff: noqa: D400
"""The cleaning robot against the lecture's f and ρ."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the environments)
from envs import cleaning_robot_mdp

# (x, u) -> (f(x, u), ρ(x, u)), for u = −1 (action 0) and u = +1 (action 1), as in the lecture.
LECTURE_TABLE = {
    (0, -1): (0, 0.0), (0, 1): (0, 0.0),
    (1, -1): (0, 1.0), (1, 1): (2, 0.0),
    (2, -1): (1, 0.0), (2, 1): (3, 0.0),
    (3, -1): (2, 0.0), (3, 1): (4, 0.0),
    (4, -1): (3, 0.0), (4, 1): (5, 5.0),
    (5, -1): (5, 0.0), (5, 1): (5, 0.0),
}  # fmt: skip


def test_f_and_rho_match_the_lecture() -> None:
    """Do P and ρ give the lecture's f(x, u) and ρ(x, u) for all twelve (x, u)?"""
    mdp = cleaning_robot_mdp()
    assert (mdp.n_states, mdp.n_actions) == (6, 2)
    for (x, u), (x_next, reward) in LECTURE_TABLE.items():
        a = {-1: 0, 1: 1}[u]
        expected_row = np.zeros(6)
        expected_row[x_next] = 1.0
        np.testing.assert_array_equal(mdp.P[x, a], expected_row, err_msg=f"f({x}, {u})")
        assert mdp.rho[x, a] == reward, f"ρ({x}, {u})"
        assert mdp.R[x, a, x_next] == reward
    np.testing.assert_array_equal(mdp.terminal, [True, False, False, False, False, True])


def test_trash_episode() -> None:
    """Does always moving right from x0 = 4 collect the trash (+5) and terminate in one step?"""
    env = gym.make("rlcourse/CleaningRobot-v0", x0=4)
    x, _ = env.reset(seed=0)
    assert x == 4
    assert env.step(1) == (5, 5.0, True, False, {})


def test_x0_tuple_draws_only_those_states() -> None:
    """With x0=(2, 3), are the start states exactly 2 and 3, both of them drawn?"""
    env = gym.make("rlcourse/CleaningRobot-v0", x0=(2, 3))
    starts = {env.reset(seed=seed)[0] for seed in range(100)}
    assert starts == {2, 3}


def test_default_x0_draws_every_nonterminal_state() -> None:
    """By default, does an episode start in each of the non-terminal cells 1..4?"""
    env = gym.make("rlcourse/CleaningRobot-v0")
    starts = {env.reset(seed=seed)[0] for seed in range(100)}
    assert starts == {1, 2, 3, 4}


@pytest.mark.parametrize("x0", [0, 5, 6, -1, (), (2, 9), (2.0,)])
def test_bad_x0_is_refused(x0) -> None:
    """Are start states that are terminal, out of range or not integers refused?"""
    with pytest.raises(ValueError, match="x0"):
        gym.make("rlcourse/CleaningRobot-v0", x0=x0)
