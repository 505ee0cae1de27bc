"""Inputs the hidden suites of 01_dynamic_programming share: random stochastic MDPs."""

from dataclasses import dataclass
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest

import envs
from autograder.suites.hidden_lib.tabular import backup, q_of_policy, q_star
from envs import TabularMDP


@dataclass(frozen=True)
class MDPCase:
    label: str
    mdp: TabularMDP
    gamma: float


def random_mdp(rng: np.random.Generator, n_states: int, n_actions: int,
               terminal: bool) -> TabularMDP:
    """A stochastic MDP with Dirichlet rows and rewards in [−1, 1]; maybe one terminal state."""
    P = rng.dirichlet(np.full(n_states, 0.5), size=(n_states, n_actions))
    R = rng.uniform(-1.0, 1.0, size=(n_states, n_actions, n_states))
    is_terminal = np.zeros(n_states, dtype=bool)
    if terminal:
        x = n_states - 1
        is_terminal[x] = True
        P[x] = 0.0
        P[x, :, x] = 1.0
        R[x] = 0.0
    return TabularMDP(P=P, R=R, terminal=is_terminal)


def make_cases(seed: int, count: int) -> list[MDPCase]:
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(count):
        n_states, n_actions = int(rng.integers(3, 8)), int(rng.integers(2, 4))
        gamma = float(rng.choice([0.5, 0.8, 0.9, 0.95]))
        terminal = bool(i % 2)
        mdp = random_mdp(rng, n_states, n_actions, terminal)
        kind = "with a terminal state" if terminal else "continuing"
        cases.append(MDPCase(f"random stochastic MDP #{i + 1} ({n_states} states, "
                             f"{n_actions} actions, {kind}), γ = {gamma}", mdp, gamma))
    return cases


@pytest.fixture(scope="session")
def random_cases() -> list[MDPCase]:
    return make_cases(seed=20170621, count=12)


@pytest.fixture(scope="session")
def cleaning_robot() -> TabularMDP:
    return gym.make("rlcourse/CleaningRobot-v0").unwrapped.mdp


@pytest.fixture(scope="session")
def recycling_robot() -> TabularMDP:
    return envs.recycling_robot_mdp()


@pytest.fixture(scope="session")
def dp() -> SimpleNamespace:
    """The grader's own dynamic-programming helpers, for building expected values."""
    return SimpleNamespace(backup=backup, q_star=q_star, q_of_policy=q_of_policy,
                           random_mdp=random_mdp, make_cases=make_cases)
