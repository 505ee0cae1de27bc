"""Sutton & Barto's recycling robot (Example 3.3), a continuing task with two states."""

from __future__ import annotations

import numpy as np

from envs.tabular import TabularEnv, TabularMDP

HIGH, LOW = 0, 1
"""States: the battery's charge level."""

SEARCH, WAIT, RECHARGE = 0, 1, 2
"""Actions."""

RESCUE_REWARD = -3.0
"""The reward when the battery runs flat while searching and the robot has to be rescued."""


def recycling_robot_mdp(
    alpha: float = 0.8, beta: float = 0.6, r_search: float = 2.0, r_wait: float = 1.0
) -> TabularMDP:
    """Build the recycling-robot MDP: states 0 = high, 1 = low; actions search, wait, recharge.

    Searching from high keeps the charge high with probability ``alpha`` (else low); searching
    from low keeps it low with probability ``beta``, else the battery runs flat, the robot is
    rescued (reward −3) and recharged to high. Searching otherwise earns ``r_search``, waiting
    stays put and earns ``r_wait``, recharging goes to high and earns 0 (from high it does
    nothing). There are no terminal states.
    """
    for name, probability in (("alpha", alpha), ("beta", beta)):
        if not 0.0 <= probability <= 1.0:
            raise ValueError(f"{name} = {probability} is a probability and must lie in [0, 1]")
    P = np.zeros((2, 3, 2))
    R = np.zeros_like(P)
    P[HIGH, SEARCH, HIGH], P[HIGH, SEARCH, LOW] = alpha, 1.0 - alpha
    R[HIGH, SEARCH, :] = r_search
    P[LOW, SEARCH, LOW], P[LOW, SEARCH, HIGH] = beta, 1.0 - beta
    R[LOW, SEARCH, LOW], R[LOW, SEARCH, HIGH] = r_search, RESCUE_REWARD
    for x in (HIGH, LOW):
        P[x, WAIT, x] = 1.0
        R[x, WAIT, x] = r_wait
        P[x, RECHARGE, HIGH] = 1.0
    return TabularMDP(P=P, R=R, terminal=np.zeros(2, dtype=bool))


class RecyclingRobotEnv(TabularEnv):
    """The recycling robot: search for cans, wait for them, or recharge the battery.

    ## Description

    A mobile robot collects empty soda cans (Sutton & Barto, *Reinforcement Learning*, 2nd ed.,
    Example 3.3). Its state is the charge of its battery. Actively searching finds more cans
    but drains the battery; if the battery runs flat the robot must be rescued. Waiting for
    someone to bring a can does not drain the battery. This is a continuing task: there are no
    terminal states, so it is meant for discounted returns.

    The model is exposed as `env.unwrapped.mdp` (a `TabularMDP`) for educational purposes.
    With γ = 0.9 and the default arguments, v*(high) ≈ 16.949153 and v*(low) ≈ 15.254237:
    search when high, recharge when low.

    ## Action Space

    `Discrete(3)`:

    | Num | Action   | Effect                                               |
    |-----|----------|------------------------------------------------------|
    | 0   | search   | high stays high w.p. alpha; low stays low w.p. beta  |
    | 1   | wait     | the charge level stays the same                      |
    | 2   | recharge | go to high (from high: nothing happens)              |

    ## Observation Space

    `Discrete(2)`, the battery's charge level:

    | Num | Observation |
    |-----|-------------|
    | 0   | high        |
    | 1   | low         |

    ## Rewards

    `r_search` for searching, except −3 when searching from low runs the battery flat (then
    the robot is rescued and recharged: the next state is high); `r_wait` for waiting; 0 for
    recharging.

    ## Starting State

    Always high (x_0 = 0).

    ## Episode End

    1. Termination: never; the task is continuing.
    2. Truncation: after 200 steps (`max_episode_steps` in the registration).

    ## Arguments

    ```python
    import gymnasium as gym
    import envs

    env = gym.make("rlcourse/RecyclingRobot-v0", alpha=0.8, beta=0.6, r_search=2.0, r_wait=1.0)
    ```

    `alpha`, `beta`: the probabilities that searching keeps the charge high, or low.
    `r_search`, `r_wait`: the expected number of cans collected by searching, or by waiting
    (r_search > r_wait).

    ## Version History

    * v0: Initial version.
    """

    def __init__(
        self, alpha: float = 0.8, beta: float = 0.6, r_search: float = 2.0, r_wait: float = 1.0
    ) -> None:
        """Create the recycling robot with the given dynamics and rewards; it starts high."""
        super().__init__(recycling_robot_mdp(alpha, beta, r_search, r_wait), HIGH)
