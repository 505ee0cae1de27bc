"""The 1-D linear-quadratic system of the policy-gradient lecture, as a gymnasium environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

DT = 0.2
"""The default Euler step Δt, in seconds."""

HORIZON = 5
"""The default number of steps of an episode, which then ends in truncation."""

Q, R = 1.0, 0.1
"""The weights of the running cost ℓ(x, u) = q x² + r u²."""

U_MAX = 20.0
"""The bound of the action space; larger velocities are clipped to it."""


class LinearQuadraticEnv(gym.Env):
    """The scalar system ẋ = u with cost x² + 0.1 u², Euler-discretised.

    ## Description

    The lecture's REINFORCE example: a state x ∈ ℝ is driven by its velocity u, and the
    running cost is ℓ(x, u) = x² + 0.1 u². With the Euler step Δt the dynamics are
    x_{t+1} = x_t + Δt u_t and the reward of a step is −ℓ(x_t, u_t) Δt. In continuous time
    and over an infinite horizon the optimal feedback is u = θ* x with θ* = −√(q/r) = −√10; a
    finite horizon and a coarse Δt make the best gain of this discretised problem smaller in
    magnitude.

    ## Action Space

    `Box(-20, 20, (1,), float64)`: the velocity u, clipped to ±20. A Gaussian policy
    N(θx, σ²) with a stabilising gain stays far inside (|θx| ≤ 3 from x₀ = 1), so its samples
    can be used as they are.

    ## Observation Space

    `Box(-b, b, (1,), float64)`: the state x, with b = |x₀| + 20 Δt `horizon`, the farthest
    a clipped action can drive it.

    ## Rewards

    −(x_t² + 0.1 u_t²) Δt for each step, computed from the state before the step.

    ## Starting State

    x₀ = `x0` (1.0 by default), or uniform in [low, high] when `x0` is a pair.

    ## Episode End

    The episode never terminates; it is truncated after `horizon` steps.

    ## Arguments

    `gym.make("rlcourse/LinearQuadratic-v0", dt=0.2, horizon=5, x0=1.0)`.
    """

    metadata = {"render_modes": []}

    def __init__(self, dt: float = DT, horizon: int = HORIZON,
                 x0: float | tuple[float, float] = 1.0):
        """Build the system with step `dt`, `horizon` steps per episode and start `x0`."""
        if dt <= 0 or horizon < 1:
            raise ValueError("dt must be positive and horizon at least 1")
        self.dt = float(dt)
        self.horizon = int(horizon)
        self.x0 = x0
        # |x_t| ≤ |x₀| + U_MAX Δt t: the reachable states bound the observation space.
        reach = float(np.max(np.abs(x0))) + U_MAX * self.dt * self.horizon
        self.observation_space = spaces.Box(-reach, reach, shape=(1,), dtype=np.float64)
        self.action_space = spaces.Box(-U_MAX, U_MAX, shape=(1,), dtype=np.float64)
        self._x = 0.0
        self._t = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode at x₀; return the observation and an empty info dict."""
        super().reset(seed=seed)
        if isinstance(self.x0, tuple | list):
            low, high = self.x0
            self._x = float(self.np_random.uniform(low, high))
        else:
            self._x = float(self.x0)
        self._t = 0
        return np.array([self._x]), {}

    def step(self, action):
        """Apply u for Δt; the reward is −(x² + 0.1u²)Δt; truncate after `horizon` steps."""
        u = float(np.clip(np.asarray(action, dtype=np.float64).reshape(-1)[0], -U_MAX, U_MAX))
        reward = -(Q * self._x**2 + R * u**2) * self.dt
        self._x = self._x + self.dt * u
        self._t += 1
        return np.array([self._x]), reward, False, self._t >= self.horizon, {}

