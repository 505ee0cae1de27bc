"""Public checks of 01_dynamic_programming: the lecture's own tables and numbers.

These ship to students and run in their kernel with ``check("q_iteration_step")``.
"""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.feedback import (
    Mistake,
    as_array,
    as_float,
    as_sequence,
    expect_close,
    expect_equal_ints,
    fail,
    subscript,
)

pytestmark = pytest.mark.timeout(20)

GAMMA = 0.5
LEFT, RIGHT = 0, 1

# The lecture's Q-iteration table on the cleaning robot, γ = 0.5: rows x = 0..5, (left; right).
LECTURE_Q = [
    np.zeros((6, 2)),
    np.array([[0, 0], [1, 0], [0, 0], [0, 0], [0, 5], [0, 0]], dtype=float),
    np.array([[0, 0], [1, 0], [0.5, 0], [0, 2.5], [0, 5], [0, 0]]),
    np.array([[0, 0], [1, 0.25], [0.5, 1.25], [0.25, 2.5], [1.25, 5], [0, 0]]),
    np.array([[0, 0], [1, 0.625], [0.5, 1.25], [0.625, 2.5], [1.25, 5], [0, 0]]),
    np.array([[0, 0], [1, 0.625], [0.5, 1.25], [0.625, 2.5], [1.25, 5], [0, 0]]),
]
Q_STAR = LECTURE_Q[5]
H_STAR = np.array([0, LEFT, RIGHT, RIGHT, RIGHT, 0])  # h*(0), h*(5) are irrelevant (terminal)
NONTERMINAL = np.array([False, True, True, True, True, False])

# The lecture's policy-iteration table from "always left": h₀, h₁, h₂, h₃ = h*.
LECTURE_POLICIES = [
    np.array([LEFT, LEFT, LEFT, LEFT, LEFT, LEFT]),
    np.array([LEFT, LEFT, LEFT, LEFT, RIGHT, LEFT]),
    np.array([LEFT, LEFT, LEFT, RIGHT, RIGHT, LEFT]),
    np.array([LEFT, LEFT, RIGHT, RIGHT, RIGHT, LEFT]),
]
# Q^{h₀} of "always left", the converged rows of the lecture's policy-evaluation table.
Q_ALWAYS_LEFT = np.array([[0, 0], [1, 0.25], [0.5, 0.125], [0.25, 0.0625], [0.125, 5], [0, 0]])


def cleaning_robot():
    return gym.make("rlcourse/CleaningRobot-v0").unwrapped.mdp


def recycling_robot():
    return gym.make("rlcourse/RecyclingRobot-v0").unwrapped.mdp


def xu(where: tuple) -> str:
    x, u = where
    return f"x = {x}, u = {'−1 (left)' if u == LEFT else '+1 (right)'}"


def at_x(where: tuple) -> str:
    return f"x = {where[0]}"


def policy_text(h) -> str:
    arrows = {LEFT: "−1", RIGHT: "+1"}
    return "(" + ", ".join("*" if not NONTERMINAL[x] else arrows.get(int(a), str(a))
                           for x, a in enumerate(h)) + ")"


@pytest.mark.function("q_iteration_step")
@pytest.mark.points(1)
def test_q_iteration_step_reproduces_lecture_table(student):
    """Do backups from Q₀ = 0 reproduce the lecture's Q₁ … Q₅ on the cleaning robot?"""
    mdp = cleaning_robot()
    rho = np.einsum("xuy,xuy->xu", mdp.P, mdp.R)
    Q = LECTURE_Q[0]
    for ell in range(1, 6):
        got = student.q_iteration_step(mdp, Q, GAMMA)
        after = np.einsum("xuy,y->xu", mdp.P, Q.max(axis=1))  # Σ_x' P max_u' Q(x', u')
        mistakes = [
            Mistake("γ is missing from the backup", rho + after),
            Mistake("min instead of max over the next actions u'",
                    rho + GAMMA * np.einsum("xuy,y->xu", mdp.P, Q.min(axis=1))),
            Mistake("the backup uses Q(x, u) of the current state instead of max_u' Q(x', u')",
                    rho + GAMMA * Q),
        ]
        expect_close(got, LECTURE_Q[ell], function="q_iteration_step",
                     case=f"the cleaning robot, γ = 0.5, Q{subscript(ell)} from the lecture's "
                     f"Q{subscript(ell - 1)}", mistakes=mistakes,
                     what="Q(x, u), one value per state and action (6, 2)", labels=xu)
        Q = LECTURE_Q[ell]  # continue from the lecture's iterate, not from a wrong one


@pytest.mark.function("q_iteration")
@pytest.mark.points(1)
def test_q_iteration_converges_to_lecture_q_star(student, figure):
    """Does Q-iteration on the cleaning robot reach the lecture's Q*?"""
    got = student.q_iteration(cleaning_robot(), GAMMA)
    table = as_array(got, function="q_iteration", case="the cleaning robot, γ = 0.5",
                     what="Q*(x, u) (6, 2)")
    if table.shape == Q_STAR.shape and np.all(np.isfinite(table)):
        figure(kind="heatmap", title="Q*(x, u) on the cleaning robot, γ = 0.5",
               student=table, reference=Q_STAR, reference_label="the lecture's Q*",
               row_labels=[f"x = {x}" for x in range(6)], col_labels=["left", "right"],
               atol=1e-6)
    expect_close(got, Q_STAR, function="q_iteration", case="the cleaning robot, γ = 0.5",
                 atol=1e-6, what="Q*(x, u) (6, 2)", labels=xu)


@pytest.mark.function("greedy_policy")
@pytest.mark.points(0.5)
def test_greedy_policy_of_lecture_q_star(student, figure):
    """Is the policy greedy in the lecture's Q* the lecture's h*?"""
    got = student.greedy_policy(Q_STAR)
    try:
        h = np.asarray(got)
    except (ValueError, TypeError):  # not an array: the check below says what is wrong
        h = np.zeros(0)
    if h.shape == H_STAR.shape and h.dtype.kind in "biuf" and np.all(np.isfinite(h)):
        figure(kind="policy", title="h(x) greedy in the lecture's Q*, on the cleaning robot",
               student=h[None, :], reference=H_STAR[None, :], reference_label="the lecture's h*",
               arrows={str(LEFT): "←", str(RIGHT): "→"}, mask=NONTERMINAL[None, :],
               col_labels=[f"x = {x}" for x in range(6)], row_labels=[""])
    expect_equal_ints(got, H_STAR, function="greedy_policy",
                      case="the lecture's Q* of the cleaning robot", mask=NONTERMINAL,
                      what="h(x), one action index per state (6,)", labels=at_x)


@pytest.mark.function("policy_evaluation")
@pytest.mark.points(1)
def test_policy_evaluation_of_always_left(student):
    """Does policy evaluation of "always left" give the lecture's Q^{h₀}?"""
    got = student.policy_evaluation(cleaning_robot(), LECTURE_POLICIES[0], GAMMA)
    expect_close(got, Q_ALWAYS_LEFT, function="policy_evaluation",
                 case='the cleaning robot, γ = 0.5, h₀ = "always left"', atol=1e-6,
                 what="Q^h(x, u) (6, 2)", labels=xu)


@pytest.mark.function("policy_iteration")
@pytest.mark.points(1.5)
def test_policy_iteration_lecture_sequence(student):
    """From "always left", does policy iteration visit the lecture's h₀, h₁, h₂, h₃ = h*?"""
    case = 'the cleaning robot, γ = 0.5, h₀ = "always left"'
    result = student.policy_iteration(cleaning_robot(), GAMMA, LECTURE_POLICIES[0])
    if not isinstance(result, tuple | list) or len(result) != 3:
        raise fail("policy_iteration", case, "expected a tuple (h, Q, policies)")
    h, Q, policies = result
    policies = as_sequence(policies, function="policy_iteration", case=case,
                           what="policies, a list [h₀, h₁, …, h_L]")
    expected = [policy_text(p) for p in LECTURE_POLICIES]
    got = [policy_text(as_array(p, function="policy_iteration", case=case, shape=(6,),
                                what="each policy: one action index per state (6,)",
                                integer=True)) for p in policies]
    if got != expected:
        hint = ""
        if got[:-1] == expected and got[-1] == expected[-1]:
            hint = " Likely mistake: h_L is repeated at the end; list it once."
        raise fail("policy_iteration", case,
                   f"expected policies {' → '.join(expected)}, got {' → '.join(got)}.{hint}")
    expect_equal_ints(h, H_STAR, function="policy_iteration", case=case + ", the returned h",
                      mask=NONTERMINAL, what="h (6,)", labels=at_x)
    expect_close(Q, Q_STAR, function="policy_iteration", case=case + ", the returned Q",
                 atol=1e-6, what="Q^{h_L} (6, 2)", labels=xu)


@pytest.mark.function("value_iteration")
@pytest.mark.points(1)
def test_value_iteration_recycling_robot(student):
    """On the recycling robot with γ = 0.9, is V* = (16.949153, 15.254237), search / recharge?"""
    case = "the recycling robot, γ = 0.9"
    result = student.value_iteration(recycling_robot(), 0.9)
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail("value_iteration", case, "expected a tuple (V, h)")
    V, h = result
    expect_close(V, [16.949153, 15.254237], function="value_iteration", case=case, atol=1e-5,
                 what="V*(x), one value per state (2,)",
                 labels=lambda w: ("x = high", "x = low")[w[0]])
    expect_equal_ints(h, [0, 2], function="value_iteration", case=case + ", the policy",
                      what="h (2,)",
                      labels=lambda w: ("x = high (search)", "x = low (recharge)")[w[0]])


@pytest.mark.function("min_discount")
@pytest.mark.points(0.5)
def test_min_discount_lecture_example(student):
    """For rewards 60 steps ahead to weigh at least 0.05, is γ ≥ 0.05^(1/60) ≈ 0.9513?"""
    got = as_float(student.min_discount(60, 0.05), function="min_discount",
                   case="horizon 60, weight 0.05")
    if not np.isclose(got, 0.05 ** (1 / 60), atol=1e-9):
        raise fail("min_discount", "horizon 60, weight 0.05",
                   f"expected {0.05 ** (1 / 60):.6f} (the lecture's 0.9513), got {got:.6f}")


@pytest.mark.function("discounted_riccati")
@pytest.mark.points(0.5)
def test_discounted_riccati_solves_the_equation(student):
    """On a double integrator, does Y satisfy the discounted Riccati equation, with K as stated?"""
    A = np.array([[1.0, 0.1], [0.0, 1.0]])
    B = np.array([[0.005], [0.1]])
    Q, R, gamma = np.eye(2), np.array([[0.1]]), 0.95
    case = "the double integrator (Δt = 0.1), Q = I, R = 0.1, γ = 0.95"
    result = student.discounted_riccati(A, B, Q, R, gamma)
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail("discounted_riccati", case, "expected a tuple (Y, K)")
    Y = as_array(result[0], function="discounted_riccati", case=case, shape=(2, 2), what="Y")
    K = as_array(result[1], function="discounted_riccati", case=case, shape=(1, 2), what="K")
    gain = np.linalg.solve(gamma * B.T @ Y @ B + R, B.T @ Y)
    rhs = A.T @ (gamma * Y - gamma**2 * Y @ B @ gain) @ A + Q
    expect_close(Y, rhs, function="discounted_riccati", case=case + ": Y against the "
                 "right-hand side Aᵀ(γY − γ²YB(γBᵀYB + R)⁻¹BᵀY)A + Q of the equation",
                 atol=1e-6, rtol=1e-6, what="Y (2, 2)")
    expect_close(K, gamma * gain @ A, function="discounted_riccati",
                 case=case + ": K against γ(γBᵀYB + R)⁻¹BᵀYA", atol=1e-6, what="K (1, 2)",
                 mistakes=[Mistake("K has the wrong sign: h*(x) = −Kx", -gamma * gain @ A),
                           Mistake("K is missing the factor γ in front", gain @ A)])
