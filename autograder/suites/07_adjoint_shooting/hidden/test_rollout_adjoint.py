"""Hidden tests of euler_rollout, shooting_cost and adjoint_gradient on random controls.

Random LQ systems (1–4 states, 1–3 controls) and random Earth–Moon problems (starts near the
lecture's orbit, other targets and weights, Δt ∈ {0.01, 0.02, 0.05}, trajectories that keep
clear of both bodies), with horizons from N = 1 up. The expected values are the grader's own:
the Euler unroll in torch, and its gradient by reverse-mode autodiff. Everything in 07 is
float64, so the tolerances are tight: the gradient must reach a relative accuracy of 1e-6.
"""

import pytest

from autograder.feedback import as_array, as_float, expect_close, fail
from autograder.suites.hidden_lib import control

pytestmark = pytest.mark.timeout(60)

CASES = control.random_cases(seed=7070, n_lq=6, n_earth_moon=6)
LQ_GRADIENT_CASES = control.random_cases(seed=7071, n_lq=10, n_earth_moon=0)
EARTH_MOON_GRADIENT_CASES = control.random_cases(seed=7072, n_lq=0, n_earth_moon=4,
                                                 max_earth_moon_steps=400)
GRADIENT_ACCURACY = 1e-6


def state_entry(where: tuple) -> str:
    return f"x_{where[0]}[{where[1]}]"


def control_entry(where: tuple) -> str:
    return f"∇_(u_{where[0]})J[{where[1]}]"


@pytest.mark.function("euler_rollout")
@pytest.mark.points(1.5)
def test_euler_rollout_random_controls(student, each):
    """Is X = (x₀, …, x_N) the Euler rollout, on random LQ and Earth–Moon problems?"""

    def check(case: control.Case):
        p = case.problem
        expected = control.rollout(p, case.U)
        got = student.euler_rollout(p.system, p.x0, case.U, p.dt)
        expect_close(got, expected, function="euler_rollout", case=case.label, atol=1e-9,
                     rtol=1e-9, what=f"X ({len(case.U) + 1}, {len(p.x0)}): x₀ … x_N",
                     labels=state_entry, mistakes=control.rollout_mistakes(p, case.U))

    each(CASES, check)


@pytest.mark.function("shooting_cost")
@pytest.mark.points(1.5)
def test_shooting_cost_random_controls(student, each):
    """Is J = Σ_t Δt ℓ(x_t, u_t) + ℓ_T(x_N), on random LQ and Earth–Moon problems?"""

    def check(case: control.Case):
        p = case.problem
        got = as_float(student.shooting_cost(p.system, p.x0, case.U, p.dt),
                       function="shooting_cost", case=case.label, what="J, a number")
        expect_close(got, control.cost(p, case.U), function="shooting_cost", case=case.label,
                     atol=1e-10, rtol=1e-9, what="J",
                     mistakes=control.cost_mistakes(p, case.U))

    each(CASES, check)


def check_gradient(student, case: control.Case) -> None:
    p = case.problem
    result = student.adjoint_gradient(p.system, p.x0, case.U, p.dt)
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail("adjoint_gradient", case.label, f"returned a {type(result).__name__}, "
                   "expected a tuple (J, grad)")
    J, expected = control.cost_and_gradient(p, case.U)
    grad = as_array(result[1], function="adjoint_gradient", case=case.label,
                    shape=case.U.shape, what=f"grad {case.U.shape}, the shape of U")
    error = control.relative_error(grad, expected)
    if error > GRADIENT_ACCURACY:
        try:
            expect_close(grad, expected, function="adjoint_gradient", case=case.label,
                         atol=0.0, rtol=0.0, what="grad", labels=control_entry,
                         mistakes=control.gradient_mistakes(p, case.U))
        except AssertionError as failure:
            raise fail("adjoint_gradient", case.label, f"‖grad − ∇J‖/‖∇J‖ = {error:.2e} "
                       f"against autograd through the Euler unroll, expected at most "
                       f"{GRADIENT_ACCURACY:g}; "
                       f"{str(failure).removeprefix(f'adjoint_gradient on {case.label}: ')}"
                       ) from None
    expect_close(as_float(result[0], function="adjoint_gradient", case=case.label), J,
                 function="adjoint_gradient", case=case.label, atol=1e-10, rtol=1e-9,
                 what="J, the first of (J, grad)")


@pytest.mark.function("adjoint_gradient")
@pytest.mark.points(2)
def test_adjoint_gradient_linear_quadratic_matches_autograd(student, each):
    """On random LQ systems, is the sweep's gradient the one autograd gives through the Euler
    unroll, to a relative accuracy of 1e-6?"""
    each(LQ_GRADIENT_CASES, lambda case: check_gradient(student, case))


@pytest.mark.function("adjoint_gradient")
@pytest.mark.points(2)
def test_adjoint_gradient_earth_moon_matches_autograd(student, each):
    """On Earth–Moon problems with random thrusts (up to N = 400), is the sweep's gradient
    the one autograd gives through the Euler unroll, to a relative accuracy of 1e-6?"""
    each(EARTH_MOON_GRADIENT_CASES, lambda case: check_gradient(student, case))


@pytest.mark.function("adjoint_gradient")
@pytest.mark.points(0.5)
def test_adjoint_gradient_returns_the_cost(student, each):
    """Is the J that adjoint_gradient returns the cost of U, on random LQ and Earth–Moon
    problems?"""

    def check(case: control.Case):
        p = case.problem
        result = student.adjoint_gradient(p.system, p.x0, case.U, p.dt)
        if not isinstance(result, tuple | list) or len(result) != 2:
            raise fail("adjoint_gradient", case.label, f"returned a {type(result).__name__}, "
                       "expected a tuple (J, grad)")
        expect_close(as_float(result[0], function="adjoint_gradient", case=case.label),
                     control.cost(p, case.U), function="adjoint_gradient", case=case.label,
                     atol=1e-10, rtol=1e-9, what="J, the first of (J, grad)",
                     mistakes=control.cost_mistakes(p, case.U))

    each(CASES, check)
