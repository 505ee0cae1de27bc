"""Hidden tests of the learners: sarsa, q_learning, n_step_sarsa.

Two kinds of test:

- exact: on a chain with ONE action (so no choice, and no random draw matters) whose episodes
  end in a non-absorbing state, every correct learner computes the same Q and the same
  undiscounted returns, which the grader computes itself;
- statistical: on a 5-state chain whose exits land in non-absorbing states, with a −6 cliff
  beside the path, Q must approach what any correct learner approaches (Q* for Q-learning, the
  ε-greedy fixed point for SARSA), computed from the model by hidden_lib, and the last
  episodes' returns must match the expected return of the learned ε-greedy policy.
"""

import numpy as np
import pytest

import envs  # noqa: F401 - registers the course environments
from autograder.boundary import Env, Rng
from autograder.feedback import Mistake, as_array, expect_close, fail, state_action
from autograder.plugin import attach_figure
from autograder.suites.hidden_lib import td
from autograder.suites.hidden_lib.tabular import Model, epsilon_greedy_fixed_point, q_star

pytestmark = pytest.mark.timeout(30)

SEED = 11
CHAIN_REWARDS = [1.0, 2.0, 3.0, 4.0]
TERMINAL = ("terminal states must not bootstrap: the episode ended in x' = 0, which is not "
            "absorbing, so the last target is r alone")


def run(student, function, env, n, n_episodes, alpha, epsilon, gamma, rng):
    if function == "n_step_sarsa":
        return student.n_step_sarsa(env, n, n_episodes, alpha, epsilon, gamma, rng)
    return getattr(student, function)(env, n_episodes, alpha, epsilon, gamma, rng)


def unpack(result, function, case, n_states, n_actions, n_episodes):
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(function, case, "expected a tuple (Q, episode_returns)")
    Q = as_array(result[0], function=function, case=case, shape=(n_states, n_actions),
                 what=f"Q ({n_states}, {n_actions}), one value per state and action")
    returns = as_array(result[1], function=function, case=case, shape=(n_episodes,),
                       what=f"episode_returns, one entry per episode ({n_episodes},)")
    return Q, returns


def check_chain(student, function, n):
    """Q and the returns on the one-action chain, for a few budgets and learning rates."""
    K = len(CHAIN_REWARDS)
    for n_episodes, alpha, gamma in ((1, 0.5, 0.9), (5, 0.3, 0.9), (3, 0.2, 0.5)):
        step = f"n = {n}, " if function == "n_step_sarsa" else ""
        case = (f"the one-action chain 0 → 1 → 2 → 3 → (end) 0 with rewards 1, 2, 3, 4, whose "
                f"episodes end in the non-absorbing start state 0; {step}{n_episodes} "
                f"episodes, α = {alpha}, ε = 0.3, γ = {gamma}")
        env = Env(td.UNKNOWN, seed=n_episodes, kwargs=td.chain_model(CHAIN_REWARDS))
        result = run(student, function, env, n, n_episodes, alpha, 0.3, gamma, Rng(n_episodes))
        Q, returns = unpack(result, function, case, K, 1, n_episodes)
        expected = td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, gamma)[:, None]
        mistakes = [
            Mistake(TERMINAL, td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, gamma,
                                      bootstrap_terminal=True)[:, None]),
            Mistake("γ is missing", td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, 1.0)[:, None]),
            Mistake("Q(x, u) ← target: α is not applied",
                    td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, gamma,
                            averaging=False)[:, None]),
        ]
        if function == "n_step_sarsa":
            mistakes += [
                Mistake("the bootstrap is discounted by γ^(n−1) instead of γ^n",
                        td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, gamma,
                                exponent_offset=1)[:, None]),
                Mistake("one reward too few in the n-step return",
                        td.chain_q(CHAIN_REWARDS, n, n_episodes, alpha, gamma,
                                reward_offset=1)[:, None]),
            ]
        expect_close(Q, expected, function=function, case=case, atol=1e-5, rtol=1e-5,
                     labels=state_action, what=f"Q ({K}, 1)", mistakes=mistakes)
        if not np.allclose(returns, sum(CHAIN_REWARDS)):
            discounted = sum(gamma**k * r for k, r in enumerate(CHAIN_REWARDS))
            hint = (" Likely mistake: the returns are discounted; episode_returns is the "
                    "undiscounted sum of rewards" if np.isclose(returns[0], discounted) else "")
            raise fail(function, case, f"episode_returns[0] = {returns[0]:.6g}, expected "
                       f"1 + 2 + 3 + 4 = 10 for every episode.{hint}")


def check_convergence(student, function, seed):
    """The statistical test on td.LEARNER_CASES: Q near its fixed point, returns plausible."""
    for i, case in enumerate(td.cases_for(function)):
        s = td.case_seed(seed, i)
        env = Env(case.env_id, seed=s, kwargs=case.env_kwargs())
        label = case.label + (f", n = {td.N_STEP}" if function == "n_step_sarsa" else "")
        result = run(student, function, env, td.N_STEP, case.n_episodes, case.alpha,
                     case.epsilon, case.gamma, Rng(s))
        m = case.model
        Q, returns = unpack(result, function, label, m.n_states, m.n_actions, case.n_episodes)
        target = td.learner_target(function, case)
        stats = td.learner_statistic(Q, returns, case, target)
        if td.learner_passes(stats, case):
            continue
        what = ("Q*, which Q-learning approaches" if function == "q_learning" else
                "the Q of the ε-greedy policy (the ε-greedy fixed point), which SARSA "
                "approaches with ε fixed")
        continuing = Model(m.P, m.R, np.zeros_like(m.end))
        wrong = {
            "q_learning": [
                ("Q-learning bootstraps from the next action taken (SARSA's target) instead of "
                 "the max", epsilon_greedy_fixed_point(m, case.gamma, case.epsilon)),
                (TERMINAL, q_star(continuing, case.gamma))],
        }.get(function, [
            ("the target uses max_u' Q(x', u') (Q-learning's) instead of the next action's "
             "Q(x', u')", q_star(m, case.gamma)),
            (TERMINAL, epsilon_greedy_fixed_point(continuing, case.gamma, case.epsilon))])
        hint = ""
        for description, candidate in wrong:
            if np.abs(Q - candidate).max() < np.abs(Q - target).max() and (
                    abs(np.mean(Q - candidate)) < case.bias_atol):
                hint = f" Likely mistake: {description}."
                break
        if not hint and np.any((Q == 0) & (np.abs(target) > 0.5)):
            hint = (" Likely mistake: some actions were never tried (Q stayed 0 there): "
                    "explore ε-greedily")
        details = (f"\n  expected about {np.round(target, 3).tolist()}"
                   f"\n  got          {np.round(Q, 3).tolist()}")
        show_run(function, label, Q, returns, target, stats, case)
        if stats["q_error"] > case.q_atol:
            x, u = np.unravel_index(np.argmax(np.abs(Q - target)), Q.shape)
            raise fail(function, label, f"Q should approach {what}; at {state_action((x, u))} "
                       f"expected about {target[x, u]:.4g} (within {case.q_atol}), got "
                       f"{Q[x, u]:.4g}.{hint}{details}")
        if abs(stats["bias"]) > case.bias_atol:
            side = "too high" if stats["bias"] > 0 else "too low"
            raise fail(function, label, f"Q should approach {what}, but it is {side} on average: "
                       f"the mean of Q − expected over all (x, u) is {stats['bias']:+.3f}, "
                       f"beyond ±{case.bias_atol}.{hint}{details}")
        raise fail(function, label, f"the mean of the last {case.last_episodes} episode returns "
                   f"is {stats['mean_return']:.4g}, but the ε-greedy policy of the returned Q "
                   f"collects {stats['expected_return']:.4g} on average (within "
                   f"{case.return_atol}): episode_returns[m] is the undiscounted sum of the "
                   "rewards collected in episode m")


def show_run(function, label, Q, returns, target, stats, case):
    """The figures of a failed run: its learning curve, and Q beside what it should approach."""
    start = case.n_episodes - case.last_episodes
    attach_figure(kind="curve", title=f"{function} on {label}", xlabel="episode m",
                  ylabel="episode_returns[m]", smooth=25,
                  series=[{"label": "your episode returns", "y": returns}],
                  milestones=[{"y": round(stats["expected_return"], 4),
                               "label": "what the ε-greedy policy of your Q collects"},
                              {"x": start, "label": f"the last {case.last_episodes} episodes"}])
    attach_figure(kind="heatmap", title=f"{function}: Q(x, u)", student=Q,
                  reference=np.round(target, 3), reference_label="expected about",
                  xlabel="u", ylabel="x", atol=case.q_atol)


STATISTICAL = """

    Statistical: Q must be within 3.5 of its fixed point everywhere, within 0.65 on average over
    the pairs (x, u), and the mean of the last 150 episode returns within 2.0 of the expected
    return of the ε-greedy policy of Q (td.LEARNER_CASES). False-fail rate: 0 failures in 3000
    seeds for each of two correct implementations (the reference, and one drawing its random
    numbers in another order) in benchmarks/false_fail_03.py, so at most 0.1% (rule of three,
    95%).
    """


@pytest.mark.function("sarsa")
@pytest.mark.points(1)
def test_sarsa_one_action_chain(student):
    """On a one-action chain ending in a non-absorbing state, are Q and the returns exact?"""
    check_chain(student, "sarsa", 1)


@pytest.mark.function("sarsa")
@pytest.mark.points(2)
def test_sarsa_approaches_epsilon_greedy_fixed_point(student):
    """Does SARSA (ε fixed) approach the ε-greedy fixed point, not Q*, with plausible returns?"""
    check_convergence(student, "sarsa", SEED)


@pytest.mark.function("q_learning")
@pytest.mark.points(1)
def test_q_learning_one_action_chain(student):
    """On a one-action chain ending in a non-absorbing state, are Q and the returns exact?"""
    check_chain(student, "q_learning", 1)


@pytest.mark.function("q_learning")
@pytest.mark.points(2)
def test_q_learning_approaches_q_star(student):
    """Does Q-learning approach Q*, not the ε-greedy fixed point, with plausible returns?"""
    check_convergence(student, "q_learning", SEED)


@pytest.mark.function("n_step_sarsa")
@pytest.mark.points(1)
def test_n_step_sarsa_one_action_chain(student, each):
    """On a one-action chain, are Q and the returns exact for n = 1, 2, 3 and 6 (past the end)?"""
    each([1, 2, 3, 6], lambda n: check_chain(student, "n_step_sarsa", n))


@pytest.mark.function("n_step_sarsa")
@pytest.mark.points(2)
def test_n_step_sarsa_approaches_epsilon_greedy_fixed_point(student):
    """Does 3-step SARSA (ε fixed) approach the ε-greedy fixed point, with plausible returns?"""
    check_convergence(student, "n_step_sarsa", SEED)


for _test in (test_sarsa_approaches_epsilon_greedy_fixed_point, test_q_learning_approaches_q_star):
    _test.__doc__ += STATISTICAL
test_sarsa_approaches_epsilon_greedy_fixed_point.__doc__ += """
    SARSA's tolerances were also confirmed on 3000 fresh seeds (50000 to 52999), 0 failures
    for each of the two implementations.
    """
test_n_step_sarsa_approaches_epsilon_greedy_fixed_point.__doc__ += STATISTICAL.replace(
    "within 0.65 on average", "within 0.9 on average").replace("td.LEARNER_CASES",
                                                              "td.N_STEP_CASES")
