"""Hidden tests of direct_shooting: its iterates, the LQ optimum, and Adam's budget on the
Earth–Moon problem.

The iterates of gradient descent and of Adam are fixed by the contract (U₀ = U0, costs[k] =
J(U_k), U = U_{n_iters}), so they are compared with the grader's own iteration, whose gradients
come from torch autograd through the Euler unroll. Rounding differences between a numpy sweep
and autograd (about 1e-14 relative) stay that small over the few iterations compared.
"""

import numpy as np
import pytest

from autograder.boundary import Control
from autograder.feedback import Mistake, as_array, expect_close, fail
from autograder.suites.hidden_lib import control

pytestmark = pytest.mark.timeout(90)

FUNCTION = "direct_shooting"


def shooting_result(student, problem: control.Problem, U0, n_iters, lr, method, case):
    result = student.direct_shooting(problem.system, problem.x0, U0, problem.dt, n_iters, lr,
                                     method=method)
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(FUNCTION, case, f"returned a {type(result).__name__}, expected a tuple "
                   "(U, costs)")
    U = as_array(result[0], function=FUNCTION, case=case, shape=np.shape(U0),
                 what=f"U {np.shape(U0)}, the shape of U0")
    costs = as_array(result[1], function=FUNCTION, case=case, shape=(n_iters,),
                     what="costs (n_iters,): costs[k] = J(U_k) for k = 0 … n_iters − 1")
    return U, costs


def compare_iterates(student, problem, U0, n_iters, lr, method, label):
    case = f"{label}, method={method!r}, lr = {lr:.4g}, {n_iters} iterations from random U0"
    U, costs = shooting_result(student, problem, U0, n_iters, lr, method, case)
    iterates, costs_one_more = control.shooting_history(problem, U0, n_iters + 1, lr, method)
    expected_U, expected_costs = iterates[n_iters], costs_one_more[:n_iters]
    if (np.allclose(costs, expected_costs, atol=1e-10, rtol=1e-8)
            and np.allclose(U, expected_U, atol=1e-9, rtol=1e-7)):
        return
    # Wrong somewhere: name the mistake if it is a classic one.
    cost_mistakes = [Mistake("costs[k] must be J(U_k), recorded before the k-th step: these "
                             "are J(U_1) … J(U_n)", costs_one_more[1:])]
    U_mistakes = [Mistake("U must be U_{n_iters}, after the last step: this is U_{n_iters−1}",
                          iterates[n_iters - 1]),
                  Mistake("one step too many: this is U_{n_iters+1}", iterates[n_iters + 1])]
    if method == "gd":
        U_mistakes.append(Mistake("the step is U ← U − lr·∇J: this one climbs (U + lr·∇J)",
                                  control.shooting(problem, U0, n_iters, -lr, "gd")[0]))
    else:
        U_mistakes.append(Mistake("Adam's moments need the bias correction m̂ = m/(1 − β₁ᵏ), "
                                  "v̂ = v/(1 − β₂ᵏ)", control.shooting(
                                      problem, U0, n_iters, lr, "adam",
                                      bias_correction=False)[0]))
    expect_close(costs, expected_costs, function=FUNCTION, case=case, atol=1e-10, rtol=1e-8,
                 what="costs: costs[k] = J(U_k)", labels=lambda w: f"costs[{w[0]}]",
                 mistakes=cost_mistakes)
    expect_close(U, expected_U, function=FUNCTION, case=case, atol=1e-9, rtol=1e-7,
                 what="U = U_{n_iters}", labels=lambda w: f"U[{w[0]}, {w[1]}]",
                 mistakes=U_mistakes)


def lq_iterate_cases(seed: int, count: int):
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(count):
        problem = control.random_lq_problem(rng, i + 1)
        m = np.asarray(problem.system.kwargs["B"]).shape[1]
        N = int(rng.integers(2, 25))
        cases.append((problem, N, rng.normal(size=(N, m))))
    return cases


@pytest.mark.function("direct_shooting")
@pytest.mark.points(0.75)
def test_direct_shooting_gd_iterates(student, each):
    """With method="gd", are U and costs the iterates of U ← U − lr·∇J, on random LQ systems?"""

    def check(item):
        problem, N, U0 = item
        lr, _ = control.gd_step_size(problem, N, fraction=0.5)
        compare_iterates(student, problem, U0, 12, lr, "gd", f"{problem.label}, N = {N}")

    each(lq_iterate_cases(seed=7073, count=4), check)


@pytest.mark.function("direct_shooting")
@pytest.mark.points(0.75)
def test_direct_shooting_adam_iterates(student, each):
    """With method="adam", are U and costs the iterates of the lecture code's Adam (β₁ = 0.9,
    β₂ = 0.999, ε = 1e-8, bias-corrected), on random LQ systems and an Earth–Moon problem?"""
    rng = np.random.default_rng(7074)
    target = control.LECTURE_X0 + rng.normal(scale=0.3, size=4)
    earth_moon = control.Problem(
        f"an Earth–Moon problem (x₀ = (0.9, 0.1, 0, 1.05), target "
        f"{np.round(target, 3).tolist()}, α = 50, β = 10, Δt = 0.02), N = 100",
        Control("EarthMoon", {"x_target": target, "alpha": 50.0, "beta": 10.0}),
        control.LECTURE_X0.copy(), control.LECTURE_DT)
    cases = [(p, N, U0, 12, 0.05, p.label + f", N = {N}")
             for p, N, U0 in lq_iterate_cases(seed=7075, count=3)]
    cases.append((earth_moon, 100, rng.normal(scale=0.05, size=(100, 2)), 5, 5e-3,
                  earth_moon.label))

    def check(item):
        problem, _, U0, n_iters, lr, label = item
        compare_iterates(student, problem, U0, n_iters, lr, "adam", label)

    each(cases, check)


OSCILLATOR = control.Problem(
    "the damped oscillator ẋ = (x₂, −x₁ − 0.2x₂ + u) (x₀ = (1, −0.5), N = 50, Δt = 0.05, "
    "Q = I, R = 0.5, Q_T = 5I)",
    Control("LinearQuadratic", {"A": np.array([[0.0, 1.0], [-1.0, -0.2]]),
                                "B": np.array([[0.0], [1.0]]), "Q": np.eye(2),
                                "R": np.array([[0.5]]), "Q_T": 5 * np.eye(2)}),
    np.array([1.0, -0.5]), 0.05)


@pytest.mark.function("direct_shooting")
@pytest.mark.points(0.75)
def test_direct_shooting_gd_reaches_the_riccati_optimum_hidden(student, each):
    """With method="gd" and enough steps, do U and J(U) reach the Riccati solution, on a damped
    oscillator and a 4-state system? (lr = 0.80/L and 0.89/L, where ∇²J has condition numbers
    16 and 21. After the 250 and 300 steps the reference is within 3e-7 and 1.1e-6 of U*,
    relative to max|u*|, against the tolerance 1e-5, and within 1e-14 of J*.)"""
    four_states = control.random_lq_problem(np.random.default_rng(2), 1)
    cases = [(OSCILLATOR, 50, 2.0, 250), (four_states, 30, 1.0, 300)]

    def check(item):
        problem, N, lr, n_iters = item
        m = np.asarray(problem.system.kwargs["B"]).shape[1]
        case = f"{problem.label}, N = {N}, method=\"gd\", lr = {lr}, {n_iters} iterations " \
               "from U = 0"
        U, costs = shooting_result(student, problem, np.zeros((N, m)), n_iters, lr, "gd", case)
        U_star, J_star = control.riccati_optimum(problem, N)
        if not costs[-1] <= costs[0]:
            raise fail(FUNCTION, case, f"the cost went from {costs[0]:.6g} to {costs[-1]:.6g}: "
                       "steps U ← U − lr·∇J must lower it here")
        J = control.cost(problem, U)
        expect_close(J, J_star, function=FUNCTION, case=case, atol=1e-10, rtol=1e-8,
                     what="J(U), which should have reached the Riccati optimum J* = ½x₀ᵀP₀x₀")
        expect_close(U, U_star, function=FUNCTION, case=case, atol=1e-5 * np.abs(U_star).max(),
                     rtol=0.0, what="U, which should have reached the Riccati controls "
                     "u*_t = −K_t x*_t", labels=lambda w: f"U[{w[0]}, {w[1]}]")

    each(cases, check)


EARTH_MOON_TRIPS = [np.array([-0.8, 0.3, -0.3, -1.0])]
ADAM_ITERS, ADAM_LR, ADAM_FACTOR = 60, 5e-3, 10.0


@pytest.mark.function("direct_shooting")
@pytest.mark.points(0.75)
def test_direct_shooting_adam_lowers_another_earth_moon_trip(student, each):
    """With Adam (lr 5e-3) for 60 iterations from U = 0, does the cost of the return trip from
    another start fall by a factor of 10? (The reference: 36.79 → 1.09, a factor of 34, on a
    smooth stretch of its cost curve: from iteration 50 to 70 its cost stays within 0.9–1.4.)"""

    def check(start):
        problem = control.Problem(
            f"the Earth–Moon return trip from x₀ = {start.tolist()} (target x₀, α = 50, "
            "β = 10, Δt = 0.02, N = 400)",
            Control("EarthMoon", {"x_target": start, "alpha": 50.0, "beta": 10.0}), start,
            control.LECTURE_DT)
        case = f"{problem.label}, method=\"adam\", lr = {ADAM_LR}, {ADAM_ITERS} iterations " \
               "from U = 0"
        U0 = np.zeros((control.LECTURE_N, 2))
        U, costs = shooting_result(student, problem, U0, ADAM_ITERS, ADAM_LR, "adam", case)
        J0, J = control.cost(problem, U0), control.cost(problem, U)
        if not J <= J0 / ADAM_FACTOR:
            raise fail(FUNCTION, case, f"J(U) = {J:.6g} for the U returned, expected at most "
                       f"{J0 / ADAM_FACTOR:.4g} (a tenth of J(0) = {J0:.4g}). Check Adam's "
                       "moments (β₁ = 0.9, β₂ = 0.999), the bias correction and ε")

    each(EARTH_MOON_TRIPS, check)
