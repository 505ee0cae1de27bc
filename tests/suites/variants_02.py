"""Alternative implementations of assignment 02's graded functions, for testing the suites.

Each variant is the source of one notebook cell. A test pastes it into a copy of the solution
notebook as an extra cell at the end, so its definition overrides the reference one, grades the
copy and checks the outcome:

- a ``correct`` variant differs from the reference only in a legitimate way (loops instead of
  vectorised code, lists instead of arrays, another order of random draws, batch instead of
  incremental averages, other tie-breaking) and must keep full marks on its function;
- a wrong variant makes one classic student mistake, written in ``mistake``, and must lose
  marks on its function.

Every cell is self-contained: it imports numpy and defines exactly one function, the graded
one, with the contract's signature (helpers are nested inside it), so it does not depend on the
other graded functions of the notebook.

Which input exposes each wrong variant:

- the exact functions (``discounted_returns``, ``mc_policy_evaluation``, ``off_policy_mc``)
  are compared on the cleaning robot's trials and on random episodes with revisited pairs and
  single-step episodes; first-visit averaging and the update order need the revisits;
- ``epsilon_greedy`` mistakes show in the action frequencies (ε = 0.5 with four actions, and
  ε = 1, where the greedy action must keep probability 1/A);
- ``mc_control`` mistakes show against the Q of the ε-greedy policy on UnknownMDP models: never
  exploring leaves the better action at Q = 0; ignoring γ inflates every value;
- ``run_bandit`` mistakes show in the residuals' variance and in the fraction of optimal
  actions.
"""

from __future__ import annotations

from variant import Variant, cell

# --------------------------------------------------------------------------------------------
# mc_control (first, because benchmarks/false_fail_02.py measures its correct variant)
# --------------------------------------------------------------------------------------------

MC_CONTROL_FIRST_VISIT_CHOICE = Variant(
    name="mc_control_first_visit_batch_choice",
    function="mc_control",
    correct=True,
    source=cell(
        """
        import numpy as np


        def mc_control(env, n_episodes, gamma, epsilon, rng, alpha=None):
            n_states, n_actions = env.observation_space.n, env.action_space.n
            total = np.zeros((n_states, n_actions))
            count = np.zeros((n_states, n_actions))
            Q = np.zeros((n_states, n_actions))

            def act(q):
                # the ε-greedy probabilities, ties split evenly, one draw with rng.choice
                best = np.flatnonzero(q == q.max())
                probs = np.full(n_actions, epsilon / n_actions)
                probs[best] += (1.0 - epsilon) / len(best)
                return int(rng.choice(n_actions, p=probs))

            for _ in range(n_episodes):
                x, _ = env.reset()
                trial = []
                done = False
                while not done:
                    u = act(Q[x])
                    x_next, r, terminated, truncated, _ = env.step(u)
                    trial.append((x, u, r))
                    done = terminated or truncated
                    x = x_next
                first = {}
                for k, (x, u, _) in enumerate(trial):
                    first.setdefault((x, u), k)
                G = 0.0
                for k in range(len(trial) - 1, -1, -1):   # backwards: G_k = r + γ G_{k+1}
                    x, u, r = trial[k]
                    G = r + gamma * G
                    if alpha is None:
                        if first[(x, u)] == k:            # first visit only
                            total[x, u] += G
                            count[x, u] += 1
                    else:
                        Q[x, u] += alpha * (G - Q[x, u])
                if alpha is None:
                    Q = np.divide(total, count, out=np.zeros_like(total), where=count > 0)
            return Q
        """
    ),
)


# --------------------------------------------------------------------------------------------
# run_bandit (the correct variant is also measured by benchmarks/false_fail_02.py)
# --------------------------------------------------------------------------------------------

RUN_BANDIT_CHOICE = Variant(
    name="run_bandit_lists_choice_batch_means",
    function="run_bandit",
    correct=True,
    source=cell(
        """
        import numpy as np


        def run_bandit(true_means, n_steps, epsilon, rng):
            n_arms = len(true_means)
            history = [[] for _ in range(n_arms)]   # every reward of every arm
            rewards, actions = [], []
            for _ in range(n_steps):
                Q = np.array([np.mean(h) if h else 0.0 for h in history])
                best = np.flatnonzero(Q == Q.max())
                probs = np.full(n_arms, epsilon / n_arms)
                probs[best] += (1.0 - epsilon) / len(best)   # ties split evenly
                u = int(rng.choice(n_arms, p=probs))
                r = float(true_means[u] + rng.standard_normal())
                history[u].append(r)
                rewards.append(r)
                actions.append(u)
            return rewards, actions
        """
    ),
)


MC_CONTROL_OTHER_DRAW_ORDER = Variant(
    name="mc_control_other_draw_order_lists",
    function="mc_control",
    correct=True,
    source=cell(
        """
        import numpy as np


        def mc_control(env, n_episodes, gamma, epsilon, rng, alpha=None):
            n_states, n_actions = env.observation_space.n, env.action_space.n
            Q = [[0.0] * n_actions for _ in range(n_states)]
            total = [[0.0] * n_actions for _ in range(n_states)]
            count = [[0] * n_actions for _ in range(n_states)]
            for _ in range(n_episodes):
                x, _ = env.reset()
                trial = []
                while True:
                    random_action = int(rng.integers(n_actions))   # drawn first, every step
                    if rng.random() < epsilon:
                        u = random_action
                    else:
                        row = Q[x]
                        u = row.index(max(row))
                    x_next, r, terminated, truncated, _ = env.step(u)
                    trial.append((x, u, r))
                    if terminated or truncated:
                        break
                    x = x_next
                returns = [0.0] * len(trial)
                G = 0.0
                for k in range(len(trial) - 1, -1, -1):
                    G = trial[k][2] + gamma * G
                    returns[k] = G
                for (x, u, _), G in zip(trial, returns):
                    if alpha is None:
                        total[x][u] += G
                        count[x][u] += 1
                        Q[x][u] = total[x][u] / count[x][u]   # batch average A / C
                    else:
                        Q[x][u] += alpha * (G - Q[x][u])
            return Q
        """
    ),
)

RUN_BANDIT_OTHER_DRAW_ORDER = Variant(
    name="run_bandit_other_draw_order_lists",
    function="run_bandit",
    correct=True,
    source=cell(
        """
        import numpy as np


        def run_bandit(true_means, n_steps, epsilon, rng):
            n_arms = len(true_means)
            total = [0.0] * n_arms
            pulls = [0] * n_arms
            Q = [0.0] * n_arms
            noise = rng.standard_normal(n_steps)       # all the reward noise, drawn up front
            explore = rng.random(n_steps) < epsilon
            random_arms = rng.integers(n_arms, size=n_steps)
            rewards, actions = [], []
            for t in range(n_steps):
                u = int(random_arms[t]) if explore[t] else Q.index(max(Q))
                r = float(true_means[u]) + float(noise[t])
                total[u] += r
                pulls[u] += 1
                Q[u] = total[u] / pulls[u]
                rewards.append(r)
                actions.append(u)
            return rewards, actions
        """
    ),
)


def _wrong(name: str, function: str, mistake: str, source: str) -> Variant:
    return Variant(name=name, function=function, correct=False, mistake=mistake,
                   source=cell(source))


def _right(name: str, function: str, source: str) -> Variant:
    return Variant(name=name, function=function, correct=True, source=cell(source))


_OTHERS = (
    # ---------------------------------------------------------------- discounted_returns
    _right("discounted_returns_vectorised_list", "discounted_returns", """
        import numpy as np


        def discounted_returns(rewards, gamma):
            r = np.asarray(rewards, dtype=np.float32)
            K = len(r)
            powers = np.triu(np.float32(gamma) ** np.subtract.outer(
                np.arange(K), np.arange(K)).T.astype(np.float32))   # γ^(j−k) for j ≥ k
            return list(powers @ r)
        """),
    _wrong("discounted_returns_no_discount", "discounted_returns",
           "sums the rewards that follow without discounting", """
        import numpy as np


        def discounted_returns(rewards, gamma):
            return np.cumsum(np.asarray(rewards, dtype=float)[::-1])[::-1]
        """),
    _wrong("discounted_returns_off_by_one", "discounted_returns",
           "G_k starts one reward late, at r_(k+2)", """
        import numpy as np


        def discounted_returns(rewards, gamma):
            rewards = np.asarray(rewards, dtype=float)
            G = np.zeros(len(rewards))
            running = 0.0
            for k in range(len(rewards) - 1, -1, -1):
                G[k] = running
                running = rewards[k] + gamma * running
            return G
        """),
    # ---------------------------------------------------------------- epsilon_greedy
    _right("epsilon_greedy_choice_with_probabilities", "epsilon_greedy", """
        import numpy as np


        def epsilon_greedy(q_values, epsilon, rng):
            q = np.asarray(q_values, dtype=float)
            best = np.flatnonzero(q == q.max())
            probs = np.full(len(q), epsilon / len(q))
            probs[best] += (1.0 - epsilon) / len(best)
            return int(rng.choice(len(q), p=probs))
        """),
    _right("epsilon_greedy_integers_first", "epsilon_greedy", """
        import numpy as np


        def epsilon_greedy(q_values, epsilon, rng):
            candidate = rng.integers(len(q_values))     # drawn before the coin
            explore = rng.uniform() < epsilon
            return int(candidate) if explore else int(np.argmax(q_values))
        """),
    _wrong("epsilon_greedy_excludes_greedy", "epsilon_greedy",
           "the random action is drawn from the non-greedy actions only", """
        import numpy as np


        def epsilon_greedy(q_values, epsilon, rng):
            greedy = int(np.argmax(q_values))
            if rng.random() < epsilon:
                others = [u for u in range(len(q_values)) if u != greedy]
                return int(rng.choice(others))
            return greedy
        """),
    _wrong("epsilon_greedy_epsilon_is_greedy_probability", "epsilon_greedy",
           "uses ε as the probability of the greedy choice", """
        import numpy as np


        def epsilon_greedy(q_values, epsilon, rng):
            if rng.random() < epsilon:
                return int(np.argmax(q_values))
            return int(rng.integers(len(q_values)))
        """),
    # ---------------------------------------------------------------- mc_policy_evaluation
    _right("mc_policy_evaluation_incremental_lists", "mc_policy_evaluation", """
        import numpy as np


        def mc_policy_evaluation(episodes, n_states, n_actions, gamma):
            Q = [[0.0] * n_actions for _ in range(n_states)]
            n = [[0] * n_actions for _ in range(n_states)]
            for states, actions, rewards in episodes:
                G = 0.0
                for k in range(len(actions) - 1, -1, -1):   # backwards, incremental means
                    G = float(rewards[k]) + gamma * G
                    x, u = int(states[k]), int(actions[k])
                    n[x][u] += 1
                    Q[x][u] += (G - Q[x][u]) / n[x][u]
            return Q
        """),
    _wrong("mc_policy_evaluation_first_visit", "mc_policy_evaluation",
           "first-visit instead of every-visit averages", """
        import numpy as np


        def mc_policy_evaluation(episodes, n_states, n_actions, gamma):
            total = np.zeros((n_states, n_actions))
            count = np.zeros((n_states, n_actions))
            for states, actions, rewards in episodes:
                G = np.zeros(len(rewards))
                running = 0.0
                for k in range(len(rewards) - 1, -1, -1):
                    running = rewards[k] + gamma * running
                    G[k] = running
                seen = set()
                for k in range(len(actions)):
                    pair = (int(states[k]), int(actions[k]))
                    if pair not in seen:
                        seen.add(pair)
                        total[pair] += G[k]
                        count[pair] += 1
            return np.divide(total, count, out=np.zeros_like(total), where=count > 0)
        """),
    # ---------------------------------------------------------------- mc_control
    _wrong("mc_control_never_explores", "mc_control",
           "always acts greedily: ε is ignored, so untried actions stay at Q = 0", """
        import numpy as np


        def mc_control(env, n_episodes, gamma, epsilon, rng, alpha=None):
            Q = np.zeros((env.observation_space.n, env.action_space.n))
            count = np.zeros_like(Q)
            for _ in range(n_episodes):
                x, _ = env.reset()
                trial = []
                while True:
                    u = int(np.argmax(Q[x]))
                    x_next, r, terminated, truncated, _ = env.step(u)
                    trial.append((x, u, r))
                    if terminated or truncated:
                        break
                    x = x_next
                G = 0.0
                for x, u, r in reversed(trial):
                    G = r + gamma * G
                    count[x, u] += 1
                    step = 1.0 / count[x, u] if alpha is None else alpha
                    Q[x, u] += step * (G - Q[x, u])
            return Q
        """),
    _wrong("mc_control_ignores_gamma", "mc_control",
           "the returns are undiscounted sums of rewards", """
        import numpy as np


        def mc_control(env, n_episodes, gamma, epsilon, rng, alpha=None):
            Q = np.zeros((env.observation_space.n, env.action_space.n))
            count = np.zeros_like(Q)
            for _ in range(n_episodes):
                x, _ = env.reset()
                trial = []
                while True:
                    if rng.random() < epsilon:
                        u = int(rng.integers(Q.shape[1]))
                    else:
                        u = int(np.argmax(Q[x]))
                    x_next, r, terminated, truncated, _ = env.step(u)
                    trial.append((x, u, r))
                    if terminated or truncated:
                        break
                    x = x_next
                G = 0.0
                for x, u, r in reversed(trial):
                    G = r + G
                    count[x, u] += 1
                    step = 1.0 / count[x, u] if alpha is None else alpha
                    Q[x, u] += step * (G - Q[x, u])
            return Q
        """),
    # ---------------------------------------------------------------- off_policy_mc
    _right("off_policy_mc_backward_ratio_products", "off_policy_mc", """
        import numpy as np


        def off_policy_mc(episodes, target_probs, behavior_probs, gamma, alpha, n_states,
                          n_actions):
            Q = np.zeros((n_states, n_actions))
            for states, actions, rewards in episodes:
                T = len(actions)
                G, rho = [0.0] * T, [1.0] * T
                g, w = 0.0, 1.0
                for t in range(T - 1, -1, -1):            # ρ_t and G_t, accumulated backwards
                    g = rewards[t] + gamma * g
                    G[t], rho[t] = g, w
                    s, a = states[t], actions[t]
                    w *= target_probs[s][a] / behavior_probs[s][a]
                for t in range(T):                         # then the updates, t = 0 … T−1
                    s, a = states[t], actions[t]
                    Q[s, a] += alpha * (rho[t] * G[t] - Q[s, a])
            return Q
        """),
    _wrong("off_policy_mc_ratio_includes_t", "off_policy_mc",
           "the ratio includes π/b of step t itself", """
        import numpy as np


        def off_policy_mc(episodes, target_probs, behavior_probs, gamma, alpha, n_states,
                          n_actions):
            Q = np.zeros((n_states, n_actions))
            for states, actions, rewards in episodes:
                T = len(actions)
                pi = np.asarray(target_probs)[states[:T], actions]
                ratios = list(pi / np.asarray(behavior_probs)[states[:T], actions])
                for t in range(T):
                    G = sum(gamma ** (j - t) * rewards[j] for j in range(t, T))
                    rho = float(np.prod(ratios[t:]))
                    Q[states[t], actions[t]] += alpha * (rho * G - Q[states[t], actions[t]])
            return Q
        """),
    _wrong("off_policy_mc_ratio_wrong_order", "off_policy_mc",
           "accumulates the ratio forwards, over the steps before t, instead of after it", """
        import numpy as np


        def off_policy_mc(episodes, target_probs, behavior_probs, gamma, alpha, n_states,
                          n_actions):
            Q = np.zeros((n_states, n_actions))
            for states, actions, rewards in episodes:
                T = len(actions)
                w = 1.0
                for t in range(T):
                    s, a = states[t], actions[t]
                    G = sum(gamma ** (j - t) * rewards[j] for j in range(t, T))
                    Q[s, a] += alpha * (w * G - Q[s, a])
                    w *= target_probs[s][a] / behavior_probs[s][a]
            return Q
        """),
    _wrong("off_policy_mc_reverse_update_order", "off_policy_mc",
           "updates t = T−1 … 0 (Sutton & Barto's loop) instead of the tutorial's t = 0 … T−1",
           """
        import numpy as np


        def off_policy_mc(episodes, target_probs, behavior_probs, gamma, alpha, n_states,
                          n_actions):
            Q = np.zeros((n_states, n_actions))
            for states, actions, rewards in episodes:
                g, w = 0.0, 1.0
                for t in range(len(actions) - 1, -1, -1):
                    s, a = states[t], actions[t]
                    g = rewards[t] + gamma * g
                    Q[s, a] += alpha * (w * g - Q[s, a])
                    w *= target_probs[s][a] / behavior_probs[s][a]
            return Q
        """),
    # ---------------------------------------------------------------- run_bandit
    _wrong("run_bandit_wrong_variance", "run_bandit",
           "draws the rewards with standard deviation 2 instead of 1", """
        import numpy as np


        def run_bandit(true_means, n_steps, epsilon, rng):
            Q = np.zeros(len(true_means))
            n = np.zeros(len(true_means))
            rewards, actions = np.zeros(n_steps), np.zeros(n_steps, dtype=int)
            for t in range(n_steps):
                u = int(rng.integers(len(Q))) if rng.random() < epsilon else int(np.argmax(Q))
                r = rng.normal(true_means[u], 2.0)
                n[u] += 1
                Q[u] += (r - Q[u]) / n[u]
                rewards[t], actions[t] = r, u
            return rewards, actions
        """),
    _wrong("run_bandit_never_updates", "run_bandit",
           "never updates the estimates, so they stay at 0", """
        import numpy as np


        def run_bandit(true_means, n_steps, epsilon, rng):
            Q = np.zeros(len(true_means))
            rewards, actions = np.zeros(n_steps), np.zeros(n_steps, dtype=int)
            for t in range(n_steps):
                u = int(rng.integers(len(Q))) if rng.random() < epsilon else int(np.argmax(Q))
                rewards[t], actions[t] = rng.normal(true_means[u], 1.0), u
            return rewards, actions
        """),
)

VARIANTS: tuple[Variant, ...] = (*_OTHERS, MC_CONTROL_FIRST_VISIT_CHOICE,
                                 MC_CONTROL_OTHER_DRAW_ORDER, RUN_BANDIT_CHOICE,
                                 RUN_BANDIT_OTHER_DRAW_ORDER)
