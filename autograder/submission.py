"""The grader's side of a worker: one notebook, run behind the boundary, answering calls.

A :class:`Submission` starts its worker lazily, runs the notebook's planned cells in it and
then forwards calls. When a cell hangs or kills the worker, the worker is restarted and the
notebook is run again without that cell, so that everything else still earns its points.
When a call hangs or kills the worker, that function's later tests fail at once with the
same message, and the worker is restarted for the other functions.
"""

from __future__ import annotations

import functools
import os
import select
import signal
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from autograder import boundary
from autograder.notebook import NotebookError, Plan, plan, read_notebook
from autograder.sandbox import Isolation, Limits, Sandboxed

REPO = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Timeouts:
    """Seconds a notebook may take: each cell, all cells, and a call by default."""

    cell: float = 60.0
    notebook: float = 300.0
    call: float = 30.0


class SubmissionError(Exception):
    """A call into the submission did not return a value; ``str()`` is feedback for people."""

    #: a short machine-readable cause: raised, missing, not_implemented, timeout, crashed, …
    cause = "error"


class StudentError(SubmissionError):
    cause = "raised"

    def __init__(self, function: str, type_name: str, message: str, traceback: str):
        self.function, self.type_name, self.message, self.traceback = (
            function, type_name, message, traceback)
        text = f"{function} raised {type_name}: {message}"
        if traceback:
            text += f"\n{traceback}"
        super().__init__(text)


class NotImplementedInSubmission(SubmissionError):
    cause = "not_implemented"

    def __init__(self, function: str):
        self.function = function
        super().__init__(
            f"{function} is not implemented yet: it still raises NotImplementedError. "
            "Replace `raise NotImplementedError()` with your code."
        )


class MissingFunction(SubmissionError):
    cause = "missing"


class CallTimeout(SubmissionError):
    cause = "timeout"


class WorkerCrashed(SubmissionError):
    cause = "crashed"


class ProtocolViolation(SubmissionError):
    cause = "protocol"


@dataclass
class CellReport:
    index: int
    status: str  # "ok", "error", "timeout", "crashed"
    error: dict | None = None
    refused: list[str] = field(default_factory=list)
    seconds: float = 0.0


class Submission:
    """A notebook behind the boundary."""

    def __init__(self, path: str | Path, *, label: str = "your notebook",
                 limits: Limits | None = None, isolation: Isolation | None = None,
                 timeouts: Timeouts | None = None):
        self.path = Path(path)
        self.label = label
        self.limits = limits or Limits()
        isolation = isolation or Isolation()
        # The worker reads its interpreter, its packages and the course's code: envs/ and the
        # grader (the hidden parts of which the grading room hides).
        code = (str(REPO / "autograder"), str(REPO / "envs"), sys.prefix, sys.base_prefix,
                *[p for p in sys.path if _installed_code(p)])
        self.isolation = replace(isolation, expose=isolation.expose + code)
        self.timeouts = timeouts or Timeouts()
        self.broken: str | None = None
        self.plan: Plan | None = None
        try:
            self.plan = plan(read_notebook(self.path), self.path)
        except NotebookError as error:
            self.broken = str(error)
        self.cells: dict[int, CellReport] = {}
        self.skip: set[int] = set()
        self.failed_functions: dict[str, SubmissionError] = {}
        self.notes: list[str] = []
        self.starts = 0
        self.generation = 0
        self.notebook_seconds = 0.0
        self.call_seconds = 0.0
        self._box: Sandboxed | None = None
        self._running: float | None = None  # when the cells started running, until they ran
        self._outputs: list[str] = []

    # -- the worker's life -----------------------------------------------------------------

    def _spawn(self) -> None:
        requests_r, requests_w = os.pipe()
        responses_r, responses_w = os.pipe()
        env = {
            "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
            "MPLBACKEND": "Agg",
            "PYTHONDONTWRITEBYTECODE": "1",
            "PYTHONHASHSEED": "0",
            "AUTOGRADER_GRADING": "1",
            "OMP_NUM_THREADS": "1",
            "OPENBLAS_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
            "LANG": "C.UTF-8",
            "PYTHONPATH": str(REPO),
        }
        for name in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "VIRTUAL_ENV"):
            if name in os.environ:
                env[name] = os.environ[name]
        command = [sys.executable, "-m", "autograder.worker", str(requests_r), str(responses_w)]
        try:
            self._box = Sandboxed(command, limits=self.limits, isolation=self.isolation,
                                  pass_fds=(requests_r, responses_w), env=env,
                                  private={"HOME": "", "MPLCONFIGDIR": ".matplotlib"},
                                  seed=matplotlib_cache())
        finally:
            os.close(requests_r)
            os.close(responses_w)
        self._requests = requests_w
        self._responses = responses_r
        self.starts += 1
        self.generation += 1

    def _stop(self) -> None:
        if self._box is None:
            return
        for fd in (self._requests, self._responses):
            try:
                os.close(fd)
            except OSError:
                pass
        self._box.close()
        self._outputs.append(self._box.output.text())
        self._box = None

    def close(self) -> None:
        if self._box is not None and self._box.alive():
            try:
                os.write(self._requests, boundary.dumps({"op": "bye"}))
            except OSError:
                pass
        self._stop()

    @property
    def isolation_mode(self) -> str:
        return self.isolation.resolved()

    def output(self) -> str:
        """What the notebook printed, across every run of its worker (capped)."""
        parts = self._outputs + ([self._box.output.text()] if self._box else [])
        return "\n".join(p for p in parts if p)

    def start(self) -> None:
        """Start running the notebook's cells in a worker, without waiting for them.

        Workers are started from the grader's main thread only: bubblewrap's
        ``--die-with-parent`` follows the thread that started it.
        """
        if self.broken or self._box is not None:
            return
        self._launch()

    def _launch(self) -> None:
        left = self.timeouts.notebook - self.notebook_seconds
        if left <= 0:
            raise SubmissionError(
                f"{self.label} used up its {self.timeouts.notebook:.0f} s for running its "
                "cells, so nothing more of it can be graded")
        cells = [c for c in self.plan.cells if c.index not in self.skip]
        self._spawn()
        self._running = time.monotonic()
        self._send({"op": "run", "cells": [{"index": c.index, "source": c.source}
                                           for c in cells]})

    def ready(self) -> None:
        """Run the notebook's cells in a worker, if that is not done already, and wait."""
        if self.broken:
            raise SubmissionError(self.broken)
        if self._box is not None and self._box.alive() and self._running is None:
            return
        if self._box is None or not self._box.alive():
            self._stop()
            self._launch()
        while True:
            left = self.timeouts.notebook - self.notebook_seconds
            try:
                outcome = self._run_events(self._running + left - time.monotonic())
            finally:
                self.notebook_seconds += time.monotonic() - self._running
                self._running = None
            if outcome is None:
                return
            self.skip.add(outcome)
            self._stop()
            self._launch()

    def _run_events(self, budget: float) -> int | None:
        """Read cell events; return the index of a cell that hung or crashed, else None."""
        deadline = time.monotonic() + budget
        current, cell_started = None, time.monotonic()
        while True:
            cell_deadline = min(deadline, cell_started + self.timeouts.cell)
            try:
                event = self._receive(cell_deadline)
            except CallTimeout:
                if current is None:
                    raise SubmissionError(f"{self.label} did not start in time") from None
                self._box.kill("timeout")
                limit = min(self.timeouts.cell, budget)
                self.cells[current] = CellReport(current, "timeout", seconds=limit)
                self.notes.append(f"cell {current} did not finish within {limit:.0f} s and was "
                                  "stopped; the notebook was run again without it")
                return current
            except (WorkerCrashed, ProtocolViolation) as error:
                if current is None:
                    raise
                self.cells[current] = CellReport(current, "crashed")
                self.notes.append(f"cell {current} stopped the notebook ({error}); the "
                                  "notebook was run again without it")
                return current
            kind = event.get("event")
            if kind == "cell_start":
                current, cell_started = _int(event.get("index")), time.monotonic()
            elif kind == "cell_done":
                index = _int(event.get("index"))
                refused = [str(r)[:200] for r in event.get("refused", [])][:20]
                error = _error_fields(event["error"]) if "error" in event else None
                self.cells[index] = CellReport(index, "error" if error else "ok", error,
                                               refused, time.monotonic() - cell_started)
                current = None
            elif kind == "ran":
                return None
            else:
                raise ProtocolViolation(f"the worker sent an unexpected event {kind!r}")

    # -- pipes -----------------------------------------------------------------------------

    def _send(self, message: dict) -> None:
        data = boundary.dumps(message)
        try:
            view = memoryview(data)
            while view:
                written = os.write(self._requests, view)
                view = view[written:]
        except (BrokenPipeError, OSError):
            raise self._crashed() from None

    def _receive(self, deadline: float) -> dict:
        header = self._read(4, deadline)
        try:
            length = boundary.parse_header(header)
            message = boundary.loads(self._read(length, deadline))
        except boundary.BoundaryError as error:
            self._box.kill("protocol")
            raise ProtocolViolation(f"the worker sent a malformed message ({error})") from None
        if not isinstance(message, dict):
            self._box.kill("protocol")
            raise ProtocolViolation("the worker sent a malformed message")
        return message

    def _read(self, count: int, deadline: float) -> bytes:
        chunks, left = [], count
        while left:
            wait = deadline - time.monotonic()
            if wait <= 0:
                raise CallTimeout("timeout")
            ready, _, _ = select.select([self._responses], [], [], min(wait, 0.5))
            if not ready:
                if not self._box.alive() and not select.select([self._responses], [], [], 0)[0]:
                    raise self._crashed()
                continue
            chunk = os.read(self._responses, min(left, 1 << 20))
            if not chunk:
                raise self._crashed()
            chunks.append(chunk)
            left -= len(chunk)
        return b"".join(chunks)

    def _crashed(self) -> WorkerCrashed:
        box = self._box
        try:
            box.process.wait(timeout=2)
        except Exception:  # noqa: BLE001
            box.kill()
        reason = box.stopped_for
        if reason == "memory":
            text = f"it used more than {self.limits.memory_bytes / 2**30:.1f} GiB of memory"
        elif reason == "output":
            text = f"it printed more than {self.limits.flood_bytes // 2**20} MiB of output"
        elif reason == "processes":
            text = f"it started more than {self.limits.processes} processes"
        else:
            code = box.process.returncode
            if code is not None and code < 0:
                name = signal.Signals(-code).name if -code in signal.valid_signals() else "?"
                text = f"the process was killed by signal {-code} ({name})"
                if -code == signal.SIGKILL:
                    text += ", perhaps by the system for running out of memory"
            elif code is not None and code > 128 and code - 128 in signal.valid_signals():
                text = (f"the process was killed by signal {code - 128} "
                        f"({signal.Signals(code - 128).name})")
            else:
                text = f"the process exited with status {code}"
        return WorkerCrashed(text)

    # -- calls -----------------------------------------------------------------------------

    def call(self, name: str, args: tuple = (), kwargs: dict | None = None, *,
             timeout: float | None = None, grad: list[str] | None = None,
             keep: bool = False) -> Any:
        """Call the notebook's ``name`` in the worker and return the value it returned.

        With ``keep``, the value stays in the worker and a :class:`~autograder.boundary.Handle`
        comes back: pass it to later calls instead of sending a large value again.
        """
        if name in self.failed_functions:
            raise type(self.failed_functions[name])(
                f"{self.failed_functions[name]} (on an earlier test; its remaining tests were "
                "not run)")
        self.ready()
        self._check_handles(args, kwargs)
        request = {"op": "call", "name": name,
                   "args": boundary.encode(list(args)),
                   "kwargs": boundary.encode(dict(kwargs or {})),
                   "grad": grad, "keep": keep}
        return self._exchange(name, request, timeout)

    def _check_handles(self, args: tuple, kwargs: dict | None) -> None:
        for value in (*args, *(kwargs or {}).values()):
            if isinstance(value, boundary.Handle) and (
                    value._owner is not self or value.generation != self.generation):
                raise WorkerCrashed(f"the {value.type_name} passed in is gone: it was kept by "
                                    "another worker, or its worker was stopped")

    def call_handle(self, handle: boundary.Handle, args: tuple, kwargs: dict,
                    timeout: float | None = None) -> Any:
        label = f"the {handle.type_name} that was returned"
        if handle.generation != self.generation or self._box is None or not self._box.alive():
            raise WorkerCrashed(f"{label} is gone: its worker was stopped")
        request = {"op": "call_handle", "id": handle.id,
                   "args": boundary.encode(list(args)),
                   "kwargs": boundary.encode(dict(kwargs or {}))}
        return self._exchange(label, request, timeout)

    def map_handle(self, handle: boundary.Handle, batch: list[tuple],
                   timeout: float | None = None) -> list:
        """``[handle(*args) for args in batch]``, run in the worker in one exchange."""
        label = f"the {handle.type_name} that was returned"
        if handle.generation != self.generation or self._box is None or not self._box.alive():
            raise WorkerCrashed(f"{label} is gone: its worker was stopped")
        request = {"op": "map_handle", "id": handle.id,
                   "batch": boundary.encode([list(args) for args in batch])}
        values = self._exchange(label, request, timeout)
        if not isinstance(values, list) or len(values) != len(batch):
            raise ProtocolViolation(f"{label} answered a batch of {len(batch)} calls with "
                                    "something else")
        return values

    def _exchange(self, name: str, request: dict, timeout: float | None) -> Any:
        limit = self.timeouts.call if timeout is None else timeout
        started = time.monotonic()
        try:
            self._send(request)
            reply = self._receive(started + limit)
        except CallTimeout:
            self._box.kill("timeout")
            self._stop()
            error = CallTimeout(f"{name} did not return within {limit:g} s and was stopped "
                                "(an infinite loop, or a stopping rule that never fires?)")
            self.failed_functions.setdefault(name, error)
            raise error from None
        except WorkerCrashed as error:
            self._stop()
            failure = WorkerCrashed(f"calling {name} stopped the notebook: {error}")
            self.failed_functions.setdefault(name, failure)
            raise failure from None
        finally:
            self.call_seconds += time.monotonic() - started
        return self._value(name, reply)

    def _value(self, name: str, reply: dict) -> Any:
        ok = reply.get("ok")
        if ok is True:
            generation = self.generation
            try:
                return boundary.decode_from_worker(
                    reply.get("value"),
                    make_handle=lambda i, t: boundary.Handle(self, i, t, generation))
            except boundary.BoundaryError as error:
                raise ProtocolViolation(
                    f"{name} returned a value that cannot be graded: {error}") from None
        if ok is not False or not isinstance(reply.get("error"), dict):
            self._box.kill("protocol")
            self._stop()
            raise ProtocolViolation("the worker sent a malformed reply")
        error = _error_fields(reply["error"])
        kind = error["type"]
        if kind == "MissingFunction":
            raise MissingFunction(self._missing_message(name))
        if kind == "NotImplementedError":
            raise NotImplementedInSubmission(name)
        if kind in ("ProtocolError", "BoundaryError"):
            raise ProtocolViolation(f"{name}: {error['message']}")
        if kind == "NotCallable":
            raise MissingFunction(f"{error['message']}, not a function")
        raise StudentError(name, kind, error["message"], error["traceback"])

    def _missing_message(self, name: str) -> str:
        cell = self.plan.defining_cell(name) if self.plan else None
        if cell is None:
            return f"{self.label} defines no function named {name}"
        report = self.cells.get(cell.index)
        if report is not None and report.status == "error":
            err = report.error
            return (f"{name} is not defined: cell {cell.index}, which defines it, raised "
                    f"{err['type']}: {err['message']}")
        if report is not None and report.status in ("timeout", "crashed"):
            return f"{name} is not defined: cell {cell.index}, which defines it, was stopped"
        return f"{name} is not defined after running {self.label}"

    def cell_notes(self) -> list[str]:
        """What a student should know about how their cells ran."""
        notes = []
        for index in sorted(self.cells):
            report = self.cells[index]
            if report.status == "error":
                notes.append(f"cell {index} raised {report.error['type']}: "
                             f"{report.error['message']}")
            for refused in report.refused:
                notes.append(f"cell {index}: {refused} was refused (shell escapes and "
                             "package installs do not run while grading)")
        return self.notes + notes  # a stopped cell first: it explains the errors after it


def _installed_code(path: str) -> bool:
    """Whether a ``sys.path`` entry is installed code, not the checkout (exposed in parts)."""
    if not path or not os.path.isdir(path):
        return False
    resolved = Path(path).resolve()
    return not resolved.is_relative_to(REPO) or resolved.is_relative_to(Path(sys.prefix).resolve())


def _int(value: Any) -> int:
    if type(value) is not int:
        raise ProtocolViolation("the worker sent a malformed event")
    return value


def _error_fields(error: Any) -> dict:
    if not isinstance(error, dict):
        raise ProtocolViolation("the worker sent a malformed error")
    return {key: str(error.get(key, ""))[:4000] for key in ("type", "message", "traceback")}


@functools.cache
def matplotlib_cache() -> dict[str, Path]:
    """The font list matplotlib builds on its first import, to seed every worker's ``/tmp``.

    A worker's ``/tmp`` starts empty, so each would spend most of a second listing the
    system's fonts. The grader's interpreter builds the list once per machine and matplotlib
    version, in its own cache folder, from no submission's code; workers get copies.
    """
    import importlib.metadata
    import subprocess
    import tempfile

    try:
        version = importlib.metadata.version("matplotlib")
    except importlib.metadata.PackageNotFoundError:
        return {}
    cache = (Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rlcourse"
             / f"matplotlib-{version}")
    found = sorted(cache.glob("fontlist-*.json"))
    if not found:
        try:
            cache.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=cache) as build:
                subprocess.run([sys.executable, "-c", "import matplotlib.font_manager"],
                               env={"PATH": os.environ.get("PATH", "/usr/bin:/bin"),
                                    "HOME": build, "MPLCONFIGDIR": build,
                                    "MPLBACKEND": "Agg"},
                               capture_output=True, timeout=120, check=True)
                for made in Path(build).glob("fontlist-*.json"):
                    os.replace(made, cache / made.name)  # atomic: graders may race here
        except (OSError, subprocess.SubprocessError):
            return {}
        found = sorted(cache.glob("fontlist-*.json"))
    return {f".matplotlib/{path.name}": path for path in found}
