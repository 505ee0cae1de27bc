"""Grading one submission: find its assignment, run the suites under pytest, read the result.

pytest runs in a child process of the grader (trusted: it only imports the suites and the
plugin). The plugin starts the submission's and the reference's workers; the result comes
back as a JSON file that only the grader's processes can reach.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from autograder.notebook import NotebookError, assignment_of, read_notebook
from autograder.results import Case, Result
from autograder.runner import fresh

PACKAGE = Path(__file__).resolve().parent
SUITES = PACKAGE / "suites"
REPO = PACKAGE.parent


class GradingError(RuntimeError):
    """Grading itself could not run (not a problem of the submission)."""


@dataclass(frozen=True)
class Options:
    """How to grade; the defaults are what ``autograder grade`` uses."""

    assignment: str | None = None
    select: str | None = None
    isolation: str = "auto"
    solutions: Path | None = None
    notebook_timeout: float = 300.0
    cell_timeout: float = 60.0
    include_hidden: bool = True
    #: the worker's memory cap; None: the assignment's default (MEMORY_MB)
    memory_mb: int | None = None
    #: a folder where the reference's answers are kept, shared by gradings (grade-class)
    reference_cache: Path | None = None
    #: the cores the grading and its workers run on (None: any); grade-class sets them
    cpus: tuple[int, ...] | None = None
    #: where pytest runs: ``runner(args, env, cwd) -> (status, output)``; None: a fresh
    #: interpreter (:func:`autograder.runner.fresh`); grade-class gives a preloaded one
    runner: Callable[[list[str], dict, str], tuple[int, str]] | None = field(
        default=None, compare=False, repr=False)


# What each assignment's worker may use, in MiB: training with torch needs more.
MEMORY_MB = {"05_reinforce": 4096, "06_ppo_sac": 6144}
DEFAULT_MEMORY_MB = 2048


def solutions_dir(options: Options) -> Path:
    if options.solutions is not None:
        return Path(options.solutions)
    return Path(os.environ.get("AUTOGRADER_SOLUTIONS", REPO / "solutions"))


def grade(path: str | Path, options: Options = Options()) -> Result:
    """Grade a notebook, or each assignment notebook in a folder."""
    path = Path(path)
    if path.is_dir():
        return _grade_folder(path, options)
    if not path.exists():
        raise GradingError(f"{path} does not exist")
    declared = declared_assignment(path)
    assignment = options.assignment or declared
    if assignment is None:
        raise GradingError(f"cannot tell which assignment {path.name} is: name it after the "
                           "assignment or pass --assignment")
    refuse = None
    if options.assignment and declared and declared != options.assignment:
        refuse = (f"{path.name} is the notebook of {declared}, not of {options.assignment}: "
                  "it was not graded")
    return grade_notebook(path, assignment, options, refuse=refuse)


def _grade_folder(path: Path, options: Options) -> Result:
    files = sorted(p for p in path.rglob("*") if p.is_file()
                   and ".ipynb_checkpoints" not in p.parts)
    found = [(nb, declared_assignment(nb)) for nb in files if nb.suffix == ".ipynb"]
    found = [(nb, a) for nb, a in found
             if a is not None and (options.assignment is None or a == options.assignment)]
    if not found:
        raise GradingError(f"{path} holds no notebook of "
                           f"{options.assignment or 'a known assignment'}")
    result = Result(submission=str(path), assignment=None)
    for notebook, assignment in found:
        result.merge(grade_notebook(notebook, assignment, options))
    graded = {nb for nb, _ in found}
    ignored = [str(p.relative_to(path)) for p in files if p not in graded]
    if ignored:
        shown = ", ".join(ignored[:10]) + (f" and {len(ignored) - 10} more" if
                                           len(ignored) > 10 else "")
        result.notes.append(f"ignored (only the assignments' notebooks are graded): {shown}")
    return result


def declared_assignment(path: Path) -> str | None:
    """The assignment a notebook says it is, by its metadata or else its file name."""
    try:
        return assignment_of(read_notebook(path), path)
    except NotebookError:
        return assignment_of({}, path)


def suite_dirs(assignment: str, include_hidden: bool = True) -> list[Path]:
    root = SUITES / assignment
    dirs = [root / "public"] + ([root / "hidden"] if include_hidden else [])
    return [d for d in dirs if d.is_dir()]


def hidden_paths(solutions: Path) -> list[Path]:
    """What a worker must not see: the solutions, every hidden suite, and what they share."""
    return [solutions, SUITES / "hidden_lib", *sorted(SUITES.glob("*/hidden"))]


def provenance(assignment: str, reference: Path) -> dict:
    """What a regrade needs: the grader's version, hashes of the suites and the reference."""
    from autograder.worker import GLOBAL_SEED

    digest = hashlib.sha256()
    files = [SUITES / "pytest.ini", *sorted((SUITES / "hidden_lib").glob("*.py")),
             *sorted((SUITES / assignment).rglob("*.py"))]
    for path in files:
        digest.update(str(path.relative_to(SUITES)).encode() + b"\0" + path.read_bytes())
    try:
        version = importlib.metadata.version("rlcourse")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    return {
        "grader": version,
        "grader_commit": _commit(),
        "suites_sha256": digest.hexdigest(),
        "reference_sha256": (hashlib.sha256(reference.read_bytes()).hexdigest()
                             if reference.exists() else None),
        "seeds": {"global": GLOBAL_SEED, "tests": "fixed in the suites"},
        "python": sys.version.split()[0],
    }


@functools.cache
def _commit() -> str | None:
    if not (REPO / ".git").exists():
        return None
    run = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=REPO)
    return run.stdout.strip() or None


def grade_notebook(path: Path, assignment: str, options: Options,
                   refuse: str | None = None) -> Result:
    dirs = suite_dirs(assignment, options.include_hidden)
    if not dirs:
        raise GradingError(f"there are no suites for {assignment}")
    solutions = solutions_dir(options)
    reference = solutions / assignment / f"{assignment}.ipynb"
    with tempfile.TemporaryDirectory(prefix="autograder-") as scratch:
        os.chmod(scratch, 0o700)
        results = Path(scratch) / "result.json"
        command = [
            *map(str, dirs),
            "-c", str(SUITES / "pytest.ini"), "--rootdir", str(SUITES),
            "-p", "autograder.plugin", "-q", "--no-header", "-p", "no:cacheprovider",
            "--submission", str(path.resolve()),
            "--assignment", assignment,
            "--results", str(results),
            "--isolation", options.isolation,
            "--notebook-timeout", str(options.notebook_timeout),
            "--cell-timeout", str(options.cell_timeout),
            "--memory-mb", str(options.memory_mb or MEMORY_MB.get(assignment,
                                                                  DEFAULT_MEMORY_MB)),
        ]
        if reference.exists():
            command += ["--reference", str(reference)]
        if options.select:
            command += ["--grade-function", options.select]
        if options.cpus:
            command += ["--cpus", ",".join(map(str, options.cpus))]
        if refuse:
            command += ["--refuse", refuse]
        for hidden in hidden_paths(solutions):
            command += ["--hide", str(hidden)]
        if options.reference_cache is not None:
            command += ["--reference-cache", str(options.reference_cache),
                        "--hide", str(options.reference_cache)]
        # Only the plugins named here: what else is installed need not load in every grading.
        env = {**os.environ, "PYTHONPATH": str(REPO), "AUTOGRADER_GRADER": "1",
               "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
        env.pop("AUTOGRADER_GRADING", None)
        status, output = (options.runner or fresh)(command, env, scratch)
        if status not in (0, 1, 5) or not results.exists():
            raise GradingError(f"the suites of {assignment} could not run "
                               f"(pytest exit {status}):\n{output[-4000:]}")
        result = Result.from_json(results.read_text(encoding="utf-8"))
    result.provenance = provenance(assignment, reference)
    if options.select and not result.cases:
        result.notes.append(f"no test of {assignment} is marked {options.select!r}")
    result.cases = [Case(**{**c.__dict__, "assignment": assignment}) for c in result.cases]
    return result
