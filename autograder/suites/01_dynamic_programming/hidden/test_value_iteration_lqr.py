"""Hidden tests of value iteration, the choice of γ, and the discounted Riccati equation."""

import numpy as np
import pytest
import scipy.linalg

from autograder.feedback import Mistake, as_array, as_float, expect_close, fail, state

pytestmark = pytest.mark.timeout(20)


def split_pair(result, function, label, names="(V, h)"):
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(function, label, f"expected a tuple {names}")
    return result


@pytest.mark.function("value_iteration")
@pytest.mark.points(1.5)
def test_value_iteration_random_stochastic_mdps(student, random_cases, dp, each):
    """Is V* right and h greedy in it on random stochastic MDPs?"""

    def check(case):
        S = case.mdp.n_states
        target = dp.q_star(case.mdp, case.gamma)
        V, h = split_pair(student.value_iteration(case.mdp, case.gamma), "value_iteration",
                          case.label)
        rho = dp.backup(case.mdp, np.zeros(S), 0.0)
        expect_close(V, target.max(axis=1), labels=state,
                     function="value_iteration", case=case.label,
                     atol=1e-5, rtol=1e-6, what="V*(x), shape (S,)",
                     mistakes=[Mistake("stopped after one update (V₁ = max_u ρ(x, u))",
                                       rho.max(axis=1)),
                               Mistake("min instead of max over actions",
                                       lambda: _v_min(dp, case.mdp, case.gamma))])
        h = as_array(h, function="value_iteration", case=case.label, shape=(S,), integer=True,
                     what="h, one action index per state")
        chosen = target[np.arange(S), h]
        bad = np.flatnonzero(chosen < target.max(axis=1) - 1e-6)
        if bad.size:
            x = int(bad[0])
            raise fail("value_iteration", case.label,
                       f"h is not greedy at x = {x}: Q*(x, h(x)) = {chosen[x]:.6g} < "
                       f"V*(x) = {target[x].max():.6g}")

    each(random_cases, check)


def _v_min(dp, mdp, gamma):
    V = np.zeros(mdp.n_states)
    for _ in range(3000):
        V = dp.backup(mdp, V, gamma).min(axis=1)
    return V


@pytest.mark.function("value_iteration")
@pytest.mark.points(0.5)
def test_value_iteration_stopping_rule(student, reference, recycling_robot):
    """Does max_iters bound the number of updates, returning the last iterate?"""
    for max_iters in (1, 2, 5):
        expected, _ = reference.value_iteration(recycling_robot, 0.9, max_iters=max_iters)
        V, _ = split_pair(student.value_iteration(recycling_robot, 0.9, max_iters=max_iters),
                          "value_iteration", "the recycling robot")
        expect_close(V, expected, labels=state, function="value_iteration",
                     case=f"the recycling robot, γ = 0.9, max_iters = {max_iters}",
                     what=f"V_{max_iters}, the iterate after {max_iters} updates")


@pytest.mark.function("min_discount")
@pytest.mark.points(0.5)
def test_min_discount_is_the_smallest(student):
    """Is γ the smallest discount with γ^horizon ≥ weight, for other horizons and weights?"""
    for horizon, weight in ((10, 0.5), (100, 0.01), (1, 0.3), (25, 0.9)):
        label = f"horizon {horizon}, weight {weight}"
        gamma = as_float(student.min_discount(horizon, weight), function="min_discount",
                         case=label)
        expected = weight ** (1 / horizon)
        if not np.isclose(gamma, expected, rtol=0, atol=1e-9):
            hint = ""
            if np.isclose(gamma, weight**horizon):
                hint = " Likely mistake: weight**horizon instead of weight**(1/horizon)."
            raise fail("min_discount", label, f"expected {expected:.9f}, got {gamma:.9f}; "
                       f"γ^{horizon} should just reach {weight}.{hint}")


def scipy_riccati(A, B, Q, R, gamma):
    """The grader's own answer: the standard DARE of the system scaled by √γ."""
    Y = scipy.linalg.solve_discrete_are(np.sqrt(gamma) * A, np.sqrt(gamma) * B, Q, R)
    K = gamma * np.linalg.solve(gamma * B.T @ Y @ B + R, B.T @ Y @ A)
    return Y, K


def lqr_cases():
    rng = np.random.default_rng(2017)
    cases = [("a scalar system a = 1.2, b = 0.5, q = 1, r = 2, γ = 0.9",
              np.array([[1.2]]), np.array([[0.5]]), np.eye(1), np.array([[2.0]]), 0.9)]
    for i in range(4):
        n, m = (3, 2) if i % 2 == 0 else (4, 1)
        A = rng.normal(scale=0.6, size=(n, n))
        B = rng.normal(size=(n, m))
        M = rng.normal(size=(n, n))
        Q = M @ M.T + 0.1 * np.eye(n)
        N = rng.normal(size=(m, m))
        R = N @ N.T + 0.5 * np.eye(m)
        gamma = (0.9, 0.95, 0.8, 0.99)[i]
        cases.append((f"random system #{i + 1} (n = {n}, m = {m}), γ = {gamma}",
                      A, B, Q, R, gamma))
    return cases


@pytest.mark.function("discounted_riccati")
@pytest.mark.points(1.5)
def test_discounted_riccati_matches_scipy(student, each):
    """Do Y and K match scipy's solve_discrete_are on the √γ-scaled system?"""

    def check(case):
        label, A, B, Q, R, gamma = case
        Y_ref, K_ref = scipy_riccati(A, B, Q, R, gamma)
        Y, K = split_pair(student.discounted_riccati(A, B, Q, R, gamma), "discounted_riccati",
                          label, "(Y, K)")
        Y_plain, K_plain = scipy_riccati(A, B, Q, R, 1.0) if _stabilisable(A, B) else (None,
                                                                                       None)
        mistakes = [Mistake("γ is missing: this is the undiscounted Riccati equation", Y_plain)
                    ] if Y_plain is not None else []
        expect_close(Y, Y_ref, function="discounted_riccati", case=label, atol=1e-6, rtol=1e-6,
                     what=f"Y, shape {Y_ref.shape}", mistakes=mistakes)
        gain = np.linalg.solve(gamma * B.T @ Y_ref @ B + R, B.T @ Y_ref @ A)
        expect_close(K, K_ref, function="discounted_riccati", case=label, atol=1e-6, rtol=1e-6,
                     what=f"K, shape {K_ref.shape}, with h*(x) = −Kx",
                     mistakes=[Mistake("K has the wrong sign: h*(x) = −Kx", -K_ref),
                               Mistake("K is missing the factor γ in front", gain)])

    each(lqr_cases(), check)


def _stabilisable(A, B) -> bool:
    try:
        scipy.linalg.solve_discrete_are(A, B, np.eye(A.shape[0]), np.eye(B.shape[1]))
    except (np.linalg.LinAlgError, ValueError):
        return False
    return True
