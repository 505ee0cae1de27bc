"""The grader's inputs and classic mistakes for 06_ppo_sac's hidden tests.

The inputs are rollouts as a trainer sees them: ``next_values[t]`` equals ``values[t + 1]``
wherever the episode goes on, and holds the value of the state the episode really reached
(a terminal one, or the last one before a time limit) where it ends. The mistakes are numpy
versions of what a wrong submission returns, so that feedback can name them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Rollout:
    label: str
    rewards: np.ndarray
    values: np.ndarray
    next_values: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    gamma: float
    gae_lambda: float

    def args(self) -> tuple:
        return (self.rewards, self.values, self.next_values, self.terminated, self.truncated,
                self.gamma, self.gae_lambda)


def rollout(rng: np.random.Generator, label: str, shape: tuple[int, ...], gamma: float,
            gae_lambda: float, terminated_at=(), truncated_at=(), p_end: float = 0.0
            ) -> Rollout:
    """A rollout of ``shape`` (T,) or (T, N): episodes end where the flags say (a list of
    indices, or at random with probability ``p_end`` per step, as often by each kind)."""
    T = shape[0]
    terminated = np.zeros(shape, dtype=bool)
    truncated = np.zeros(shape, dtype=bool)
    for t in terminated_at:
        terminated[t] = True
    for t in truncated_at:
        truncated[t] = True
    if p_end:
        ends = rng.random(shape) < p_end
        kinds = rng.random(shape) < 0.5
        terminated |= ends & kinds
        truncated |= ends & ~kinds
    values = rng.normal(2.0, 3.0, size=shape)
    # V(s_{t+1}) is the next row's V where the episode goes on; elsewhere another state's
    next_values = np.concatenate([values[1:], rng.normal(2.0, 3.0, size=(1, *shape[1:]))])
    ended = terminated | truncated
    next_values = np.where(ended, rng.normal(-4.0, 3.0, size=shape), next_values)
    rewards = rng.normal(0.5, 1.0, size=shape)
    assert T == len(rewards)
    return Rollout(label, rewards, values, next_values, terminated, truncated, gamma,
                   gae_lambda)


def gae(rollout: Rollout, *, mask_bootstrap=True, cut_at_termination=True,
        cut_at_truncation=True, next_from_values=False) -> tuple[np.ndarray, np.ndarray]:
    """GAE by the recursion, or with one of its classic mistakes switched on."""
    term = rollout.terminated.astype(float)
    trunc = rollout.truncated.astype(float)
    next_values = rollout.next_values
    if next_from_values:  # V(s_{t+1}) read from the next row, even across a reset
        next_values = np.concatenate([rollout.values[1:], rollout.next_values[-1:]])
    alive = 1.0 - term if mask_bootstrap else np.ones_like(term)
    cut = (1.0 - term if cut_at_termination else 1.0) * (1.0 - trunc if cut_at_truncation
                                                          else 1.0)
    deltas = rollout.rewards + rollout.gamma * alive * next_values - rollout.values
    advantages = np.zeros_like(deltas)
    following = np.zeros_like(deltas[0])
    for t in reversed(range(len(deltas))):
        following = deltas[t] + rollout.gamma * rollout.gae_lambda * cut[t] * following
        advantages[t] = following
    return advantages, advantages + rollout.values


def gae_mistakes(rollout: Rollout) -> list[tuple[str, tuple[np.ndarray, np.ndarray]]]:
    """Each classic mistake's (advantages, returns) on ``rollout``."""
    return [
        ("a terminated step must not bootstrap: δ_t = r_t − V(s_t) when term_t, the terminal "
         "state is worth 0", gae(rollout, mask_bootstrap=False)),
        ("the λ-trace must stop where an episode ends: A_{t+1} belongs to the next episode "
         "after a truncation (×(1 − trunc_t))", gae(rollout, cut_at_truncation=False)),
        ("the λ-trace must stop at a termination too (×(1 − term_t))",
         gae(rollout, cut_at_termination=False)),
        ("a truncated step bootstraps from V(s_{t+1}) = next_values[t], the state the episode "
         "really reached, not values[t+1] (the next episode's first state)",
         gae(rollout, next_from_values=True)),
        ("a truncation must not be treated as a termination: the time limit cut the episode, "
         "s_{t+1} is still worth V(s_{t+1})",
         gae(Rollout(**{**rollout.__dict__,
                        "terminated": rollout.terminated | rollout.truncated}))),
    ]


def clip_objective(log_probs, old_log_probs, advantages, clip_eps) -> float:
    ratio = np.exp(log_probs - old_log_probs)
    return float(np.mean(np.minimum(ratio * advantages,
                                    np.clip(ratio, 1 - clip_eps, 1 + clip_eps) * advantages)))


def clip_objective_mistakes(log_probs, old_log_probs, advantages, clip_eps) -> list:
    ratio = np.exp(log_probs - old_log_probs)
    clipped = np.clip(ratio, 1 - clip_eps, 1 + clip_eps)
    normalised = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    return [
        ("the objective takes min(r_t A_t, clip(r_t) A_t): it must not be the clipped term "
         "alone", np.mean(clipped * advantages)),
        ("min, not max, of the two terms", np.mean(np.maximum(ratio * advantages,
                                                              clipped * advantages))),
        ("the advantages are used as given: normalising them is the trainer's job",
         clip_objective(log_probs, old_log_probs, normalised, clip_eps)),
        ("r_t = exp(log_probs − old_log_probs), not the other way round",
         clip_objective(old_log_probs, log_probs, advantages, clip_eps)),
        ("L^CLIP is a mean over the batch, not a sum",
         len(ratio) * clip_objective(log_probs, old_log_probs, advantages, clip_eps)),
        ("the clip is applied to the ratio r_t, not to log_probs − old_log_probs",
         np.mean(np.minimum(ratio * advantages, np.exp(np.clip(
             log_probs - old_log_probs, -clip_eps, clip_eps)) * advantages))),
    ]


def ppo_loss(log_probs, old_log_probs, advantages, values, returns, entropy, clip_eps, c1, c2):
    return (-clip_objective(log_probs, old_log_probs, advantages, clip_eps)
            + c1 * np.mean((values - returns) ** 2) - c2 * np.mean(entropy))


def ppo_loss_mistakes(log_probs, old_log_probs, advantages, values, returns, entropy,
                      clip_eps, c1, c2) -> list:
    surrogate = clip_objective(log_probs, old_log_probs, advantages, clip_eps)
    value_loss = np.mean((values - returns) ** 2)
    entropy_term = np.mean(entropy)
    return [
        ("the loss is −L^CLIP (L^CLIP is maximised)", surrogate + c1 * value_loss
         - c2 * entropy_term),
        ("the entropy bonus is subtracted: −c2·H, so minimising the loss raises the entropy",
         -surrogate + c1 * value_loss + c2 * entropy_term),
        ("the value loss is mean((V − R)²), not half of it",
         -surrogate + 0.5 * c1 * value_loss - c2 * entropy_term),
        ("the value loss is weighted by c1", -surrogate + value_loss - c2 * entropy_term),
    ]


def tanh_gaussian_log_prob(mean, log_std, pre_tanh, correction=True):
    std = np.exp(log_std)
    gaussian = -0.5 * ((pre_tanh - mean) / std) ** 2 - log_std - 0.5 * np.log(2 * np.pi)
    squash = np.log(1.0 - np.tanh(pre_tanh) ** 2) if correction else 0.0
    return (gaussian - squash).sum(-1)


def tanh_gaussian_mistakes(mean, log_std, pre_tanh) -> list:
    exact = tanh_gaussian_log_prob(mean, log_std, pre_tanh)
    squash = np.log(1.0 - np.tanh(pre_tanh) ** 2).sum(-1)
    return [
        ("the change of variables a = tanh(u) subtracts Σ log(1 − tanh(u)²): it is missing",
         tanh_gaussian_log_prob(mean, log_std, pre_tanh, correction=False)),
        ("the correction log(1 − tanh(u)²) is subtracted, not added", exact + 2 * squash),
        ("log_std is log σ: σ = exp(log_std)",
         tanh_gaussian_log_prob(mean, np.log(np.abs(log_std) + 1e-12), pre_tanh)),
        ("the Gaussian's normaliser −½ log(2π) − log σ is part of the density",
         exact + (log_std + 0.5 * np.log(2 * np.pi)).sum(-1)),
    ]
