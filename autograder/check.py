"""``check("q_iteration_step")``: a function's public tests, run in the student's kernel.

The public tests are the same pytest functions the grader runs, but here ``student`` calls
the kernel's own functions. Values still make the codec's round trip, so a check sees what
the grader would see. While a notebook is being graded (``AUTOGRADER_GRADING=1``) a check
does nothing: the grader runs the public tests itself, behind the boundary.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from autograder import boundary
from autograder.notebook import ASSIGNMENTS
from autograder.plugin import Collector
from autograder.submission import MissingFunction, NotImplementedInSubmission, StudentError
from autograder.worker import build_spec, decode_kwargs, describe, with_gradients

SUITES = Path(__file__).resolve().parent / "suites"


class CheckFailed(AssertionError):
    """Some public checks failed; the printed summary says which and why."""

    def _render_traceback_(self) -> list[str]:  # IPython shows this instead of a traceback
        return [f"CheckFailed: {self}"]


class Kernel:
    """The student's own namespace, called the way the worker would call it."""

    def __init__(self, namespace: dict):
        self.namespace = namespace
        self._handles: dict[int, Any] = {}

    def _build(self, tag: str, node: dict) -> Any:
        return build_spec(tag, node, self._handles)

    def call(self, name: str, args: tuple, kwargs: dict, *, timeout: float | None = None,
             grad: list[str] | None = None, keep: bool = False) -> Any:
        target = self.namespace.get(name)
        if target is None:
            raise MissingFunction(f"{name} is not defined here yet: run the cell that defines it")
        return self._call(name, target, args, kwargs, grad, keep)

    def call_handle(self, handle: boundary.Handle, args: tuple, kwargs: dict) -> Any:
        return self._call(handle.type_name, self._handles[handle.id], args, kwargs, None)

    def map_handle(self, handle: boundary.Handle, batch: list[tuple],
                   timeout: float | None = None) -> list:
        """``[handle(*args) for args in batch]``, as the worker answers ``Handle.map``."""
        return [self.call_handle(handle, tuple(args), {}) for args in batch]

    def _call(self, name: str, target: Any, args: tuple, kwargs: dict, grad,
              keep: bool = False) -> Any:
        tensors: dict = {}
        live_args = boundary.decode_from_grader(boundary.encode(list(args)), build=self._build)
        live_kwargs = decode_kwargs(boundary.encode(dict(kwargs)), self._build, tensors)
        try:
            value = target(*live_args, **live_kwargs)
            if grad is not None:
                value = with_gradients(value, grad, tensors)
        except NotImplementedError:
            raise NotImplementedInSubmission(name) from None
        except Exception as error:  # noqa: BLE001 - reported like the grader reports it
            info = describe(error)
            raise StudentError(name, info["type"], info["message"], info["traceback"]) from None
        encoded = self._keep(value) if keep else boundary.encode(value, keep=self._keep)
        return boundary.decode_from_worker(
            encoded, make_handle=lambda i, t: boundary.Handle(self, i, t, 0))

    def _keep(self, value: Any) -> dict:
        handle_id = len(self._handles) + 1
        self._handles[handle_id] = value
        return {"$": "handle", "id": handle_id, "type": type(value).__name__}


class LocalCheck(Collector):
    """The plugin object of one ``check``: the kernel behind ``student``."""

    def __init__(self, namespace: dict, function: str):
        super().__init__(function)
        self.kernel = Kernel(namespace)

    def pytest_configure(self, config) -> None:
        config._autograder_session = self

    def student_backend(self) -> Kernel:
        return self.kernel

    def reference_backend(self):
        import pytest

        raise pytest.UsageError("public checks never use the reference solution")


def find_assignment(function: str, namespace: dict) -> str:
    """The assignment whose public suite checks ``function``."""
    session = os.environ.get("JPY_SESSION_NAME", "")
    candidates = [a for a in ASSIGNMENTS if _public_dir(a).is_dir()
                  and function in _functions_in(_public_dir(a))]
    for assignment in candidates:
        if assignment in session:
            return assignment
    if not candidates:
        raise ValueError(f"no public checks are named {function!r}; is it spelled as in the "
                         "assignment?")
    return max(candidates, key=lambda a: sum(f in namespace for f in _functions_in(
        _public_dir(a))))


def _public_dir(assignment: str) -> Path:
    return SUITES / assignment / "public"


def _functions_in(folder: Path) -> set[str]:
    found = set()
    for path in folder.glob("test_*.py"):
        text = path.read_text(encoding="utf-8")
        for part in text.split('mark.function("')[1:]:
            found.add(part.split('"', 1)[0])
    return found


def check(function: str, assignment: str | None = None, namespace: dict | None = None):
    """Run the public checks of ``function`` and print a short summary.

    Raises :class:`CheckFailed` when a check fails, so a grade cell fails too.
    """
    if os.environ.get("AUTOGRADER_GRADING") == "1":
        return None
    import pytest

    if namespace is None:
        namespace = _caller_namespace()
    assignment = assignment or find_assignment(function, namespace)
    plugin = LocalCheck(namespace, function)
    code = pytest.main(
        [str(_public_dir(assignment)), "-c", str(SUITES / "pytest.ini"),
         "--rootdir", str(SUITES), "-p", "no:terminal", "-p", "autograder.plugin",
         "-W", "ignore::DeprecationWarning"],
        plugins=[plugin],
    )
    cases = plugin.cases
    if code not in (0, 1) or not cases:
        raise RuntimeError(f"the public checks of {function} could not run (pytest exit {code})")
    failed = [c for c in cases if c.status != "passed"]
    print(summary(function, cases))
    show_figures(cases)
    if failed:
        raise CheckFailed(f"{len(failed)} of {len(cases)} public checks of {function} failed")
    return None


def show_figures(cases: list) -> None:
    """Draw the figures the checks attached (your values beside the lecture's) in the notebook."""
    from autograder.plots import show

    for case in cases:
        for spec in case.figures:
            try:
                show(spec)
            except Exception:  # noqa: BLE001 - a figure never hides the summary above
                pass


def summary(function: str, cases: list) -> str:
    failed = [c for c in cases if c.status != "passed"]
    checks = "1 public check" if len(cases) == 1 else f"{len(cases)} public checks"
    if not failed:
        return f"✓ {function}: {'the' if len(cases) == 1 else 'all'} {checks} passed"
    lines = [f"✗ {function}: {len(failed)} of {checks} failed"]
    for case in failed:
        question = case.name.split(": ", 1)[-1]
        lines.append(f"  ✗ {question}")
        lines.extend("      " + line for line in case.message.splitlines())
    return "\n".join(lines)


def _caller_namespace() -> dict:
    try:
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:  # pragma: no cover - IPython is a dependency
        shell = None
    if shell is not None:
        return shell.user_ns
    import __main__

    return vars(__main__)
