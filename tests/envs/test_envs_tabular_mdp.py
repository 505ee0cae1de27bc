# Test docstrings are the questions the tests answer, so they end in '?'.
# ruff: noqa: D400
"""Validation of TabularMDP: bad models are refused with ValueError, good ones are frozen."""

import dataclasses

import numpy as np
import pytest

from envs import TabularMDP


def _two_state_chain() -> dict[str, np.ndarray]:
    """State 0 moves to the terminal state 1 with reward 1, under either of 2 actions."""
    P = np.zeros((2, 2, 2))
    P[0, :, 1] = 1.0
    P[1, :, 1] = 1.0
    R = np.zeros_like(P)
    R[0, :, 1] = 1.0
    return {"P": P, "R": R, "terminal": np.array([False, True])}


def test_valid_model_is_accepted() -> None:
    """Does a valid model build, with the right sizes and ρ = Σ_x' P R?"""
    mdp = TabularMDP(**_two_state_chain())
    assert (mdp.n_states, mdp.n_actions) == (2, 2)
    np.testing.assert_array_equal(mdp.rho, [[1.0, 1.0], [0.0, 0.0]])
    assert mdp.P.dtype == np.float64 and mdp.terminal.dtype == np.bool_


def test_arrays_are_read_only_copies() -> None:
    """Are P, R and terminal read-only copies, so the caller's arrays stay independent?"""
    arrays = _two_state_chain()
    mdp = TabularMDP(**arrays)
    arrays["P"][0, 0] = [0.5, 0.5]
    assert mdp.P[0, 0, 1] == 1.0
    for array in (mdp.P, mdp.R, mdp.terminal, mdp.rho):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        mdp.P = arrays["P"]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda a: a.update(P=a["P"][:, :, :1]), "P has shape"),
        (lambda a: a.update(P=a["P"][0]), "P has shape"),
        (lambda a: a.update(R=a["R"][:, :1]), "R has shape"),
        (lambda a: a.update(terminal=np.array([False, True, False])), "terminal has shape"),
        (lambda a: a.update(terminal=np.array([0, 1])), "bool array"),
    ],
)
def test_bad_shapes_are_refused(change, message: str) -> None:
    """Do mismatched shapes raise ValueError saying which array is wrong?"""
    arrays = _two_state_chain()
    change(arrays)
    with pytest.raises(ValueError, match=message):
        TabularMDP(**arrays)


def test_row_not_summing_to_one_is_refused() -> None:
    """Does a row P[x, u] that does not sum to 1 raise ValueError naming that row?"""
    arrays = _two_state_chain()
    arrays["P"][0, 1, 0] = 0.5
    with pytest.raises(ValueError, match=r"row P\[0, 1\] sums to 1.5"):
        TabularMDP(**arrays)


def test_row_within_tolerance_is_accepted() -> None:
    """Is a row that sums to 1 up to rounding (1e-12) still accepted?"""
    arrays = _two_state_chain()
    arrays["P"][0, 0, 1] += 1e-12
    assert TabularMDP(**arrays).n_states == 2


def test_negative_probability_is_refused() -> None:
    """Does a negative entry of P raise ValueError, even if its row sums to 1?"""
    arrays = _two_state_chain()
    arrays["P"][0, 0] = [-0.5, 1.5]
    with pytest.raises(ValueError, match="negative"):
        TabularMDP(**arrays)


def test_nan_is_refused() -> None:
    """Does a nan reward raise ValueError?"""
    arrays = _two_state_chain()
    arrays["R"][0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        TabularMDP(**arrays)


def test_terminal_state_that_can_be_left_is_refused() -> None:
    """Does a terminal state that does not loop on itself raise ValueError?"""
    arrays = _two_state_chain()
    arrays["P"][1, 0] = [1.0, 0.0]
    with pytest.raises(ValueError, match="state 1 is terminal"):
        TabularMDP(**arrays)


def test_rewarded_terminal_state_is_refused() -> None:
    """Does a terminal state whose self-loop earns a reward raise ValueError?"""
    arrays = _two_state_chain()
    arrays["R"][1, 1, 1] = 1.0
    with pytest.raises(ValueError, match="reward 0"):
        TabularMDP(**arrays)
