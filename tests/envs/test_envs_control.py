"""The optimal-control systems of ``envs.control``: their Jacobians and cost gradients against
central finite differences and against torch autograd of an independent torch implementation,
at many random points."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from envs.control import SYSTEMS, EarthMoon, LinearQuadratic

N_POINTS = 200
H = 1e-6  # central differences: truncation ~H², rounding ~1e-16/H


def earth_moon_points(seed: int, count: int = N_POINTS):
    """(x, u) pairs with the craft at least 0.15 from either body, where gravity is smooth."""
    rng = np.random.default_rng(seed)
    points = []
    while len(points) < count:
        q = rng.uniform(-1.6, 1.6, size=2)
        if min(np.linalg.norm(q), np.linalg.norm(q - [1.0, 0.0])) < 0.15:
            continue
        x = np.concatenate([q, rng.normal(scale=1.0, size=2)])
        points.append((x, rng.normal(scale=0.5, size=2)))
    return points


def random_lq(rng: np.random.Generator) -> tuple[LinearQuadratic, dict]:
    """A random LQ system; the weights are not symmetric half of the time."""
    n, m = int(rng.integers(1, 5)), int(rng.integers(1, 4))
    matrices = {"A": rng.normal(size=(n, n)), "B": rng.normal(size=(n, m)),
                "Q": rng.normal(size=(n, n)), "R": rng.normal(size=(m, m)),
                "Q_T": rng.normal(size=(n, n))}
    if rng.random() < 0.5:
        for name in ("Q", "R", "Q_T"):
            matrices[name] = matrices[name] @ matrices[name].T
    return LinearQuadratic(**matrices), matrices


def lq_cases(seed: int, count: int = 60):
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(count):
        system, matrices = random_lq(rng)
        x = rng.normal(size=system.state_dim)
        u = rng.normal(size=system.control_dim)
        cases.append((system, matrices, x, u))
    return cases


def numeric_jacobian(function, x: np.ndarray) -> np.ndarray:
    """∂function/∂x by central differences, shape (outputs, len(x)); scalars give (len(x),)."""
    columns = []
    for j in range(len(x)):
        step = np.zeros_like(x)
        step[j] = H
        columns.append((np.asarray(function(x + step)) - np.asarray(function(x - step)))
                       / (2 * H))
    return np.stack(columns, axis=-1)


# The torch versions, written from the lecture's formulas independently of envs.control.

def torch_earth_moon(x_target: np.ndarray, alpha: float, beta: float):
    q_E, q_M = torch.tensor([[0.0, 0.0], [1.0, 0.0]], dtype=torch.float64)
    target = torch.tensor(x_target, dtype=torch.float64)

    def f(x, u):
        q, v = x[:2], x[2:]
        dE, dM = q - q_E, q - q_M
        return torch.cat([v, -1.0 * dE / dE.norm() ** 3 - 0.012 * dM / dM.norm() ** 3 + u])

    def running(x, u):
        return 0.5 * (u ** 2).sum()

    def l_T(x):
        return (0.5 * alpha * ((x[:2] - target[:2]) ** 2).sum()
                + 0.5 * beta * ((x[2:] - target[2:]) ** 2).sum())

    return f, running, l_T


def torch_lq(matrices: dict):
    A, B, Q, R, Q_T = (torch.tensor(matrices[k], dtype=torch.float64)
                       for k in ("A", "B", "Q", "R", "Q_T"))
    return (lambda x, u: A @ x + B @ u,
            lambda x, u: 0.5 * (x @ Q @ x + u @ R @ u),
            lambda x: 0.5 * x @ Q_T @ x)


def autograd(function, *arrays: np.ndarray):
    """The Jacobian (or gradient) of ``function`` with respect to each of ``arrays``."""
    tensors = tuple(torch.tensor(a, dtype=torch.float64) for a in arrays)
    jacobians = torch.autograd.functional.jacobian(function, tensors)
    return [j.numpy() for j in jacobians]


def assert_derivatives(system, torch_f, torch_l, torch_l_T, x, u, label: str) -> None:
    got = {"f_x": system.f_x(x, u), "f_u": system.f_u(x, u), "l_x": system.l_x(x, u),
           "l_u": system.l_u(x, u), "l_T_x": system.l_T_x(x)}
    n, m = len(x), len(u)
    shapes = {"f_x": (n, n), "f_u": (n, m), "l_x": (n,), "l_u": (m,), "l_T_x": (n,)}
    for name, value in got.items():
        assert np.asarray(value).shape == shapes[name], (label, name)
    by_differences = {
        "f_x": numeric_jacobian(lambda y: system.f(y, u), x),
        "f_u": numeric_jacobian(lambda w: system.f(x, w), u),
        "l_x": numeric_jacobian(lambda y: system.l(y, u), x),
        "l_u": numeric_jacobian(lambda w: system.l(x, w), u),
        "l_T_x": numeric_jacobian(system.l_T, x),
    }
    f_x, f_u = autograd(torch_f, x, u)
    l_x, l_u = autograd(torch_l, x, u)
    (l_T_x,) = autograd(torch_l_T, x)
    by_autograd = {"f_x": f_x, "f_u": f_u, "l_x": l_x, "l_u": l_u, "l_T_x": l_T_x}
    for name, value in got.items():
        scale = 1.0 + np.abs(by_autograd[name]).max()
        np.testing.assert_allclose(value, by_autograd[name], rtol=1e-12, atol=1e-12 * scale,
                                   err_msg=f"{label}: {name} against autograd")
        np.testing.assert_allclose(value, by_differences[name], rtol=1e-6, atol=1e-6 * scale,
                                   err_msg=f"{label}: {name} against finite differences")
    tx, tu = torch.tensor(x), torch.tensor(u)
    np.testing.assert_allclose(system.f(x, u), torch_f(tx, tu).numpy(), rtol=1e-13, atol=1e-13)
    assert system.l(x, u) == pytest.approx(float(torch_l(tx, tu)), rel=1e-13, abs=1e-13)
    assert system.l_T(x) == pytest.approx(float(torch_l_T(tx)), rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("weights", [(50.0, 10.0), (1.0, 0.0), (3.5, 7.25)])
def test_earth_moon_derivatives_match_autograd_and_finite_differences(weights):
    """Are EarthMoon's f_x, f_u, l_x, l_u and l_T_x the derivatives of f, ℓ and ℓ_T, at 200
    random states (away from the two bodies) and thrusts, against autograd and differences?"""
    alpha, beta = weights
    rng = np.random.default_rng(7)
    for i, (x, u) in enumerate(earth_moon_points(seed=int(alpha * 100 + beta))):
        target = rng.normal(size=4)
        system = EarthMoon(target, alpha=alpha, beta=beta)
        assert_derivatives(system, *torch_earth_moon(target, alpha, beta), x, u,
                           f"point #{i}: x = {x}, u = {u}")


def test_linear_quadratic_derivatives_match_autograd_and_finite_differences():
    """Are LinearQuadratic's Jacobians and cost gradients right for 60 random systems of
    1–4 states and 1–3 controls, with symmetric and non-symmetric weights?"""
    for i, (system, matrices, x, u) in enumerate(lq_cases(seed=11)):
        assert_derivatives(system, *torch_lq(matrices), x, u, f"LQ system #{i}")


def test_earth_moon_matches_the_lecture():
    """Do the bodies, masses and costs sit where the lecture puts them?"""
    x0 = np.array([0.9, 0.1, 0.0, 1.05])
    system = EarthMoon(x0)
    assert (system.alpha, system.beta) == (50.0, 10.0)
    assert (system.mu_E, system.mu_M, system.q_E, system.q_M) == (1.0, 0.012, (0, 0), (1, 0))
    assert (system.state_dim, system.control_dim) == (4, 2)
    # Gravity: at q = (0.5, 0), the Earth pulls with 1/0.25 and the Moon with 0.012/0.25.
    x = np.array([0.5, 0.0, 0.3, -0.2])
    np.testing.assert_allclose(system.f(x, [0.1, 0.2]), [0.3, -0.2, -4 + 0.048 + 0.1, 0.2],
                               rtol=1e-14)
    assert system.l(x, [3.0, 4.0]) == 12.5
    assert system.l_T(x0) == 0.0
    assert system.l_T(x0 + [1, 0, 0, 2]) == pytest.approx(25.0 + 20.0)
    np.testing.assert_array_equal(system.l_x(x, [3.0, 4.0]), np.zeros(4))


def test_linear_quadratic_values():
    """Are f = Ax + Bu, ℓ = ½(xᵀQx + uᵀRu) and ℓ_T = ½xᵀQ_Tx what LinearQuadratic computes?"""
    system = LinearQuadratic(A=[[0.0, 1.0], [-2.0, -0.5]], B=[[0.0], [1.0]],
                             Q=np.diag([2.0, 1.0]), R=[[0.5]], Q_T=np.eye(2) * 3)
    x, u = np.array([1.0, -2.0]), np.array([4.0])
    np.testing.assert_allclose(system.f(x, u), [-2.0, -2.0 + 1.0 + 4.0])
    assert system.l(x, u) == pytest.approx(0.5 * (2 + 4 + 8))
    assert system.l_T(x) == pytest.approx(7.5)
    assert (system.state_dim, system.control_dim) == (2, 1)


def test_systems_copy_their_inputs_and_stay_unchanged():
    """Does a system keep its own read-only copy, so that a caller changing an array later (or
    an algorithm writing into a Jacobian it got) leaves the system as it was?"""
    A = np.eye(2)
    system = LinearQuadratic(A, np.ones((2, 1)), np.eye(2), np.eye(1), np.eye(2))
    A[0, 0] = 5.0
    jacobian = system.f_x(np.zeros(2), np.zeros(1))
    jacobian[:] = 7.0
    np.testing.assert_array_equal(system.f_x(np.zeros(2), np.zeros(1)), np.eye(2))
    target = np.array([0.9, 0.1, 0.0, 1.05])
    moon = EarthMoon(target)
    target[0] = 0.0
    moon.f_u(target, np.zeros(2))[:] = 3.0
    assert moon.l_T([0.9, 0.1, 0.0, 1.05]) == 0.0
    np.testing.assert_array_equal(moon.f_u(target, np.zeros(2))[2:], np.eye(2))
    with pytest.raises(ValueError):
        system.A[0, 0] = 1.0


def test_systems_accept_lists_and_return_float64():
    """Do the methods take lists as well as arrays, and return float64 arrays and floats?"""
    for system, x, u in ((EarthMoon([0.9, 0.1, 0.0, 1.05]), [0.5, 0.5, 0.0, 1.0], [0.1, 0.0]),
                         (LinearQuadratic([[1.0]], [[2.0]], [[1.0]], [[1.0]], [[1.0]]), [1.0],
                          [2.0])):
        for name in ("f", "f_x", "f_u", "l_x", "l_u"):
            assert getattr(system, name)(x, u).dtype == np.float64, name
        assert system.l_T_x(x).dtype == np.float64
        assert isinstance(system.l(x, u), float) and isinstance(system.l_T(x), float)


@pytest.mark.parametrize("kwargs, message", [
    ({"A": np.ones((2, 3))}, "A has shape (2, 3)"),
    ({"B": np.ones((3, 1))}, "B has shape (3, 1)"),
    ({"R": np.ones((2, 2))}, "R has shape (2, 2)"),
    ({"Q_T": np.ones(2)}, "Q_T has shape (2,)"),
    ({"Q": [[1.0, np.nan], [0.0, 1.0]]}, "Q holds NaN"),
    ({"A": "matrix"}, "A must be a float array"),
])
def test_linear_quadratic_rejects_malformed_matrices(kwargs, message):
    """Does a malformed LQ system fail at once with a message that names the matrix?"""
    matrices = {"A": np.eye(2), "B": np.ones((2, 1)), "Q": np.eye(2), "R": np.eye(1),
                "Q_T": np.eye(2), **kwargs}
    with pytest.raises(ValueError, match=rf"LinearQuadratic: {message}".replace("(", r"\(")
                       .replace(")", r"\)")):
        LinearQuadratic(**matrices)


def test_earth_moon_rejects_a_target_of_the_wrong_shape():
    """Does EarthMoon refuse a target that is not a 4-vector (q*, v*)?"""
    with pytest.raises(ValueError, match="x_target has shape"):
        EarthMoon([0.9, 0.1])


def test_systems_are_named_for_the_grader():
    """Does SYSTEMS hold each system under the name the grader's Control spec uses?"""
    assert SYSTEMS == {"EarthMoon": EarthMoon, "LinearQuadratic": LinearQuadratic}
