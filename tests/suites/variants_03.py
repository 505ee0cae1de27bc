"""Alternative implementations of assignment 03's graded functions, for testing the suites.

Each variant is the source of one notebook cell. A test pastes it into a copy of the solution
notebook as an extra cell at the end, so its definition overrides the reference one, grades the
copy on its function's tests and checks the outcome:

- a ``correct`` variant differs from the reference only in a legitimate way (loops, lists,
  float32, in-place updates, another order of random draws, other tie-breaking) and must keep
  full marks on its function;
- a wrong variant makes one classic mistake, written in ``mistake``, and must lose marks.

Every cell is self-contained: it imports numpy and defines exactly one function, the graded
one, with the contract's signature (helpers are nested inside it). Most learner variants are
the same template (``_LEARNER``) with one line changed, so that each differs from a correct
learner in exactly the mistake it names.

Which input exposes each wrong variant:

- the update functions' mistakes: the exact comparisons on random transitions (terminated ones
  among them) of the hidden suite;
- bootstrapping from the state where an episode terminated: the 5-state chain whose exits
  land in non-absorbing states (and, exactly, the one-action chains);
- the wrong target (SARSA with max, Q-learning with the next action): the mean signed error on
  the 5-state chain, whose −6 cliff separates Q* from the ε-greedy fixed point;
- ignoring γ: the 2-state model with a reward on every step (γ = 0.5), and the random walk at
  γ = 0.9 for td0_prediction;
- never exploring: actions never tried keep Q = 0, far from the fixed point;
- discounted ``episode_returns``: the one-action chains, whose returns are known exactly;
- n-step SARSA's wrong number of rewards or bootstrap exponent: the one-action chains (exact)
  and the convergence test.
"""

from __future__ import annotations

from variant import Variant, cell, edit

# --------------------------------------------------------------------------------------------
# The update functions
# --------------------------------------------------------------------------------------------

_TD0_UPDATE = cell(
    """
    import numpy as np


    def td0_update(V, x, r, x_next, terminated, alpha, gamma):
        V = np.array(V, dtype=float)
        target = r if terminated else r + gamma * V[x_next]
        V[x] += alpha * (target - V[x])
        return V
    """
)
_SARSA_UPDATE = cell(
    """
    import numpy as np


    def sarsa_update(Q, x, u, r, x_next, u_next, terminated, alpha, gamma):
        Q = np.array(Q, dtype=float)
        target = r if terminated else r + gamma * Q[x_next, u_next]
        Q[x, u] += alpha * (target - Q[x, u])
        return Q
    """
)
_Q_LEARNING_UPDATE = cell(
    """
    import numpy as np


    def q_learning_update(Q, x, u, r, x_next, terminated, alpha, gamma):
        Q = np.array(Q, dtype=float)
        target = r if terminated else r + gamma * Q[x_next].max()
        Q[x, u] += alpha * (target - Q[x, u])
        return Q
    """
)

_UPDATES = (
    Variant("td0_update_in_place_list", "td0_update", True, cell(
        """
        import numpy as np


        def td0_update(V, x, r, x_next, terminated, alpha, gamma):
            # Changes the table in place and returns it as a list.
            bootstrap = 0.0 if terminated else gamma * V[x_next]
            V[x] = (1 - alpha) * V[x] + alpha * (r + bootstrap)
            return list(V)
        """)),
    Variant("td0_update_bootstraps_on_terminated", "td0_update", False,
            edit(_TD0_UPDATE, "r if terminated else r + gamma * V[x_next]",
                  "r + gamma * V[x_next]"),
            "bootstraps from V(x') when the transition terminated"),
    Variant("td0_update_no_averaging", "td0_update", False,
            edit(_TD0_UPDATE, "V[x] += alpha * (target - V[x])", "V[x] = target"),
            "V(x) ← r + γV(x'): α is not applied"),
    Variant("td0_update_ignores_gamma", "td0_update", False,
            edit(_TD0_UPDATE, "r + gamma * V[x_next]", "r + V[x_next]"), "leaves out γ"),
    Variant("sarsa_update_in_place", "sarsa_update", True, cell(
        """
        import numpy as np


        def sarsa_update(Q, x, u, r, x_next, u_next, terminated, alpha, gamma):
            # Changes the table in place and returns the same object.
            target = r
            if not terminated:
                target += gamma * Q[x_next][u_next]
            Q[x][u] += alpha * (target - Q[x][u])
            return Q
        """)),
    Variant("sarsa_update_nested_lists_float32", "sarsa_update", True, cell(
        """
        import numpy as np


        def sarsa_update(Q, x, u, r, x_next, u_next, terminated, alpha, gamma):
            Q = np.asarray(Q, dtype=np.float32).copy()
            target = np.float32(r) + (0 if terminated else np.float32(gamma) * Q[x_next, u_next])
            Q[x, u] += np.float32(alpha) * (target - Q[x, u])
            return Q.tolist()
        """)),
    Variant("sarsa_update_bootstraps_on_terminated", "sarsa_update", False,
            edit(_SARSA_UPDATE, "r if terminated else r + gamma * Q[x_next, u_next]",
                  "r + gamma * Q[x_next, u_next]"),
            "bootstraps from Q(x', u') when the transition terminated"),
    Variant("sarsa_update_uses_max", "sarsa_update", False,
            edit(_SARSA_UPDATE, "gamma * Q[x_next, u_next]", "gamma * Q[x_next].max()"),
            "uses the Q-learning target max_u' Q(x', u')"),
    Variant("sarsa_update_no_averaging", "sarsa_update", False,
            edit(_SARSA_UPDATE, "Q[x, u] += alpha * (target - Q[x, u])", "Q[x, u] = target"),
            "Q(x, u) ← r + γQ(x', u'): α is not applied"),
    Variant("q_learning_update_in_place", "q_learning_update", True, cell(
        """
        import numpy as np


        def q_learning_update(Q, x, u, r, x_next, terminated, alpha, gamma):
            best = max(Q[x_next])
            Q[x, u] = (1 - alpha) * Q[x, u] + alpha * (r + (0.0 if terminated else gamma * best))
            return Q
        """)),
    Variant("q_learning_update_bootstraps_on_terminated", "q_learning_update", False,
            edit(_Q_LEARNING_UPDATE, "r if terminated else r + gamma * Q[x_next].max()",
                  "r + gamma * Q[x_next].max()"),
            "bootstraps from max_u' Q(x', u') when the transition terminated"),
    Variant("q_learning_update_no_averaging", "q_learning_update", False,
            edit(_Q_LEARNING_UPDATE, "Q[x, u] += alpha * (target - Q[x, u])",
                  "Q[x, u] = target"),
            "Q(x, u) ← r + γ max Q(x', ·): α is not applied"),
)

# --------------------------------------------------------------------------------------------
# td0_prediction
# --------------------------------------------------------------------------------------------

_TD0_PREDICTION = cell(
    """
    import numpy as np


    def td0_prediction(env, policy_probs, n_episodes, alpha, gamma, rng, v_init=0.0):
        probs = np.asarray(policy_probs, dtype=float)
        n_states, n_actions = probs.shape
        V = np.full(n_states, float(v_init))
        mdp = getattr(env.unwrapped, "mdp", None)
        if mdp is not None:
            V[np.asarray(mdp.terminal)] = 0.0
        for _ in range(n_episodes):
            x, _ = env.reset()
            while True:
                u = int(rng.choice(n_actions, p=probs[x]))
                x_next, r, terminated, truncated, _ = env.step(u)
                target = r if terminated else r + gamma * V[x_next]
                V[x] += alpha * (target - V[x])
                if terminated or truncated:
                    break
                x = x_next
        return V
    """
)

_TD0_PREDICTION_VARIANTS = (
    Variant("td0_prediction_inverse_cdf_lists", "td0_prediction", True, cell(
        """
        import math

        import numpy as np


        def td0_prediction(env, policy_probs, n_episodes, alpha, gamma, rng, v_init=0.0):
            # Actions by inverse CDF from a uniform made from a normal draw, Φ(z),
            # values in a list, terminal states from the model: other draws than the reference.
            n_states = env.observation_space.n
            cdf = np.cumsum(np.asarray(policy_probs, dtype=float), axis=1)
            terminal = getattr(getattr(env.unwrapped, "mdp", None), "terminal", None)
            V = [0.0 if terminal is not None and terminal[x] else float(v_init)
                 for x in range(n_states)]
            for _ in range(n_episodes):
                x, _ = env.reset()
                done = False
                while not done:
                    z = 0.5 * (1.0 + math.erf(rng.standard_normal() / math.sqrt(2.0)))
                    u = int(min(np.searchsorted(cdf[x], z, side="right"),
                                cdf.shape[1] - 1))
                    x_next, r, terminated, truncated, _ = env.step(u)
                    target = r + (0.0 if terminated else gamma * V[x_next])
                    V[x] = V[x] + alpha * (target - V[x])
                    done = terminated or truncated
                    x = x_next
            return V
        """)),
    Variant("td0_prediction_bootstraps_on_terminated", "td0_prediction", False,
            edit(_TD0_PREDICTION, "r if terminated else r + gamma * V[x_next]",
                  "r + gamma * V[x_next]"),
            "bootstraps from V(x') when the episode terminated in x'"),
    Variant("td0_prediction_ignores_gamma", "td0_prediction", False,
            edit(_TD0_PREDICTION, "r + gamma * V[x_next]", "r + V[x_next]"), "leaves out γ"),
    Variant("td0_prediction_terminal_starts_at_v_init", "td0_prediction", False,
            edit(_TD0_PREDICTION, "V[np.asarray(mdp.terminal)] = 0.0", "pass"),
            "terminal states start at v_init instead of 0"),
    Variant("td0_prediction_greedy_actions", "td0_prediction", False,
            edit(_TD0_PREDICTION, "int(rng.choice(n_actions, p=probs[x]))",
                  "int(np.argmax(probs[x]))"),
            "follows the most likely action instead of sampling π(u|x)"),
)

# --------------------------------------------------------------------------------------------
# The learners: one template, one change per wrong variant
# --------------------------------------------------------------------------------------------

_LEARNER = cell(
    """
    import numpy as np


    def NAME(env, n_episodes, alpha, epsilon, gamma, rng):
        def explore(q):
            if rng.random() < epsilon:
                return int(rng.integers(len(q)))
            best = np.flatnonzero(q == q.max())
            return int(rng.choice(best))

        Q = np.zeros((env.observation_space.n, env.action_space.n))
        episode_returns = np.zeros(n_episodes)
        for m in range(n_episodes):
            x, _ = env.reset()
            u = explore(Q[x])
            k = 0
            while True:
                x_next, r, terminated, truncated, _ = env.step(u)
                episode_returns[m] += r
                u_next = explore(Q[x_next])
                target = r if terminated else r + gamma * NEXT
                Q[x, u] += alpha * (target - Q[x, u])
                k += 1
                if terminated or truncated:
                    break
                x, u = x_next, u_next
        return Q, episode_returns
    """
)


def _learner(name: str, next_value: str) -> str:
    return edit(edit(_LEARNER, "NAME", name), "NEXT", next_value)


_SARSA = _learner("sarsa", "Q[x_next, u_next]")
# Q-learning with the same loop: the behaviour action u_next is drawn ε-greedily after the
# update would make no difference to the target, which is the max.
_Q_LEARNING = _learner("q_learning", "Q[x_next].max()")


def _learner_mistakes(function: str, source: str) -> tuple[Variant, ...]:
    return (
        Variant(f"{function}_bootstraps_on_terminated", function, False,
                edit(source, "r if terminated else r + gamma *", "r + gamma *"),
                "bootstraps from x' when the episode terminated there"),
        Variant(f"{function}_ignores_gamma", function, False,
                edit(source, "r + gamma *", "r +"), "leaves out γ"),
        Variant(f"{function}_never_explores", function, False,
                edit(source, "if rng.random() < epsilon:", "if False:"),
                "ignores ε: always greedy (ties at random)"),
        Variant(f"{function}_discounted_returns", function, False,
                edit(source, "episode_returns[m] += r", "episode_returns[m] += gamma**k * r"),
                "episode_returns holds the discounted return"),
    )


_LEARNERS = (
    Variant("sarsa_template", "sarsa", True, _SARSA),
    Variant("sarsa_other_draw_order_float32_lists", "sarsa", True, cell(
        """
        import numpy as np


        def sarsa(env, n_episodes, alpha, epsilon, gamma, rng):
            # Draws the random action first and the coin second, breaks ties by shuffling,
            # stores Q in float32 and returns lists.
            n_actions = env.action_space.n

            def explore(q):
                random_action = int(rng.integers(n_actions))
                if rng.random() < epsilon:
                    return random_action
                order = rng.permutation(n_actions)
                return int(order[np.argmax(q[order])])

            Q = np.zeros((env.observation_space.n, n_actions), dtype=np.float32)
            episode_returns = []
            for _ in range(n_episodes):
                x, _ = env.reset()
                u = explore(Q[x])
                total = 0.0
                done = False
                while not done:
                    x_next, r, terminated, truncated, _ = env.step(u)
                    total += r
                    u_next = explore(Q[x_next])
                    bootstrap = 0.0 if terminated else gamma * float(Q[x_next, u_next])
                    Q[x, u] += alpha * (r + bootstrap - Q[x, u])
                    done = terminated or truncated
                    x, u = x_next, u_next
                episode_returns.append(total)
            return Q.tolist(), episode_returns
        """)),
    *_learner_mistakes("sarsa", _SARSA),
    Variant("sarsa_uses_max", "sarsa", False, _learner("sarsa", "Q[x_next].max()"),
            "uses the Q-learning target max_u' Q(x', u')"),
    Variant("q_learning_template", "q_learning", True, _Q_LEARNING),
    Variant("q_learning_other_draw_order", "q_learning", True, cell(
        """
        import numpy as np


        def q_learning(env, n_episodes, alpha, epsilon, gamma, rng):
            # One uniform draw decides both exploring and the random action; ties go to the
            # last maximiser; the table is a list of lists.
            n_states, n_actions = env.observation_space.n, env.action_space.n
            Q = [[0.0] * n_actions for _ in range(n_states)]
            episode_returns = np.zeros(n_episodes)
            for m in range(n_episodes):
                x, _ = env.reset()
                while True:
                    z = rng.random()
                    if z < epsilon:
                        u = min(int(z / epsilon * n_actions), n_actions - 1)
                    else:
                        best = max(Q[x])
                        u = max(a for a in range(n_actions) if Q[x][a] == best)
                    x_next, r, terminated, truncated, _ = env.step(u)
                    episode_returns[m] += r
                    target = r if terminated else r + gamma * max(Q[x_next])
                    Q[x][u] += alpha * (target - Q[x][u])
                    if terminated or truncated:
                        break
                    x = x_next
            return np.array(Q), episode_returns
        """)),
    *_learner_mistakes("q_learning", _Q_LEARNING),
    Variant("q_learning_uses_next_action", "q_learning", False,
            _learner("q_learning", "Q[x_next, u_next]"),
            "bootstraps from the next action taken (the SARSA target) instead of the max"),
)

# --------------------------------------------------------------------------------------------
# n_step_sarsa
# --------------------------------------------------------------------------------------------

_N_STEP = cell(
    """
    import numpy as np


    def n_step_sarsa(env, n, n_episodes, alpha, epsilon, gamma, rng):
        def explore(q):
            if rng.random() < epsilon:
                return int(rng.integers(len(q)))
            best = np.flatnonzero(q == q.max())
            return int(rng.choice(best))

        Q = np.zeros((env.observation_space.n, env.action_space.n))
        episode_returns = np.zeros(n_episodes)
        for m in range(n_episodes):
            x, _ = env.reset()
            states, actions, rewards = [x], [explore(Q[x])], [0.0]
            T, t = None, 0
            while True:
                if T is None:
                    x_next, r, terminated, truncated, _ = env.step(actions[t])
                    states.append(x_next)
                    rewards.append(r)
                    actions.append(explore(Q[x_next]))
                    if terminated or truncated:
                        T, cut = t + 1, truncated and not terminated
                tau = t - n + 1
                if tau >= 0:
                    end = tau + n if T is None else min(tau + n, T)
                    G = sum(gamma ** (i - tau - 1) * rewards[i] for i in range(tau + 1, end + 1))
                    if T is None or tau + n < T or cut:
                        G += gamma ** (end - tau) * Q[states[end], actions[end]]
                    Q[states[tau], actions[tau]] += alpha * (G - Q[states[tau], actions[tau]])
                if T is not None and tau == T - 1:
                    break
                t += 1
            episode_returns[m] = sum(rewards)
        return Q, episode_returns
    """
)

_N_STEP_VARIANTS = (
    Variant("n_step_sarsa_template", "n_step_sarsa", True, _N_STEP),
    Variant("n_step_sarsa_ring_buffer_other_draws", "n_step_sarsa", True, cell(
        """
        import numpy as np


        def n_step_sarsa(env, n, n_episodes, alpha, epsilon, gamma, rng):
            # Sutton & Barto's storage modulo n + 1, the random action drawn before the coin,
            # ties to the first maximiser after a random shift; returns a list.
            n_actions = env.action_space.n

            def explore(q):
                a = int(rng.integers(n_actions))
                if rng.random() < epsilon:
                    return a
                shift = int(rng.integers(n_actions))
                order = np.roll(np.arange(n_actions), shift)
                return int(order[np.argmax(np.asarray(q)[order])])

            Q = np.zeros((env.observation_space.n, n_actions))
            episode_returns = []
            size = n + 1
            for _ in range(n_episodes):
                S, A, R = [0] * size, [0] * size, [0.0] * size
                S[0], _ = env.reset()
                A[0] = explore(Q[S[0]])
                T, t, total, bootstrap_at_end = float("inf"), 0, 0.0, False
                while True:
                    if t < T:
                        x_next, r, terminated, truncated, _ = env.step(A[t % size])
                        S[(t + 1) % size], R[(t + 1) % size] = x_next, r
                        total += r
                        if terminated or truncated:
                            T = t + 1
                            bootstrap_at_end = not terminated
                            if bootstrap_at_end:
                                A[(t + 1) % size] = explore(Q[x_next])
                        else:
                            A[(t + 1) % size] = explore(Q[x_next])
                    tau = t - n + 1
                    if tau >= 0:
                        G = 0.0
                        for i in range(tau + 1, int(min(tau + n, T)) + 1):
                            G += gamma ** (i - tau - 1) * R[i % size]
                        if tau + n < T:
                            G += gamma ** n * Q[S[(tau + n) % size], A[(tau + n) % size]]
                        elif bootstrap_at_end:
                            G += gamma ** (T - tau) * Q[S[T % size], A[T % size]]
                        s, a = S[tau % size], A[tau % size]
                        Q[s, a] += alpha * (G - Q[s, a])
                    if tau == T - 1:
                        break
                    t += 1
                episode_returns.append(total)
            return Q, episode_returns
        """)),
    Variant("n_step_sarsa_one_reward_too_few", "n_step_sarsa", False,
            edit(_N_STEP, "for i in range(tau + 1, end + 1))", "for i in range(tau + 1, end))"),
            "sums one reward too few before bootstrapping"),
    Variant("n_step_sarsa_bootstrap_exponent_n_minus_1", "n_step_sarsa", False,
            edit(_N_STEP, "gamma ** (end - tau) * Q", "gamma ** (end - tau - 1) * Q"),
            "discounts the bootstrap with γ^(n−1) instead of γ^n"),
    Variant("n_step_sarsa_bootstraps_past_termination", "n_step_sarsa", False,
            edit(_N_STEP, "if T is None or tau + n < T or cut:", "if True:"),
            "bootstraps from the state where the episode terminated"),
    Variant("n_step_sarsa_discounted_returns", "n_step_sarsa", False,
            edit(_N_STEP, "episode_returns[m] = sum(rewards)",
                  "episode_returns[m] = sum(gamma ** (i - 1) * rewards[i] "
                  "for i in range(1, len(rewards)))"),
            "episode_returns holds the discounted return"),
)

VARIANTS: tuple[Variant, ...] = (*_UPDATES, *_TD0_PREDICTION_VARIANTS, *_LEARNERS,
                                 *_N_STEP_VARIANTS)

FALSE_FAIL_VARIANTS = {
    "td0_prediction": "td0_prediction_inverse_cdf_lists",
    "sarsa": "sarsa_other_draw_order_float32_lists",
    "q_learning": "q_learning_other_draw_order",
    "n_step_sarsa": "n_step_sarsa_ring_buffer_other_draws",
}
"""The correct variant benchmarks/false_fail_03.py measures, beside the reference."""
