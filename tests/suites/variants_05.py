"""Alternative implementations of assignment 05's graded functions, for testing the suites.

Each variant is the source of one notebook cell, pasted after the solution's cells so that its
definition overrides the reference one (see variants_03.py). Cells may use what the notebook
defines (np, torch, nn, discounted_returns, td_target).

Which input exposes each wrong variant:

- td_target and dqn_loss: the public small batch and the hidden random batches, 30% of whose
  transitions are terminated; the target-is-a-constant test passes a next_q_values that
  requires grad;
- reinforce_loss: the worked three-step episode and random episodes with γ < 1;
- the trainers that do not learn or do not play: the grader's own evaluation episodes, and
  the near-zero budgets for hand-coded controllers;
- train_lqr_reinforce: the final θ against the best gain, and the pace of the first tenth.
"""

from __future__ import annotations

from variant import Variant, cell, edit

_TD_TARGET = cell(
    """
    def td_target(rewards, next_q_values, terminated, gamma):
        return rewards + gamma * (1 - terminated) * next_q_values.max(dim=1).values
    """
)
_DQN_LOSS = cell(
    """
    def dqn_loss(q_values, actions, rewards, next_q_values, terminated, gamma):
        with torch.no_grad():
            y = rewards + gamma * (1 - terminated) * next_q_values.max(dim=1).values
        taken = q_values[torch.arange(len(actions)), torch.as_tensor(actions)]
        return ((taken - y) ** 2).mean()
    """
)
_REINFORCE_LOSS = cell(
    """
    def reinforce_loss(log_probs, rewards, gamma):
        G = torch.as_tensor(discounted_returns(rewards.numpy(), gamma))
        discounts = gamma ** torch.arange(len(G), dtype=torch.float64)
        return -(discounts * G * log_probs).sum()
    """
)
_LQR = cell(
    """
    def train_lqr_reinforce(env, n_episodes, sigma, lr, seed):
        rng = np.random.default_rng(seed)
        theta, thetas = 0.0, []
        for _ in range(n_episodes):
            x, _ = env.reset()
            xs, us, rs, done = [], [], [], False
            while not done:
                u = theta * x[0] + sigma * rng.standard_normal()
                xs.append(x[0]); us.append(u)
                x, r, terminated, truncated, _ = env.step(np.array([u]))
                rs.append(r)
                done = terminated or truncated
            xs, us = np.array(xs), np.array(us)
            G = np.cumsum(rs[::-1])[::-1]
            theta += lr * np.sum((us - theta * xs) * xs / sigma**2 * G)
            thetas.append(theta)
        return thetas
    """
)



VARIANTS = [
    # -- td_target ------------------------------------------------------------------------
    Variant("td_target_numpy_loop", "td_target", True, cell(
        """
        def td_target(rewards, next_q_values, terminated, gamma):
            r, q, t = (np.asarray(v, dtype=float) for v in (rewards, next_q_values, terminated))
            return [r[i] + (0.0 if t[i] else gamma * max(q[i])) for i in range(len(r))]
        """)),
    Variant("td_target_float32", "td_target", True,
            edit(_TD_TARGET, "return rewards",
                  "rewards, next_q_values = rewards.float(), next_q_values.float()\n"
                  "    terminated = terminated.float()\n    return rewards")),
    Variant("td_target_bootstraps_terminal", "td_target", False,
            edit(_TD_TARGET, "(1 - terminated) * ", ""), "bootstraps from terminal states"),
    Variant("td_target_mean", "td_target", False,
            edit(_TD_TARGET, "next_q_values.max(dim=1).values", "next_q_values.mean(dim=1)"),
            "the mean over actions instead of the max"),
    Variant("td_target_no_gamma", "td_target", False, edit(_TD_TARGET, "gamma * ", ""),
            "forgets γ"),
    # -- dqn_loss -------------------------------------------------------------------------
    Variant("dqn_loss_gather", "dqn_loss", True,
            edit(_DQN_LOSS, "taken = q_values[torch.arange(len(actions)), "
                  "torch.as_tensor(actions)]",
                  "taken = q_values.gather(1, torch.as_tensor(actions).view(-1, 1)).view(-1)")),
    Variant("dqn_loss_detach_and_float32", "dqn_loss", True, cell(
        """
        def dqn_loss(q_values, actions, rewards, next_q_values, terminated, gamma):
            y = td_target(rewards, next_q_values, terminated, gamma).detach().float()
            taken = q_values.float()[torch.arange(len(actions)), torch.as_tensor(actions)]
            return torch.nn.functional.mse_loss(taken, y)
        """)),
    Variant("dqn_loss_through_target", "dqn_loss", False,
            edit(_DQN_LOSS, "    with torch.no_grad():\n        y =", "    y ="),
            "differentiates through the target"),
    Variant("dqn_loss_taken_action", "dqn_loss", False,
            edit(_DQN_LOSS, "next_q_values.max(dim=1).values",
                  "next_q_values[torch.arange(len(actions)), torch.as_tensor(actions)]"),
            "the target uses the taken action instead of the max"),
    Variant("dqn_loss_sum", "dqn_loss", False, edit(_DQN_LOSS, ".mean()", ".sum()"),
            "sums over the batch instead of averaging"),
    Variant("dqn_loss_bootstraps_terminal", "dqn_loss", False,
            edit(_DQN_LOSS, "(1 - terminated) * ", ""), "bootstraps from terminal states"),
    # -- discounted_returns ---------------------------------------------------------------
    Variant("discounted_returns_matrix", "discounted_returns", True, cell(
        """
        def discounted_returns(rewards, gamma):
            r = np.asarray(rewards, dtype=float)
            k = np.arange(len(r))
            powers = np.triu(float(gamma) ** (k[None, :] - k[:, None]))
            return list(powers @ r)
        """)),
    Variant("discounted_returns_undiscounted", "discounted_returns", False, cell(
        """
        def discounted_returns(rewards, gamma):
            return np.cumsum(np.asarray(rewards, dtype=float)[::-1])[::-1]
        """), "forgets γ"),
    # -- reinforce_loss -------------------------------------------------------------------
    Variant("reinforce_loss_float32_loop", "reinforce_loss", True, cell(
        """
        def reinforce_loss(log_probs, rewards, gamma):
            loss, g = 0.0, 0.0
            returns = []
            for r in reversed(rewards.tolist()):
                g = r + gamma * g
                returns.append(g)
            returns.reverse()
            for t, (lp, G) in enumerate(zip(log_probs.float(), returns)):
                loss = loss - gamma**t * G * lp
            return loss
        """)),
    Variant("reinforce_loss_sign", "reinforce_loss", False,
            edit(_REINFORCE_LOSS, "return -(", "return ("), "the wrong sign"),
    Variant("reinforce_loss_no_discount_factor", "reinforce_loss", False,
            edit(_REINFORCE_LOSS, "return -(discounts * G", "return -(G"),
            "the γ^t factor is missing"),
    Variant("reinforce_loss_rewards", "reinforce_loss", False,
            edit(_REINFORCE_LOSS, "G = torch.as_tensor(discounted_returns(rewards.numpy(), "
                  "gamma))", "G = rewards"), "rewards in place of the returns"),
    Variant("reinforce_loss_normalised", "reinforce_loss", False,
            edit(_REINFORCE_LOSS, "discounts = ", "G = (G - G.mean()) / (G.std() + 1e-8)\n"
                  "    discounts = "), "normalises the returns, which the loss must not do"),
    # -- the trainers ---------------------------------------------------------------------
    Variant("train_reinforce_never_learns", "train_reinforce", False, cell(
        """
        def train_reinforce(env, n_episodes, gamma, lr, seed):
            torch.manual_seed(seed)
            policy = nn.Sequential(nn.Linear(4, 32), nn.Tanh(), nn.Linear(32, 2))
            returns = []
            for _ in range(n_episodes):
                obs, _ = env.reset()
                done, total = False, 0.0
                while not done:
                    with torch.no_grad():
                        a = int(policy(torch.as_tensor(obs)).argmax())
                    obs, r, terminated, truncated, _ = env.step(a)
                    total += r
                    done = terminated or truncated
                returns.append(total)
                if len(returns) >= 20:
                    break
            act = lambda obs: int(policy(torch.as_tensor(obs)).argmax())
            return act, returns
        """), "never updates the policy"),
    Variant("train_reinforce_hand_coded", "train_reinforce", False, cell(
        """
        def train_reinforce(env, n_episodes, gamma, lr, seed):
            return (lambda obs: int(obs[2] + 0.5 * obs[3] > 0)), [10.0]
        """), "a hand-coded controller, not a learner"),
    Variant("train_dqn_hand_coded", "train_dqn", False, cell(
        """
        def train_dqn(env, total_timesteps, seed):
            return (lambda obs: int(obs[2] + 0.5 * obs[3] > 0)), [10.0]
        """), "a hand-coded controller, not a learner"),
    # -- train_lqr_reinforce --------------------------------------------------------------
    Variant("train_lqr_reinforce_noise_first", "train_lqr_reinforce", True, cell(
        """
        def train_lqr_reinforce(env, n_episodes, sigma, lr, seed):
            rng = np.random.default_rng(seed + 1)
            theta, thetas = 0.0, []
            for _ in range(n_episodes):
                noise = rng.normal(0.0, sigma, size=env.unwrapped.horizon)
                x, _ = env.reset()
                grads, rewards, done, t = [], [], False, 0
                while not done:
                    u = theta * float(x[0]) + noise[t]
                    grads.append(noise[t] * float(x[0]) / sigma**2)
                    x, r, terminated, truncated, _ = env.step([u])
                    rewards.append(r)
                    done, t = terminated or truncated, t + 1
                G = discounted_returns(rewards, 1.0)
                theta = theta + lr * float(np.dot(grads, G))
                thetas.append(np.float32(theta))
            return np.array(thetas)
        """)),
    Variant("train_lqr_reinforce_descent", "train_lqr_reinforce", False,
            edit(_LQR, "theta += lr", "theta -= lr"), "descends the return"),
    Variant("train_lqr_reinforce_no_exploration", "train_lqr_reinforce", False,
            edit(_LQR, "u = theta * x[0] + sigma * rng.standard_normal()", "u = theta * x[0]"),
            "acts with the mean, so the score is always 0"),
    Variant("train_lqr_reinforce_immediate_reward", "train_lqr_reinforce", False,
            edit(_LQR, "G = np.cumsum(rs[::-1])[::-1]", "G = np.array(rs)"),
            "r_t in place of the return G_t"),
    Variant("train_lqr_reinforce_no_sigma_squared", "train_lqr_reinforce", False,
            edit(_LQR, "xs / sigma**2 * G", "xs * G"), "the score is missing 1/σ²"),
]
