"""Public checks of 02_monte_carlo: the lectures' examples on the cleaning robot.

These ship to students and run in their kernel with ``check("discounted_returns")``.
"""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Rng
from autograder.feedback import (
    Mistake,
    as_array,
    expect_close,
    fail,
)
from autograder.plugin import attach_figure

pytestmark = pytest.mark.timeout(30)

GAMMA = 0.5
LEFT, RIGHT = 0, 1


def xu(where: tuple) -> str:
    x, u = where
    return f"x = {x}, u = {'−1 (left)' if u == LEFT else '+1 (right)'}"


def trial(x0: int, actions: list[int]):
    """A cleaning-robot trial from x0 with the given actions, as (states, actions, rewards)."""
    states, rewards = [x0], []
    for u in actions:
        x = states[-1]
        rewards.append(1.0 if (x, u) == (1, LEFT) else 5.0 if (x, u) == (4, RIGHT) else 0.0)
        states.append(x - 1 if u == LEFT else x + 1)
    return (np.array(states, dtype=np.int64), np.array(actions, dtype=np.int64),
            np.array(rewards))


# Five trials of the cleaning robot from x₀ = 2 or 3, some wandering back and forth (so that
# pairs repeat within a trial), each ending in the terminal cell 0 or 5.
LECTURE_TRIALS = [trial(3, [1, 1]), trial(2, [0, 0]), trial(2, [1, 0, 1, 1, 1]),
                  trial(3, [0, 1, 0, 0, 0]), trial(3, [1, 0, 1, 0, 0, 1, 1, 1])]
TRIALS_TEXT = ("the cleaning robot's trials x = 3→4→5; 2→1→0; 2→3→2→3→4→5; 3→2→3→2→1→0; "
               "3→4→3→4→3→2→3→4→5")

# Every-visit averages of the returns on those trials, γ = 0.5 (and two classic mistakes).
MC_Q = np.array([[0, 0], [1, 0], [0.5, 0.734375], [0.390625, 1.5390625], [0.1953125, 5],
                 [0, 0]])
MC_Q_FIRST_VISIT = np.array([[0, 0], [1, 0], [0.5, 0.5625], [0.4375, 1.6796875],
                             [0.078125, 5], [0, 0]])
MC_Q_NO_GAMMA = np.array([[0, 0], [1, 0], [1, 4], [3, 5], [5, 5], [0, 0]], dtype=float)

# Off-policy constant-α MC on the same trials: π(right) = 0.8, b uniform, γ = 0.5, α = 0.5.
TARGET = np.tile([0.2, 0.8], (6, 1))
BEHAVIOR = np.full((6, 2), 0.5)
OFF_Q = np.array([[0, 0], [0.75, 0], [0.15, 2.034], [1.4508, 2.402648], [0.27648, 4.375],
                  [0, 0]])
OFF_Q_INCLUDING_T = np.array([[0, 0], [0.3, 0], [0.06, 3.2544], [0.58032, 3.8442368],
                              [0.110592, 7], [0, 0]])
OFF_Q_REVERSED = np.array([[0, 0], [0.75, 0], [0.15, 1.866], [1.4466, 0.908792],
                           [0.16896, 4.375], [0, 0]])
OFF_Q_NO_RATIO = np.array([[0, 0], [0.75, 0], [0.375, 0.83203125], [0.421875, 1.5283203125],
                           [0.17578125, 4.375], [0, 0]])

# The Q of the ε-greedy policy on the cleaning robot, γ = 0.5, ε = 0.3: the values optimistic
# Monte Carlo with ε fixed approaches. Q(3, right) ≈ 2.20, below Q*(3, right) = 2.5.
Q_EPSILON_GREEDY = np.array([[0, 0], [1, 0.4455148206], [0.4584136115, 0.9673736465],
                             [0.4455148206, 2.1975530235], [0.9673736465, 5], [0, 0]])
LECTURE_CONTROL_TOLERANCE = 0.25
LECTURE_CONTROL = {"x0": (2, 3), "gamma": 0.5, "epsilon": 0.3, "n_episodes": 2000}


def lecture_control_error(Q) -> tuple[float, tuple[int, int]]:
    """max |Q − Q_ε| over the start cells x = 2, 3 (both actions), and where it is largest."""
    diff = np.zeros((6, 2))
    diff[2:4] = np.abs(np.asarray(Q, dtype=float)[2:4] - Q_EPSILON_GREEDY[2:4])
    where = np.unravel_index(int(np.argmax(diff)), diff.shape)
    return float(diff[where]), (int(where[0]), int(where[1]))


@pytest.mark.function("discounted_returns")
@pytest.mark.points(0.5)
def test_discounted_returns_always_right(student):
    """From x₀ = 2, "always right" collects 0, 0, 5: are the returns 1.25, 2.5, 5 at γ = 0.5?"""
    case = 'the cleaning robot, "always right" from x₀ = 2: rewards (0, 0, 5), γ = 0.5'
    got = student.discounted_returns(np.array([0.0, 0.0, 5.0]), GAMMA)
    expect_close(got, [1.25, 2.5, 5.0], function="discounted_returns", case=case,
                 what="G_k for k = 0, 1, 2 (3,)", labels=lambda w: f"k = {w[0]}",
                 mistakes=[Mistake("γ is missing: the returns are undiscounted", [5, 5, 5]),
                           Mistake("one discount too many: G_k = Σ_j γ^(j−k+1) r_(j+1)",
                                   [0.625, 1.25, 2.5]),
                           Mistake("the returns are accumulated forwards from the start "
                                   "(Σ_(j≤k)) instead of over the rewards that follow",
                                   [0.0, 0.0, 1.25])])


@pytest.mark.function("epsilon_greedy")
@pytest.mark.points(1)
def test_epsilon_greedy_zero_is_greedy(student):
    """With ε = 0, is the action always the greedy one, an integer index in range?"""
    q = np.array([0.0, 2.5])  # Q(3, ·) of the lecture's Q*: right is greedy
    for seed in range(40):
        got = student.epsilon_greedy(q, 0.0, Rng(seed))
        action = as_array(got, function="epsilon_greedy", case="Q(x, ·) = (0, 2.5), ε = 0",
                          what="one action index", integer=True)
        if action.shape != () or int(action) != RIGHT:
            raise fail("epsilon_greedy", f"Q(x, ·) = (0, 2.5), ε = 0, rng seed {seed}",
                       f"expected the greedy action 1, got {got!r}")
    q = np.array([0.1, 0.5, -0.2, 0.3])
    for seed in range(40):
        got = student.epsilon_greedy(q, 0.5, Rng(seed))
        action = as_array(got, function="epsilon_greedy", case="Q(x, ·) = (0.1, 0.5, −0.2, 0.3)"
                          ", ε = 0.5", what="one action index", integer=True)
        if action.shape != () or not 0 <= int(action) < 4:
            raise fail("epsilon_greedy", f"Q(x, ·) = (0.1, 0.5, −0.2, 0.3), ε = 0.5, rng seed "
                       f"{seed}", f"expected an action index in 0 … 3, got {got!r}")


@pytest.mark.function("mc_policy_evaluation")
@pytest.mark.points(1)
def test_mc_policy_evaluation_cleaning_robot_trials(student):
    """On five cleaning-robot trials with revisits, is Q the every-visit average of returns?"""
    got = student.mc_policy_evaluation(LECTURE_TRIALS, 6, 2, GAMMA)
    expect_close(got, MC_Q, function="mc_policy_evaluation", case=TRIALS_TEXT + ", γ = 0.5",
                 what="Q(x, u) (6, 2)", labels=xu,
                 mistakes=[Mistake("first-visit averages: every visit of (x, u) in a trial "
                                   "counts, not only the first", MC_Q_FIRST_VISIT),
                           Mistake("γ is missing from the returns", MC_Q_NO_GAMMA)])


@pytest.mark.function("mc_control")
@pytest.mark.points(1.5)
def test_mc_control_lecture_demo(student):
    """On the lecture's demo (x₀ ∈ {2, 3}, γ = 0.5, ε = 0.3), does Q reach the ε-greedy Q?

    After 2000 trials, Q(x, u) at x = 2, 3 must lie within 0.25 of the Q of the ε-greedy
    policy (Q(3, right) ≈ 2.20, not Q*(3, right) = 2.5). False-fail rate: 0 failures in 3000
    seeds for each of two correct implementations (benchmarks/false_fail_02.py), so ≤ 0.1%
    (rule of three, 95%).
    """
    setting = LECTURE_CONTROL
    case = ("the cleaning robot, trials from x₀ ∈ {2, 3}, γ = 0.5, ε = 0.3, "
            f"{setting['n_episodes']} trials, averages")
    env = Env("rlcourse/CleaningRobot-v0", seed=20, kwargs={"x0": setting["x0"]})
    Q = as_array(student.mc_control(env, setting["n_episodes"], setting["gamma"],
                                    setting["epsilon"], Rng(21)),
                 function="mc_control", case=case, shape=(6, 2), what="Q(x, u) (6, 2)")
    if np.all(np.isfinite(Q)):
        attach_figure(kind="heatmap", title=f"Q(x, u) after {setting['n_episodes']} trials "
                      "from x₀ ∈ {2, 3}", student=Q[2:4], reference=Q_EPSILON_GREEDY[2:4],
                      reference_label="the ε-greedy policy's Q (the lecture's)",
                      row_labels=["x = 2", "x = 3"], col_labels=["left", "right"],
                      atol=LECTURE_CONTROL_TOLERANCE, rtol=0)
    error, where = lecture_control_error(Q)
    if error > LECTURE_CONTROL_TOLERANCE:
        hint = ""
        if Q[3, RIGHT] > 3.5:
            hint = " Likely mistake: the returns are not discounted (γ is missing)."
        elif np.all(Q[2:4].min(axis=1) == 0):
            hint = (" Likely mistake: no exploration, so one action per state is never tried "
                    "(ε is not used).")
        elif abs(Q[3, RIGHT] - 2.5) < 0.1:
            hint = (" Q(3, right) is close to Q* = 2.5: with ε fixed, trials keep exploring, "
                    "so Q should approach the ε-greedy policy's Q (2.20).")
        raise fail("mc_control", case,
                   f"at {xu(where)} expected {Q_EPSILON_GREEDY[where]:.4g} ± "
                   f"{LECTURE_CONTROL_TOLERANCE} (the Q of the ε-greedy policy), got "
                   f"{Q[where]:.4g}.{hint}\n  expected (x = 2, 3) "
                   f"{np.round(Q_EPSILON_GREEDY[2:4], 3).tolist()}\n  got      (x = 2, 3) "
                   f"{np.round(Q[2:4], 3).tolist()}")


@pytest.mark.function("off_policy_mc")
@pytest.mark.points(1)
def test_off_policy_mc_cleaning_robot_trials(student):
    """With b uniform and π(right) = 0.8, are the tutorial's updates right on five trials?"""
    case = TRIALS_TEXT + ", b uniform, π(right|x) = 0.8, γ = 0.5, α = 0.5"
    got = student.off_policy_mc(LECTURE_TRIALS, TARGET, BEHAVIOR, GAMMA, 0.5, 6, 2)
    expect_close(got, OFF_Q, function="off_policy_mc", case=case, what="Q(x, u) (6, 2)",
                 labels=xu,
                 mistakes=[Mistake("the ratio includes π/b at step t itself: ρ_t starts at "
                                   "τ = t + 1", OFF_Q_INCLUDING_T),
                           Mistake("the steps are updated from t = T−1 back to 0; the "
                                   "tutorial takes t = 0 … T−1 in order", OFF_Q_REVERSED),
                           Mistake("no importance ratio (ρ_t = 1)", OFF_Q_NO_RATIO)])


def greedy_violation(rewards: np.ndarray, actions: np.ndarray, n_arms: int) -> int | None:
    """The first step whose action is not greedy in the sample averages so far (from 0)."""
    total = np.zeros(n_arms)
    pulls = np.zeros(n_arms)
    for t, (r, u) in enumerate(zip(rewards, actions, strict=True)):
        Q = np.divide(total, pulls, out=np.zeros(n_arms), where=pulls > 0)
        if Q[u] < Q.max() - 1e-9:
            return t
        total[u] += r
        pulls[u] += 1
    return None


@pytest.mark.function("run_bandit")
@pytest.mark.points(1)
def test_run_bandit_greedy_shapes(student):
    """With ε = 0, does each step pull an arm greedy in the sample averages, with (n,) arrays?"""
    means = np.array([-1.0, 0.5, -0.5, 1.0, 0.0])
    for seed in range(3):
        case = f"a 5-armed bandit q* = {means.tolist()}, ε = 0, 200 steps, rng seed {seed}"
        result = student.run_bandit(means, 200, 0.0, Rng(seed))
        if not isinstance(result, tuple | list) or len(result) != 2:
            raise fail("run_bandit", case, "expected a tuple (rewards, actions)")
        rewards = as_array(result[0], function="run_bandit", case=case, shape=(200,),
                           what="rewards, one per step (n_steps,)")
        actions = as_array(result[1], function="run_bandit", case=case, shape=(200,),
                           what="actions, one arm index per step (n_steps,)", integer=True)
        if actions.min() < 0 or actions.max() >= len(means):
            raise fail("run_bandit", case, "actions must be arm indices in 0 … 4")
        t = greedy_violation(rewards, actions, len(means))
        if t is not None:
            raise fail("run_bandit", case,
                       f"step {t} pulled arm {actions[t]}, which is not greedy in the sample "
                       "averages of the rewards so far (estimates start at 0). Likely mistake: "
                       "the estimates are not updated after each pull, or they are not sample "
                       "averages")
