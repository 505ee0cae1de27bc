"""The grader's own solution of the 1-D linear-quadratic problem of ``rlcourse/LinearQuadratic-v0``:
the expected return of the Gaussian policy N(θx, σ²), and the gain that maximises it."""

from __future__ import annotations

import numpy as np

from envs.linear_quadratic import DT, HORIZON, Q, R


def expected_return(theta: float, sigma: float, dt: float = DT, horizon: int = HORIZON,
                    x0_second_moment: float = 1.0) -> float:
    """E[Σ_t r_t] under the Gaussian policy u ~ N(θx, σ²), computed from the model.

    With a = 1 + Δtθ, E[x_{t+1}²] = a² E[x_t²] + Δt² σ², and
    E[r_t] = −Δt((q + r θ²) E[x_t²] + r σ²).
    """
    a = 1.0 + dt * theta
    second, total = x0_second_moment, 0.0
    for _ in range(horizon):
        total -= dt * ((Q + R * theta**2) * second + R * sigma**2)
        second = a * a * second + dt * dt * sigma**2
    return total


def best_gain(sigma: float, dt: float = DT, horizon: int = HORIZON,
              x0_second_moment: float = 1.0) -> float:
    """The θ that maximises :func:`expected_return`, by a golden-section search."""
    low, high = -2.0 / dt, 0.0  # beyond −2/Δt the closed loop |1 + Δtθ| > 1 diverges
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(200):
        left, right = high - ratio * (high - low), low + ratio * (high - low)
        args = (sigma, dt, horizon, x0_second_moment)
        if expected_return(left, *args) < expected_return(right, *args):
            low = left
        else:
            high = right
    return (low + high) / 2.0
