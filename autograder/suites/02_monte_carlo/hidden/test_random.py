"""Hidden tests of the random routines: ε-greedy frequencies, MC control, the bandit."""

import numpy as np
import pytest

from autograder.boundary import Env, Rng
from autograder.feedback import as_array, fail, state_action
from autograder.suites.hidden_lib import mc

pytestmark = pytest.mark.timeout(60)


def frequency_check(student, case: mc.FrequencyCase) -> None:
    counts = np.zeros(len(case.q_values), dtype=int)
    for i in range(case.n_calls):
        got = student.epsilon_greedy(case.q_values, case.epsilon, Rng(case.first_seed + i))
        action = as_array(got, function="epsilon_greedy", case=case.label,
                          what="one action index", integer=True)
        if action.shape != () or not 0 <= int(action) < len(counts):
            raise fail("epsilon_greedy", case.label,
                       f"expected an action index in 0 … {len(counts) - 1}, got {got!r}")
        counts[int(action)] += 1
    greedy = int(np.argmax(case.q_values))
    for u, (lo, hi) in enumerate(case.intervals()):
        if not lo <= counts[u] <= hi:
            share = counts / case.n_calls
            hint = ""
            A, eps = len(counts), case.epsilon
            if abs(share[greedy] - (1 - eps)) < abs(share[greedy] - (1 - eps + eps / A)) and \
                    abs(share[greedy] - (1 - eps)) < 0.05:
                hint = (" Likely mistake: the random action excludes the greedy one; it is "
                        "drawn from all actions, so the greedy one has 1 − ε + ε/A.")
            elif abs(share[greedy] - (eps + (1 - eps) / A)) < 0.05:
                hint = " Likely mistake: ε is used as the probability of the greedy choice."
            raise fail("epsilon_greedy", f"{case.label}, {case.n_calls} calls",
                       f"action {u} was chosen {counts[u]} times, expected {lo} … {hi} "
                       f"(probability {case.probs[u]:.3f}); frequencies "
                       f"{np.round(share, 3).tolist()}, expected "
                       f"{np.round(case.probs, 3).tolist()}.{hint}")


@pytest.mark.function("epsilon_greedy")
@pytest.mark.points(1)
def test_epsilon_greedy_frequencies_unique_greedy(student):
    """With a unique greedy action and ε = 0.5, are the action frequencies 1 − ε + ε/A, ε/A?

    1000 calls, each with its own Rng(seed). Each action's count must lie in its exact
    Binomial(1000, p) interval with tails of 5·10⁻⁵ on each side: a correct implementation
    fails with probability ≤ 4 actions × 2 tails × 5·10⁻⁵ = 4·10⁻⁴ (analytical, union bound).
    """
    frequency_check(student, mc.FREQUENCY_CASES[0])


@pytest.mark.function("epsilon_greedy")
@pytest.mark.points(1)
def test_epsilon_greedy_uniform_when_epsilon_is_one(student):
    """With ε = 1, is the action uniform over all actions, the greedy one included?

    600 calls, each with its own Rng(seed); each count in its exact Binomial(600, 1/3)
    interval with tails of 5·10⁻⁵: false-fail rate ≤ 3 × 2 × 5·10⁻⁵ = 3·10⁻⁴ (analytical).
    """
    frequency_check(student, mc.FREQUENCY_CASES[1])


def control_check(student, case: mc.ControlCase, alpha, seed: int) -> None:
    env = Env("rlcourse/UnknownMDP-v0", seed=seed, kwargs=case.model.env_kwargs(x0=case.x0))
    label = f"{case.label}, {case.n_episodes} trials, " + (
        "averages (alpha=None)" if alpha is None else f"constant α = {alpha}")
    S, A = case.model.n_states, case.model.n_actions
    Q = as_array(student.mc_control(env, case.n_episodes, case.gamma, case.epsilon,
                                    Rng(seed + 1), alpha=alpha),
                 function="mc_control", case=label, shape=(S, A), what="Q(x, u), shape (S, A)")
    error, where = mc.control_error(Q, case)
    if error <= case.tolerance:
        return
    target = case.target
    hint = ""
    if np.any(case.compared & (Q == 0)):
        hint = (" Likely mistake: some pairs were never tried (Q = 0 there): the trials do "
                "not explore; choose actions ε-greedily.")
    elif np.all(Q[case.compared] > target[case.compared] + case.tolerance):
        hint = " Likely mistake: the returns are not discounted (γ is missing)."
    raise fail("mc_control", label,
               f"at {state_action(where)} expected {target[where]:.4g} ± {case.tolerance} (the "
               f"Q of the ε-greedy policy, which Monte Carlo with ε fixed approaches), got "
               f"{Q[where]:.4g}.{hint}\n  expected {np.round(target, 3).tolist()}\n"
               f"  got      {np.round(Q, 3).tolist()}")


@pytest.mark.function("mc_control")
@pytest.mark.points(2)
def test_mc_control_averages_unknown_mdps(student, each):
    """With averages and ε fixed, does Q approach the ε-greedy policy's Q on unknown MDPs?

    Each model passes when max |Q − Q_ε| ≤ 0.5 after 1000 trials (Q_ε from
    hidden_lib.tabular.epsilon_greedy_fixed_point). False-fail rate: 0 failures in 3000 seeds
    for each of two correct implementations (benchmarks/false_fail_02.py), so ≤ 0.1% (rule of
    three, 95%).
    """
    cases = mc.control_cases(None)
    each(list(enumerate(cases)), lambda c: control_check(student, c[1], None, 100 + 10 * c[0]))


@pytest.mark.function("mc_control")
@pytest.mark.points(1.5)
def test_mc_control_constant_alpha_unknown_mdps(student, each):
    """With constant α = 0.02 and ε fixed, does Q approach the ε-greedy policy's Q?

    Each model passes when max |Q − Q_ε| ≤ 0.65 after 1000 trials. False-fail rate: 0
    failures in 3000 seeds for each of two correct implementations
    (benchmarks/false_fail_02.py), so ≤ 0.1% (rule of three, 95%).
    """
    cases = mc.control_cases(mc.CONTROL_ALPHA)
    each(list(enumerate(cases)),
         lambda c: control_check(student, c[1], mc.CONTROL_ALPHA, 200 + 10 * c[0]))


def bandit_run(student, means, n_steps, epsilon, seed, label):
    result = student.run_bandit(means, n_steps, epsilon, Rng(seed))
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail("run_bandit", label, "expected a tuple (rewards, actions)")
    rewards = as_array(result[0], function="run_bandit", case=label, shape=(n_steps,),
                       what="rewards, one per step (n_steps,)")
    actions = as_array(result[1], function="run_bandit", case=label, shape=(n_steps,),
                       what="actions, one arm index per step (n_steps,)", integer=True)
    if actions.min() < 0 or actions.max() >= len(means):
        raise fail("run_bandit", label, f"actions must be arm indices in 0 … {len(means) - 1}")
    return rewards, actions


@pytest.mark.function("run_bandit")
@pytest.mark.points(1.5)
def test_run_bandit_rewards_are_unit_gaussians(student):
    """Are the rewards r ~ N(q*(u), 1): residuals r − q*(u) with mean 0 and variance 1?

    Whatever arms are pulled, the residuals of a correct implementation are n = 5000 iid
    N(0, 1). The test needs |mean| ≤ z/√n with 2(1 − Φ(z)) = 2·10⁻⁴, and Σ residual² (which
    is χ²_n) between its 10⁻⁴ and 1 − 10⁻⁴ quantiles: false-fail rate ≤ 4·10⁻⁴ (analytical,
    union bound).
    """
    means = np.random.default_rng(2).normal(size=10)
    label = "the 10-armed testbed bandit q* = " + str(np.round(means, 2).tolist()) + \
        ", ε = 0.1, 1000 steps"
    residuals = []
    for seed in range(5):
        rewards, actions = bandit_run(student, means, 1000, 0.1, 300 + seed,
                                      f"{label}, rng seed {300 + seed}")
        residuals.append(rewards - means[actions])
    residuals = np.concatenate(residuals)
    n = len(residuals)
    mean_bound, low, high = mc.residual_bounds(n)
    mean, square = float(residuals.mean()), float(np.sum(residuals ** 2))
    if abs(mean) > mean_bound:
        raise fail("run_bandit", f"{label}, 5 runs",
                   f"the residuals r − q*(u) average {mean:.4f}, expected 0 ± "
                   f"{mean_bound:.4f}: the rewards are not centred on the pulled arm's mean "
                   "q*(u)")
    if not low <= square <= high:
        raise fail("run_bandit", f"{label}, 5 runs",
                   f"the residuals r − q*(u) have variance {square / n:.4f}, expected 1 (within "
                   f"{low / n:.3f} … {high / n:.3f}). Likely mistake: the reward noise is not "
                   "N(0, 1); draw r = rng.normal(q*(u), 1.0)")


@pytest.mark.function("run_bandit")
@pytest.mark.points(1.5)
def test_run_bandit_finds_the_best_arm(student):
    """Does ε-greedy with sample averages (ε = 0.1) settle on a clearly best arm?

    10 runs of 1000 steps on a bandit whose best arm leads by 1: the fraction of optimal
    actions over the last 500 steps of each run, pooled, must reach 0.75 (a correct run gets
    about 0.91). False-fail rate: 0 failures in 3000 seeds for each of two correct
    implementations (benchmarks/false_fail_02.py), so ≤ 0.1% (rule of three, 95%).
    """
    setting = mc.BANDIT_BEST_ARM
    means = setting["true_means"]
    label = (f"a 10-armed bandit q* = {means.tolist()} (best arm {int(np.argmax(means))}), "
             f"ε = {setting['epsilon']}, {setting['n_steps']} steps")
    runs = [bandit_run(student, means, setting["n_steps"], setting["epsilon"],
                       setting["first_seed"] + i, f"{label}, run {i + 1}")[1]
            for i in range(setting["n_runs"])]
    fraction = mc.best_arm_fraction(runs)
    if fraction < setting["min_fraction"]:
        raise fail("run_bandit", f"{label}, {setting['n_runs']} runs",
                   f"the best arm was pulled in {fraction:.1%} of the last 500 steps, expected "
                   f"at least {setting['min_fraction']:.0%} (about 91% for ε-greedy with "
                   "sample averages). Likely mistake: the estimates are not updated, or the "
                   "actions are not greedy in them")
