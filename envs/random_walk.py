"""Sutton & Barto's 5-state random walk (Example 6.2), as a controllable chain."""

from __future__ import annotations

import numpy as np

from envs.tabular import TabularEnv, TabularMDP

N_STATES = 7
"""States 0..6: the terminal ends 0 and 6 and the example's A..E as 1..5."""

START_STATE = 3
"""The centre state, C in the book."""

LEFT, RIGHT = 0, 1
"""Actions."""


def random_walk_mdp() -> TabularMDP:
    """Build the random-walk chain: 7 states, 0 and 6 terminal, 2 deterministic actions.

    Action 0 steps left and action 1 steps right; the reward is 1 on reaching state 6 and 0
    otherwise. Under the equiprobable policy this is the book's random walk, whose true values
    are v(1..5) = 1/6, 2/6, …, 5/6 without discounting.
    """
    terminal = np.zeros(N_STATES, dtype=bool)
    terminal[[0, N_STATES - 1]] = True
    P = np.zeros((N_STATES, 2, N_STATES))
    R = np.zeros_like(P)
    for x in range(N_STATES):
        for u, step in ((LEFT, -1), (RIGHT, 1)):
            x_next = x if terminal[x] else x + step
            P[x, u, x_next] = 1.0
            if not terminal[x] and x_next == N_STATES - 1:
                R[x, u, x_next] = 1.0
    return TabularMDP(P=P, R=R, terminal=terminal)


class RandomWalkEnv(TabularEnv):
    """The random walk: a chain of five states between two terminal ends.

    ## Description

    Sutton & Barto's random walk (*Reinforcement Learning*, 2nd ed., Example 6.2): states
    A..E (here 1..5) lie in a row between two terminal states (0 and 6). Every episode starts
    in the centre. Here the agent chooses the direction, so the book's walk is the
    equiprobable policy, π(left | x) = π(right | x) = 1/2, whose true values without
    discounting are v(x) = x/6 for x = 1..5. The dynamics are deterministic.

    The model is exposed as `env.unwrapped.mdp` (a `TabularMDP`) for educational purposes.

    ## Action Space

    `Discrete(2)`:

    | Num | Action |
    |-----|--------|
    | 0   | left   |
    | 1   | right  |

    ## Observation Space

    `Discrete(7)`, the position in the chain:

    | Num | Observation            |
    |-----|------------------------|
    | 0   | left end (terminal)    |
    | 1-5 | A, B, C, D, E          |
    | 6   | right end (terminal)   |

    ## Rewards

    +1 on reaching the right end (state 6), 0 for every other transition.

    ## Starting State

    Always the centre, C (x_0 = 3).

    ## Episode End

    1. Termination: the walk reaches state 0 or state 6.
    2. Truncation: after 1000 steps (`max_episode_steps` in the registration).

    ## Arguments

    ```python
    import gymnasium as gym
    import envs

    env = gym.make("rlcourse/RandomWalk-v0")
    ```

    No arguments.

    ## Version History

    * v0: Initial version.
    """

    def __init__(self) -> None:
        """Create the random walk, starting in the centre state."""
        super().__init__(random_walk_mdp(), START_STATE)
