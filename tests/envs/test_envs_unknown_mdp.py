"""The grader's environment for learners: a model the agent cannot read."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401


def test_unknown_mdp_hides_its_model():
    """Does rlcourse/UnknownMDP-v0 offer no `mdp`, P or R for a learner to read?"""
    env = gym.make("rlcourse/UnknownMDP-v0")
    assert not hasattr(env.unwrapped, "mdp")
    assert not any(hasattr(env.unwrapped, name) for name in ("P", "R", "terminal"))


def test_unknown_mdp_ends_episodes_in_non_absorbing_states():
    """Can an episode end on entering a state that other transitions pass through?"""
    P = np.zeros((2, 1, 2))
    P[0, 0, 1] = P[1, 0, 0] = 1.0
    end = np.zeros((2, 1, 2))
    end[1, 0, 0] = 1.0  # 0 → 1 goes on; 1 → 0 ends the episode in state 0, the start state
    env = gym.make("rlcourse/UnknownMDP-v0", P=P, R=np.ones_like(P), end=end, x0=0)
    x, _ = env.reset(seed=1)
    assert x == 0
    assert env.step(0)[:3] == (1, 1.0, False)
    assert env.step(0)[:3] == (0, 1.0, True)


def test_unknown_mdp_samples_transitions_with_their_probabilities():
    """Do sampled next states follow P (a binomial check, false-fail rate below 1e-6)?"""
    P = np.array([[[0.3, 0.7]], [[0.5, 0.5]]])
    env = gym.make("rlcourse/UnknownMDP-v0", P=P, R=np.zeros_like(P), x0=0)
    env.reset(seed=0)
    n = 4000
    hits = 0
    for _ in range(n):
        env.unwrapped._x = 0
        hits += env.step(0)[0] == 1
    # |hits/n − 0.7| ≤ 5 standard deviations: two-sided normal tail < 1e-6.
    assert abs(hits / n - 0.7) <= 5 * np.sqrt(0.7 * 0.3 / n)


def test_unknown_mdp_rejects_a_bad_model():
    """Is a transition row that does not sum to 1 refused with a clear ValueError?"""
    with pytest.raises(ValueError, match="probability distribution"):
        gym.make("rlcourse/UnknownMDP-v0", P=np.ones((2, 1, 2)), R=np.zeros((2, 1, 2)))
