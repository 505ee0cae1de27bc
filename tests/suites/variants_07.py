"""Alternative implementations of assignment 07's graded functions, for testing the suites.

Each variant is the source of one notebook cell, appended to a copy of the solution notebook so
that its definition overrides the reference one; the copy is graded on its function's tests:

- a ``correct`` variant differs from the reference only in a legitimate way (lists, a loop
  that accumulates, the adjoints stored first, torch's own form of the Adam step) and must keep
  full marks on its function;
- a wrong variant makes one classic mistake, written in ``mistake``, and must lose marks.

Cells import numpy and define exactly one graded function; a ``direct_shooting`` variant uses
the notebook's ``adjoint_gradient`` (the reference one), except where its mistake lives in a
rollout of its own. Most wrong variants are a correct template with one line changed.

Which input exposes each wrong variant:

- the sweep's slips (no Δt, p̂_N = 0, p̂_t for p̂_{t+1}, no transpose): the gradient against
  autograd on random LQ systems (non-symmetric A) and Earth–Moon problems, relative accuracy 1e-6;
- the rollout's and the cost's slips: the lecture's numbers and the random controls;
- direct shooting's off-by-one costs or iterate, the missing bias correction, the ascent step
  and the lecture's in-place x₀: the exact comparison of the iterates.
"""

from __future__ import annotations

from variant import Variant, cell, edit

# --------------------------------------------------------------------------------------------
# euler_rollout
# --------------------------------------------------------------------------------------------

_ROLLOUT = cell(
    """
    import numpy as np


    def euler_rollout(system, x0, U, dt):
        U = np.asarray(U, dtype=np.float64)
        X = np.empty((len(U) + 1, len(x0)))
        X[0] = x0
        for t in range(len(U)):
            X[t + 1] = X[t] + dt * system.f(X[t], U[t])
        return X
    """
)

_ROLLOUTS = (
    Variant("euler_rollout_list_of_states", "euler_rollout", True, cell(
        """
        import numpy as np


        def euler_rollout(system, x0, U, dt):
            # A list of rows, each a new array; x updated in place on a copy of x0.
            x = np.array(x0, dtype=float)
            states = [x.copy()]
            for u in U:
                x += dt * system.f(x, u)
                states.append(x.copy())
            return [list(s) for s in states]
        """)),
    Variant("euler_rollout_no_dt", "euler_rollout", False,
            edit(_ROLLOUT, "X[t] + dt * system.f(X[t], U[t])", "X[t] + system.f(X[t], U[t])"),
            "x_{t+1} = x_t + f(x_t, u_t), without Δt"),
    Variant("euler_rollout_same_array_every_row", "euler_rollout", False, cell(
        """
        import numpy as np


        def euler_rollout(system, x0, U, dt):
            # Appends the same array each step: every row ends up as x_N.
            x = np.array(x0, dtype=float)
            states = [x]
            for u in U:
                x += dt * system.f(x, u)
                states.append(x)
            return np.array(states)
        """), "appends one array updated in place, so every row is the last state"),
    Variant("euler_rollout_next_control", "euler_rollout", False,
            edit(_ROLLOUT, "system.f(X[t], U[t])", "system.f(X[t], U[min(t + 1, len(U) - 1)])"),
            "pairs x_t with u_{t+1}"),
    Variant("euler_rollout_float32", "euler_rollout", False,
            edit(_ROLLOUT, "X = np.empty((len(U) + 1, len(x0)))",
                  "X = np.empty((len(U) + 1, len(x0)), dtype=np.float32)"),
            "stores the states in float32 (07 demands float64)"),
)

# --------------------------------------------------------------------------------------------
# shooting_cost
# --------------------------------------------------------------------------------------------

_COST = cell(
    """
    import numpy as np


    def shooting_cost(system, x0, U, dt):
        U = np.asarray(U, dtype=np.float64)
        X = euler_rollout(system, x0, U, dt)
        running = sum(system.l(X[t], U[t]) for t in range(len(U)))
        return dt * running + system.l_T(X[-1])
    """
)

_COSTS = (
    Variant("shooting_cost_accumulated_in_the_rollout", "shooting_cost", True, cell(
        """
        import numpy as np


        def shooting_cost(system, x0, U, dt):
            # One loop that simulates and accumulates; returns a 0-d array.
            x, J = np.array(x0, dtype=float), 0.0
            for u in np.asarray(U, dtype=float):
                J += dt * system.l(x, u)
                x = x + dt * system.f(x, u)
            return np.array(J + system.l_T(x))
        """)),
    Variant("shooting_cost_no_dt", "shooting_cost", False,
            edit(_COST, "return dt * running + system.l_T(X[-1])",
                  "return running + system.l_T(X[-1])"), "Σ_t ℓ(x_t, u_t) without Δt"),
    Variant("shooting_cost_no_terminal_cost", "shooting_cost", False,
            edit(_COST, "return dt * running + system.l_T(X[-1])", "return dt * running"),
            "leaves out ℓ_T(x_N)"),
    Variant("shooting_cost_next_state", "shooting_cost", False,
            edit(_COST, "system.l(X[t], U[t])", "system.l(X[t + 1], U[t])"),
            "pairs u_t with x_{t+1} in the running cost"),
)

# --------------------------------------------------------------------------------------------
# adjoint_gradient
# --------------------------------------------------------------------------------------------

_ADJOINT = cell(
    """
    import numpy as np


    def adjoint_gradient(system, x0, U, dt):
        U = np.asarray(U, dtype=np.float64)
        X = euler_rollout(system, x0, U, dt)
        N = len(U)
        J = dt * sum(system.l(X[t], U[t]) for t in range(N)) + system.l_T(X[N])
        p = system.l_T_x(X[N])
        grad = np.empty_like(U)
        for t in reversed(range(N)):
            x, u = X[t], U[t]
            grad[t] = dt * (system.l_u(x, u) + system.f_u(x, u).T @ p)
            p = p + dt * (system.l_x(x, u) + system.f_x(x, u).T @ p)
        return J, grad
    """
)

_ADJOINTS = (
    Variant("adjoint_gradient_adjoints_stored_first", "adjoint_gradient", True, cell(
        """
        import numpy as np


        def adjoint_gradient(system, x0, U, dt):
            # All p̂_0 … p̂_N first (row vectors times f_x), then the gradient from them; lists.
            U = np.asarray(U, dtype=float)
            N = len(U)
            X = [np.array(x0, dtype=float)]
            for t in range(N):
                X.append(X[t] + dt * system.f(X[t], U[t]))
            P = [None] * (N + 1)
            P[N] = system.l_T_x(X[N])
            for t in range(N - 1, -1, -1):
                P[t] = P[t + 1] + dt * (system.l_x(X[t], U[t]) + P[t + 1] @ system.f_x(X[t], U[t]))
            grad = [list(dt * (system.l_u(X[t], U[t]) + P[t + 1] @ system.f_u(X[t], U[t])))
                    for t in range(N)]
            J = sum(dt * system.l(X[t], U[t]) for t in range(N)) + system.l_T(X[N])
            return (J, grad)
        """)),
    Variant("adjoint_gradient_no_dt_in_sweep", "adjoint_gradient", False,
            edit(_ADJOINT, "p = p + dt * (system.l_x(x, u) + system.f_x(x, u).T @ p)",
                  "p = p + (system.l_x(x, u) + system.f_x(x, u).T @ p)"),
            "forgets Δt in the sweep"),
    Variant("adjoint_gradient_no_dt_in_gradient", "adjoint_gradient", False,
            edit(_ADJOINT, "grad[t] = dt * (system.l_u(x, u) + system.f_u(x, u).T @ p)",
                  "grad[t] = system.l_u(x, u) + system.f_u(x, u).T @ p"),
            "forgets Δt in the gradient"),
    Variant("adjoint_gradient_starts_from_zero", "adjoint_gradient", False,
            edit(_ADJOINT, "p = system.l_T_x(X[N])", "p = np.zeros(len(X[N]))"),
            "starts the sweep from p̂_N = 0"),
    Variant("adjoint_gradient_uses_p_t", "adjoint_gradient", False, edit(
        _ADJOINT,
        """        grad[t] = dt * (system.l_u(x, u) + system.f_u(x, u).T @ p)
        p = p + dt * (system.l_x(x, u) + system.f_x(x, u).T @ p)""",
        """        p = p + dt * (system.l_x(x, u) + system.f_x(x, u).T @ p)
        grad[t] = dt * (system.l_u(x, u) + system.f_u(x, u).T @ p)"""),
            "uses p̂_t in place of p̂_{t+1} in the gradient"),
    Variant("adjoint_gradient_drops_the_transpose", "adjoint_gradient", False,
            edit(_ADJOINT, "system.f_x(x, u).T @ p", "system.f_x(x, u) @ p"),
            "drops the transpose of f_x in the sweep"),
    Variant("adjoint_gradient_swapped_pair", "adjoint_gradient", False,
            edit(_ADJOINT, "return J, grad", "return grad, J"),
            "returns (grad, J)"),
)

# --------------------------------------------------------------------------------------------
# direct_shooting
# --------------------------------------------------------------------------------------------

_SHOOTING = cell(
    """
    import numpy as np


    def direct_shooting(system, x0, U0, dt, n_iters, lr, method="adam"):
        U = np.array(U0, dtype=np.float64)
        costs = []
        m, v = np.zeros_like(U), np.zeros_like(U)
        for k in range(1, n_iters + 1):
            J, g = adjoint_gradient(system, x0, U, dt)
            costs.append(J)
            if method == "gd":
                U = U - lr * g
            else:
                m = 0.9 * m + 0.1 * g
                v = 0.999 * v + 0.001 * g * g
                m_hat = m / (1 - 0.9 ** k)
                v_hat = v / (1 - 0.999 ** k)
                U = U - lr * m_hat / (np.sqrt(v_hat) + 1e-8)
        return U, costs
    """
)

_SHOOTINGS = (
    Variant("direct_shooting_torch_form_of_adam", "direct_shooting", True, cell(
        """
        import math

        import numpy as np


        def direct_shooting(system, x0, U0, dt, n_iters, lr, method="adam"):
            # Adam as torch.optim.Adam computes it: step size lr / (1 − β₁ᵏ), denominator
            # √v / √(1 − β₂ᵏ) + ε; the moments updated in place; costs as a tuple.
            U = np.array(U0, dtype=float)
            m, v = np.zeros_like(U), np.zeros_like(U)
            costs = []
            for k in range(1, n_iters + 1):
                J, g = adjoint_gradient(system, x0, U, dt)
                costs.append(float(J))
                if method == "gd":
                    U -= lr * g
                    continue
                m *= 0.9
                m += 0.1 * g
                v *= 0.999
                v += 0.001 * g * g
                denominator = np.sqrt(v) / math.sqrt(1 - 0.999 ** k) + 1e-8
                U -= (lr / (1 - 0.9 ** k)) * m / denominator
            return U, tuple(costs)
        """)),
    Variant("direct_shooting_costs_after_the_step", "direct_shooting", False, edit(
        _SHOOTING, "    return U, costs",
        "    return U, costs[1:] + [adjoint_gradient(system, x0, U, dt)[0]]"),
            "records J(U_{k+1}) instead of J(U_k)"),
    Variant("direct_shooting_returns_the_previous_iterate", "direct_shooting", False, edit(edit(
        _SHOOTING, "        J, g = adjoint_gradient(system, x0, U, dt)",
        "        previous = U\n        J, g = adjoint_gradient(system, x0, U, dt)"),
        "    return U, costs", "    return previous, costs"),
            "returns U_{n_iters − 1}"),
    Variant("direct_shooting_no_bias_correction", "direct_shooting", False, edit(edit(
        _SHOOTING, "m_hat = m / (1 - 0.9 ** k)", "m_hat = m"),
        "v_hat = v / (1 - 0.999 ** k)", "v_hat = v"),
            "Adam without the bias correction"),
    Variant("direct_shooting_swapped_betas", "direct_shooting", False, edit(edit(
        _SHOOTING, "m = 0.9 * m + 0.1 * g", "m = 0.999 * m + 0.001 * g"),
        "v = 0.999 * v + 0.001 * g * g", "v = 0.9 * v + 0.1 * g * g").replace(
            "m_hat = m / (1 - 0.9 ** k)", "m_hat = m / (1 - 0.999 ** k)").replace(
            "v_hat = v / (1 - 0.999 ** k)", "v_hat = v / (1 - 0.9 ** k)"),
            "Adam with β₁ and β₂ swapped"),
    Variant("direct_shooting_gradient_ascent", "direct_shooting", False,
            edit(_SHOOTING, "U = U - lr * g", "U = U + lr * g"), "steps up the gradient"),
    Variant("direct_shooting_moves_x0_in_place", "direct_shooting", False, cell(
        """
        import numpy as np


        def direct_shooting(system, x0, U0, dt, n_iters, lr, method="adam"):
            # The lecture's slip: x = x0; x += ... writes into x0, so each iteration starts
            # where the last one ended.
            def sweep(U):
                x = x0
                X = [x.copy()]
                for u in U:
                    x += dt * system.f(x, u)
                    X.append(x.copy())
                N = len(U)
                J = dt * sum(system.l(X[t], U[t]) for t in range(N)) + system.l_T(X[N])
                p, grad = system.l_T_x(X[N]), np.empty_like(U)
                for t in reversed(range(N)):
                    grad[t] = dt * (system.l_u(X[t], U[t]) + system.f_u(X[t], U[t]).T @ p)
                    p = p + dt * (system.l_x(X[t], U[t]) + system.f_x(X[t], U[t]).T @ p)
                return J, grad

            U = np.array(U0, dtype=np.float64)
            costs = []
            m, v = np.zeros_like(U), np.zeros_like(U)
            for k in range(1, n_iters + 1):
                J, g = sweep(U)
                costs.append(J)
                if method == "gd":
                    U = U - lr * g
                else:
                    m = 0.9 * m + 0.1 * g
                    v = 0.999 * v + 0.001 * g * g
                    U = U - lr * (m / (1 - 0.9 ** k)) / (np.sqrt(v / (1 - 0.999 ** k)) + 1e-8)
            return U, costs
        """), "moves x₀ in place, as the lecture's code does"),
)

VARIANTS: tuple[Variant, ...] = (*_ROLLOUTS, *_COSTS, *_ADJOINTS, *_SHOOTINGS)
