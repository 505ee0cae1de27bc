"""The grader's own answers for 07_adjoint_shooting: torch autograd through the Euler unroll,
the sweeps a classic slip gives, the finite-horizon Riccati solution, and shooting iterations.

The problems are the contract's: x_{t+1} = x_t + Δt f(x_t, u_t) for t = 0 … N − 1 and
J(u) = Σ_t Δt ℓ(x_t, u_t) + ℓ_T(x_N). The torch systems here are written from the lecture's
formulas, independently of ``envs.control``, so that a gradient the grader computes never
rests on the Jacobians the submission is handed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from autograder.boundary import Control
from autograder.feedback import Mistake

LECTURE_X0 = np.array([0.9, 0.1, 0.0, 1.05])
LECTURE_N, LECTURE_DT = 400, 0.02
MU_E, MU_M = 1.0, 0.012


@dataclass(frozen=True)
class Problem:
    """One shooting problem: a system (as the spec that crosses), x₀, Δt and its label."""

    label: str
    system: Control
    x0: np.ndarray
    dt: float

    def live(self):
        """The ``envs.control`` system itself, for the grader's numpy sweeps."""
        import envs.control

        return envs.control.SYSTEMS[self.system.name](**self.system.kwargs)


def lecture_problem() -> Problem:
    """The lecture's Earth–Moon return trip: x₀ = (0.9, 0.1, 0, 1.05), back to x₀, α = 50,
    β = 10, Δt = 0.02 (N = 400 is the controls' length)."""
    return Problem("the lecture's Earth–Moon return trip (x₀ = (0.9, 0.1, 0, 1.05), target "
                   "x₀, α = 50, β = 10, Δt = 0.02)",
                   Control("EarthMoon", {"x_target": LECTURE_X0.copy(), "alpha": 50.0,
                                         "beta": 10.0}), LECTURE_X0.copy(), LECTURE_DT)


def torch_system(spec: Control) -> tuple[Callable, Callable, Callable]:
    """(f, ℓ, ℓ_T) in torch for a ``Control`` spec."""
    kwargs = spec.kwargs
    if spec.name == "EarthMoon":
        target = torch.tensor(np.asarray(kwargs["x_target"]), dtype=torch.float64)
        alpha, beta = float(kwargs.get("alpha", 50.0)), float(kwargs.get("beta", 10.0))
        q_E = torch.tensor([0.0, 0.0], dtype=torch.float64)
        q_M = torch.tensor([1.0, 0.0], dtype=torch.float64)

        def f(x, u):
            q, v = x[:2], x[2:]
            dE, dM = q - q_E, q - q_M
            return torch.cat([v, -MU_E * dE / dE.norm() ** 3 - MU_M * dM / dM.norm() ** 3 + u])

        def running(x, u):
            return 0.5 * (u ** 2).sum()

        def terminal(x):
            return (0.5 * alpha * ((x[:2] - target[:2]) ** 2).sum()
                    + 0.5 * beta * ((x[2:] - target[2:]) ** 2).sum())

        return f, running, terminal
    if spec.name == "LinearQuadratic":
        A, B, Q, R, Q_T = (torch.tensor(np.asarray(kwargs[k]), dtype=torch.float64)
                           for k in ("A", "B", "Q", "R", "Q_T"))
        return (lambda x, u: A @ x + B @ u, lambda x, u: 0.5 * (x @ Q @ x + u @ R @ u),
                lambda x: 0.5 * x @ Q_T @ x)
    raise ValueError(f"no torch version of {spec.name}")


def unroll(problem: Problem, U: np.ndarray, *, grad: bool = False):
    """(X, J, ∇J): the Euler unroll in torch, and the gradient by reverse-mode autodiff."""
    f, running, terminal = torch_system(problem.system)
    u = torch.tensor(np.asarray(U, dtype=np.float64), requires_grad=grad)
    x = torch.tensor(problem.x0, dtype=torch.float64)  # a new tensor: x₀ is never changed
    states, J = [x], torch.zeros((), dtype=torch.float64)
    for t in range(u.shape[0]):
        J = J + problem.dt * running(x, u[t])
        x = x + problem.dt * f(x, u[t])
        states.append(x)
    J = J + terminal(x)
    gradient = None
    if grad:
        J.backward()
        gradient = u.grad.numpy().copy()
    return torch.stack(states).detach().numpy(), float(J.detach()), gradient


def rollout(problem: Problem, U: np.ndarray) -> np.ndarray:
    return unroll(problem, U)[0]


def cost(problem: Problem, U: np.ndarray) -> float:
    return unroll(problem, U)[1]


def cost_and_gradient(problem: Problem, U: np.ndarray) -> tuple[float, np.ndarray]:
    _, J, gradient = unroll(problem, U, grad=True)
    return J, gradient


def relative_error(got: np.ndarray, expected: np.ndarray) -> float:
    """‖got − expected‖ / ‖expected‖ (Frobenius), the measure of the 1e-6 accuracy."""
    scale = np.linalg.norm(expected)
    return float(np.linalg.norm(got - expected) / (scale if scale > 0 else 1.0))


# ----------------------------------------------------------------------------------------
# What a classic slip gives, for naming it in the feedback.


def _sweep(problem: Problem, U: np.ndarray, *, slip: str = "") -> np.ndarray:
    system = problem.live()
    U = np.asarray(U, dtype=np.float64)
    dt, N = problem.dt, len(U)
    X = np.empty((N + 1, len(problem.x0)))
    X[0] = problem.x0
    for t in range(N):
        X[t + 1] = X[t] + dt * system.f(X[t], U[t])
    p = np.zeros_like(X[N]) if slip == "p_N = 0" else system.l_T_x(X[N])
    grad = np.empty_like(U)
    for t in reversed(range(N)):
        f_x, f_u = system.f_x(X[t], U[t]), system.f_u(X[t], U[t])
        if slip == "no transpose":
            f_x = f_x.T
        p_next = p
        step = system.l_x(X[t], U[t]) + f_x.T @ p_next
        p = p_next + (step if slip == "no dt in sweep" else dt * step)
        p_used = p if slip == "p_t for p_t+1" else p_next
        direction = system.l_u(X[t], U[t]) + f_u.T @ p_used
        grad[t] = direction if slip == "no dt in gradient" else dt * direction
    return grad


SLIPS = {
    "no dt in sweep": "the sweep p̂_t = p̂_{t+1} + Δt(∇ₓℓ_t + f_xᵀ p̂_{t+1}) needs its Δt",
    "no dt in gradient": "the gradient ∇_{u_t}J = Δt(∇_uℓ_t + f_uᵀ p̂_{t+1}) needs its Δt",
    "p_N = 0": "the sweep starts from p̂_N = ∇ℓ_T(x_N), not from 0",
    "p_t for p_t+1": "∇_{u_t}J uses p̂_{t+1}, the adjoint before the step back to t, not p̂_t",
    "no transpose": "the sweep uses f_xᵀ p̂_{t+1}: f_x p̂_{t+1} drops the transpose",
}


def gradient_mistakes(problem: Problem, U: np.ndarray) -> list[Mistake]:
    return [Mistake(text, _sweep(problem, U, slip=slip)) for slip, text in SLIPS.items()]


def rollout_mistakes(problem: Problem, U: np.ndarray) -> list[Mistake]:
    system = problem.live()
    U = np.asarray(U, dtype=np.float64)
    no_dt = [np.asarray(problem.x0, dtype=np.float64)]
    for t in range(len(U)):
        no_dt.append(no_dt[-1] + system.f(no_dt[-1], U[t]))
    float32 = rollout(problem, U).astype(np.float32)
    return [Mistake("x_{t+1} = x_t + Δt f(x_t, u_t): the step needs its Δt", np.array(no_dt)),
            Mistake("the states are float32 (or were rounded to it): 07 is float64 throughout",
                    float32)]


def cost_mistakes(problem: Problem, U: np.ndarray) -> list[Mistake]:
    system = problem.live()
    X = rollout(problem, U)
    running = sum(system.l(X[t], U[t]) for t in range(len(U)))
    terminal = system.l_T(X[-1])
    shifted = sum(system.l(X[t + 1], U[t]) for t in range(len(U)))
    return [
        Mistake("the running cost is Σ_t Δt ℓ(x_t, u_t): it needs its Δt", running + terminal),
        Mistake("J includes the terminal cost ℓ_T(x_N)", problem.dt * running),
        Mistake("the running cost ℓ(x_t, u_t) pairs u_t with x_t, not x_{t+1}",
                problem.dt * shifted + terminal),
    ]


# ----------------------------------------------------------------------------------------
# The optimum of an LQ problem and the shooting iterations.


def riccati_optimum(problem: Problem, N: int) -> tuple[np.ndarray, float]:
    """(U*, J*) of an LQ problem from the finite-horizon discrete Riccati recursion, with
    A_d = I + Δt A, B_d = Δt B, stage weights Δt Q, Δt R and final weight Q_T."""
    k = problem.system.kwargs
    A, B, Q, R, Q_T = (np.asarray(k[name], dtype=np.float64)
                       for name in ("A", "B", "Q", "R", "Q_T"))
    dt = problem.dt
    A_d, B_d = np.eye(len(A)) + dt * A, dt * B
    Q_d, R_d = dt * 0.5 * (Q + Q.T), dt * 0.5 * (R + R.T)
    P = 0.5 * (Q_T + Q_T.T)
    gains = []
    for _ in range(N):
        K = np.linalg.solve(R_d + B_d.T @ P @ B_d, B_d.T @ P @ A_d)
        P = Q_d + A_d.T @ P @ (A_d - B_d @ K)
        gains.append(K)
    x, U = np.asarray(problem.x0, dtype=np.float64), []
    for K in reversed(gains):
        U.append(-K @ x)
        x = A_d @ x + B_d @ U[-1]
    return np.array(U), float(0.5 * problem.x0 @ P @ problem.x0)


ADAM_BETAS, ADAM_EPS = (0.9, 0.999), 1e-8


def shooting(problem: Problem, U0: np.ndarray, n_iters: int, lr: float, method: str, *,
             bias_correction: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(U_{n_iters}, [J(U_0) … J(U_{n_iters−1})]) with the grader's autograd gradients."""
    iterates, costs = shooting_history(problem, U0, n_iters, lr, method,
                                       bias_correction=bias_correction)
    return iterates[-1], costs


def shooting_history(problem: Problem, U0: np.ndarray, n_iters: int, lr: float, method: str,
                     *, bias_correction: bool = True) -> tuple[list[np.ndarray], np.ndarray]:
    """([U_0 … U_{n_iters}], [J(U_0) … J(U_{n_iters−1})])."""
    U = np.array(U0, dtype=np.float64)
    m, v = np.zeros_like(U), np.zeros_like(U)
    beta1, beta2 = ADAM_BETAS
    iterates, costs = [U], []
    for k in range(1, n_iters + 1):
        J, g = cost_and_gradient(problem, U)
        costs.append(J)
        if method == "gd":
            U = U - lr * g
        else:
            m = beta1 * m + (1 - beta1) * g
            v = beta2 * v + (1 - beta2) * g * g
            m_hat = m / (1 - beta1 ** k) if bias_correction else m
            v_hat = v / (1 - beta2 ** k) if bias_correction else v
            U = U - lr * m_hat / (np.sqrt(v_hat) + ADAM_EPS)
        iterates.append(U)
    return iterates, np.array(costs)


def lq_hessian(problem: Problem, N: int) -> np.ndarray:
    """∇²J (N·m, N·m) of an LQ problem: its gradient is affine in U, so column i is
    ∇J(e_i) − ∇J(0)."""
    m = np.asarray(problem.system.kwargs["B"]).shape[1]
    zero = _sweep(problem, np.zeros((N, m))).ravel()
    columns = []
    for i in range(N * m):
        U = np.zeros(N * m)
        U[i] = 1.0
        columns.append(_sweep(problem, U.reshape(N, m)).ravel() - zero)
    return np.stack(columns, axis=1)


def gd_step_size(problem: Problem, N: int, fraction: float = 1.0) -> tuple[float, float]:
    """(lr, κ): ``fraction``/L with L the largest eigenvalue of ∇²J, and ∇²J's condition."""
    H = lq_hessian(problem, N)
    eigenvalues = np.linalg.eigvalsh(0.5 * (H + H.T))
    return fraction / eigenvalues[-1], eigenvalues[-1] / eigenvalues[0]


# ----------------------------------------------------------------------------------------
# Random problems and controls.


@dataclass(frozen=True)
class Case:
    label: str
    problem: Problem
    U: np.ndarray


def random_lq_problem(rng: np.random.Generator, index: int) -> Problem:
    n, m = int(rng.integers(1, 5)), int(rng.integers(1, 4))
    A = rng.normal(scale=0.8, size=(n, n))
    B = rng.normal(size=(n, m))
    weights = []
    for size in (n, m, n):
        M = rng.normal(size=(size, size))
        weights.append(M @ M.T / size + 0.1 * np.eye(size))
    Q, R, Q_T = weights
    dt = float(rng.choice([0.05, 0.1]))
    x0 = rng.normal(size=n)
    return Problem(f"random LQ system #{index} ({n} states, {m} controls, Δt = {dt}, "
                   f"x₀ = {np.round(x0, 3).tolist()})",
                   Control("LinearQuadratic", {"A": A, "B": B, "Q": Q, "R": R, "Q_T": Q_T}),
                   x0, dt)


def random_earth_moon_problem(rng: np.random.Generator, index: int) -> Problem:
    x0 = LECTURE_X0 + rng.normal(scale=0.05, size=4)
    target = LECTURE_X0 + rng.normal(scale=0.3, size=4)
    alpha, beta = float(rng.choice([50.0, 5.0, 1.0])), float(rng.choice([10.0, 2.0, 0.0]))
    dt = float(rng.choice([0.01, 0.02, 0.05]))
    return Problem(f"Earth–Moon problem #{index} (x₀ = {np.round(x0, 3).tolist()}, target "
                   f"{np.round(target, 3).tolist()}, α = {alpha:g}, β = {beta:g}, Δt = {dt})",
                   Control("EarthMoon", {"x_target": target, "alpha": alpha, "beta": beta}),
                   x0, dt)


def clear_of_the_bodies(problem: Problem, U: np.ndarray, distance: float = 0.1) -> bool:
    """Whether the Euler trajectory keeps ``distance`` from the Earth and the Moon."""
    system = problem.live()
    X = [np.asarray(problem.x0, dtype=np.float64)]
    with np.errstate(all="ignore"):
        for u in U:
            X.append(X[-1] + problem.dt * system.f(X[-1], u))
    X = np.array(X)
    q = X[:, :2]
    return bool(np.all(np.isfinite(X))
                and np.linalg.norm(q, axis=1).min() > distance
                and np.linalg.norm(q - [1.0, 0.0], axis=1).min() > distance)


def random_cases(seed: int, n_lq: int, n_earth_moon: int, max_lq_steps: int = 40,
                 max_earth_moon_steps: int = 300) -> list[Case]:
    """Random problems with random controls; the first of each kind has N = 1."""
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n_lq):
        problem = random_lq_problem(rng, i + 1)
        m = np.asarray(problem.system.kwargs["B"]).shape[1]
        N = 1 if i == 0 else int(rng.integers(2, max_lq_steps + 1))
        U = rng.normal(size=(N, m))
        cases.append(Case(f"{problem.label}, N = {N}, random controls", problem, U))
    while len(cases) < n_lq + n_earth_moon:
        problem = random_earth_moon_problem(rng, len(cases) - n_lq + 1)
        first = len(cases) == n_lq
        N = 1 if first else int(rng.integers(2, max_earth_moon_steps + 1))
        U = rng.normal(scale=0.2, size=(N, 2))
        if clear_of_the_bodies(problem, U):
            cases.append(Case(f"{problem.label}, N = {N}, random thrusts", problem, U))
    return cases
