"""Hidden tests of policy evaluation and policy iteration."""

import numpy as np
import pytest

from autograder.feedback import (
    GradingFailure,
    Mistake,
    as_array,
    as_sequence,
    expect_close,
    fail,
    state_action,
)
from envs import TabularMDP

pytestmark = pytest.mark.timeout(20)


def evaluation_mistakes(dp, mdp, h, gamma):
    S = mdp.n_states
    h = np.asarray(h)
    rho = dp.backup(mdp, np.zeros(S), 0.0)

    def same_action():
        # The fixed point of Q(x, u) = ρ(x, u) + γ Σ_x' P[x, u, x'] Q(x', h(x)).
        Q = np.zeros_like(rho)
        for _ in range(3000):
            Q = rho + gamma * np.einsum("xuy,yx->xu", mdp.P, Q[:, h])
        return Q

    # Computed only when a submission fails (see Mistake): they cost nothing otherwise.
    return [
        Mistake("this is Q*, not Q^h: the backup maximises over u' instead of following h(x')",
                lambda: dp.q_star(mdp, gamma)),
        Mistake("a single sweep: iterate until the stopping rule holds", rho),
        Mistake("the backup uses Q(x', h(x)), the current state's action, instead of "
                "Q(x', h(x'))", same_action),
    ]


@pytest.mark.function("policy_evaluation")
@pytest.mark.points(1.5)
def test_policy_evaluation_random_policies(student, random_cases, dp, each):
    """Is Q^h right for random policies on random stochastic MDPs?"""
    rng = np.random.default_rng(5)

    def check(case):
        h = rng.integers(0, case.mdp.n_actions, size=case.mdp.n_states)
        expected = dp.q_of_policy(case.mdp, h, case.gamma)
        got = student.policy_evaluation(case.mdp, h, case.gamma)
        expect_close(got, expected, labels=state_action, function="policy_evaluation",
                     case=f"{case.label}, h = {h.tolist()}", atol=1e-5, rtol=1e-6,
                     what="Q^h(x, u), shape (S, A)",
                     mistakes=evaluation_mistakes(dp, case.mdp, h, case.gamma))

    each(random_cases, check)


@pytest.mark.function("policy_evaluation")
@pytest.mark.points(0.5)
def test_policy_evaluation_stopping_rule(student, reference, cleaning_robot):
    """Does max_iters bound the number of sweeps, returning the last iterate?"""
    always_left = np.zeros(6, dtype=np.int64)
    for max_iters in (1, 2, 4):
        expected = reference.policy_evaluation(cleaning_robot, always_left, 0.5,
                                               max_iters=max_iters)
        got = student.policy_evaluation(cleaning_robot, always_left, 0.5, max_iters=max_iters)
        expect_close(got, expected, labels=state_action, function="policy_evaluation",
                     case=f'the cleaning robot, γ = 0.5, "always left", max_iters = {max_iters}',
                     what=f"Q_{max_iters}, the iterate after {max_iters} sweeps",
                     mistakes=[Mistake("one sweep too few", lambda m=max_iters: reference
                                       .policy_evaluation(cleaning_robot, always_left, 0.5,
                                                          max_iters=m - 1))])


def check_policy_iteration(student, dp, mdp, gamma, h0, label):
    """What any correct policy iteration satisfies; returns (h, Q, policies) as arrays."""
    result = student.policy_iteration(mdp, gamma, h0)
    if not isinstance(result, tuple | list) or len(result) != 3:
        raise fail("policy_iteration", label, "expected a tuple (h, Q, policies)")
    S, A = mdp.n_states, mdp.n_actions
    h = as_array(result[0], function="policy_iteration", case=label, shape=(S,), integer=True,
                 what="h, one action index per state")
    Q = as_array(result[1], function="policy_iteration", case=label, shape=(S, A),
                 what="Q^h, shape (S, A)")
    listed = as_sequence(result[2], function="policy_iteration", case=label,
                         what="policies, a list [h₀, …, h_L]")
    if not listed:
        raise fail("policy_iteration", label, "policies should be a non-empty list [h₀, …, h_L]")
    policies = [as_array(p, function="policy_iteration", case=label, shape=(S,), integer=True,
                         what="each policy in the list") for p in listed]
    live = ~mdp.terminal
    if not np.array_equal(policies[0][live], np.asarray(h0)[live]):
        raise fail("policy_iteration", label, "policies[0] should be h₀")
    if not np.array_equal(policies[-1][live], h[live]):
        raise fail("policy_iteration", label, "the last entry of policies should be h = h_L")
    for k in range(1, len(policies)):
        if np.array_equal(policies[k][live], policies[k - 1][live]):
            hint = (" Likely mistake: h_L is repeated at the end; list it once."
                    if k == len(policies) - 1 else "")
            raise fail("policy_iteration", label,
                       f"policies[{k}] equals policies[{k - 1}]: each entry must be a new "
                       f"policy.{hint}")
    target = dp.q_star(mdp, gamma)
    expect_close(Q, target, labels=state_action,
                 function="policy_iteration", case=label + ", the returned Q",
                 atol=1e-5, what="Q^{h_L} = Q*, shape (S, A)",
                 mistakes=[Mistake("Q is the Q-function of the previous policy, not of h_L",
                                   lambda: dp.q_of_policy(mdp, policies[-2], gamma))]
                 if len(policies) > 1 else ())
    chosen = target[np.arange(S), h]
    bad = np.flatnonzero(live & (chosen < target.max(axis=1) - 1e-6))
    if bad.size:
        x = int(bad[0])
        raise fail("policy_iteration", label, f"h is not optimal at x = {x}: Q*(x, h(x)) = "
                   f"{chosen[x]:.6g} < max_u Q*(x, u) = {target[x].max():.6g}")
    return h, Q, policies


@pytest.mark.function("policy_iteration")
@pytest.mark.points(1.5)
def test_policy_iteration_random_stochastic_mdps(student, reference, random_cases, dp, each):
    """On random stochastic MDPs, is h optimal, Q = Q^h, and the sequence of policies right?

    Along every sequence, the best action of each state leads the second best by more than
    1e-3, so evaluating each policy exactly or by iteration to eps gives the same sequence.
    """
    rng = np.random.default_rng(9)

    def check(case):
        h0 = rng.integers(0, case.mdp.n_actions, size=case.mdp.n_states)
        h0[case.mdp.terminal] = 0
        label = f"{case.label}, h₀ = {h0.tolist()}"
        _, _, policies = check_policy_iteration(student, dp, case.mdp, case.gamma, h0, label)
        _, _, expected = reference.policy_iteration(case.mdp, case.gamma, h0)
        live = ~case.mdp.terminal  # policy comparisons exclude terminal states
        got = [p[live].tolist() for p in policies]
        want = [np.asarray(p)[live].tolist() for p in expected]
        if got != want:
            raise GradingFailure(
                f"policy_iteration on {label}: expected the policies {want}, got {got}; each "
                "h_{ℓ+1} is greedy in the exact Q^{h_ℓ}, keeping h_ℓ(x) where it is still a "
                "maximiser")

    each(random_cases, check)


def tied_mdp() -> TabularMDP:
    """The cleaning robot with a third action identical to "right": every policy has ties."""
    S = 6
    P = np.zeros((S, 3, S))
    R = np.zeros((S, 3, S))
    for x in range(S):
        for u, move in enumerate((-1, 1, 1)):
            nxt = x if x in (0, S - 1) else x + move
            P[x, u, nxt] = 1.0
            if x == 1 and move == -1:
                R[x, u, nxt] = 1.0
            if x == 4 and move == 1:
                R[x, u, nxt] = 5.0
    return TabularMDP(P=P, R=R, terminal=np.array([True, False, False, False, False, True]))


@pytest.mark.function("policy_iteration")
@pytest.mark.points(1)
def test_policy_iteration_keeps_the_policy_on_ties(student, dp):
    """When h_ℓ(x) is still a maximiser, does the improvement keep it (and stop)?"""
    mdp = tied_mdp()
    label = ("the cleaning robot with a second 'right' action (index 2), γ = 0.5, "
             "h₀ = h* using action 2")
    h0 = np.array([0, 0, 2, 2, 2, 0])  # optimal: left at 1, right (as action 2) elsewhere
    _, _, policies = check_policy_iteration(student, dp, mdp, 0.5, h0, label)
    if len(policies) != 1:
        raise fail("policy_iteration", label,
                   f"h₀ is already optimal, so policies should be [h₀]; got {len(policies)} "
                   "policies. Likely mistake: the improvement switches between tied actions "
                   "instead of keeping h_ℓ(x) where it is still a maximiser within 1e-9")
    h0 = np.array([0, 0, 0, 2, 2, 0])  # improve at x = 2 to a tie between actions 1 and 2
    check_policy_iteration(student, dp, mdp, 0.5, h0, label.replace("h* using action 2",
                                                                     "(*, −1, −1, 2, 2, *)"))
