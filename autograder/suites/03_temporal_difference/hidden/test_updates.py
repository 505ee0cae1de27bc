"""Hidden tests of the update functions: td0_update, sarsa_update, q_learning_update.

Each is compared with its formula on many random transitions: terminated ones (no bootstrap),
self-loops x' = x, and x' = x with u' = u (the same pair on both sides of the update).
"""

from dataclasses import dataclass

import numpy as np
import pytest

from autograder.feedback import Mistake, expect_close, state, state_action

pytestmark = pytest.mark.timeout(20)

TERMINAL = "terminal states must not bootstrap: when terminated the target is r alone"


@dataclass(frozen=True)
class Transition:
    label: str
    table: np.ndarray
    x: int
    u: int
    r: float
    x_next: int
    u_next: int
    terminated: bool
    alpha: float
    gamma: float


def transitions(seed: int, count: int = 30) -> list[Transition]:
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(count):
        S, A = int(rng.integers(3, 8)), int(rng.integers(2, 4))
        table = rng.normal(scale=2.0, size=(S, A))
        x, u = int(rng.integers(S)), int(rng.integers(A))
        kind = i % 5
        x_next, u_next = int(rng.integers(S)), int(rng.integers(A))
        if kind == 1:
            x_next = x  # a self-loop
        if kind == 2:
            x_next, u_next = x, u  # the same pair on both sides
        terminated = kind in (3, 4)
        alpha = float(rng.choice([0.1, 0.5, 0.9, 1.0]))
        gamma = float(rng.choice([0.0, 0.5, 0.9, 1.0] if kind != 0 else [0.5, 0.9]))
        r = float(np.round(rng.normal(scale=2.0), 3))
        what = ("terminated" if terminated else
                {0: "", 1: ", a self-loop x' = x", 2: ", x' = x and u' = u"}[kind])
        label = (f"random transition #{i + 1} ({S} states, {A} actions): x = {x}, u = {u}, "
                 f"r = {r}, x' = {x_next}, u' = {u_next}{', ' + what if terminated else what}, "
                 f"α = {alpha}, γ = {gamma}")
        cases.append(Transition(label, table, x, u, r, x_next, u_next, terminated, alpha, gamma))
    return cases


def updated(table, where, target, alpha):
    new = np.array(table, dtype=float)
    new[where] += alpha * (target - new[where])
    return new


def replaced(table, where, value):
    new = np.array(table, dtype=float)
    new[where] = value
    return new


@pytest.mark.function("td0_update")
@pytest.mark.points(1.5)
def test_td0_update_random_transitions(student, each):
    """Is one TD(0) update right on random tables and transitions, terminated ones included?"""

    def check(c: Transition):
        V = c.table[:, 0].copy()
        boot = c.r + c.gamma * V[c.x_next]
        target = c.r if c.terminated else boot
        mistakes = [
            Mistake(TERMINAL, updated(V, c.x, boot, c.alpha)),
            Mistake("V(x) ← target: the update must move V(x) only a step α towards it",
                    replaced(V, c.x, target)),
            Mistake("γ is missing from the target",
                    updated(V, c.x, c.r + (0 if c.terminated else V[c.x_next]), c.alpha)),
            Mistake("V(x) += α·target: the TD error must subtract V(x)",
                    replaced(V, c.x, V[c.x] + c.alpha * target)),
        ]
        got = student.td0_update(V.copy(), c.x, c.r, c.x_next, c.terminated, c.alpha, c.gamma)
        expect_close(got, updated(V, c.x, target, c.alpha), function="td0_update",
                     case=c.label.replace(f", u = {c.u}", "").replace(f", u' = {c.u_next}", ""),
                     atol=1e-5, rtol=1e-5, labels=state,
                     what="V (S,)", mistakes=mistakes)

    each(transitions(301), check)


@pytest.mark.function("sarsa_update")
@pytest.mark.points(1.5)
def test_sarsa_update_random_transitions(student, each):
    """Is one SARSA update right on random tables and transitions, terminated ones included?"""

    def check(c: Transition):
        Q, xu = c.table, (c.x, c.u)
        boot = c.r + c.gamma * Q[c.x_next, c.u_next]
        target = c.r if c.terminated else boot
        mistakes = [
            Mistake(TERMINAL, updated(Q, xu, boot, c.alpha)),
            Mistake("the target uses max_u' Q(x', u') (Q-learning's) instead of Q(x', u') of "
                    "the next action", updated(Q, xu, c.r + (0 if c.terminated else c.gamma
                                                               * Q[c.x_next].max()), c.alpha)),
            Mistake("Q(x, u) ← target: the update must move Q(x, u) only a step α towards it",
                    replaced(Q, xu, target)),
            Mistake("γ is missing from the target", updated(
                Q, xu, c.r + (0 if c.terminated else Q[c.x_next, c.u_next]), c.alpha)),
        ]
        got = student.sarsa_update(Q.copy(), c.x, c.u, c.r, c.x_next, c.u_next, c.terminated,
                                   c.alpha, c.gamma)
        expect_close(got, updated(Q, xu, target, c.alpha), function="sarsa_update",
                     case=c.label, atol=1e-5, rtol=1e-5, labels=state_action, what="Q (S, A)",
                     mistakes=mistakes)

    each(transitions(302), check)


@pytest.mark.function("q_learning_update")
@pytest.mark.points(1.5)
def test_q_learning_update_random_transitions(student, each):
    """Is one Q-learning update right on random tables and transitions, terminated ones too?"""

    def check(c: Transition):
        Q, xu = c.table, (c.x, c.u)
        boot = c.r + c.gamma * Q[c.x_next].max()
        target = c.r if c.terminated else boot
        mistakes = [
            Mistake(TERMINAL, updated(Q, xu, boot, c.alpha)),
            Mistake("min instead of max over the next actions", updated(
                Q, xu, c.r + (0 if c.terminated else c.gamma * Q[c.x_next].min()), c.alpha)),
            Mistake("the mean instead of the max over the next actions", updated(
                Q, xu, c.r + (0 if c.terminated else c.gamma * Q[c.x_next].mean()), c.alpha)),
            Mistake("Q(x, u) ← target: the update must move Q(x, u) only a step α towards it",
                    replaced(Q, xu, target)),
            Mistake("γ is missing from the target", updated(
                Q, xu, c.r + (0 if c.terminated else Q[c.x_next].max()), c.alpha)),
        ]
        label = c.label.replace(f", u' = {c.u_next}", "")
        got = student.q_learning_update(Q.copy(), c.x, c.u, c.r, c.x_next, c.terminated,
                                        c.alpha, c.gamma)
        expect_close(got, updated(Q, xu, target, c.alpha), function="q_learning_update",
                     case=label, atol=1e-5, rtol=1e-5, labels=state_action, what="Q (S, A)",
                     mistakes=mistakes)

    each(transitions(303), check)
