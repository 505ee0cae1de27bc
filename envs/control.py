"""Systems for optimal control: continuous-time dynamics, their Jacobians and their costs.

A system describes the lecture's finite-horizon problem

    minimise J(u) = ∫₀ᵀ ℓ(x_t, u_t) dt + ℓ_T(x_T)   subject to   ẋ_t = f(x_t, u_t),

with a state x ∈ Rⁿ and a control u ∈ Rᵐ. Each system has the same methods, on float64 numpy
arrays of one state ``x`` (n,) and one control ``u`` (m,):

==================  =========================  ===========================================
method              returns                    what
==================  =========================  ===========================================
``f(x, u)``         (n,)                       the dynamics ẋ = f(x, u)
``f_x(x, u)``       (n, n)                     the Jacobian ∂f/∂x, entry [i, j] = ∂f_i/∂x_j
``f_u(x, u)``       (n, m)                     the Jacobian ∂f/∂u, entry [i, j] = ∂f_i/∂u_j
``l(x, u)``         float                      the running cost ℓ(x, u)
``l_x(x, u)``       (n,)                       its gradient ∇ₓℓ
``l_u(x, u)``       (m,)                       its gradient ∇_uℓ
``l_T(x)``          float                      the terminal cost ℓ_T(x)
``l_T_x(x)``        (n,)                       its gradient ∇ℓ_T
==================  =========================  ===========================================

So the discrete adjoint's (∇ₓf_t)ᵀ p̂ is ``system.f_x(x, u).T @ p_hat``. The systems are plain
numpy and know nothing about time steps: discretising (x_{t+1} = x_t + Δt f(x_t, u_t)) is the
algorithm's business.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["SYSTEMS", "EarthMoon", "LinearQuadratic"]


def _matrix(values: Any, name: str, system: str, shape: tuple[int | None, ...]) -> np.ndarray:
    try:
        array = np.array(values, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{system}: {name} must be a float array: {error}") from error
    expected = tuple(array.shape[i] if n is None and i < array.ndim else n
                     for i, n in enumerate(shape))
    if array.shape != expected:
        shown = "×".join("?" if n is None else str(n) for n in shape)
        raise ValueError(f"{system}: {name} has shape {array.shape}, expected {shown}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{system}: {name} holds NaN or infinite entries")
    array.setflags(write=False)
    return array


class EarthMoon:
    """A spacecraft between the Earth and the Moon, steered by its thrust (the lecture's example).

    ## Description

    The planar restricted problem in normalised units: the Earth (μ_E = 1) sits at q_E = (0, 0)
    and the Moon (μ_M = 0.012) at q_M = (1, 0), both fixed. The state is the position and the
    velocity, x = (q, v) ∈ R⁴; the control is the thrust acceleration u ∈ R²:

        q̇ = v,   v̇ = −μ_E (q − q_E)/‖q − q_E‖³ − μ_M (q − q_M)/‖q − q_M‖³ + u.

    ## Costs

    - Running cost (fuel): ℓ(x, u) = ½‖u‖².
    - Terminal cost: ℓ_T(x) = α/2 ‖q − q*‖² + β/2 ‖v − v*‖², with (q*, v*) = ``x_target``.

    ## Arguments

    - ``x_target``: the state (q*, v*) the terminal cost pulls towards, shape (4,). The
      lecture's return trip uses the start state itself.
    - ``alpha``, ``beta``: the weights α, β of the terminal position and velocity errors.

    The gravity terms are singular at the two bodies; the Jacobians hold wherever q differs
    from q_E and q_M.

    ## Version History

    - v0: the lecture's system.
    """

    state_dim = 4
    control_dim = 2
    mu_E = 1.0
    mu_M = 0.012
    q_E = (0.0, 0.0)
    q_M = (1.0, 0.0)

    def __init__(self, x_target: Any, alpha: float = 50.0, beta: float = 10.0):
        """Build the system with the terminal cost's target state and weights."""
        self.x_target = _matrix(x_target, "x_target", "EarthMoon", (4,))
        self.alpha = float(alpha)
        self.beta = float(beta)

    def __repr__(self) -> str:
        """Show the target and the weights, as the constructor takes them."""
        target = ", ".join(f"{value:g}" for value in self.x_target)
        return f"EarthMoon(x_target=[{target}], alpha={self.alpha:g}, beta={self.beta:g})"

    def _bodies(self, x: Any):
        """For each body: μ, the offset d = q − q_body, and ‖d‖²."""
        qx, qy = float(x[0]), float(x[1])
        for mu, (bx, by) in ((self.mu_E, self.q_E), (self.mu_M, self.q_M)):
            dx, dy = qx - bx, qy - by
            yield mu, dx, dy, dx * dx + dy * dy

    def f(self, x: Any, u: Any) -> np.ndarray:
        """ẋ = (v, gravity of the Earth and the Moon + u), shape (4,)."""
        x = np.asarray(x, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        ax, ay = float(u[0]), float(u[1])
        for mu, dx, dy, r2 in self._bodies(x):
            c = mu / (r2 * math.sqrt(r2))  # −μ d/‖d‖³
            ax -= c * dx
            ay -= c * dy
        return np.array([x[2], x[3], ax, ay])

    def f_x(self, x: Any, u: Any) -> np.ndarray:
        """∂f/∂x (4, 4): [[0, I], [∂(gravity)/∂q, 0]]."""
        x = np.asarray(x, dtype=np.float64)
        gxx = gxy = gyy = 0.0
        for mu, dx, dy, r2 in self._bodies(x):
            # ∂/∂q of −μ d/‖d‖³ is −μ (I/‖d‖³ − 3 d dᵀ/‖d‖⁵)
            c = mu / (r2 * math.sqrt(r2))
            gxx -= c * (1.0 - 3.0 * dx * dx / r2)
            gxy += c * 3.0 * dx * dy / r2
            gyy -= c * (1.0 - 3.0 * dy * dy / r2)
        return np.array([[0.0, 0.0, 1.0, 0.0],
                         [0.0, 0.0, 0.0, 1.0],
                         [gxx, gxy, 0.0, 0.0],
                         [gxy, gyy, 0.0, 0.0]])

    def f_u(self, x: Any, u: Any) -> np.ndarray:
        """∂f/∂u (4, 2): the thrust changes the velocity only, [[0], [I]]."""
        return np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])

    def l(self, x: Any, u: Any) -> float:  # noqa: E743 - the contract names ℓ `l`
        """ℓ = ½‖u‖², the fuel spent per unit of time."""
        u = np.asarray(u, dtype=np.float64)
        return 0.5 * float(u @ u)

    def l_x(self, x: Any, u: Any) -> np.ndarray:
        """∇ₓℓ = 0 (4,): fuel does not depend on where the craft is."""
        return np.zeros(4)

    def l_u(self, x: Any, u: Any) -> np.ndarray:
        """∇_uℓ = u (2,)."""
        return np.array(u, dtype=np.float64)

    def l_T(self, x: Any) -> float:
        """ℓ_T = α/2 ‖q − q*‖² + β/2 ‖v − v*‖²."""
        error = np.asarray(x, dtype=np.float64) - self.x_target
        return 0.5 * (self.alpha * float(error[:2] @ error[:2])
                      + self.beta * float(error[2:] @ error[2:]))

    def l_T_x(self, x: Any) -> np.ndarray:
        """∇ℓ_T = (α (q − q*), β (v − v*)), shape (4,)."""
        error = np.asarray(x, dtype=np.float64) - self.x_target
        return np.concatenate([self.alpha * error[:2], self.beta * error[2:]])


class LinearQuadratic:
    """A linear system with quadratic costs: the continuous-time LQ problem.

    ## Description

    ẋ = A x + B u, with state x ∈ Rⁿ and control u ∈ Rᵐ.

    ## Costs

    - Running cost: ℓ(x, u) = ½ (xᵀQx + uᵀRu).
    - Terminal cost: ℓ_T(x) = ½ xᵀQ_T x.

    With the Euler step x_{t+1} = x_t + Δt f(x_t, u_t) and the cost Σ_t Δt ℓ_t + ℓ_T(x_N),
    this is the finite-horizon discrete LQR problem with A_d = I + Δt A, B_d = Δt B, stage
    weights Δt Q and Δt R, and final weight Q_T, which the discrete Riccati recursion solves.

    ## Arguments

    - ``A`` (n, n), ``B`` (n, m): the dynamics.
    - ``Q`` (n, n), ``R`` (m, m), ``Q_T`` (n, n): the cost weights. The gradients are those
      of the quadratic forms as written, so a weight that is not symmetric acts through its
      symmetric part.

    ## Version History

    - v0: first version.
    """

    def __init__(self, A: Any, B: Any, Q: Any, R: Any, Q_T: Any):
        """Build the system from its matrices (copied, read-only, float64)."""
        self.A = _matrix(A, "A", "LinearQuadratic", (None, None))
        n = self.A.shape[0]
        if self.A.shape != (n, n):
            raise ValueError(f"LinearQuadratic: A has shape {self.A.shape}, expected a square "
                             "matrix n×n")
        self.B = _matrix(B, "B", "LinearQuadratic", (n, None))
        m = self.B.shape[1]
        self.Q = _matrix(Q, "Q", "LinearQuadratic", (n, n))
        self.R = _matrix(R, "R", "LinearQuadratic", (m, m))
        self.Q_T = _matrix(Q_T, "Q_T", "LinearQuadratic", (n, n))
        self._Q_sym = 0.5 * (self.Q + self.Q.T)
        self._R_sym = 0.5 * (self.R + self.R.T)
        self._Q_T_sym = 0.5 * (self.Q_T + self.Q_T.T)

    @property
    def state_dim(self) -> int:
        """n, the dimension of the state."""
        return self.A.shape[0]

    @property
    def control_dim(self) -> int:
        """m, the dimension of the control."""
        return self.B.shape[1]

    def __repr__(self) -> str:
        """Name the system and its dimensions."""
        return f"LinearQuadratic(n={self.state_dim}, m={self.control_dim})"

    def f(self, x: Any, u: Any) -> np.ndarray:
        """ẋ = A x + B u, shape (n,)."""
        return self.A @ np.asarray(x, dtype=np.float64) + self.B @ np.asarray(u, np.float64)

    def f_x(self, x: Any, u: Any) -> np.ndarray:
        """∂f/∂x = A (n, n)."""
        return self.A.copy()

    def f_u(self, x: Any, u: Any) -> np.ndarray:
        """∂f/∂u = B (n, m)."""
        return self.B.copy()

    def l(self, x: Any, u: Any) -> float:  # noqa: E743 - the contract names ℓ `l`
        """ℓ = ½ (xᵀQx + uᵀRu)."""
        x = np.asarray(x, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        return 0.5 * float(x @ self.Q @ x + u @ self.R @ u)

    def l_x(self, x: Any, u: Any) -> np.ndarray:
        """∇ₓℓ = ½ (Q + Qᵀ) x, which is Q x for a symmetric Q."""
        return self._Q_sym @ np.asarray(x, dtype=np.float64)

    def l_u(self, x: Any, u: Any) -> np.ndarray:
        """∇_uℓ = ½ (R + Rᵀ) u, which is R u for a symmetric R."""
        return self._R_sym @ np.asarray(u, dtype=np.float64)

    def l_T(self, x: Any) -> float:
        """ℓ_T = ½ xᵀQ_T x."""
        x = np.asarray(x, dtype=np.float64)
        return 0.5 * float(x @ self.Q_T @ x)

    def l_T_x(self, x: Any) -> np.ndarray:
        """∇ℓ_T = ½ (Q_T + Q_Tᵀ) x, which is Q_T x for a symmetric Q_T."""
        return self._Q_T_sym @ np.asarray(x, dtype=np.float64)


SYSTEMS = {"EarthMoon": EarthMoon, "LinearQuadratic": LinearQuadratic}
"""The systems by name, as ``autograder.boundary.Control`` names them."""
