"""The course's environments, registered with gymnasium under the ``rlcourse/`` namespace.

Importing this package is enough before ``gym.make("rlcourse/CleaningRobot-v0")``. Tabular
environments expose their model as ``env.unwrapped.mdp``, a :class:`TabularMDP`; the grader's
``rlcourse/UnknownMDP-v0`` does not, so that learners must learn.

The systems for optimal control (``EarthMoon``, ``LinearQuadratic``: dynamics, Jacobians and
costs, no gymnasium environments) are in :mod:`envs.control`.
"""

from gymnasium.envs.registration import register, registry

from envs import control
from envs.cleaning_robot import cleaning_robot_mdp
from envs.random_walk import random_walk_mdp
from envs.recycling_robot import recycling_robot_mdp
from envs.tabular import TabularEnv, TabularMDP

__all__ = [
    "COURSE_ENV_IDS",
    "MODEL_ENV_IDS",
    "TABULAR_ENV_IDS",
    "TabularEnv",
    "TabularMDP",
    "cleaning_robot_mdp",
    "control",
    "random_walk_mdp",
    "recycling_robot_mdp",
]

COURSE_ENV_IDS = (
    "rlcourse/CleaningRobot-v0",
    "rlcourse/RecyclingRobot-v0",
    "rlcourse/RandomWalk-v0",
    "rlcourse/UnknownMDP-v0",
    "rlcourse/LinearQuadratic-v0",
)
"""The ids of every environment this package registers."""

TABULAR_ENV_IDS = COURSE_ENV_IDS[:4]
"""The environments with discrete states and actions."""

MODEL_ENV_IDS = COURSE_ENV_IDS[:3]
"""The environments that expose their model as ``env.unwrapped.mdp``."""

# Registering again (after importlib.reload, or a notebook's autoreload) would only make
# gymnasium warn about overriding, so register once per process.
if not all(env_id in registry for env_id in COURSE_ENV_IDS):
    register(
        id="rlcourse/CleaningRobot-v0",
        entry_point="envs.cleaning_robot:CleaningRobotEnv",
        max_episode_steps=100,
    )
    register(
        id="rlcourse/RecyclingRobot-v0",
        entry_point="envs.recycling_robot:RecyclingRobotEnv",
        max_episode_steps=200,
    )
    register(
        id="rlcourse/RandomWalk-v0",
        entry_point="envs.random_walk:RandomWalkEnv",
        max_episode_steps=1000,
    )
    register(
        id="rlcourse/LinearQuadratic-v0",
        entry_point="envs.linear_quadratic:LinearQuadraticEnv",
    )
    register(
        id="rlcourse/UnknownMDP-v0",
        entry_point="envs.unknown_mdp:UnknownMDPEnv",
        max_episode_steps=500,
    )
