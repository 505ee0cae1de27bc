"""Hidden tests of td0_prediction: initial values, an exact chain, the random walk."""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Rng
from autograder.feedback import Mistake, as_array, expect_close, fail, state
from autograder.suites.hidden_lib import td

pytestmark = pytest.mark.timeout(20)

SEED = 3


@pytest.mark.function("td0_prediction")
@pytest.mark.points(0.5)
def test_td0_prediction_initial_values(student, each):
    """Does V start at v_init (0 in terminal states), on environments with and without a model?"""
    unknown = td.chain_model([1.0, 2.0, 3.0])
    cases = [
        ("the random walk, 0 episodes, v_init = 0.3", Env("rlcourse/RandomWalk-v0", seed=1),
         np.full((7, 2), 0.5), 0, 0.1, 0.3, [0, 0.3, 0.3, 0.3, 0.3, 0.3, 0]),
        ("the random walk, 4 episodes with α = 0, v_init = 2", Env("rlcourse/RandomWalk-v0",
         seed=2), np.tile([0.2, 0.8], (7, 1)), 4, 0.0, 2.0, [0, 2, 2, 2, 2, 2, 0]),
        ("the cleaning robot, 0 episodes, v_init = −1", Env("rlcourse/CleaningRobot-v0",
         seed=3), np.full((6, 2), 0.5), 0, 0.1, -1.0, [0, -1, -1, -1, -1, 0]),
        ("an environment without a model (no terminal states known), 0 episodes, "
         "v_init = 0.7", Env(td.UNKNOWN, seed=4, kwargs=unknown), np.ones((3, 1)), 0, 0.1,
         0.7, [0.7, 0.7, 0.7]),
    ]

    def check(case):
        label, env, probs, n_episodes, alpha, v_init, expected = case
        got = student.td0_prediction(env, probs, n_episodes, alpha, 0.9, Rng(5), v_init=v_init)
        expect_close(got, expected, function="td0_prediction", case=label, labels=state,
                     what="V (S,): v_init for the non-terminal states, 0 for terminal ones",
                     mistakes=[Mistake("the terminal states must start at 0, not v_init",
                                       np.full(len(expected), v_init)),
                               Mistake("v_init is ignored: V starts at 0",
                                       np.zeros(len(expected)))])

    each(cases, check)


@pytest.mark.function("td0_prediction")
@pytest.mark.points(0.5)
def test_td0_prediction_one_action_chain(student):
    """On a chain with one action whose episodes end in a non-absorbing state, is V exact?"""
    rewards = [1.0, 2.0, 3.0]
    for n_episodes, alpha, gamma in ((1, 0.5, 0.9), (6, 0.3, 0.9), (4, 0.2, 0.5)):
        case = (f"the one-action chain 0 → 1 → 2 → (end) 0 with rewards 1, 2, 3, whose episodes "
                f"end in the non-absorbing start state 0; {n_episodes} episodes, α = {alpha}, "
                f"γ = {gamma}")
        env = Env(td.UNKNOWN, seed=n_episodes, kwargs=td.chain_model(rewards))
        got = student.td0_prediction(env, np.ones((3, 1)), n_episodes, alpha, gamma, Rng(1))
        expected = td.chain_q(rewards, 1, n_episodes, alpha, gamma)
        mistakes = [
            Mistake("terminal states must not bootstrap: the episode ended in x' = 0, so the "
                    "last target is r alone", td.chain_q(rewards, 1, n_episodes, alpha, gamma,
                                                      bootstrap_terminal=True)),
            Mistake("γ is missing from the target", td.chain_q(rewards, 1, n_episodes, alpha, 1.0)),
            Mistake("V(x) ← target: α is not applied",
                    td.chain_q(rewards, 1, n_episodes, alpha, gamma, averaging=False)),
        ]
        expect_close(got, expected, function="td0_prediction", case=case, atol=1e-6,
                     labels=state, what="V (3,)", mistakes=mistakes)


@pytest.mark.function("td0_prediction")
@pytest.mark.points(1)
def test_td0_prediction_random_walk_true_values(student):
    """On the random walk, does TD(0) from V = 0.5 approach the true values 1/6 … 5/6?

    Statistical: after 100 episodes with α = 0.05 (Example 6.2's setting), every |V(x) − x/6|
    must be at most 0.3. False-fail rate: 0 failures in 3000 seeds for each of two correct
    implementations (the reference, and one drawing its actions by inverse CDF in another
    order) in benchmarks/false_fail_03.py, so at most 0.1% (rule of three, 95%).
    """
    case = td.PREDICTION_CASES[0]
    s = td.case_seed(SEED, 0)
    got = student.td0_prediction(Env(case.env_id, seed=s, kwargs=case.env_kwargs()),
                                 case.policy_probs, case.n_episodes, case.alpha, case.gamma,
                                 Rng(s), v_init=case.v_init)
    expected = case.true_values()
    V = as_array(got, function="td0_prediction", case=case.label, shape=(7,), what="V (7,)")
    error = td.prediction_error(V, case)
    if error > case.v_atol:
        x = int(np.argmax(np.where(td.terminal_states(case), -1, np.abs(V - expected))))
        hint = ""
        if np.allclose(V[1:6], case.v_init):
            hint = " Likely mistake: V never changes (are the updates kept?)"
        raise fail("td0_prediction", case.label,
                   f"at x = {x} expected about {expected[x]:.4f} (within {case.v_atol}), got "
                   f"{V[x]:.4g}.{hint}\n  true V  {np.round(expected, 3)}\n  got     "
                   f"{np.round(V, 3)}")
