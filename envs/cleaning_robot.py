"""The 1-D cleaning robot of the first lecture (Buşoniu, ADP and RL, part 1)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.tabular import TabularEnv, TabularMDP

N_STATES = 6
"""Cells 0..5 of the 1-D world."""

MOVES = (-1, 1)
"""The lecture's action u for each action index: 0 is u = −1 (left), 1 is u = +1 (right)."""

POWER_PACK_REWARD = 1.0
"""ρ(1, −1): the reward for collecting the power pack in cell 0."""

TRASH_REWARD = 5.0
"""ρ(4, +1): the reward for collecting the trash in cell 5."""


def cleaning_robot_mdp() -> TabularMDP:
    """Build the deterministic cleaning-robot MDP: 6 states, 2 actions, 0 and 5 terminal.

    x' = f(x, u) = x if x is terminal, else x + u; r = ρ(x, u) = 1 for x = 1, u = −1 (power
    pack), 5 for x = 4, u = +1 (trash), else 0. Action index a stands for u = ``MOVES[a]``.
    """
    terminal = np.zeros(N_STATES, dtype=bool)
    terminal[[0, N_STATES - 1]] = True
    P = np.zeros((N_STATES, len(MOVES), N_STATES))
    R = np.zeros_like(P)
    for x in range(N_STATES):
        for a, u in enumerate(MOVES):
            x_next = x if terminal[x] else x + u
            P[x, a, x_next] = 1.0
            if x == 1 and u == -1:
                R[x, a, x_next] = POWER_PACK_REWARD
            elif x == 4 and u == 1:
                R[x, a, x_next] = TRASH_REWARD
    return TabularMDP(P=P, R=R, terminal=terminal)


class CleaningRobotEnv(TabularEnv):
    """The cleaning robot: collect the trash (+5) or the power pack (+1) in a 1-D world.

    ## Description

    A robot lives in a corridor of six cells, x ∈ {0, …, 5}. A power pack lies in cell 0 and
    trash in cell 5; once the robot collects either, the episode ends. This is the running
    example of the first lecture (Buşoniu, *Approximate dynamic programming and reinforcement
    learning*, part 1): x' = f(x, u) = x + u outside the terminal states, and
    r = ρ(x, u). The dynamics are deterministic.

    The model is exposed as `env.unwrapped.mdp` (a `TabularMDP`) for educational purposes:
    `P[x, a]` is one-hot at f(x, u) and `mdp.rho[x, a]` is ρ(x, u).

    ## Action Space

    `Discrete(2)`:

    | Num | Action | u  |
    |-----|--------|----|
    | 0   | left   | −1 |
    | 1   | right  | +1 |

    ## Observation Space

    `Discrete(6)`, the robot's cell x:

    | Num | Observation                                   |
    |-----|-----------------------------------------------|
    | 0   | power pack collected (terminal)               |
    | 1   | next to the power pack                        |
    | 2   | corridor                                      |
    | 3   | corridor                                      |
    | 4   | next to the trash                             |
    | 5   | trash collected (terminal)                    |

    ## Rewards

    +1 for moving left from cell 1 (collecting the power pack), +5 for moving right from
    cell 4 (collecting the trash), 0 for every other transition. Terminal states cannot be
    left and are not rewarded.

    ## Starting State

    x_0 is drawn uniformly from `x0`, by default from {1, 2, 3, 4}.

    ## Episode End

    1. Termination: the robot reaches cell 0 or cell 5.
    2. Truncation: after 100 steps (`max_episode_steps` in the registration).

    ## Arguments

    ```python
    import gymnasium as gym
    import envs

    env = gym.make("rlcourse/CleaningRobot-v0", x0=(2, 3))
    ```

    `x0`: a start state, or a tuple of non-terminal start states drawn uniformly. The
    default is `(1, 2, 3, 4)`; the lecture's demos use `(2, 3)`.

    ## Version History

    * v0: Initial version.
    """

    def __init__(self, x0: int | Sequence[int] = (1, 2, 3, 4)) -> None:
        """Create the cleaning robot, starting each episode in a cell drawn from ``x0``."""
        super().__init__(cleaning_robot_mdp(), x0)
