"""Public checks of 06_ppo_sac: the lecture's formulas on small inputs, and the training runs.

These ship to students and run in their kernel with ``check("compute_gae")``. The building
blocks are checked on small hand-made batches whose answers follow from the lecture's
definitions (GAE as the sum A_t = Σ_l (γλ)^l δ_{t+l} inside one episode, the clipped surrogate
region by region). The trainers are run exactly as the grader runs them:

- ``train_ppo`` on InvertedPendulum-v5 (best return 1000) with a budget of 20,000 steps;
- ``train_sac`` on Pendulum-v1 (about −150 is optimal) with a budget of 4,000 steps.

The returned ``act`` is played on 10 episodes of the grader's own seeded environments, and each
milestone of the mean return earns half of the points. A run with a budget of 0 steps must stay
near random first: an ``act`` that does well without training earns nothing.
"""

import math

import numpy as np
import pytest

from autograder.boundary import Env, Tensor
from autograder.feedback import Mistake, as_sequence, expect_close, fail
from autograder.rollout import play

pytestmark = pytest.mark.timeout(30)


def at_t(where: tuple) -> str:
    return f"t = {where[0]}"


# --------------------------------------------------------------------------------------------
# compute_gae on one hand-made rollout


def lecture_gae(rewards, values, next_values, terminated, truncated, gamma, gae_lambda):
    """The lecture's definition: A_t = Σ_l (γλ)^l δ_{t+l}, summed while the episode lasts."""
    T = len(rewards)
    deltas = [rewards[t] + gamma * (0.0 if terminated[t] else next_values[t]) - values[t]
              for t in range(T)]
    advantages = []
    for t in range(T):
        total, weight = 0.0, 1.0
        for k in range(t, T):
            total += weight * deltas[k]
            if terminated[k] or truncated[k]:
                break
            weight *= gamma * gae_lambda
        advantages.append(total)
    return np.array(advantages), np.array(advantages) + np.asarray(values)


@pytest.mark.function("compute_gae")
@pytest.mark.points(1)
def test_compute_gae_two_episode_ends(student):
    """On 6 steps where one episode terminates at t = 1 and the next is truncated at t = 3,
    are the advantages and returns the lecture's sums (γ = 0.9, λ = 0.8)?"""
    rewards = np.array([1.0, 2.0, 0.5, 1.0, -1.0, 0.0])
    values = np.array([3.0, 2.0, 4.0, 3.0, 1.0, 2.0])
    # V(s_{t+1}): the next row's V, except where the episode ended (terminal: 5.0 is what the
    # critic says, and it must be ignored; truncated: the last state's value, 2.5)
    next_values = np.array([2.0, 5.0, 3.0, 2.5, 2.0, 1.5])
    terminated = np.array([False, True, False, False, False, False])
    truncated = np.array([False, False, False, True, False, False])
    gamma, gae_lambda = 0.9, 0.8
    expected = lecture_gae(rewards, values, next_values, terminated, truncated, gamma,
                           gae_lambda)
    case = ("6 steps: terminated at t = 1, truncated at t = 3 (V(s_4) = 2.5 is the last "
            "state's value), γ = 0.9, λ = 0.8")
    got = as_sequence(student.compute_gae(rewards, values, next_values, terminated, truncated,
                                          gamma, gae_lambda), function="compute_gae",
                      case=case, what="a pair (advantages, returns)")
    if len(got) != 2:
        raise fail("compute_gae", case, f"returned {len(got)} values, expected a pair "
                   "(advantages, returns)")
    through_truncation = lecture_gae(rewards, values, next_values, terminated,
                                     np.zeros(6, dtype=bool), gamma, gae_lambda)
    bootstrapped = lecture_gae(rewards, values, next_values, np.zeros(6, dtype=bool),
                               terminated, gamma, gae_lambda)
    for k, name in enumerate(("advantages", "returns")):
        expect_close(got[k], expected[k], function="compute_gae", case=case,
                     what=f"{name} (6,)", labels=at_t, rtol=1e-4, atol=1e-5, mistakes=[
                         Mistake("the λ-trace must stop at a truncation: the next step belongs "
                                 "to another episode", through_truncation[k]),
                         Mistake("a terminated step must not bootstrap from V(s_{t+1})",
                                 bootstrapped[k]),
                     ])


# --------------------------------------------------------------------------------------------
# PPO's clipped surrogate and full loss


def _clip_case():
    # ratios 1.1 (inside), 1.5 (above), 0.6 (below), 1.5 and 0.6 again with the other sign of A
    ratios = np.array([1.1, 1.5, 0.6, 1.5, 0.6])
    advantages = np.array([2.0, 1.0, -1.0, -2.0, 3.0])
    old = np.array([-1.0, -0.5, -2.0, -1.5, -0.2])
    return old + np.log(ratios), old, advantages, ratios


@pytest.mark.function("ppo_clip_objective")
@pytest.mark.points(1)
def test_ppo_clip_objective_each_clip_region(student):
    """With one sample in each region of the clip (ε = 0.2), are L^CLIP and its gradient right:
    the clipped term wins (gradient 0) where r_t A_t would gain beyond the clip range?"""
    log_probs, old, advantages, ratios = _clip_case()
    clipped = np.clip(ratios, 0.8, 1.2)
    terms = np.minimum(ratios * advantages, clipped * advantages)
    unclipped_wins = ratios * advantages <= clipped * advantages
    expected_grad = np.where(unclipped_wins, ratios * advantages, 0.0) / 5
    case = "r_t = (1.1, 1.5, 0.6, 1.5, 0.6), A_t = (2, 1, −1, −2, 3), ε = 0.2"
    value, grads = student.call_with_grad(
        "ppo_clip_objective", wrt=["log_probs"], log_probs=Tensor(log_probs, requires_grad=True),
        old_log_probs=Tensor(old), advantages=Tensor(advantages), clip_eps=0.2)
    expect_close(value, terms.mean(), function="ppo_clip_objective", case=case,
                 what="L^CLIP, a scalar", rtol=1e-5, atol=1e-6, mistakes=[
                     Mistake("the clipped term alone is not the objective: take the min with "
                             "r_t A_t", np.mean(clipped * advantages)),
                     Mistake("min, not max", np.mean(np.maximum(ratios * advantages,
                                                                clipped * advantages))),
                 ])
    if grads["log_probs"] is None:
        raise fail("ppo_clip_objective", case, "the result does not depend on log_probs "
                   "through autograd: keep the computation in torch")
    expect_close(grads["log_probs"], expected_grad, function="ppo_clip_objective", case=case,
                 what="the gradient w.r.t. log_probs (5,)", rtol=1e-5, atol=1e-6,
                 labels=lambda w: f"sample {w[0]}")


@pytest.mark.function("ppo_loss")
@pytest.mark.points(1)
def test_ppo_loss_lecture_coefficients(student):
    """With the lecture's c1 = 0.5, c2 = 0.01 (the defaults), is 𝓛 = −L^CLIP + c1 L^VF − c2 H,
    and are its gradients w.r.t. values and entropy right?"""
    log_probs, old, advantages, ratios = _clip_case()
    values = np.array([1.0, 0.0, 2.0, -1.0, 0.5])
    returns = np.array([1.5, 1.0, 1.0, -1.0, 2.5])
    entropy = np.array([1.4, 1.2, 1.0, 1.3, 1.1])
    surrogate = np.mean(np.minimum(ratios * advantages, np.clip(ratios, 0.8, 1.2) * advantages))
    expected = -surrogate + 0.5 * np.mean((values - returns) ** 2) - 0.01 * entropy.mean()
    case = "the batch of the clip check, with V, R and H of 5 samples, default coefficients"
    value, grads = student.call_with_grad(
        "ppo_loss", wrt=["values", "entropy"], log_probs=Tensor(log_probs, requires_grad=True),
        old_log_probs=Tensor(old), advantages=Tensor(advantages),
        values=Tensor(values, requires_grad=True), returns=Tensor(returns),
        entropy=Tensor(entropy, requires_grad=True))
    expect_close(value, expected, function="ppo_loss", case=case, what="𝓛, a scalar",
                 rtol=1e-5, atol=1e-6, mistakes=[
                     Mistake("the loss is −L^CLIP", surrogate + 0.5 * np.mean(
                         (values - returns) ** 2) - 0.01 * entropy.mean()),
                     Mistake("the entropy bonus enters as −c2·H", -surrogate + 0.5 * np.mean(
                         (values - returns) ** 2) + 0.01 * entropy.mean()),
                 ])
    for name, want in (("values", 0.5 * 2 * (values - returns) / 5),
                       ("entropy", np.full(5, -0.01 / 5))):
        if grads[name] is None:
            raise fail("ppo_loss", case, f"the loss does not depend on {name} through autograd")
        expect_close(grads[name], want, function="ppo_loss", case=case,
                     what=f"the gradient w.r.t. {name} (5,)", rtol=1e-5, atol=1e-7)


# --------------------------------------------------------------------------------------------
# SAC's targets and policy loss


Q1 = np.array([1.0, 4.0, -2.0, 0.5])
Q2 = np.array([2.0, 3.0, -1.0, 0.5])
LOG_PROBS = np.array([-1.0, 0.5, -2.0, 0.0])


@pytest.mark.function("sac_value_target")
@pytest.mark.points(0.5)
def test_sac_value_target_four_samples(student):
    """Is the target of J_V min(Q_θ1, Q_θ2) − α log π on four samples (α = 0.2)?"""
    got = student.sac_value_target(Tensor(Q1), Tensor(Q2), Tensor(LOG_PROBS), 0.2)
    expect_close(got, np.minimum(Q1, Q2) - 0.2 * LOG_PROBS, function="sac_value_target",
                 case="q1 = (1, 4, −2, 0.5), q2 = (2, 3, −1, 0.5), log π = (−1, 0.5, −2, 0), "
                 "α = 0.2", what="the targets (4,)", rtol=1e-5, atol=1e-6, mistakes=[
                     Mistake("the twin Qs are combined by their minimum, not the maximum",
                             np.maximum(Q1, Q2) - 0.2 * LOG_PROBS)])


@pytest.mark.function("sac_q_target")
@pytest.mark.points(0.5)
def test_sac_q_target_terminal_transition(student):
    """Is Q̂ = r + γ(1 − term)V_ψ̄(s') on four transitions, one of them terminal (γ = 0.99)?"""
    rewards = np.array([1.0, -0.5, 2.0, 0.0])
    terminated = np.array([0.0, 1.0, 0.0, 0.0])
    next_values = np.array([10.0, 8.0, -3.0, 1.0])
    got = student.sac_q_target(Tensor(rewards), Tensor(terminated), Tensor(next_values), 0.99)
    expect_close(got, rewards + 0.99 * (1 - terminated) * next_values, function="sac_q_target",
                 case="r = (1, −0.5, 2, 0), term = (0, 1, 0, 0), V_ψ̄(s') = (10, 8, −3, 1), "
                 "γ = 0.99", what="Q̂ (4,)", rtol=1e-5, atol=1e-6, mistakes=[
                     Mistake("a terminal s' is worth 0: mask the bootstrap with (1 − term)",
                             rewards + 0.99 * next_values)])


@pytest.mark.function("sac_policy_loss")
@pytest.mark.points(1)
def test_sac_policy_loss_four_samples(student):
    """Are J_π = mean(α log π − min(q1, q2)) and its gradients right on four samples?"""
    case = "q1 = (1, 4, −2, 0.5), q2 = (2, 3, −1, 0.5), log π = (−1, 0.5, −2, 0), α = 0.2"
    value, grads = student.call_with_grad(
        "sac_policy_loss", wrt=["log_probs", "q1"], log_probs=Tensor(LOG_PROBS, True),
        q1=Tensor(Q1, True), q2=Tensor(Q2, True), alpha=0.2)
    expect_close(value, np.mean(0.2 * LOG_PROBS - np.minimum(Q1, Q2)),
                 function="sac_policy_loss", case=case, what="J_π, a scalar", rtol=1e-5,
                 atol=1e-6, mistakes=[Mistake("min, not max, of the twin Qs", np.mean(
                     0.2 * LOG_PROBS - np.maximum(Q1, Q2)))])
    if grads["log_probs"] is None:
        raise fail("sac_policy_loss", case, "the loss does not depend on log_probs through "
                   "autograd")
    expect_close(grads["log_probs"], np.full(4, 0.2 / 4), function="sac_policy_loss",
                 case=case, what="the gradient w.r.t. log_probs (4,)", rtol=1e-5, atol=1e-7)


# --------------------------------------------------------------------------------------------
# The squashed Gaussian and Polyak averaging


@pytest.mark.function("tanh_gaussian_log_prob")
@pytest.mark.points(1)
def test_tanh_gaussian_log_prob_one_dimension(student):
    """For d = 1, is log π(a|s) the Gaussian's log-density of u less log(1 − tanh(u)²)?"""
    mean = np.array([[0.0], [0.5], [-1.0]])
    log_std = np.array([[0.0], [-1.0], [0.5]])
    pre_tanh = np.array([[0.0], [1.0], [-3.0]])
    std = np.exp(log_std)
    gaussian = (-0.5 * ((pre_tanh - mean) / std) ** 2 - log_std - 0.5 * math.log(2 * math.pi))
    squash = np.log(1 - np.tanh(pre_tanh) ** 2)
    got = student.tanh_gaussian_log_prob(Tensor(mean), Tensor(log_std), Tensor(pre_tanh))
    expect_close(got, (gaussian - squash).sum(-1), function="tanh_gaussian_log_prob",
                 case="mean = (0, 0.5, −1), log_std = (0, −1, 0.5), u = (0, 1, −3), d = 1",
                 what="log π (3,)", rtol=1e-4, atol=1e-3, mistakes=[
                     Mistake("the change of variables a = tanh(u) subtracts log(1 − tanh(u)²)",
                             gaussian.sum(-1))])


@pytest.mark.function("polyak_update")
@pytest.mark.points(0.5)
def test_polyak_update_small_tau(student):
    """With τ = 0.005, is the soft update 0.005·source + 0.995·target?"""
    target, source = np.array([1.0, -2.0, 0.0]), np.array([3.0, 2.0, 10.0])
    got = student.polyak_update(target, source, 0.005)
    expect_close(got, 0.005 * source + 0.995 * target, function="polyak_update",
                 case="target = (1, −2, 0), source = (3, 2, 10), τ = 0.005",
                 what="the updated target (3,)", rtol=1e-6, atol=1e-8, mistakes=[
                     Mistake("τ weighs the source", 0.005 * target + 0.995 * source)])


# --------------------------------------------------------------------------------------------
# The trainers, with their stated budgets


PPO_ENV, PPO_BUDGET, PPO_MILESTONES, PPO_NEAR_RANDOM = ("InvertedPendulum-v5", 20_000,
                                                        (500, 900), 100)
SAC_ENV, SAC_BUDGET, SAC_MILESTONES, SAC_NEAR_RANDOM = "Pendulum-v1", 4_000, (-850, -750), -950
EVAL_EPISODES, EVAL_SEED, TRAIN_SEED = 10, 10_000, 7


def _grade_training(student, credit, function: str, env_id: str, budget: int,
                    milestones: tuple, near_random: float) -> None:
    def evaluate(total_timesteps: int) -> float:
        act = getattr(student, function)(Env(env_id, seed=TRAIN_SEED), total_timesteps,
                                         TRAIN_SEED)
        returns = play(act, env_id, EVAL_EPISODES, EVAL_SEED, function=f"{function}'s act",
                       timeout=30)
        return float(np.mean(returns))

    untrained = evaluate(0)
    if untrained > near_random:
        raise fail(function, f"{env_id} with a budget of 0 steps", f"the returned act scores "
                   f"{untrained:.1f} over {EVAL_EPISODES} episodes without any training (near "
                   f"random is below {near_random}): act must be the policy the run trained")
    mean_return = evaluate(budget)
    reached = [m for m in milestones if mean_return >= m]
    credit.award(len(reached), len(milestones))
    if len(reached) < len(milestones):
        raise fail(function, f"{env_id}, {budget:,} steps, seed {TRAIN_SEED}",
                   f"the trained act's mean return over {EVAL_EPISODES} episodes is "
                   f"{mean_return:.1f}: milestones {' and '.join(map(str, milestones))}, "
                   f"{len(reached)} reached")


@pytest.mark.function("train_ppo")
@pytest.mark.points(4)
@pytest.mark.timeout(300)
def test_train_ppo_inverted_pendulum_milestones(student, credit):
    """Trained for 20,000 steps on InvertedPendulum-v5, does the act reach a mean return of 500
    (half the points) and 900 (all) on 10 seeded episodes, after a 0-step run stayed below 100?

    Margin: the reference's mean return, trained with this budget on 20 calibration seeds
    (100 … 119) and played on these 10 episodes: median 1000, worst 1000 (20 of 20 at or above
    900), about 18 s of CPU per run. An untrained policy scores about 22.
    """
    _grade_training(student, credit, "train_ppo", PPO_ENV, PPO_BUDGET, PPO_MILESTONES,
                    PPO_NEAR_RANDOM)


@pytest.mark.function("train_sac")
@pytest.mark.points(4)
@pytest.mark.timeout(300)
def test_train_sac_pendulum_milestones(student, credit):
    """Trained for 4,000 steps on Pendulum-v1, does the act reach a mean return of −850 (half
    the points) and −750 (all) on 10 seeded episodes, after a 0-step run stayed below −950?

    Margin: the reference's mean return over 20 calibration seeds (100 … 119), played on these
    10 episodes: median −127, worst −623 (18 of 20 at or above −250), about 34 s of CPU per
    run. At this budget SAC is sometimes still learning the swing-up (2 of 20 seeds between
    −650 and −450), so both milestones sit below the worst seed. An untrained policy scores
    about −1200 (−1160 to −1380).
    """
    _grade_training(student, credit, "train_sac", SAC_ENV, SAC_BUDGET, SAC_MILESTONES,
                    SAC_NEAR_RANDOM)
