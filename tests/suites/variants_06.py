"""Alternative implementations of assignment 06's graded functions, for testing the suites.

Each variant is the source of one notebook cell, pasted at the end of a copy of the solution
notebook so that its definition overrides the reference one; the copy is graded on that
function's tests only. A ``correct`` variant differs from the reference in a legitimate way
(loops, float32, torch instead of numpy, the lecture's sum instead of the recursion, CleanRL's
``+ 1e-6`` in the squashing correction, in-place updates) and must keep full marks; a wrong one
makes one classic mistake, written in ``mistake``, and must lose marks.

Which input exposes each wrong variant:

- GAE's mistakes: the hidden rollouts, whose episodes terminate and are truncated mid-batch,
  with ``next_values`` at an episode's end differing from the next row's value;
- the clip's and the losses' mistakes: ratios on both sides of the clip range, advantages of
  both signs and with a non-zero mean, coefficients other than the defaults;
- the twin-Q and terminal-mask mistakes: batches with q1 > q2 and q1 < q2, terminal
  transitions among them;
- the squashed Gaussian's: |u| up to 3, where log(1 − tanh(u)²) ≈ −4.6;
- the trainers': the 0-step run (a hand-made controller) and the milestones (no learning).
"""

from __future__ import annotations

from variant import Variant, cell

_IMPORTS = "import numpy as np\nimport torch\n\n\n"


def _cell(source: str) -> str:
    return cell(source) if source.lstrip().startswith("import") else _IMPORTS + cell(source)


_GAE = """
def compute_gae(rewards, values, next_values, terminated, truncated, gamma, gae_lambda):
    rewards, values = np.asarray(rewards, float), np.asarray(values, float)
    next_values = np.asarray(next_values, float)
    term, trunc = np.asarray(terminated, float), np.asarray(truncated, float)
    deltas = rewards + gamma * MASK * next_values - values
    advantages = np.zeros_like(deltas)
    following = np.zeros_like(deltas[0])
    for t in reversed(range(len(deltas))):
        following = deltas[t] + gamma * gae_lambda * CUT * following
        advantages[t] = following
    return advantages, advantages + values
"""


def _gae(mask: str = "(1 - term)", cut: str = "(1 - term[t]) * (1 - trunc[t])") -> str:
    return _cell(_GAE.replace("MASK", mask).replace("CUT", cut))


def _wrong(name: str, function: str, mistake: str, source: str) -> Variant:
    return Variant(name, function, False, _cell(source) if "\n" in source else source, mistake)


def _right(name: str, function: str, source: str) -> Variant:
    return Variant(name, function, True, _cell(source))


VARIANTS = [
    # ---------------------------------------------------------------------------- compute_gae
    Variant("gae_bootstraps_through_termination", "compute_gae", False, _gae(mask="1.0"),
            "δ_t bootstraps from V(s_{t+1}) even when s_{t+1} is terminal"),
    Variant("gae_trace_crosses_truncation", "compute_gae", False,
            _gae(cut="(1 - term[t])"), "the λ-trace runs on across a truncation"),
    Variant("gae_trace_crosses_termination", "compute_gae", False,
            _gae(cut="(1 - trunc[t])"), "the λ-trace runs on across a termination"),
    Variant("gae_truncation_as_termination", "compute_gae", False,
            _gae(mask="(1 - np.maximum(term, trunc))"),
            "a truncated step does not bootstrap, as if it were terminal"),
    _wrong("gae_next_row_value", "compute_gae",
           "V(s_{t+1}) read from values[t + 1], even where the episode ended", """
        def compute_gae(rewards, values, next_values, terminated, truncated, gamma,
                        gae_lambda):
            values = np.asarray(values, float)
            shifted = np.concatenate([values[1:], np.asarray(next_values, float)[-1:]])
            term, trunc = np.asarray(terminated, float), np.asarray(truncated, float)
            deltas = np.asarray(rewards, float) + gamma * (1 - term) * shifted - values
            advantages = np.zeros_like(deltas)
            following = np.zeros_like(deltas[0])
            for t in reversed(range(len(deltas))):
                following = deltas[t] + gamma * gae_lambda * (1 - term[t]) * (1 - trunc[t]) \\
                    * following
                advantages[t] = following
            return advantages, advantages + values
        """),
    _right("gae_lecture_sum_float32_loops", "compute_gae", """
        def compute_gae(rewards, values, next_values, terminated, truncated, gamma,
                        gae_lambda):
            # the lecture's sum A_t = Σ_l (γλ)^l δ_{t+l}, environment by environment, float32
            r = np.asarray(rewards, np.float32)
            v = np.asarray(values, np.float32)
            nv = np.asarray(next_values, np.float32)
            term, trunc = np.asarray(terminated, bool), np.asarray(truncated, bool)
            flat = r.ndim == 1
            if flat:
                r, v, nv, term, trunc = (x[:, None] for x in (r, v, nv, term, trunc))
            T, N = r.shape
            advantages = np.zeros((T, N), np.float32)
            for n in range(N):
                for t in range(T):
                    total, weight = 0.0, 1.0
                    for k in range(t, T):
                        delta = r[k, n] + (0.0 if term[k, n] else gamma * nv[k, n]) - v[k, n]
                        total += weight * delta
                        if term[k, n] or trunc[k, n]:
                            break
                        weight *= gamma * gae_lambda
                    advantages[t, n] = total
            returns = advantages + v
            if flat:
                return list(advantages[:, 0]), list(returns[:, 0])
            return advantages, returns
        """),
    _right("gae_torch_tensors", "compute_gae", """
        def compute_gae(rewards, values, next_values, terminated, truncated, gamma,
                        gae_lambda):
            r, v, nv = (torch.as_tensor(x, dtype=torch.float64) for x in
                        (rewards, values, next_values))
            done = torch.as_tensor(terminated).bool()
            stop = done | torch.as_tensor(truncated).bool()
            deltas = r + gamma * torch.where(done, 0.0, nv) - v
            advantages = torch.zeros_like(deltas)
            last = torch.zeros_like(deltas[0])
            for t in range(len(deltas) - 1, -1, -1):
                last = deltas[t] + gamma * gae_lambda * torch.where(stop[t], 0.0, last)
                advantages[t] = last
            return advantages, advantages + v
        """),
    # --------------------------------------------------------------------- ppo_clip_objective
    _wrong("clip_without_min", "ppo_clip_objective", "the clipped term alone, no min", """
        def ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps):
            ratio = torch.exp(log_probs - old_log_probs)
            return (torch.clamp(ratio, 1 - clip_eps, 1 + clip_eps) * advantages).mean()
        """),
    _wrong("clip_max", "ppo_clip_objective", "max instead of min of the two terms", """
        def ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps):
            ratio = torch.exp(log_probs - old_log_probs)
            clipped = torch.clamp(ratio, 1 - clip_eps, 1 + clip_eps)
            return torch.max(ratio * advantages, clipped * advantages).mean()
        """),
    _wrong("clip_normalises_advantages", "ppo_clip_objective",
           "normalises the advantages inside the objective", """
        def ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps):
            advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
            ratio = torch.exp(log_probs - old_log_probs)
            clipped = torch.clamp(ratio, 1 - clip_eps, 1 + clip_eps)
            return torch.min(ratio * advantages, clipped * advantages).mean()
        """),
    _wrong("clip_on_log_ratio", "ppo_clip_objective", "clips the log-ratio, not the ratio", """
        def ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps):
            log_ratio = log_probs - old_log_probs
            clipped = torch.exp(torch.clamp(log_ratio, -clip_eps, clip_eps))
            return torch.min(torch.exp(log_ratio) * advantages, clipped * advantages).mean()
        """),
    _right("clip_float32_where", "ppo_clip_objective", """
        def ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps):
            ratio = (log_probs.float() - old_log_probs.float()).exp()
            a = advantages.float()
            low, high = 1 - clip_eps, 1 + clip_eps
            pessimistic = torch.where(a >= 0, torch.minimum(ratio, torch.tensor(high)) * a,
                                      torch.maximum(ratio, torch.tensor(low)) * a)
            return pessimistic.sum() / len(a)
        """),
    # ------------------------------------------------------------------------------- ppo_loss
    _wrong("loss_plus_surrogate", "ppo_loss", "adds L^CLIP instead of subtracting it", """
        def ppo_loss(log_probs, old_log_probs, advantages, values, returns, entropy,
                     clip_eps=0.2, c1=0.5, c2=0.01):
            surrogate = ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps)
            return surrogate + c1 * ((values - returns) ** 2).mean() - c2 * entropy.mean()
        """),
    _wrong("loss_entropy_sign", "ppo_loss", "adds the entropy instead of subtracting it", """
        def ppo_loss(log_probs, old_log_probs, advantages, values, returns, entropy,
                     clip_eps=0.2, c1=0.5, c2=0.01):
            surrogate = ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps)
            return -surrogate + c1 * ((values - returns) ** 2).mean() + c2 * entropy.mean()
        """),
    _wrong("loss_default_c2_zero", "ppo_loss", "the default c2 is 0 instead of the lecture's "
           "0.01", """
        def ppo_loss(log_probs, old_log_probs, advantages, values, returns, entropy,
                     clip_eps=0.2, c1=0.5, c2=0.0):
            surrogate = ppo_clip_objective(log_probs, old_log_probs, advantages, clip_eps)
            return -surrogate + c1 * ((values - returns) ** 2).mean() - c2 * entropy.mean()
        """),
    _right("loss_inline_float32", "ppo_loss", """
        def ppo_loss(log_probs, old_log_probs, advantages, values, returns, entropy,
                     clip_eps=0.2, c1=0.5, c2=0.01):
            ratio = torch.exp(log_probs.float() - old_log_probs.float())
            a = advantages.float()
            clip = torch.min(ratio * a, ratio.clamp(1 - clip_eps, 1 + clip_eps) * a).mean()
            value_loss = torch.nn.functional.mse_loss(values.float(), returns.float())
            return -clip + c1 * value_loss - c2 * entropy.float().mean()
        """),
    # ---------------------------------------------------------------------- the SAC functions
    _wrong("value_target_max", "sac_value_target", "max instead of min of the twin Qs", """
        def sac_value_target(q1, q2, log_probs, alpha):
            return torch.max(q1, q2) - alpha * log_probs
        """),
    _wrong("value_target_entropy_sign", "sac_value_target", "+ α log π", """
        def sac_value_target(q1, q2, log_probs, alpha):
            return torch.min(q1, q2) + alpha * log_probs
        """),
    _right("value_target_numpy", "sac_value_target", """
        def sac_value_target(q1, q2, log_probs, alpha):
            return np.minimum(np.asarray(q1), np.asarray(q2)) - alpha * np.asarray(log_probs)
        """),
    _wrong("q_target_no_terminal_mask", "sac_q_target", "no terminal mask", """
        def sac_q_target(rewards, terminated, next_values, gamma):
            return rewards + gamma * next_values
        """),
    _wrong("q_target_masks_reward", "sac_q_target", "masks the reward too", """
        def sac_q_target(rewards, terminated, next_values, gamma):
            return (1 - terminated) * (rewards + gamma * next_values)
        """),
    _right("q_target_where", "sac_q_target", """
        def sac_q_target(rewards, terminated, next_values, gamma):
            return torch.where(terminated.bool(), rewards, rewards + gamma * next_values)
        """),
    _wrong("policy_loss_max", "sac_policy_loss", "max instead of min of the twin Qs", """
        def sac_policy_loss(log_probs, q1, q2, alpha):
            return (alpha * log_probs - torch.max(q1, q2)).mean()
        """),
    _wrong("policy_loss_no_alpha", "sac_policy_loss", "log π not weighted by α", """
        def sac_policy_loss(log_probs, q1, q2, alpha):
            return (log_probs - torch.min(q1, q2)).mean()
        """),
    _right("policy_loss_float32_minimum", "sac_policy_loss", """
        def sac_policy_loss(log_probs, q1, q2, alpha):
            return torch.mean(alpha * log_probs.float() - torch.minimum(q1.float(), q2.float()))
        """),
    _wrong("squash_no_tanh_correction", "tanh_gaussian_log_prob", "no tanh correction", """
        def tanh_gaussian_log_prob(mean, log_std, pre_tanh):
            normal = torch.distributions.Normal(mean, log_std.exp())
            return normal.log_prob(pre_tanh).sum(-1)
        """),
    _wrong("squash_correction_added", "tanh_gaussian_log_prob",
           "adds log(1 − tanh²) instead of subtracting it", """
        def tanh_gaussian_log_prob(mean, log_std, pre_tanh):
            normal = torch.distributions.Normal(mean, log_std.exp())
            return (normal.log_prob(pre_tanh) + torch.log(1 - torch.tanh(pre_tanh) ** 2)).sum(-1)
        """),
    _wrong("squash_not_summed", "tanh_gaussian_log_prob", "returns (B, d), not summed", """
        def tanh_gaussian_log_prob(mean, log_std, pre_tanh):
            normal = torch.distributions.Normal(mean, log_std.exp())
            return normal.log_prob(pre_tanh) - torch.log(1 - torch.tanh(pre_tanh) ** 2)
        """),
    _wrong("squash_std_as_log_std", "tanh_gaussian_log_prob", "uses log_std as σ", """
        def tanh_gaussian_log_prob(mean, log_std, pre_tanh):
            normal = torch.distributions.Normal(mean, log_std.abs() + 1e-12)
            return (normal.log_prob(pre_tanh) - torch.log(1 - torch.tanh(pre_tanh) ** 2)).sum(-1)
        """),
    _right("squash_cleanrl_epsilon_float32", "tanh_gaussian_log_prob", """
        def tanh_gaussian_log_prob(mean, log_std, pre_tanh):
            # CleanRL's form: the Normal's log-density, less log(1 − tanh(u)² + 1e-6), float32
            normal = torch.distributions.Normal(mean.float(), log_std.float().exp())
            u = pre_tanh.float()
            log_prob = normal.log_prob(u) - torch.log(1 - torch.tanh(u).pow(2) + 1e-6)
            return log_prob.sum(1)
        """),
    _wrong("polyak_swapped", "polyak_update", "τ weighs the target", """
        def polyak_update(target, source, tau):
            return tau * target + (1 - tau) * source
        """),
    _right("polyak_in_place", "polyak_update", """
        def polyak_update(target, source, tau):
            target *= 1 - tau
            target += tau * source
            return target
        """),
    # ------------------------------------------------------------------------------ trainers
    _wrong("ppo_hand_coded_controller", "train_ppo",
           "returns a hand-made controller whatever the budget", """
        def train_ppo(env, total_timesteps, seed):
            low, high = env.action_space.low, env.action_space.high
            if env.observation_space.shape == (4,):  # InvertedPendulum: a PD controller
                return lambda obs: np.clip([10 * obs[1] + 2 * obs[3] + 0.5 * obs[0]
                                            + 0.5 * obs[2]], low, high)
            return lambda obs: np.zeros(env.action_space.shape)
        """),
    _wrong("sac_never_learns", "train_sac",
           "returns the untrained policy network (no gradient steps)", """
        def train_sac(env, total_timesteps, seed):
            torch.manual_seed(seed)
            net = torch.nn.Sequential(torch.nn.Linear(env.observation_space.shape[0], 64),
                                      torch.nn.ReLU(),
                                      torch.nn.Linear(64, env.action_space.shape[0]))
            scale = float(env.action_space.high[0])
            obs, _ = env.reset(seed=seed)
            for _ in range(total_timesteps):  # it steps, but never updates
                obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
                if terminated or truncated:
                    obs, _ = env.reset()

            def act(obs):
                with torch.no_grad():
                    x = torch.as_tensor(np.asarray(obs), dtype=torch.float32)
                    return (scale * torch.tanh(net(x))).numpy().astype(float)

            return act
        """),
]
