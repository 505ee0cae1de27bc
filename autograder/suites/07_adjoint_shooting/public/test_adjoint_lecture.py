"""Public checks of 07_adjoint_shooting: the lecture's Earth–Moon return trip and a double
integrator whose optimum the discrete Riccati recursion gives.

These ship to students and run in their kernel with ``check("euler_rollout")``. They hold only
numbers of the lecture's problem (x₀ = (0.9, 0.1, 0, 1.05), N = 400, Δt = 0.02, α = 50, β = 10,
back to the start) and of the double integrator, and the budgets of the shooting checks.
"""

import numpy as np
import pytest

from autograder.boundary import Control
from autograder.feedback import Mistake, as_array, as_float, expect_close, fail

pytestmark = pytest.mark.timeout(60)

X0 = np.array([0.9, 0.1, 0.0, 1.05])
N, DT = 400, 0.02
EARTH_MOON = Control("EarthMoon", {"x_target": X0, "alpha": 50.0, "beta": 10.0})
LECTURE = "the lecture's Earth–Moon return trip (x₀ = (0.9, 0.1, 0, 1.05), N = 400, Δt = 0.02)"

# With no thrust (U = 0): the states x₁, x₂₀₀, x₄₀₀ and the cost; with the constant thrust
# u_t = (0.05, −0.02): the cost; the gradient at U = 0 at t = 0, 100, 200, 399.
X_NO_THRUST = {1: [0.9, 0.121, -0.01575578532511799, 1.0388212667702774],
               200: [0.4386352306585958, -0.8030504039008665, 1.0817171260809235,
                     0.276213923318638],
               400: [-0.17898576592124166, 1.2242758847402953, -0.8194315095355243,
                     -0.26817401443406136]}
J_NO_THRUST = 72.75041735747493
J_CONSTANT_THRUST = 102.20378448791426
GRAD_NO_THRUST = {0: [-1.442288854793068, -0.09116735147535014],
                  100: [9.226284853725303, 11.459697890748696],
                  200: [-6.27958577751668, 2.623258862825277],
                  399: [-0.16388630190710488, -0.2636348028868123]}

# The double integrator q̈ = u from x₀ = (1, 0), N = 50, Δt = 0.05, Q = Q_T = I, R = 1, and the
# optimal cost J* = ½ x₀ᵀ P₀ x₀ from the finite-horizon discrete Riccati recursion.
DOUBLE_INTEGRATOR = Control("LinearQuadratic", {
    "A": np.array([[0.0, 1.0], [0.0, 0.0]]), "B": np.array([[0.0], [1.0]]), "Q": np.eye(2),
    "R": np.array([[1.0]]), "Q_T": np.eye(2)})
DI_X0, DI_N, DI_DT = np.array([1.0, 0.0]), 50, 0.05
DI_J_STAR = 0.9029569312155662
DI_LABEL = ("the double integrator q̈ = u (x₀ = (1, 0), N = 50, Δt = 0.05, Q = Q_T = I, "
            "R = 1)")

ADAM_ITERS, ADAM_LR, ADAM_FACTOR = 60, 5e-3, 10.0


def lecture_states(where: tuple) -> str:
    return f"x_{where[0]}[{where[1]}]" if len(where) == 2 else f"x[{where[0]}]"


def pair(result, function: str, case: str) -> tuple:
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(function, case, f"returned a {type(result).__name__}, expected a tuple of "
                   "two: (J, grad)" if function == "adjoint_gradient" else "expected a tuple "
                   "(U, costs)")
    return result[0], result[1]


@pytest.mark.function("euler_rollout")
@pytest.mark.points(0.5)
def test_euler_rollout_lecture_trip_without_thrust(student):
    """Without thrust, does the rollout start at x₀ and pass the lecture's states x₁, x₂₀₀,
    x₄₀₀?"""
    case = f"{LECTURE}, U = 0"
    X = as_array(student.euler_rollout(EARTH_MOON, X0, np.zeros((N, 2)), DT),
                 function="euler_rollout", case=case, shape=(N + 1, 4),
                 what="X (N + 1, 4): x₀ … x_N")
    float32 = "the states are float32 (or were rounded to it): 07 is float64 throughout"
    expect_close(X[0], X0, function="euler_rollout", case=case, atol=1e-12,
                 what="x₀, the first row of X", mistakes=[Mistake(float32, np.float32(X0))])
    for t, expected in X_NO_THRUST.items():
        mistakes = [Mistake(float32, np.float32(expected))]
        if t == 1:
            mistakes.append(Mistake("x_{t+1} = x_t + Δt f(x_t, u_t): the step needs its Δt",
                                    X0 + (np.asarray(expected) - X0) / DT))
        expect_close(X[t], expected, function="euler_rollout", case=case, atol=1e-9,
                     rtol=1e-9, what=f"x_{t}", mistakes=mistakes)


@pytest.mark.function("shooting_cost")
@pytest.mark.points(0.5)
def test_shooting_cost_lecture_trip(student):
    """Is J the lecture's 72.7504 without thrust, and 102.2038 with u_t = (0.05, −0.02)?"""
    for U, expected, label in ((np.zeros((N, 2)), J_NO_THRUST, "U = 0"),
                               (np.tile([0.05, -0.02], (N, 1)), J_CONSTANT_THRUST,
                                "u_t = (0.05, −0.02) for every t")):
        case = f"{LECTURE}, {label}"
        J = as_float(student.shooting_cost(EARTH_MOON, X0, U, DT), function="shooting_cost",
                     case=case, what="J, a number")
        fuel = DT * N * 0.5 * float(U[0] @ U[0])
        expect_close(J, expected, function="shooting_cost", case=case, atol=1e-9, rtol=1e-9,
                     what="J", mistakes=[Mistake("the running cost is Σ_t Δt ℓ(x_t, u_t): it "
                                                 "needs its Δt", expected + fuel / DT - fuel)]
                     if fuel else [])


@pytest.mark.function("adjoint_gradient")
@pytest.mark.points(1.5)
def test_adjoint_gradient_lecture_trip_without_thrust(student):
    """At U = 0, does the sweep return J and the gradient the lecture's problem has?"""
    case = f"{LECTURE}, U = 0"
    J, grad = pair(student.adjoint_gradient(EARTH_MOON, X0, np.zeros((N, 2)), DT),
                   "adjoint_gradient", case)
    expect_close(as_float(J, function="adjoint_gradient", case=case), J_NO_THRUST,
                 function="adjoint_gradient", case=case, atol=1e-9, rtol=1e-9,
                 what="J, the first of (J, grad)")
    grad = as_array(grad, function="adjoint_gradient", case=case, shape=(N, 2),
                    what="grad (N, 2): ∇_{u_t}J for t = 0 … N − 1")
    for t, expected in GRAD_NO_THRUST.items():
        mistakes = [Mistake("the gradient ∇_{u_t}J = Δt(∇_uℓ_t + f_uᵀ p̂_{t+1}) needs its Δt",
                            np.asarray(expected) / DT)]
        expect_close(grad[t], expected, function="adjoint_gradient", case=case, atol=1e-8,
                     rtol=1e-7, what=f"∇_(u_{t})J", mistakes=mistakes)


@pytest.mark.function("direct_shooting")
@pytest.mark.points(1)
def test_direct_shooting_gd_reaches_the_riccati_optimum(student):
    """With method="gd", 200 steps of lr 1.5 from U = 0: is J(U) the Riccati optimum J*?"""
    case = f"{DI_LABEL}, method=\"gd\", lr = 1.5, 200 iterations from U = 0"
    U, costs = pair(student.direct_shooting(DOUBLE_INTEGRATOR, DI_X0, np.zeros((DI_N, 1)),
                                            DI_DT, 200, 1.5, method="gd"),
                    "direct_shooting", case)
    as_array(U, function="direct_shooting", case=case, shape=(DI_N, 1), what="U (N, 1)")
    costs = as_array(costs, function="direct_shooting", case=case, shape=(200,),
                     what="costs (n_iters,): costs[k] = J(U_k)")
    expect_close(costs[0], 1.75, function="direct_shooting", case=case, atol=1e-9,
                 what="costs[0] = J(U₀), the cost before the first step")
    if not costs[-1] <= costs[0]:
        raise fail("direct_shooting", case, f"the cost went from {costs[0]:.6g} to "
                   f"{costs[-1]:.6g}: a step U ← U − lr·∇J must lower it here")
    expect_close(costs[-1], DI_J_STAR, function="direct_shooting", case=case, atol=1e-9,
                 rtol=1e-9, what="costs[-1], which should have reached the Riccati optimum J*")


@pytest.mark.function("direct_shooting")
@pytest.mark.points(1)
def test_direct_shooting_adam_lowers_the_earth_moon_cost(student):
    """With the lecture's Adam (lr 5e-3) and 60 iterations from U = 0, does the Earth–Moon
    cost fall by a factor of 10 (the reference reaches 1.88 from 72.75)?"""
    case = f"{LECTURE}, method=\"adam\", lr = {ADAM_LR}, {ADAM_ITERS} iterations from U = 0"
    U, costs = pair(student.direct_shooting(EARTH_MOON, X0, np.zeros((N, 2)), DT, ADAM_ITERS,
                                            ADAM_LR), "direct_shooting", case)
    as_array(U, function="direct_shooting", case=case, shape=(N, 2), what="U (N, 2)")
    costs = as_array(costs, function="direct_shooting", case=case, shape=(ADAM_ITERS,),
                     what="costs (n_iters,): costs[k] = J(U_k)")
    expect_close(costs[0], J_NO_THRUST, function="direct_shooting", case=case, atol=1e-8,
                 what="costs[0] = J(U₀), the cost before the first step")
    if not costs[-1] <= J_NO_THRUST / ADAM_FACTOR:
        raise fail("direct_shooting", case, f"costs[-1] = {costs[-1]:.6g}, expected at most "
                   f"{J_NO_THRUST / ADAM_FACTOR:.4g} (a tenth of J(0) = {J_NO_THRUST:.4g}). "
                   "Check Adam's moments (β₁ = 0.9, β₂ = 0.999), the bias correction and ε")
