"""Alternative implementations of assignment 01's graded functions, for testing the suites.

Each variant is the source of one notebook cell. A test pastes it into a copy of the solution
notebook as an extra cell at the end, so its definition overrides the reference one, grades the
copy and checks the outcome:

- a ``correct`` variant differs from the reference only in a legitimate way (loops instead of
  vectorised code, lists instead of arrays, float32, other tie-breaking) and
  must keep full marks on its function;
- a wrong variant makes one classic student mistake, written in ``mistake``, and must lose
  marks on its function.

Every cell is self-contained: it imports numpy and defines exactly one function, the graded
one, with the contract's signature (helpers are nested inside it), so it does not depend on the
other graded functions of the notebook.

Which input exposes each wrong variant (all checked against the reference):

- the cleaning robot at γ = 0.5 (the lecture's tables) exposes most of them;
- the recycling robot at γ = 0.9 and random stochastic MDPs expose the mistakes that a
  deterministic model hides (``q_iteration_step_argmax_next_state``,
  ``value_iteration_max_over_next_states``) and ``q_iteration_hard_coded_eps``;
- small ``eps`` / ``max_iters`` edge cases (``eps=1e-1``, ``max_iters`` in 1, 2, 5) expose
  ``q_iteration_returns_previous_iterate`` and ``q_iteration_max_iters_minus_one``;
- ``policy_evaluation_bootstraps_with_h_of_x`` needs a policy that is not constant;
- ``policy_iteration_plain_argmax`` needs ties: an MDP with a duplicated action, or the cleaning
  robot started from h* with "right" in the terminal states;
- ``discounted_riccati_B_transposed`` raises on a non-square B (n = 3, m = 2) and gives wrong
  values on a square, non-symmetric B.

``correct`` variants match the reference within 1e-6 at the default ``eps`` (float32 within
1e-5 relative). ``policy_evaluation_exact_solve`` solves for Q^h exactly: right at the default
arguments, but it ignores ``max_iters``, which the contract's iteration defines, so it loses the
stopping-rule test only.
"""

from __future__ import annotations

from variant import Variant, cell

# --------------------------------------------------------------------------------------------
# q_iteration_step
# --------------------------------------------------------------------------------------------

_Q_ITERATION_STEP = (
    Variant(
        name="q_iteration_step_loops_nested_list",
        function="q_iteration_step",
        correct=True,
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                P, R = mdp.P, mdp.R
                n_states, n_actions = P.shape[0], P.shape[1]
                Q = np.asarray(Q, dtype=float)
                best = [max(float(Q[y, b]) for b in range(n_actions)) for y in range(n_states)]
                Q_new = []
                for x in range(n_states):
                    row = []
                    for u in range(n_actions):
                        total = 0.0
                        for y in range(n_states):
                            total += float(P[x, u, y]) * (float(R[x, u, y]) + gamma * best[y])
                        row.append(total)
                    Q_new.append(row)
                return Q_new
            """
        ),
    ),
    Variant(
        name="q_iteration_step_float32",
        function="q_iteration_step",
        correct=True,
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                P = np.asarray(mdp.P, dtype=np.float32)
                R = np.asarray(mdp.R, dtype=np.float32)
                v_next = np.asarray(Q, dtype=np.float32).max(axis=1)
                return (P * (R + np.float32(gamma) * v_next)).sum(axis=2)
            """
        ),
    ),
    Variant(
        name="q_iteration_step_min_instead_of_max",
        function="q_iteration_step",
        correct=False,
        mistake="bootstraps from min_u' Q(x', u') instead of max_u' Q(x', u')",
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                v_next = np.asarray(Q, dtype=float).min(axis=1)
                return np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * v_next)
            """
        ),
    ),
    Variant(
        name="q_iteration_step_forgets_gamma",
        function="q_iteration_step",
        correct=False,
        mistake="leaves out the discount factor: R + max_u' Q(x', u')",
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                v_next = np.asarray(Q, dtype=float).max(axis=1)
                return np.einsum("xuy,xuy->xu", mdp.P, mdp.R + v_next)
            """
        ),
    ),
    Variant(
        name="q_iteration_step_bootstraps_same_state",
        function="q_iteration_step",
        correct=False,
        mistake="bootstraps from Q(x, u) of the same state-action pair instead of max_u' Q(x', u')",
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                rho = np.einsum("xuy,xuy->xu", mdp.P, mdp.R)
                return rho + gamma * np.asarray(Q, dtype=float)
            """
        ),
    ),
    Variant(
        name="q_iteration_step_argmax_next_state",
        function="q_iteration_step",
        correct=False,
        mistake=(
            "uses the expected reward but the value of the most likely next state only, "
            "ρ(x, u) + γ V(argmax_x' P[x, u, x']), dropping the P-weighting of the next value"
        ),
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                rho = np.einsum("xuy,xuy->xu", mdp.P, mdp.R)
                x_next = mdp.P.argmax(axis=2)
                v_next = np.asarray(Q, dtype=float).max(axis=1)
                return rho + gamma * v_next[x_next]
            """
        ),
    ),
    Variant(
        name="q_iteration_step_in_place_gauss_seidel",
        function="q_iteration_step",
        correct=False,
        mistake=(
            "updates Q in place, state by state, so later states bootstrap from already "
            "updated values (Gauss-Seidel), and returns the modified input"
        ),
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                n_states, n_actions = Q.shape
                for x in range(n_states):
                    for u in range(n_actions):
                        v_next = Q.max(axis=1)
                        Q[x, u] = np.sum(mdp.P[x, u] * (mdp.R[x, u] + gamma * v_next))
                return Q
            """
        ),
    ),
    Variant(
        name="q_iteration_step_sums_wrong_axis",
        function="q_iteration_step",
        correct=False,
        mistake=(
            "sums P (R + γV) over the current state x instead of the next state x', "
            "then transposes the (A, S) result to get the expected shape"
        ),
        source=cell(
            """
            import numpy as np


            def q_iteration_step(mdp, Q, gamma):
                v_next = np.asarray(Q, dtype=float).max(axis=1)
                return (mdp.P * (mdp.R + gamma * v_next)).sum(axis=0).T
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# q_iteration
# --------------------------------------------------------------------------------------------

_Q_ITERATION = (
    Variant(
        name="q_iteration_while_loop_list",
        function="q_iteration",
        correct=True,
        source=cell(
            """
            import numpy as np


            def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                P, R = mdp.P, mdp.R
                Q = np.zeros(P.shape[:2])
                n_updates = 0
                while n_updates < max_iters:
                    Q_next = np.sum(P * (R + gamma * Q.max(axis=1)), axis=2)
                    n_updates += 1
                    done = np.abs(Q_next - Q).max() <= eps
                    Q = Q_next
                    if done:
                        break
                return [[float(q) for q in row] for row in Q]
            """
        ),
    ),
    Variant(
        name="q_iteration_returns_previous_iterate",
        function="q_iteration",
        correct=False,
        mistake="off by one: on convergence returns Q_ℓ instead of Q_{ℓ+1}",
        source=cell(
            """
            import numpy as np


            def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                for _ in range(max_iters):
                    Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q.max(axis=1))
                    if np.max(np.abs(Q_next - Q)) <= eps:
                        return Q
                    Q = Q_next
                return Q
            """
        ),
    ),
    Variant(
        name="q_iteration_stops_after_first_update",
        function="q_iteration",
        correct=False,
        mistake="the return is indented into the loop, so it always stops after one backup",
        source=cell(
            """
            import numpy as np


            def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                for _ in range(max_iters):
                    Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q.max(axis=1))
                    if np.max(np.abs(Q_next - Q)) <= eps:
                        break
                    Q = Q_next
                    return Q
                return Q_next
            """
        ),
    ),
    Variant(
        name="q_iteration_max_iters_minus_one",
        function="q_iteration",
        correct=False,
        mistake="loops over range(max_iters - 1), so it applies one backup too few at the cap",
        source=cell(
            """
            import numpy as np


            def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                for _ in range(max_iters - 1):
                    Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q.max(axis=1))
                    if np.max(np.abs(Q_next - Q)) <= eps:
                        return Q_next
                    Q = Q_next
                return Q
            """
        ),
    ),
    Variant(
        name="q_iteration_hard_coded_eps",
        function="q_iteration",
        correct=False,
        mistake="ignores eps and stops at a hard-coded tolerance of 0.1, far too early",
        source=cell(
            """
            import numpy as np


            def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                for _ in range(max_iters):
                    Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q.max(axis=1))
                    if np.max(np.abs(Q_next - Q)) <= 1e-1:
                        return Q_next
                    Q = Q_next
                return Q
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# greedy_policy
# --------------------------------------------------------------------------------------------

_GREEDY_POLICY = (
    Variant(
        name="greedy_policy_last_maximiser_list",
        function="greedy_policy",
        correct=True,
        source=cell(
            """
            import numpy as np


            def greedy_policy(Q):
                Q = np.asarray(Q, dtype=float)
                return [int(u) for u in Q.shape[1] - 1 - np.argmax(Q[:, ::-1], axis=1)]
            """
        ),
    ),
    Variant(
        name="greedy_policy_argmin",
        function="greedy_policy",
        correct=False,
        mistake="takes argmin_u Q(x, u) instead of argmax",
        source=cell(
            """
            import numpy as np


            def greedy_policy(Q):
                return np.argmin(np.asarray(Q), axis=1)
            """
        ),
    ),
    Variant(
        name="greedy_policy_returns_max_values",
        function="greedy_policy",
        correct=False,
        mistake="returns the values max_u Q(x, u) instead of the maximising action indices",
        source=cell(
            """
            import numpy as np


            def greedy_policy(Q):
                return np.max(np.asarray(Q), axis=1)
            """
        ),
    ),
    Variant(
        name="greedy_policy_shape_s_by_1",
        function="greedy_policy",
        correct=False,
        mistake="keeps the reduced axis, returning shape (S, 1) instead of (S,)",
        source=cell(
            """
            import numpy as np


            def greedy_policy(Q):
                return np.argmax(np.asarray(Q), axis=1, keepdims=True)
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# policy_evaluation
# --------------------------------------------------------------------------------------------

_POLICY_EVALUATION = (
    Variant(
        name="policy_evaluation_loops_list",
        function="policy_evaluation",
        correct=True,
        source=cell(
            """
            import numpy as np


            def policy_evaluation(mdp, h, gamma, eps=1e-8, max_iters=10_000):
                S, A = mdp.P.shape[0], mdp.P.shape[1]
                Q = [[0.0] * A for _ in range(S)]
                for _ in range(max_iters):
                    new = [[0.0] * A for _ in range(S)]
                    for x in range(S):
                        for u in range(A):
                            total = 0.0
                            for y in range(S):
                                p = float(mdp.P[x, u, y])
                                if p:
                                    total += p * (float(mdp.R[x, u, y])
                                                  + gamma * Q[y][int(h[y])])
                            new[x][u] = total
                    gap = max(abs(new[x][u] - Q[x][u]) for x in range(S) for u in range(A))
                    Q = new
                    if gap <= eps:
                        break
                return Q
            """
        ),
    ),
    Variant(
        name="policy_evaluation_exact_solve",
        function="policy_evaluation",
        correct=False,
        mistake="solves the linear system exactly, ignoring eps and max_iters, which the "
        "contract's iteration defines (max_iters = 1 must return Q_1)",
        source=cell(
            """
            import numpy as np


            def policy_evaluation(mdp, h, gamma, eps=1e-8, max_iters=10_000):
                # Exact: v(x) = Q^h(x, h(x)) solves v = ρ_h + γ P_h v, then Q^h = ρ + γ P v.
                h = np.asarray(h, dtype=np.int64)
                states = np.arange(mdp.P.shape[0])
                rho = np.einsum("xuy,xuy->xu", mdp.P, mdp.R)
                P_h = mdp.P[states, h]  # (S, S): P[x, h(x), x']
                v = np.linalg.solve(np.eye(len(states)) - gamma * P_h, rho[states, h])
                return rho + gamma * np.einsum("xuy,y->xu", mdp.P, v)
            """
        ),
    ),
    Variant(
        name="policy_evaluation_evaluates_greedy_policy",
        function="policy_evaluation",
        correct=False,
        mistake="bootstraps from max_u' Q(x', u'), so it runs Q-iteration and ignores h",
        source=cell(
            """
            import numpy as np


            def policy_evaluation(mdp, h, gamma, eps=1e-8, max_iters=10_000):
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                for _ in range(max_iters):
                    v_next = Q.max(axis=1)
                    Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * v_next)
                    if np.max(np.abs(Q_next - Q)) <= eps:
                        return Q_next
                    Q = Q_next
                return Q
            """
        ),
    ),
    Variant(
        name="policy_evaluation_bootstraps_with_h_of_x",
        function="policy_evaluation",
        correct=False,
        mistake="bootstraps from Q(x', h(x)), the action of the current state, not Q(x', h(x'))",
        source=cell(
            """
            import numpy as np


            def policy_evaluation(mdp, h, gamma, eps=1e-8, max_iters=10_000):
                h = np.asarray(h, dtype=np.int64)
                n_states, n_actions = mdp.n_states, mdp.n_actions
                Q = np.zeros((n_states, n_actions))
                for _ in range(max_iters):
                    Q_next = np.zeros_like(Q)
                    for x in range(n_states):
                        for u in range(n_actions):
                            for y in range(n_states):
                                Q_next[x, u] += mdp.P[x, u, y] * (
                                    mdp.R[x, u, y] + gamma * Q[y, h[x]]
                                )
                    if np.max(np.abs(Q_next - Q)) <= eps:
                        return Q_next
                    Q = Q_next
                return Q
            """
        ),
    ),
    Variant(
        name="policy_evaluation_one_sweep",
        function="policy_evaluation",
        correct=False,
        mistake="applies one update from Q_0 = 0 and returns it (just the expected reward ρ)",
        source=cell(
            """
            import numpy as np


            def policy_evaluation(mdp, h, gamma, eps=1e-8, max_iters=10_000):
                h = np.asarray(h, dtype=np.int64)
                Q = np.zeros((mdp.n_states, mdp.n_actions))
                v_next = Q[np.arange(mdp.n_states), h]
                return np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * v_next)
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# policy_iteration
# --------------------------------------------------------------------------------------------

_POLICY_ITERATION = (
    Variant(
        name="policy_iteration_policies_as_2d_array",
        function="policy_iteration",
        correct=True,
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                # The policies come back as one (L + 1, S) array rather than a list.
                S = mdp.P.shape[0]
                states = np.arange(S)
                h = np.array(h0, dtype=np.int64)
                history = [h.copy()]
                for _ in range(max_iters):
                    Q = np.zeros(mdp.P.shape[:2])
                    for _ in range(100_000):
                        Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q[states, h])
                        done = np.max(np.abs(Q_next - Q)) <= eps
                        Q = Q_next
                        if done:
                            break
                    h_next = Q.argmax(axis=1)
                    keep = Q[states, h] >= Q.max(axis=1) - 1e-9
                    h_next[keep] = h[keep]
                    if np.array_equal(h_next, h):
                        return h, Q, np.stack(history)
                    h = h_next
                    history.append(h.copy())
                return h, Q, np.stack(history)
            """
        ),
    ),
    Variant(
        name="policy_iteration_loops_last_maximiser_lists",
        function="policy_iteration",
        correct=True,
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                P, R = mdp.P, mdp.R
                n_states, n_actions = P.shape[0], P.shape[1]

                def evaluate(h):
                    Q = np.zeros((n_states, n_actions))
                    for _ in range(10_000):
                        v = np.array([Q[y, h[y]] for y in range(n_states)])
                        Q_next = np.sum(P * (R + gamma * v), axis=2)
                        done = np.abs(Q_next - Q).max() <= eps
                        Q = Q_next
                        if done:
                            break
                    return Q

                def improve(Q, h):
                    h_new = []
                    for x in range(n_states):
                        best = max(Q[x])
                        if Q[x, h[x]] >= best - 1e-9:
                            h_new.append(h[x])
                        else:
                            h_new.append(max(u for u in range(n_actions) if Q[x, u] == best))
                    return h_new

                h = [int(u) for u in h0]
                policies = [list(h)]
                n_improvements = 0
                Q = evaluate(h)
                while n_improvements < max_iters:
                    h_new = improve(Q, h)
                    n_improvements += 1
                    if h_new == h:
                        break
                    h = h_new
                    policies.append(list(h))
                    Q = evaluate(h)
                return h, Q.tolist(), policies
            """
        ),
    ),
    Variant(
        name="policy_iteration_repeats_final_policy",
        function="policy_iteration",
        correct=False,
        mistake="appends every improved policy before the check, so h_L appears twice at the end",
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                def evaluate(h):
                    states = np.arange(mdp.n_states)
                    Q = np.zeros((mdp.n_states, mdp.n_actions))
                    for _ in range(10_000):
                        Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q[states, h])
                        if np.max(np.abs(Q_next - Q)) <= eps:
                            return Q_next
                        Q = Q_next
                    return Q

                h = np.array(h0, dtype=np.int64)
                policies = [h.copy()]
                states = np.arange(mdp.n_states)
                for _ in range(max_iters):
                    Q = evaluate(h)
                    h_next = np.argmax(Q, axis=1)
                    keep = Q[states, h] >= Q.max(axis=1) - 1e-9
                    h_next[keep] = h[keep]
                    policies.append(h_next.copy())
                    if np.array_equal(h_next, h):
                        return h, Q, policies
                    h = h_next
                return h, evaluate(h), policies
            """
        ),
    ),
    Variant(
        name="policy_iteration_plain_argmax",
        function="policy_iteration",
        correct=False,
        mistake=(
            "improves by plain argmax, without keeping h_ℓ(x) where it is still a maximiser, "
            "so on ties the policy flips (and the list gets an extra policy)"
        ),
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                def evaluate(h):
                    states = np.arange(mdp.n_states)
                    Q = np.zeros((mdp.n_states, mdp.n_actions))
                    for _ in range(10_000):
                        Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q[states, h])
                        if np.max(np.abs(Q_next - Q)) <= eps:
                            return Q_next
                        Q = Q_next
                    return Q

                h = np.array(h0, dtype=np.int64)
                policies = [h.copy()]
                for _ in range(max_iters):
                    Q = evaluate(h)
                    h_next = np.argmax(Q, axis=1)
                    if np.array_equal(h_next, h):
                        return h, Q, policies
                    h = h_next
                    policies.append(h.copy())
                return h, evaluate(h), policies
            """
        ),
    ),
    Variant(
        name="policy_iteration_missing_h0",
        function="policy_iteration",
        correct=False,
        mistake="starts the list empty, so policies lacks h_0 and is [h_1, ..., h_L]",
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                def evaluate(h):
                    states = np.arange(mdp.n_states)
                    Q = np.zeros((mdp.n_states, mdp.n_actions))
                    for _ in range(10_000):
                        Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q[states, h])
                        if np.max(np.abs(Q_next - Q)) <= eps:
                            return Q_next
                        Q = Q_next
                    return Q

                h = np.array(h0, dtype=np.int64)
                policies = []
                states = np.arange(mdp.n_states)
                for _ in range(max_iters):
                    Q = evaluate(h)
                    h_next = np.argmax(Q, axis=1)
                    keep = Q[states, h] >= Q.max(axis=1) - 1e-9
                    h_next[keep] = h[keep]
                    if np.array_equal(h_next, h):
                        return h, Q, policies
                    h = h_next
                    policies.append(h.copy())
                return h, evaluate(h), policies
            """
        ),
    ),
    Variant(
        name="policy_iteration_returns_previous_q",
        function="policy_iteration",
        correct=False,
        mistake="returns Q^{h_{L-1}}, the Q-function of the policy before the final one",
        source=cell(
            """
            import numpy as np


            def policy_iteration(mdp, gamma, h0, eps=1e-8, max_iters=1000):
                def evaluate(h):
                    states = np.arange(mdp.n_states)
                    Q = np.zeros((mdp.n_states, mdp.n_actions))
                    for _ in range(10_000):
                        Q_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * Q[states, h])
                        if np.max(np.abs(Q_next - Q)) <= eps:
                            return Q_next
                        Q = Q_next
                    return Q

                h = np.array(h0, dtype=np.int64)
                policies = [h.copy()]
                states = np.arange(mdp.n_states)
                Q = evaluate(h)
                Q_previous = Q
                for _ in range(max_iters):
                    h_next = np.argmax(Q, axis=1)
                    keep = Q[states, h] >= Q.max(axis=1) - 1e-9
                    h_next[keep] = h[keep]
                    if np.array_equal(h_next, h):
                        break
                    h = h_next
                    policies.append(h.copy())
                    Q_previous, Q = Q, evaluate(h)
                return h, Q_previous, policies
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# value_iteration
# --------------------------------------------------------------------------------------------

_VALUE_ITERATION = (
    Variant(
        name="value_iteration_lists_last_action_ties",
        function="value_iteration",
        correct=True,
        source=cell(
            """
            import numpy as np


            def value_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                P, R = mdp.P, mdp.R
                V = np.zeros(P.shape[0])
                n_updates = 0
                while n_updates < max_iters:
                    V_next = np.sum(P * (R + gamma * V), axis=2).max(axis=1)
                    n_updates += 1
                    done = np.abs(V_next - V).max() <= eps
                    V = V_next
                    if done:
                        break
                lookahead = np.sum(P * (R + gamma * V), axis=2)
                h = lookahead.shape[1] - 1 - np.argmax(lookahead[:, ::-1], axis=1)
                return [float(v) for v in V], [int(u) for u in h]
            """
        ),
    ),
    Variant(
        name="value_iteration_returns_first_iterate",
        function="value_iteration",
        correct=False,
        mistake="the return sits inside the loop, so it returns V_1 = max_u ρ(x, u) and its policy",
        source=cell(
            """
            import numpy as np


            def value_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                V = np.zeros(mdp.n_states)
                for _ in range(max_iters):
                    lookahead = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V)
                    V_next = lookahead.max(axis=1)
                    if np.max(np.abs(V_next - V)) <= eps:
                        break
                    V = V_next
                    return V, np.argmax(np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V), axis=1)
                return V, np.argmax(np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V), axis=1)
            """
        ),
    ),
    Variant(
        name="value_iteration_policy_argmin",
        function="value_iteration",
        correct=False,
        mistake="V* is right but the policy takes argmin of the one-step lookahead",
        source=cell(
            """
            import numpy as np


            def value_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                V = np.zeros(mdp.n_states)
                for _ in range(max_iters):
                    V_next = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V).max(axis=1)
                    converged = np.max(np.abs(V_next - V)) <= eps
                    V = V_next
                    if converged:
                        break
                lookahead = np.einsum("xuy,xuy->xu", mdp.P, mdp.R + gamma * V)
                return V, np.argmin(lookahead, axis=1)
            """
        ),
    ),
    Variant(
        name="value_iteration_max_over_next_states",
        function="value_iteration",
        correct=False,
        mistake=(
            "forgets the P-weighting: takes the best reachable next state, "
            "max_u max_{x': P>0} (R + γ V(x')), instead of the expectation"
        ),
        source=cell(
            """
            import numpy as np


            def value_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
                reachable = mdp.P > 0

                def lookahead(V):
                    return np.where(reachable, mdp.R + gamma * V, -np.inf).max(axis=2)

                V = np.zeros(mdp.n_states)
                for _ in range(max_iters):
                    V_next = lookahead(V).max(axis=1)
                    converged = np.max(np.abs(V_next - V)) <= eps
                    V = V_next
                    if converged:
                        break
                return V, np.argmax(lookahead(V), axis=1)
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# min_discount
# --------------------------------------------------------------------------------------------

_MIN_DISCOUNT = (
    Variant(
        name="min_discount_exp_log",
        function="min_discount",
        correct=True,
        source=cell(
            """
            import numpy as np


            def min_discount(horizon, weight):
                return float(np.exp(np.log(weight) / horizon))
            """
        ),
    ),
    Variant(
        name="min_discount_power_instead_of_root",
        function="min_discount",
        correct=False,
        mistake="returns weight ** horizon instead of weight ** (1 / horizon)",
        source=cell(
            """
            import numpy as np


            def min_discount(horizon, weight):
                return float(np.power(weight, horizon))
            """
        ),
    ),
    Variant(
        name="min_discount_linear",
        function="min_discount",
        correct=False,
        mistake="returns 1 - weight / horizon, a linear guess instead of the root",
        source=cell(
            """
            import numpy as np


            def min_discount(horizon, weight):
                return 1.0 - float(weight) / float(horizon)
            """
        ),
    ),
)


# --------------------------------------------------------------------------------------------
# discounted_riccati
# --------------------------------------------------------------------------------------------

_DISCOUNTED_RICCATI = (
    Variant(
        name="discounted_riccati_inv_while_lists",
        function="discounted_riccati",
        correct=True,
        source=cell(
            """
            import numpy as np


            def discounted_riccati(A, B, Q, R, gamma, eps=1e-10, max_iters=100_000):
                A, B, Q, R = (np.array(M, dtype=float) for M in (A, B, Q, R))
                Y = np.zeros((A.shape[0], A.shape[0]))
                n_updates = 0
                while n_updates < max_iters:
                    G_inv = np.linalg.inv(gamma * B.T @ Y @ B + R)
                    inner = gamma * Y - gamma**2 * Y @ B @ G_inv @ B.T @ Y
                    Y_next = A.T @ inner @ A + Q
                    n_updates += 1
                    change = max(
                        abs(Y_next[i, j] - Y[i, j])
                        for i in range(Y.shape[0])
                        for j in range(Y.shape[1])
                    )
                    Y = Y_next
                    if change <= eps:
                        break
                K = gamma * np.linalg.inv(gamma * B.T @ Y @ B + R) @ B.T @ Y @ A
                return Y.tolist(), K.tolist()
            """
        ),
    ),
    Variant(
        name="discounted_riccati_forgets_gamma",
        function="discounted_riccati",
        correct=False,
        mistake="iterates the standard undiscounted Riccati equation (γ = 1 in Y and K)",
        source=cell(
            """
            import numpy as np


            def discounted_riccati(A, B, Q, R, gamma, eps=1e-10, max_iters=100_000):
                A, B, Q, R = (np.asarray(M, dtype=float) for M in (A, B, Q, R))
                Y = np.zeros_like(A)
                for _ in range(max_iters):
                    G = B.T @ Y @ B + R
                    Y_next = A.T @ (Y - Y @ B @ np.linalg.solve(G, B.T @ Y)) @ A + Q
                    converged = np.max(np.abs(Y_next - Y)) <= eps
                    Y = Y_next
                    if converged:
                        break
                K = np.linalg.solve(B.T @ Y @ B + R, B.T @ Y @ A)
                return Y, K
            """
        ),
    ),
    Variant(
        name="discounted_riccati_K_without_gamma",
        function="discounted_riccati",
        correct=False,
        mistake="Y is right but K = (γBᵀYB + R)⁻¹BᵀYA misses the leading factor γ",
        source=cell(
            """
            import numpy as np


            def discounted_riccati(A, B, Q, R, gamma, eps=1e-10, max_iters=100_000):
                A, B, Q, R = (np.asarray(M, dtype=float) for M in (A, B, Q, R))
                Y = np.zeros_like(A)
                for _ in range(max_iters):
                    G = gamma * B.T @ Y @ B + R
                    Y_next = (
                        A.T @ (gamma * Y - gamma**2 * Y @ B @ np.linalg.solve(G, B.T @ Y)) @ A + Q
                    )
                    converged = np.max(np.abs(Y_next - Y)) <= eps
                    Y = Y_next
                    if converged:
                        break
                K = np.linalg.solve(gamma * B.T @ Y @ B + R, B.T @ Y @ A)
                return Y, K
            """
        ),
    ),
    Variant(
        name="discounted_riccati_K_sign_flipped",
        function="discounted_riccati",
        correct=False,
        mistake="returns the gain for h*(x) = +Kx, i.e. −K, the wrong sign convention",
        source=cell(
            """
            import numpy as np


            def discounted_riccati(A, B, Q, R, gamma, eps=1e-10, max_iters=100_000):
                A, B, Q, R = (np.asarray(M, dtype=float) for M in (A, B, Q, R))
                Y = np.zeros_like(A)
                for _ in range(max_iters):
                    G = gamma * B.T @ Y @ B + R
                    Y_next = (
                        A.T @ (gamma * Y - gamma**2 * Y @ B @ np.linalg.solve(G, B.T @ Y)) @ A + Q
                    )
                    converged = np.max(np.abs(Y_next - Y)) <= eps
                    Y = Y_next
                    if converged:
                        break
                K = gamma * np.linalg.solve(gamma * B.T @ Y @ B + R, B.T @ Y @ A)
                return Y, -K
            """
        ),
    ),
    Variant(
        name="discounted_riccati_B_transposed",
        function="discounted_riccati",
        correct=False,
        mistake=(
            "swaps B and Bᵀ (γBYBᵀ + R, YBᵀ(...)⁻¹BY): runs only when B is square, "
            "raises on a non-square B, and is wrong unless B is symmetric"
        ),
        source=cell(
            """
            import numpy as np


            def discounted_riccati(A, B, Q, R, gamma, eps=1e-10, max_iters=100_000):
                A, B, Q, R = (np.asarray(M, dtype=float) for M in (A, B, Q, R))
                Y = np.zeros_like(A)
                for _ in range(max_iters):
                    G = gamma * B @ Y @ B.T + R
                    Y_next = (
                        A.T @ (gamma * Y - gamma**2 * Y @ B.T @ np.linalg.solve(G, B @ Y)) @ A + Q
                    )
                    converged = np.max(np.abs(Y_next - Y)) <= eps
                    Y = Y_next
                    if converged:
                        break
                K = gamma * np.linalg.solve(gamma * B @ Y @ B.T + R, B @ Y @ A)
                return Y, K
            """
        ),
    ),
)


VARIANTS: tuple[Variant, ...] = (
    _Q_ITERATION_STEP
    + _Q_ITERATION
    + _GREEDY_POLICY
    + _POLICY_EVALUATION
    + _POLICY_ITERATION
    + _VALUE_ITERATION
    + _MIN_DISCOUNT
    + _DISCOUNTED_RICCATI
)
"""Every variant, grouped by function in the notebook's order within each group."""

CORRECT_VARIANTS: tuple[Variant, ...] = tuple(v for v in VARIANTS if v.correct)
WRONG_VARIANTS: tuple[Variant, ...] = tuple(v for v in VARIANTS if not v.correct)
