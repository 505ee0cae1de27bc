"""Hidden tests of Q-iteration: q_iteration_step, q_iteration, greedy_policy."""

import numpy as np
import pytest

from autograder.feedback import Mistake, as_array, expect_close, fail, state_action

pytestmark = pytest.mark.timeout(20)


def step_mistakes(dp, mdp, Q, gamma):
    Q = np.asarray(Q)
    rho = dp.backup(mdp, np.zeros(mdp.n_states), 0.0)
    return [
        Mistake("min instead of max over the next actions u'", dp.backup(mdp, Q.min(1), gamma)),
        Mistake("γ is missing from the backup", dp.backup(mdp, Q.max(1), 1.0)),
        Mistake("the backup uses Q(x, u) of the current state instead of max_u' Q(x', u')",
                rho + gamma * Q),
        Mistake("the reward is not weighted by the transition probabilities",
                mdp.R.sum(axis=2) + gamma * np.einsum("xuy,y->xu", mdp.P, Q.max(1))),
        Mistake("the backup forgot the reward", dp.backup(mdp, Q.max(1), gamma) - rho),
    ]


@pytest.mark.function("q_iteration_step")
@pytest.mark.points(1.5)
def test_q_iteration_step_random_stochastic_mdps(student, random_cases, dp, each):
    """Is one backup right on random stochastic MDPs, from a random Q?"""
    rng = np.random.default_rng(7)

    def check(case):
        Q = rng.normal(size=(case.mdp.n_states, case.mdp.n_actions))
        Q[case.mdp.terminal] = 0.0
        expected = dp.backup(case.mdp, Q.max(axis=1), case.gamma)
        got = student.q_iteration_step(case.mdp, Q, case.gamma)
        expect_close(got, expected, labels=state_action,
                     function="q_iteration_step", case=case.label + ", random Q",
                     atol=1e-5, rtol=1e-5, what="Q'(x, u), shape (S, A)",
                     mistakes=step_mistakes(dp, case.mdp, Q, case.gamma))

    each(random_cases, check)


@pytest.mark.function("q_iteration_step")
@pytest.mark.points(0.5)
def test_q_iteration_step_is_a_gamma_contraction(student, random_cases, dp, each):
    """Does each backup bring Q closer to Q*, by the factor γ: ‖Q_{ℓ+1} − Q*‖∞ ≤ γ‖Q_ℓ − Q*‖∞?"""
    rng = np.random.default_rng(11)

    def check(case):
        target = dp.q_star(case.mdp, case.gamma)
        Q = rng.normal(scale=3.0, size=target.shape)
        for ell in range(5):
            got = as_array(student.q_iteration_step(case.mdp, Q, case.gamma),
                           function="q_iteration_step", case=case.label, shape=target.shape,
                           what="Q'(x, u)")
            before, after = np.abs(Q - target).max(), np.abs(got - target).max()
            if after > case.gamma * before + 1e-5:
                raise fail("q_iteration_step", f"{case.label}, backup {ell + 1} from a random Q",
                           f"‖Q_ℓ₊₁ − Q*‖∞ = {after:.6g} but γ‖Q_ℓ − Q*‖∞ = "
                           f"{case.gamma * before:.6g}: the backup is not a γ-contraction")
            Q = got

    each(random_cases[:6], check)


@pytest.mark.function("q_iteration")
@pytest.mark.points(1)
def test_q_iteration_random_stochastic_mdps(student, reference, random_cases, dp, each):
    """Does Q-iteration converge to Q* on random stochastic MDPs?"""

    def check(case):
        expected = dp.q_star(case.mdp, case.gamma)
        got = student.q_iteration(case.mdp, case.gamma)
        mistakes = [Mistake("the iteration stopped after the first backup (Q₁)",
                            lambda: reference.q_iteration(case.mdp, case.gamma, max_iters=1))]
        expect_close(got, expected, labels=state_action,
                     function="q_iteration", case=case.label, atol=1e-5,
                     rtol=1e-6, what="Q*(x, u), shape (S, A)", mistakes=mistakes)

    each(random_cases, check)


@pytest.mark.function("q_iteration")
@pytest.mark.points(1)
def test_q_iteration_stopping_rule(student, reference, cleaning_robot, random_cases):
    """Do max_iters and eps stop the iteration where the contract says (returning Q_{ℓ+1})?"""
    for max_iters in (1, 2, 3):
        expected = reference.q_iteration(cleaning_robot, 0.5, max_iters=max_iters)
        got = student.q_iteration(cleaning_robot, 0.5, max_iters=max_iters)
        expect_close(got, expected, labels=state_action, function="q_iteration",
                     case=f"the cleaning robot, γ = 0.5, max_iters = {max_iters}",
                     what=f"Q_{max_iters}, the last iterate after {max_iters} backups",
                     mistakes=[Mistake("one backup too few: after max_iters backups return "
                                       "the last iterate", lambda m=max_iters: reference
                                       .q_iteration(cleaning_robot, 0.5, max_iters=m - 1)),
                               Mistake("one backup too many", lambda m=max_iters: reference
                                       .q_iteration(cleaning_robot, 0.5, max_iters=m + 1))])
    # ‖Q₁ − Q₀‖ = 5, ‖Q₂ − Q₁‖ = 2.5, ‖Q₃ − Q₂‖ = 1.25: eps = 1.3 stops at ℓ = 2, returning Q₃.
    expected = reference.q_iteration(cleaning_robot, 0.5, max_iters=3)
    got = student.q_iteration(cleaning_robot, 0.5, eps=1.3)
    expect_close(got, expected, labels=state_action, function="q_iteration",
                 case="the cleaning robot, γ = 0.5, eps = 1.3",
                 what="Q₃: the first ℓ with ‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ eps is ℓ = 2, so Q₃ is returned",
                 mistakes=[Mistake("returned Q_ℓ instead of Q_{ℓ+1} when stopping",
                                   lambda: reference.q_iteration(cleaning_robot, 0.5,
                                                                 max_iters=2)),
                           Mistake("ran on to convergence instead of stopping at eps",
                                   lambda: reference.q_iteration(cleaning_robot, 0.5))])
    case = random_cases[2]
    for eps in (0.5, 0.05):
        expected = reference.q_iteration(case.mdp, case.gamma, eps=eps)
        got = student.q_iteration(case.mdp, case.gamma, eps=eps)
        expect_close(got, expected, labels=state_action,
                     function="q_iteration", case=f"{case.label}, eps = {eps}",
                     atol=1e-6, what="the iterate where the stopping rule first holds")


@pytest.mark.function("greedy_policy")
@pytest.mark.points(0.5)
def test_greedy_policy_any_maximiser(student, each):
    """Is h(x) a maximiser of Q(x, ·) for random Q-functions, with ties broken any way?"""
    rng = np.random.default_rng(3)
    cases = []
    for i in range(8):
        Q = rng.integers(0, 3, size=(7, 3)).astype(float)  # many ties on purpose
        cases.append((f"random Q #{i + 1} (7 states, 3 actions, with ties)", Q))
    cases.append(("a Q with negative values", -np.arange(12.0).reshape(4, 3) ** 2))

    def check(case):
        label, Q = case
        h = as_array(student.greedy_policy(Q), function="greedy_policy", case=label,
                     shape=Q.shape[:1], what="h(x), one action index per state", integer=True)
        if np.any((h < 0) | (h >= Q.shape[1])):
            raise fail("greedy_policy", label, f"action indices must be in 0..{Q.shape[1] - 1}")
        chosen = Q[np.arange(Q.shape[0]), h]
        worse = np.flatnonzero(chosen < Q.max(axis=1))
        if worse.size:
            x = int(worse[0])
            hint = " Likely mistake: argmin instead of argmax." if chosen[x] == Q[x].min() else ""
            raise fail("greedy_policy", label,
                       f"at x = {x}, h(x) = {h[x]} has Q = {chosen[x]:g} but the maximum is "
                       f"{Q[x].max():g}.{hint}")

    each(cases, check)
