"""Public checks of 03_temporal_difference: the lectures' examples and exact facts.

These ship to students and run in their kernel with ``check("td0_update")``. They hold only
what a student can see: the random walk of Example 6.2, the cleaning robot and its Q* from the
lecture, and facts that hold for every run (the rewards an episode can collect, the range of Q).
"""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Rng
from autograder.feedback import Mistake, as_array, expect_close, fail
from autograder.plugin import attach_figure

pytestmark = pytest.mark.timeout(20)

LEFT, RIGHT = 0, 1
# The lecture's Q* of the cleaning robot, γ = 0.5: rows x = 0..5, (left; right).
Q_STAR = np.array([[0, 0], [1, 0.625], [0.5, 1.25], [0.625, 2.5], [1.25, 5], [0, 0]])
WALK_V0 = np.array([0.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0])  # Example 6.2's initial values


def xu(where: tuple) -> str:
    x, u = where
    return f"x = {x}, u = {'−1 (left)' if u == LEFT else '+1 (right)'}"


def at_x(where: tuple) -> str:
    return f"x = {where[0]}"


@pytest.mark.function("td0_update")
@pytest.mark.points(0.5)
def test_td0_update_random_walk_steps(student):
    """From Example 6.2's V = 0.5, are single TD(0) updates (α = 0.1, γ = 1) right?"""
    cases = [
        # (x, r, x_next, terminated, V before, expected V(x) after, label)
        (3, 0.0, 4, False, WALK_V0, 0.5, "C → D, r = 0"),
        (5, 1.0, 6, True, WALK_V0, 0.55, "E → right end, r = 1 (terminated)"),
        (1, 0.0, 0, True, WALK_V0, 0.45, "A → left end, r = 0 (terminated)"),
        (4, 0.0, 5, False, np.array([0, 0.5, 0.5, 0.5, 0.2, 0.9, 0]), 0.27, "D → E, r = 0"),
    ]
    for x, r, x_next, terminated, V, expected_x, label in cases:
        expected = V.copy()
        expected[x] = expected_x
        garbage = V.copy()
        garbage[[0, 6]] = 0.7  # a table whose terminal entries hold something
        if terminated:
            V = garbage
            expected = garbage.copy()
            expected[x] = expected_x
        bootstrapped = V.copy()
        bootstrapped[x] += 0.1 * (r + V[x_next] - V[x])
        got = student.td0_update(V.copy(), x, r, x_next, terminated, 0.1, 1.0)
        expect_close(got, expected, function="td0_update",
                     case=f"the random walk, {label}, α = 0.1, γ = 1, V = {np.round(V, 3)}",
                     what="V (7,), one value per state", labels=at_x,
                     mistakes=[Mistake("terminal states must not bootstrap: when terminated "
                                       "the target is r alone", bootstrapped)] if terminated
                     else [])


@pytest.mark.function("td0_prediction")
@pytest.mark.points(1)
def test_td0_prediction_starts_from_v_init(student):
    """With no episodes (or α = 0), is V the initial table: v_init, and 0 in terminal states?"""
    walk = Env("rlcourse/RandomWalk-v0", seed=0)
    probs = np.full((7, 2), 0.5)
    for n_episodes, alpha, v_init in ((0, 0.1, 0.5), (0, 0.1, -1.0), (3, 0.0, 0.5)):
        expected = np.where([True, False, False, False, False, False, True], 0.0, v_init)
        got = student.td0_prediction(walk, probs, n_episodes, alpha, 1.0, Rng(0), v_init=v_init)
        expect_close(got, expected, function="td0_prediction",
                     case=f"the random walk, {n_episodes} episodes, α = {alpha}, "
                     f"v_init = {v_init}", what="V (7,): v_init for the states A … E, 0 for "
                     "the two terminal ends", labels=at_x,
                     mistakes=[Mistake("the terminal states must start at 0, not v_init",
                                       np.full(7, v_init))])


def _lecture_update_cases():
    Q_terminal_garbage = np.zeros((6, 2))
    Q_terminal_garbage[5] = 3.0  # Q of the terminal state 5 holds something
    Q_one = np.zeros((6, 2))
    Q_one[4] = [0.0, 5.0]
    return Q_terminal_garbage, Q_one


@pytest.mark.function("sarsa_update")
@pytest.mark.points(0.5)
def test_sarsa_update_cleaning_robot(student):
    """On the cleaning robot (α = 0.2, γ = 0.5), are single SARSA updates right?"""
    Q_terminal_garbage, _ = _lecture_update_cases()
    cases = [
        (Q_STAR, 3, RIGHT, 0.0, 4, LEFT, False, 2.5 + 0.2 * (0.5 * 1.25 - 2.5),
         "the lecture's Q*, x = 3, u = +1 → x' = 4, u' = −1"),
        (Q_STAR, 3, RIGHT, 0.0, 4, RIGHT, False, 2.5, "the lecture's Q*, x = 3, u = +1 → "
         "x' = 4, u' = +1"),
        (Q_terminal_garbage, 4, RIGHT, 5.0, 5, LEFT, True, 1.0,
         "Q = 0 except Q(5, ·) = 3, x = 4, u = +1 → x' = 5 (trash collected, terminated)"),
    ]
    for Q, x, u, r, x_next, u_next, terminated, expected_xu, label in cases:
        expected = Q.copy()
        expected[x, u] = expected_xu
        mistakes = []
        if terminated:
            wrong = Q.copy()
            wrong[x, u] += 0.2 * (r + 0.5 * Q[x_next, u_next] - Q[x, u])
            mistakes.append(Mistake("terminal states must not bootstrap: when terminated the "
                                    "target is r alone", wrong))
        else:
            wrong = Q.copy()
            wrong[x, u] += 0.2 * (r + 0.5 * Q[x_next].max() - Q[x, u])
            mistakes.append(Mistake("the target uses max_u' Q(x', u') (Q-learning's) instead "
                                    "of Q(x', u') of the next action", wrong))
        got = student.sarsa_update(Q.copy(), x, u, r, x_next, u_next, terminated, 0.2, 0.5)
        expect_close(got, expected, function="sarsa_update",
                     case=f"the cleaning robot, {label}, r = {r:g}, α = 0.2, γ = 0.5",
                     what="Q (6, 2)", labels=xu, mistakes=mistakes)


@pytest.mark.function("q_learning_update")
@pytest.mark.points(0.5)
def test_q_learning_update_cleaning_robot(student):
    """On the cleaning robot (α = 0.2, γ = 0.5), are single Q-learning updates right?"""
    Q_terminal_garbage, Q_one = _lecture_update_cases()
    cases = [
        (Q_STAR, 3, RIGHT, 0.0, 4, False, 2.5, "the lecture's Q*, x = 3, u = +1 → x' = 4"),
        (Q_one, 3, RIGHT, 0.0, 4, False, 0.5, "Q = 0 except Q(4, +1) = 5, x = 3, u = +1 → "
         "x' = 4"),
        (Q_terminal_garbage, 4, RIGHT, 5.0, 5, True, 1.0,
         "Q = 0 except Q(5, ·) = 3, x = 4, u = +1 → x' = 5 (trash collected, terminated)"),
    ]
    for Q, x, u, r, x_next, terminated, expected_xu, label in cases:
        expected = Q.copy()
        expected[x, u] = expected_xu
        wrong = Q.copy()
        wrong[x, u] += 0.2 * (r + 0.5 * Q[x_next].max() - Q[x, u])
        mistakes = [Mistake("terminal states must not bootstrap: when terminated the target "
                            "is r alone", wrong)] if terminated else []
        got = student.q_learning_update(Q.copy(), x, u, r, x_next, terminated, 0.2, 0.5)
        expect_close(got, expected, function="q_learning_update",
                     case=f"the cleaning robot, {label}, r = {r:g}, α = 0.2, γ = 0.5",
                     what="Q (6, 2)", labels=xu, mistakes=mistakes)


def _check_cleaning_robot_run(function: str, result) -> None:
    """Facts that hold for every run on the cleaning robot from x₀ ∈ {2, 3}, γ = 0.5."""
    case = "the cleaning robot, x₀ ∈ {2, 3}, α = 0.2, ε = 0.3, γ = 0.5, 40 episodes"
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(function, case, "expected a tuple (Q, episode_returns)")
    Q = as_array(result[0], function=function, case=case, shape=(6, 2), what="Q (6, 2)")
    returns = as_array(result[1], function=function, case=case, shape=(40,),
                       what="episode_returns, one entry per episode (40,)")
    if np.all(np.isfinite(returns)):
        attach_figure(kind="curve", title=f"{function} on {case}", xlabel="episode m",
                      ylabel="episode_returns[m]", smooth=5,
                      series=[{"label": "your episode returns", "y": returns}],
                      milestones=[{"y": 5.0, "label": "the trash (5), the best an episode gets"},
                                  {"y": 1.0, "label": "the power pack (1)"}])
    odd = [float(g) for g in returns if not np.any(np.isclose(g, [0.0, 1.0, 5.0]))]
    if odd:
        raise fail(function, case, f"an episode returned {odd[0]:g}, but each episode ends "
                   "with the power pack (1) or the trash (5): episode_returns is the "
                   "undiscounted sum of rewards. Likely mistake: the returns are discounted")
    if np.any(Q[[0, 5]] != 0):
        raise fail(function, case, f"Q of the terminal states 0 and 5 is {Q[[0, 5]].tolist()}; "
                   "they are never left, so their values stay at 0")
    if np.any(Q < -1e-9) or np.any(Q > 5 + 1e-9):
        x, u = np.argwhere((Q < -1e-9) | (Q > 5 + 1e-9))[0]
        raise fail(function, case, f"Q({xu((x, u))}) = {Q[x, u]:.6g}, but every target lies in "
                   "[0, 5] (rewards 0, 1 or 5, γ = 0.5), so Q must stay in [0, 5]")


@pytest.mark.function("sarsa")
@pytest.mark.points(1)
def test_sarsa_cleaning_robot_lecture_parameters(student):
    """With the lecture's parameters, are SARSA's Q and episode returns well formed?"""
    env = Env("rlcourse/CleaningRobot-v0", seed=3, kwargs={"x0": (2, 3)})
    _check_cleaning_robot_run("sarsa", student.sarsa(env, 40, 0.2, 0.3, 0.5, Rng(3)))


@pytest.mark.function("q_learning")
@pytest.mark.points(1)
def test_q_learning_cleaning_robot_lecture_parameters(student):
    """With the lecture's parameters, are Q-learning's Q and episode returns well formed?"""
    env = Env("rlcourse/CleaningRobot-v0", seed=3, kwargs={"x0": (2, 3)})
    _check_cleaning_robot_run("q_learning", student.q_learning(env, 40, 0.2, 0.3, 0.5, Rng(3)))


@pytest.mark.function("n_step_sarsa")
@pytest.mark.points(1)
def test_n_step_sarsa_cleaning_robot_lecture_parameters(student):
    """With n = 1, 2, 3 and the lecture's parameters, are Q and episode returns well formed?"""
    for n in (1, 2, 3):
        env = Env("rlcourse/CleaningRobot-v0", seed=n, kwargs={"x0": (2, 3)})
        _check_cleaning_robot_run("n_step_sarsa",
                                  student.n_step_sarsa(env, n, 40, 0.2, 0.3, 0.5, Rng(n)))
