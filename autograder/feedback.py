"""What the suites use to compare a submission's values and to say what went wrong.

Every failure a suite raises is a :class:`GradingFailure`: its message is the feedback a
student reads. It names the function, the input in the lecture's terms, the expected and the
received value (or the first place where they differ), and the likely mistake where a suite
recognised one. It never holds test code.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from autograder.boundary import Handle


class GradingFailure(AssertionError):
    """A check failed; the message is the student's feedback."""


@dataclass(frozen=True)
class Mistake:
    """A classic mistake: what it is, and the value a submission making it would return.

    ``value`` may be a function of no arguments computing it: it then runs only when a check
    fails, so an expensive mistake (another fixed point, a call of the reference) costs
    nothing while submissions pass.
    """

    description: str
    value: Any

    def computed(self) -> Any:
        return self.value() if callable(self.value) else self.value


def state_action(where: tuple) -> str:
    """Label an entry of a Q-table: ``x = 2, u = 1``."""
    return f"x = {where[0]}, u = {where[1]}"


def state(where: tuple) -> str:
    """Label an entry of a table over states: ``x = 2``."""
    return f"x = {where[0]}"


def subscript(number: int) -> str:
    """``12`` as ``₁₂``, for iterates such as Q₁₂."""
    return str(number).translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))


def fail(function: str, case: str, message: str) -> GradingFailure:
    return GradingFailure(f"{function} on {case}: {message}")


def as_array(value: Any, *, function: str, case: str, shape: tuple[int, ...] | None = None,
             what: str = "an array", integer: bool = False) -> np.ndarray:
    """``value`` as a float (or int) array of ``shape``; a failure names what was wrong."""
    if isinstance(value, Handle):
        raise fail(function, case, f"returned {value!r}, expected {what}")
    try:
        array = np.asarray(value)
    except (ValueError, TypeError):
        raise fail(function, case, f"returned a ragged {type(value).__name__}, expected {what}"
                   ) from None
    if array.dtype.kind not in "biuf":
        raise fail(function, case,
                   f"returned {_describe(value)}, expected {what} of numbers")
    if shape is not None and array.shape != tuple(shape):
        raise fail(function, case, f"returned shape {array.shape}, expected {tuple(shape)}: {what}")
    if integer:
        if array.dtype.kind == "f":
            if not np.all(np.isfinite(array)) or not np.all(array == np.round(array)):
                raise fail(function, case, f"returned non-integer values, expected {what}")
        return array.astype(np.int64)
    return array.astype(np.float64)


def as_sequence(value: Any, *, function: str, case: str, what: str) -> list:
    """``value`` as a list of its entries: a list, a tuple, or an array along its first axis."""
    if isinstance(value, list | tuple):
        return list(value)
    if isinstance(value, np.ndarray) and value.ndim >= 1:
        return list(value)
    raise fail(function, case, f"returned {_describe(value)}, expected {what}")


def as_float(value: Any, *, function: str, case: str, what: str = "a number") -> float:
    array = as_array(value, function=function, case=case, what=what)
    if array.size != 1:
        raise fail(function, case, f"returned shape {array.shape}, expected {what}")
    return float(array.reshape(()))


def expect_close(got: Any, expected: Any, *, function: str, case: str,
                 atol: float = 1e-6, rtol: float = 1e-6, what: str = "an array",
                 mistakes: Iterable[Mistake] = (), labels: Callable[[tuple], str] | None = None
                 ) -> np.ndarray:
    """Check ``got`` against ``expected`` elementwise; name a recognised mistake if any."""
    expected = np.asarray(expected, dtype=np.float64)
    array = as_array(got, function=function, case=case, shape=expected.shape, what=what)
    close = np.isclose(array, expected, atol=atol, rtol=rtol)
    if np.all(close):
        return array
    message = _first_difference(array, expected, close, labels)
    hint = recognise(array, mistakes, atol=max(atol, 1e-6), rtol=max(rtol, 1e-6))
    if hint:
        message += f". Likely mistake: {hint}"
    if expected.size <= 24:
        message += f"\n  expected {_show(expected)}\n  got      {_show(array)}"
        _attach_comparison(array, expected, function=function, what=what, atol=atol, rtol=rtol)
    raise fail(function, case, message)


def _attach_comparison(array: np.ndarray, expected: np.ndarray, *, function: str, what: str,
                       atol: float, rtol: float) -> None:
    """A heatmap of a table beside the expected one, which the message shows too."""
    if expected.ndim not in (1, 2) or expected.size < 2 or not np.all(np.isfinite(array)):
        return
    from autograder.plugin import attach_figure

    over_states = "(x" in what
    attach_figure(kind="heatmap", title=f"{function}: {what}", student=array,
                  reference=expected, student_label="yours", reference_label="expected",
                  xlabel=("u" if expected.ndim == 2 else "x") if over_states else "",
                  ylabel="x" if over_states and expected.ndim == 2 else "",
                  atol=atol, rtol=rtol)


def recognise(array: np.ndarray, mistakes: Iterable[Mistake], *, atol: float, rtol: float
              ) -> str | None:
    for mistake in mistakes:
        candidate = np.asarray(mistake.computed(), dtype=np.float64)
        if candidate.shape == array.shape and np.allclose(array, candidate, atol=atol, rtol=rtol):
            return mistake.description
    return None


def expect_equal_ints(got: Any, expected: Any, *, function: str, case: str,
                      what: str = "an array of integers", mask: Any = None,
                      labels: Callable[[tuple], str] | None = None) -> np.ndarray:
    expected = np.asarray(expected)
    array = as_array(got, function=function, case=case, shape=expected.shape, what=what,
                     integer=True)
    same = array == expected
    if mask is not None:
        same |= ~np.asarray(mask, dtype=bool)
    if np.all(same):
        return array
    raise fail(function, case, _first_difference(array, expected, same, labels))


def _first_difference(array: np.ndarray, expected: np.ndarray, same: np.ndarray,
                      labels: Callable[[tuple], str] | None) -> str:
    where = tuple(int(i) for i in np.argwhere(~same)[0])
    place = labels(where) if labels else (f"[{', '.join(map(str, where))}]" if where else "")
    count = int(np.sum(~same))
    text = (f"at {place} expected {_num(expected[where])}, got {_num(array[where])}"
            if place else f"expected {_num(expected[where])}, got {_num(array[where])}")
    if count > 1:
        text += f" ({count} of {same.size} entries differ)"
    return text


def _num(value: Any) -> str:
    value = float(value)
    return f"{value:.6g}"


def _show(array: np.ndarray) -> str:
    return np.array2string(np.asarray(array), precision=4, suppress_small=True,
                           separator=", ").replace("\n", "\n" + " " * 11)


def _describe(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of dtype {value.dtype}"
    return f"a {type(value).__name__}"
