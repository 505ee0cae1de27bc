# Test docstrings are the questions the tests answer, so they end in '?'.
# ruff: noqa: D400
"""The recycling robot against Sutton & Barto's Example 3.3."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the environments)
from envs import recycling_robot_mdp

HIGH, LOW = 0, 1
SEARCH, WAIT, RECHARGE = 0, 1, 2


def test_transition_table_matches_the_book() -> None:
    """Does every (x, u, x') have the book's probability and reward, for generic arguments?"""
    alpha, beta, r_search, r_wait = 0.7, 0.4, 3.0, 0.5
    mdp = recycling_robot_mdp(alpha=alpha, beta=beta, r_search=r_search, r_wait=r_wait)
    # (x, u, x'): (probability, reward); every other (x, u, x') has probability 0.
    table = {
        (HIGH, SEARCH, HIGH): (alpha, r_search),
        (HIGH, SEARCH, LOW): (1 - alpha, r_search),
        (LOW, SEARCH, LOW): (beta, r_search),
        (LOW, SEARCH, HIGH): (1 - beta, -3.0),
        (HIGH, WAIT, HIGH): (1.0, r_wait),
        (LOW, WAIT, LOW): (1.0, r_wait),
        (LOW, RECHARGE, HIGH): (1.0, 0.0),
        (HIGH, RECHARGE, HIGH): (1.0, 0.0),
    }
    expected_P = np.zeros((2, 3, 2))
    for (x, u, x_next), (probability, reward) in table.items():
        expected_P[x, u, x_next] = probability
        assert mdp.R[x, u, x_next] == reward, f"R[{x}, {u}, {x_next}]"
    np.testing.assert_allclose(mdp.P, expected_P, atol=1e-15)
    assert not mdp.terminal.any()


def test_expected_rewards() -> None:
    """Is ρ(low, search) = β r_search − 3(1 − β), and ρ = r_search, r_wait, 0 elsewhere?"""
    mdp = recycling_robot_mdp()
    expected = [[2.0, 1.0, 0.0], [0.6 * 2.0 - 3.0 * 0.4, 1.0, 0.0]]
    np.testing.assert_allclose(mdp.rho, expected, atol=1e-12)


def test_optimal_values_with_gamma_0_9() -> None:
    """With γ = 0.9, is v* = (16.949153, 15.254237), searching high and recharging low?"""
    mdp, gamma = recycling_robot_mdp(), 0.9
    V = np.zeros(mdp.n_states)
    for _ in range(10_000):
        Q = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V[None, None, :])
        V_new = Q.max(axis=1)
        if np.max(np.abs(V_new - V)) < 1e-12:
            break
        V = V_new
    np.testing.assert_allclose(V, [16.949153, 15.254237], atol=1e-6)
    assert list(Q.argmax(axis=1)) == [SEARCH, RECHARGE]


def test_sampled_search_from_high_stays_high_with_probability_alpha() -> None:
    """Does the environment sample 'search from high' as staying high about alpha of the time?"""
    env = gym.make("rlcourse/RecyclingRobot-v0", alpha=0.3)
    env.reset(seed=0)
    stays = []
    for _ in range(4000):
        x, _ = env.reset()
        assert x == HIGH
        x_next, reward, *_ = env.step(SEARCH)
        assert reward == 2.0
        stays.append(x_next == HIGH)
    assert np.mean(stays) == pytest.approx(0.3, abs=0.03)


@pytest.mark.parametrize("keyword", ["alpha", "beta"])
def test_probability_out_of_range_is_refused(keyword: str) -> None:
    """Is alpha or beta outside [0, 1] refused with ValueError?"""
    with pytest.raises(ValueError, match=keyword):
        recycling_robot_mdp(**{keyword: 1.2})
