"""Grading one submission: find its assignment, run the suites under pytest, read the result.

pytest runs in a child process of the grader (trusted: it only imports the suites and the
plugin). The plugin starts the submission's and the reference's workers; the result comes
back as a JSON file that only the grader's processes can reach.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from autograder.notebook import NotebookError, assignment_of, read_notebook
from autograder.results import Case, Result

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


def solutions_dir(options: Options) -> Path:
    if options.solutions is not None:
        return Path(options.solutions)
    return Path(os.environ.get("AUTOGRADER_SOLUTIONS", REPO / "solutions"))


def grade(path: str | Path, options: Options = Options()) -> Result:
    """Grade a notebook, or each assignment notebook in a folder."""
    path = Path(path)
    if path.is_dir():
        notebooks = sorted(p for p in path.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
        found = [(nb, _assignment(nb, options)) for nb in notebooks]
        found = [(nb, a) for nb, a in found if a is not None]
        if not found:
            raise GradingError(f"{path} holds no notebook of a known assignment")
        result = Result(submission=str(path), assignment=None)
        for notebook, assignment in found:
            result.merge(grade_notebook(notebook, assignment, options))
        return result
    if not path.exists():
        raise GradingError(f"{path} does not exist")
    assignment = _assignment(path, options)
    if assignment is None:
        raise GradingError(f"cannot tell which assignment {path.name} is: name it after the "
                           "assignment or pass --assignment")
    return grade_notebook(path, assignment, options)


def _assignment(path: Path, options: Options) -> str | None:
    if options.assignment:
        return options.assignment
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


def grade_notebook(path: Path, assignment: str, options: Options) -> Result:
    dirs = suite_dirs(assignment, options.include_hidden)
    if not dirs:
        raise GradingError(f"there are no suites for {assignment}")
    solutions = solutions_dir(options)
    reference = solutions / assignment / f"{assignment}.ipynb"
    with tempfile.TemporaryDirectory(prefix="autograder-") as scratch:
        os.chmod(scratch, 0o700)
        results = Path(scratch) / "result.json"
        command = [
            sys.executable, "-m", "pytest", *map(str, dirs),
            "-c", str(SUITES / "pytest.ini"), "--rootdir", str(SUITES),
            "-p", "autograder.plugin", "-q", "--no-header", "-p", "no:cacheprovider",
            "--submission", str(path.resolve()),
            "--assignment", assignment,
            "--results", str(results),
            "--isolation", options.isolation,
            "--notebook-timeout", str(options.notebook_timeout),
            "--cell-timeout", str(options.cell_timeout),
        ]
        if reference.exists():
            command += ["--reference", str(reference)]
        if options.select:
            command += ["--grade-function", options.select]
        for hidden in hidden_paths(solutions):
            command += ["--hide", str(hidden)]
        env = {**os.environ, "PYTHONPATH": str(REPO), "AUTOGRADER_GRADER": "1"}
        env.pop("AUTOGRADER_GRADING", None)
        run = subprocess.run(command, capture_output=True, text=True, env=env, cwd=scratch)
        if run.returncode not in (0, 1, 5) or not results.exists():
            tail = (run.stdout + run.stderr)[-4000:]
            raise GradingError(f"the suites of {assignment} could not run "
                               f"(pytest exit {run.returncode}):\n{tail}")
        result = Result.from_json(results.read_text(encoding="utf-8"))
    if options.select and not result.cases:
        result.notes.append(f"no test of {assignment} is marked {options.select!r}")
    result.cases = [Case(**{**c.__dict__, "assignment": assignment}) for c in result.cases]
    return result
