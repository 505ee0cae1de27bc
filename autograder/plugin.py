"""The pytest plugin that grades: markers, the ``student`` and ``reference`` fixtures, results.

Markers (registered here; suites run with ``--strict-markers``):

- ``@pytest.mark.function("q_iteration")``: the one graded function a test exercises. Its
  name must start with ``test_q_iteration``.
- ``@pytest.mark.points(3)``: what the test is worth.
- ``@pytest.mark.timeout(10)``: seconds each call into the submission may take.
- ``@pytest.mark.hidden``: a hidden test. Tests under a ``hidden/`` folder are hidden anyway.

Fixtures:

- ``student``: the submission behind the boundary; ``student.q_iteration(mdp, 0.5)`` runs in
  the worker and returns plain data (or a handle for a value that is not data).
  ``student.call_with_grad("loss", wrt=["log_probs"], log_probs=Tensor(...))`` returns the
  value of a torch scalar and its gradients.
- ``reference``: the solution notebook, loaded the same way.
- ``credit``: partial credit; ``credit.award(k, n)`` before a failure keeps k/n of the points.
- ``each``: ``each(cases, check)`` checks many inputs, keeping partial credit for those right.
- ``figure``: ``figure({"kind": "heatmap", ...})`` attaches a figure to the test's result,
  the same as :func:`attach_figure`, which helpers without the fixture can call.

Figures: a figure is a spec of plain data (kinds and fields in :mod:`autograder.plots`); the
HTML report and ``check()`` in a notebook draw it. A hidden test's figures are kept only when
it fails, so show in them no more than the failure message says.

The same tests run in two settings: grading (``--submission``), where both fixtures are
workers, and ``autograder.check`` in a student's kernel, where ``student`` calls the
kernel's own functions and ``reference`` is not available (public tests never need it).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest

from autograder.results import Case, Result

MARKERS = (
    "function(name): the graded function a test exercises",
    "points(n): the points a test is worth",
    "timeout(seconds): the seconds each call into the submission may take",
    "hidden: a hidden test; it never ships to students",
)


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("autograder", "grading a notebook")
    group.addoption("--submission", help="the notebook to grade")
    group.addoption("--reference", help="the solution notebook behind the `reference` fixture")
    group.addoption("--assignment", help="the assignment id")
    group.addoption("--grade-function", help="grade only the tests marked with this function")
    group.addoption("--results", help="write the result as JSON to this file")
    group.addoption("--isolation", default="auto", choices=("auto", "bwrap", "user", "none"))
    group.addoption("--hide", action="append", default=[],
                    help="a path the submission must not see (repeatable)")
    group.addoption("--refuse", help="grade the submission as zero, with this reason")
    group.addoption("--notebook-timeout", type=float, default=300.0)
    group.addoption("--cell-timeout", type=float, default=60.0)
    group.addoption("--memory-mb", type=int, default=2048, help="the worker's memory cap")
    group.addoption("--reference-cache",
                    help="a folder where the reference's answers are kept between gradings")
    group.addoption("--cpus", help="cores the grading and its workers run on, such as 0 or 0,1")


def pytest_configure(config: pytest.Config) -> None:
    for marker in MARKERS:
        config.addinivalue_line("markers", marker)
    if config.getoption("submission", None) and not config.pluginmanager.has_plugin("grading"):
        config.pluginmanager.register(Grading(config), "grading")


# ----------------------------------------------------------------------------------------
# Callers: what the fixtures hand to a test.


class Caller:
    """Calls the functions of a notebook: ``caller.name(*args, **kwargs)``."""

    def __init__(self, backend: Any, timeout: float | None):
        self._backend = backend
        self._timeout = timeout

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)

        def call(*args, **kwargs):
            return self._backend.call(name, args, kwargs, timeout=self._timeout)

        call.__name__ = name
        return call

    def keep(self, name: str):
        """``caller.keep("fn")(*args)``: call, but leave the value in the worker as a handle."""

        def call(*args, **kwargs):
            return self._backend.call(name, args, kwargs, timeout=self._timeout, keep=True)

        return call

    def call_with_grad(self, name: str, *args, wrt: list[str], **kwargs) -> tuple[float, dict]:
        """Call a function returning a torch scalar; also get its gradients w.r.t. ``wrt``."""
        return self._backend.call(name, args, kwargs, timeout=self._timeout, grad=list(wrt))


class Credit:
    """Partial credit for one test: the fraction of its points it keeps even if it fails."""

    def __init__(self):
        self.fraction: float | None = None

    def award(self, earned: float, out_of: float) -> None:
        self.fraction = max(0.0, min(1.0, earned / out_of)) if out_of else 0.0


def _marker_arg(item: pytest.Item, name: str, default: Any = None) -> Any:
    marker = item.get_closest_marker(name)
    if marker is None or not marker.args:
        return default
    return marker.args[0]


def _timeout(request: pytest.FixtureRequest) -> float | None:
    return _marker_arg(request.node, "timeout")


@pytest.fixture
def student(request: pytest.FixtureRequest) -> Caller:
    session = _session(request.config)
    return Caller(session.student_backend(), _timeout(request))


@pytest.fixture
def reference(request: pytest.FixtureRequest) -> Caller:
    session = _session(request.config)
    return Caller(session.reference_backend(), _timeout(request))


@pytest.fixture
def credit(request: pytest.FixtureRequest) -> Credit:
    credit = Credit()
    request.node.stash[_CREDIT] = credit
    return credit


_CREDIT = pytest.StashKey[Credit]()
_FIGURES = pytest.StashKey[list]()
#: the test running now, so that helpers can attach figures without a fixture
_current: list[pytest.Item] = []
MAX_FIGURES = 4


def attach_figure(spec: dict | None = None, **fields: Any) -> None:
    """Attach a figure to the result of the test running now (outside a test: nothing).

    ``attach_figure({"kind": "curve", "title": ..., "series": [...], "milestones": [...]})``,
    or the same as keywords. The spec is checked and made plain data at once, so a wrong one
    fails the test that made it. A test keeps its first :data:`MAX_FIGURES` figures, and one
    table beside another only once (``expect_close`` draws the tables it shows by itself).
    """
    from autograder.plots import clean

    spec = clean({**(spec or {}), **fields})
    if _current:
        figures = _current[-1].stash.setdefault(_FIGURES, [])
        same = [f for f in figures if f["kind"] == spec["kind"]
                and f.get("student") == spec.get("student") is not None
                and f.get("reference") == spec.get("reference")]
        if len(figures) < MAX_FIGURES and not same:
            figures.append(spec)


@pytest.fixture
def figure():
    """``figure(spec)``: attach a figure to this test's result (see :func:`attach_figure`)."""
    return attach_figure


@pytest.fixture
def each(credit: Credit):
    """``each(cases, check)``: ``check`` every case, keep partial credit, report the first
    failure (with how many cases failed)."""
    return lambda cases, check: grade_each(cases, check, credit)


def grade_each(cases, check, credit: Credit) -> None:
    from autograder.feedback import GradingFailure
    from autograder.submission import NotImplementedInSubmission, SubmissionError

    cases = list(cases)
    failures = []
    for case in cases:
        try:
            check(case)
        except (AssertionError, SubmissionError) as failure:
            failures.append(failure)
    credit.award(len(cases) - len(failures), len(cases))
    if failures:
        if all(isinstance(f, NotImplementedInSubmission) for f in failures):
            raise failures[0]
        raise GradingFailure(f"{failures[0]}\n({len(failures)} of {len(cases)} inputs wrong)")


def _session(config: pytest.Config):
    session = getattr(config, "_autograder_session", None)
    if session is None:
        raise pytest.UsageError("the `student` and `reference` fixtures need --submission "
                                "(autograder grade) or autograder.check()")
    return session


# ----------------------------------------------------------------------------------------
# Collecting results (shared by grading and by check()).


class Collector:
    """Checks each test's markers and turns each outcome into a :class:`Case`."""

    def __init__(self, select: str | None = None):
        self.select = select
        self.cases: list[Case] = []
        self._started: dict[str, float] = {}

    @pytest.hookimpl(trylast=True)
    def pytest_collection_modifyitems(self, config: pytest.Config, items: list[pytest.Item]):
        for item in items:
            function = _marker_arg(item, "function")
            if not isinstance(function, str):
                raise pytest.UsageError(f"{item.nodeid} has no @pytest.mark.function(...)")
            if not item.name.startswith(f"test_{function}"):
                raise pytest.UsageError(
                    f"{item.nodeid} is marked function({function!r}); its name must start with "
                    f"test_{function}")
            if _marker_arg(item, "points") is None:
                raise pytest.UsageError(f"{item.nodeid} has no @pytest.mark.points(...)")
        if self.select is not None:
            kept = [i for i in items if _marker_arg(i, "function") == self.select]
            dropped = [i for i in items if _marker_arg(i, "function") != self.select]
            if dropped:
                config.hook.pytest_deselected(items=dropped)
            items[:] = kept

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_call(self, item: pytest.Item):
        _current.append(item)
        try:
            yield
        finally:
            _current.remove(item)

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_makereport(self, item: pytest.Item, call: pytest.CallInfo):
        outcome = yield
        report = outcome.get_result()
        if report.when == "setup" and report.passed:
            return
        if report.when == "teardown" and not report.failed:
            return
        if report.when == "teardown" and any(c.name == _case_name(item) for c in self.cases):
            return
        self.cases.append(_case(item, call, report))


def is_hidden(item: pytest.Item) -> bool:
    return item.get_closest_marker("hidden") is not None or "hidden" in Path(item.path).parts


def _case_name(item: pytest.Item) -> str:
    function = _marker_arg(item, "function")
    doc = (getattr(item, "function", None).__doc__ or "").strip().splitlines()
    question = doc[0].strip() if doc else item.name
    params = ""
    callspec = getattr(item, "callspec", None)
    if callspec is not None:
        params = f" [{callspec.id}]"
    return f"{function}: {question}{params}"


def _case(item: pytest.Item, call: pytest.CallInfo, report: pytest.TestReport) -> Case:
    points = float(_marker_arg(item, "points", 0))
    credit = item.stash.get(_CREDIT, None)
    fraction = credit.fraction if credit is not None else None
    if report.passed:
        score, status, message = points * (1.0 if fraction is None else fraction), "passed", ""
        if fraction is not None and fraction < 1:
            status = "failed"
    else:
        score = points * (fraction or 0.0)
        status = "failed"
        message = failure_message(item, call.excinfo)
    figures = item.stash.get(_FIGURES, [])
    if is_hidden(item) and status == "passed":
        figures = []
    return Case(
        name=_case_name(item),
        function=_marker_arg(item, "function"),
        points=points,
        score=round(score, 6),
        status=status,
        hidden=is_hidden(item),
        message=message,
        seconds=round(report.duration, 4),
        figures=list(figures),
    )


def failure_message(item: pytest.Item, excinfo: pytest.ExceptionInfo | None) -> str:
    """The feedback for a failed test: never the test's code."""
    from autograder.feedback import GradingFailure
    from autograder.submission import SubmissionError

    if excinfo is None:
        return "the check failed"
    error = excinfo.value
    function = _marker_arg(item, "function")
    if isinstance(error, GradingFailure | SubmissionError):
        return str(error)
    if isinstance(error, AssertionError):
        text = str(error).split("\nassert ")[0].strip()
        return f"{function}: {text}" if text else f"{function}: a check failed"
    if isinstance(error, pytest.skip.Exception | pytest.fail.Exception):
        return str(error)
    return (f"{function}: the check could not use what {function} returned "
            f"({type(error).__name__}: {error})")


# ----------------------------------------------------------------------------------------
# Grading: the submission and the reference behind the boundary.


class Grading(Collector):
    """The plugin's state while grading one notebook (``--submission``)."""

    def __init__(self, config: pytest.Config):
        from autograder.sandbox import Isolation, Limits, become_subreaper
        from autograder.submission import Submission, Timeouts

        # Before any sandbox starts (and bubblewrap's probe), so that every descendant is
        # re-parented here, never past this process, and is reaped when grading ends.
        become_subreaper()
        super().__init__(config.getoption("grade_function"))
        self.config = config
        isolation = Isolation(config.getoption("isolation"), tuple(config.getoption("hide")))
        timeouts = Timeouts(cell=config.getoption("cell_timeout"),
                            notebook=config.getoption("notebook_timeout"))
        self.started = time.monotonic()
        _pin(config.getoption("cpus"))  # the workers inherit it
        limits = Limits(memory_bytes=config.getoption("memory_mb") * 2**20)
        self.student = Submission(config.getoption("submission"), label="your notebook",
                                  isolation=isolation, timeouts=timeouts, limits=limits)
        if config.getoption("refuse"):
            self.student.broken = config.getoption("refuse")
        reference = config.getoption("reference")
        self.reference = (Submission(reference, label="the reference solution",
                                     isolation=isolation, timeouts=timeouts, limits=limits)
                          if reference else None)
        cache = config.getoption("reference_cache")
        self.answers = (RememberedReference(self.reference, Path(cache) if cache else None)
                        if self.reference is not None else None)
        config._autograder_session = self

    def pytest_sessionstart(self, session: pytest.Session) -> None:
        # Both notebooks start running their cells now, side by side; the first test of each
        # waits for its cells to finish. A reference whose answers are already kept starts
        # only if a test asks it something new.
        for submission in (self.student, self.reference):
            if submission is None or (submission is self.reference and
                                      not self.answers.claim()):
                continue
            _quietly(submission.start)

    def student_backend(self):
        return self.student

    def reference_backend(self):
        if self.reference is None:
            raise pytest.UsageError("this test needs --reference")
        return self.answers

    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        from autograder.sandbox import kill_orphans

        for submission in (self.student, self.reference):
            if submission is not None:
                submission.close()
        if self.answers is not None:
            self.answers.release()
        kill_orphans()
        path = self.config.getoption("results")
        if path:
            self.result().write(path)

    def _claimed_points_notes(self) -> list[str]:
        """Points the notebook's metadata claims that differ from the suites' (which count)."""
        claimed = self.student.plan.claimed_points if self.student.plan else {}
        given: dict[str, float] = {}
        for case in self.cases:
            given[case.function] = given.get(case.function, 0.0) + case.points
        return [f"the notebook's metadata gives {function} {claimed[function]:g} points; the "
                f"suites give it {points:g}, and theirs count"
                for function, points in given.items()
                if function in claimed and abs(claimed[function] - points) > 1e-9]

    def result(self) -> Result:
        student = self.student
        notes = [student.broken] if student.broken else student.cell_notes()
        notes.extend(self._claimed_points_notes())
        if student.isolation_mode == "user":
            notes.append("isolation reduced: without bubblewrap the submission ran as the "
                         "unprivileged user nobody, with the hidden material locked away")
        if student.isolation_mode == "none":
            notes.append("isolation reduced: without bubblewrap the submission ran in a "
                         "separate, limited process that can still read what the grader can")
        if student.plan and student.plan.skipped:
            cells = ", ".join(map(str, student.plan.skipped))
            notes.append(f"cells tagged skip-grading were not run: {cells}")
        errors = []
        if self.reference is not None:
            errors = [f"the reference solution {self.reference.path}: {note}"
                      for note in ([self.reference.broken] if self.reference.broken
                                   else self.reference.cell_notes())]
        assignment = self.config.getoption("assignment")
        cases = [Case(**{**c.__dict__, "assignment": assignment or ""}) for c in self.cases]
        return Result(
            submission=str(student.path),
            assignment=assignment,
            cases=cases,
            notes=notes,
            output=student.output(),
            seconds=round(time.monotonic() - self.started, 3),
            isolation=student.isolation_mode,
            errors=errors,
        )


class RememberedReference:
    """The reference solution, answering each distinct call once.

    The reference is deterministic (the worker resets the global seeds before every call, and
    randomness reaches it only as seeded specs), so the same call always gets the same answer.
    Within one grading, each distinct call runs once; with a ``folder`` (``grade-class`` gives
    one to all the students it grades), once per class. Calls that keep a value in the worker,
    or pass a handle, always go to the worker; so do those that fail.

    In a class, the first grading to find no answers kept claims the warming: it starts the
    reference at once, and gradings that start beside it wait for its answers (up to
    :attr:`WAIT` seconds, once) instead of running a reference of their own.
    """

    WAIT = 30.0
    WARMING = ".warming"

    def __init__(self, submission: Any, folder: Path | None):
        import hashlib

        self.submission = submission
        digest = hashlib.sha256(submission.path.read_bytes() if submission.path.is_file()
                                else b"").hexdigest()
        self.folder = folder / digest[:32] if folder is not None else None
        self._memory: dict[str, Any] = {}
        self._warming = False  # this grading warms the class's answers
        self._waited = False  # this grading has waited once for the warming grading

    def warm(self) -> bool:
        """Whether answers of this reference are already kept (by an earlier grading)."""
        return self.folder is not None and self.folder.is_dir() and any(
            p.suffix == ".json" and not p.name.startswith(".") for p in self.folder.iterdir())

    def claim(self) -> bool:
        """Whether this grading should start the reference now: it keeps no answers, or it
        is the class's first to need them (the others then wait for its answers)."""
        import os

        if self.folder is None:
            return True
        if self.warm():
            return False
        self.folder.mkdir(parents=True, exist_ok=True)
        marker = self.folder / self.WARMING
        for _ in range(2):
            try:
                descriptor = os.open(marker, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            except FileExistsError:
                if self._warmer_alive():
                    return False
                marker.unlink(missing_ok=True)  # its grading died: take the warming over
                continue
            with os.fdopen(descriptor, "w") as handle:
                handle.write(str(os.getpid()))
            self._warming = True
            return True
        return False

    def _warmer_alive(self) -> bool:
        import os

        try:
            os.kill(int((self.folder / self.WARMING).read_text()), 0)
        except (OSError, ValueError):
            return False
        return True

    def release(self) -> None:
        """At the end of the grading that warmed the answers: let the others stop waiting."""
        if self._warming:
            (self.folder / self.WARMING).unlink(missing_ok=True)
            self._warming = False

    def _await(self, key: str) -> Any:
        """The answer to ``key`` from the grading that warms the class, if it comes soon."""
        if self.folder is None or self._warming or self._waited:
            return None
        deadline = time.monotonic() + self.WAIT
        while time.monotonic() < deadline:
            answer = self._recall(key)
            if answer is not None or (self.folder / f"{key}.not-kept").exists():
                return answer
            if not self._warmer_alive():
                break  # done, or gone: this grading asks its own reference
            time.sleep(0.02)
        self._waited = True
        return None

    def call(self, name: str, args: tuple = (), kwargs: dict | None = None, *,
             timeout: float | None = None, grad: list[str] | None = None,
             keep: bool = False) -> Any:
        key = None if keep else _call_key(name, args, kwargs, grad)
        if key is not None:
            answer = self._recall(key)
            if answer is None:
                answer = self._await(key)
            if answer is not None:
                return _decode_answer(answer)
        try:
            value = self.submission.call(name, args, kwargs, timeout=timeout, grad=grad,
                                         keep=keep)
        except BaseException:
            if key is not None:
                self._not_kept(key)
            raise
        if key is not None and not self._remember(key, value):
            self._not_kept(key)
        return value

    def __getattr__(self, name: str) -> Any:  # everything else goes to the worker as is
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.submission, name)

    def _path(self, key: str) -> Path:
        return self.folder / f"{key}.json"

    def _recall(self, key: str) -> Any:
        if key in self._memory:
            return self._memory[key]
        if self.folder is None:
            return None
        try:
            answer = json.loads(self._path(key).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        self._memory[key] = answer
        return answer

    def _not_kept(self, key: str) -> None:
        """Tell the gradings waiting for this answer that it will not come (the call failed,
        or its value is one only the worker can hold)."""
        if self._warming:
            (self.folder / f"{key}.not-kept").touch()

    def _remember(self, key: str, value: Any) -> bool:
        """Keep the answer; False where it cannot be kept."""
        from autograder import boundary

        try:
            answer = {"value": boundary.encode(value)}
            text = json.dumps(answer, allow_nan=True)
        except (boundary.BoundaryError, TypeError, ValueError):
            return False
        if '"$": "handle"' in text:
            return False  # a value only the worker can hold
        self._memory[key] = answer
        if self.folder is None:
            return True
        import os
        import tempfile

        self.folder.mkdir(parents=True, exist_ok=True)
        descriptor, temporary = tempfile.mkstemp(dir=self.folder, prefix=".answer-")
        with os.fdopen(descriptor, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(temporary, self._path(key))
        return True


def _call_key(name: str, args: tuple, kwargs: dict | None, grad: list[str] | None
              ) -> str | None:
    """A digest of a call, or None where it passes something only a worker holds."""
    import hashlib

    from autograder import boundary

    try:
        encoded = [name, boundary.encode(list(args)), boundary.encode(dict(kwargs or {})), grad]
        text = json.dumps(encoded, sort_keys=True, allow_nan=True)
    except (boundary.BoundaryError, TypeError, ValueError):
        return None
    if '"$": "handle"' in text:
        return None
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _decode_answer(answer: dict) -> Any:
    from autograder import boundary

    def no_handles(*_):
        raise boundary.BoundaryError("a kept answer holds no handles")

    return boundary.decode_from_worker(answer["value"], make_handle=no_handles)


def _pin(cpus: str | None) -> None:
    """Run this process, and so every process it starts, on ``cpus`` only. A call is a round
    trip between this process and a worker; on one core it costs a fraction of what it costs
    across two, where the other must first wake from idle."""
    import os

    if not cpus or not hasattr(os, "sched_setaffinity"):
        return
    try:
        os.sched_setaffinity(0, [int(cpu) for cpu in cpus.split(",")])
    except (OSError, ValueError):
        pass


def _quietly(function) -> None:
    try:
        function()
    except Exception:  # noqa: BLE001 - the same error is raised again in the first test
        pass
