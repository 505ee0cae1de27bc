"""``GradeInSandbox``: the step of ``nbgrader autograde`` that grades with the course's grader.

nbgrader's own ``Execute`` runs the submission in a Jupyter kernel and scores a grade cell by
its output: an error or anything on stderr gives zero, a number gives partial credit, and
anything else full marks. Nothing the student's code controls may decide a score, so this step
takes ``Execute``'s place. It writes the sanitized notebook to a private folder, grades it
with :func:`autograder.grading.grade` (the submission in its sandboxed worker, the public and
hidden suites outside it), and sets each grade cell ``check("f")``'s outputs to the feedback
of ``f``'s tests followed by ``f``'s score as a number, which nbgrader's ``SaveAutoGrades``
records. The other cells keep no output: nbgrader has cleared them.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import nbformat
from nbformat.notebooknode import NotebookNode
from nbgrader.preprocessors import NbGraderPreprocessor
from traitlets import Enum, Float, Integer, Unicode

from autograder.grading import Options, grade
from autograder.nbgrader_course import checked_function
from autograder.notebook import ASSIGNMENTS
from autograder.results import Case, Result


class SandboxGradingError(RuntimeError):
    """The grader could not grade the notebook; nbgrader records no score for it."""


class GradeInSandbox(NbGraderPreprocessor):
    """Grade the notebook with the course's grader and put the points into its grade cells."""

    solutions = Unicode(
        "", help="the folder of reference solutions, <solutions>/<id>/<id>.ipynb; empty: the "
        "grader's default").tag(config=True)
    isolation = Enum(("auto", "bwrap", "user", "none"), default_value="auto",
                     help="the worker's isolation, as `autograder grade --isolation`"
                     ).tag(config=True)
    cell_timeout = Float(60.0, help="seconds one cell may take").tag(config=True)
    notebook_timeout = Float(300.0, help="seconds all cells may take").tag(config=True)
    memory_mb = Integer(None, allow_none=True,
                        help="the worker's memory cap; None: the assignment's").tag(config=True)

    def preprocess(self, nb: NotebookNode, resources: dict) -> tuple[NotebookNode, dict]:
        info = resources.get("nbgrader", {})
        assignment = info.get("assignment")
        notebook = info.get("notebook") or assignment
        if assignment not in ASSIGNMENTS:
            raise SandboxGradingError(f"nbgrader's assignment {assignment!r} is not one of the "
                                      f"course's: {', '.join(ASSIGNMENTS)}")
        result = self._grade(nb, assignment, notebook)
        if result.errors:
            raise SandboxGradingError("; ".join(result.errors))
        self.log.info("graded %s of %s in the sandbox: %g / %g (isolation: %s)", notebook,
                      info.get("student"), result.score, result.max_score, result.isolation)
        first = True
        for index, cell in enumerate(nb.cells, start=1):
            meta = cell.get("metadata", {}).get("nbgrader", {})
            if not (meta.get("grade") and cell.cell_type == "code" and not meta.get("solution")):
                continue
            function = checked_function(cell.source)
            if function is None:
                raise SandboxGradingError(
                    f"grade cell {index} ({meta.get('grade_id')}) of {notebook} is not "
                    "`check(\"function\")`: only the grader's suites give points here")
            cases = [c for c in result.cases if c.function == function]
            cell.outputs = grade_outputs(function, cases, float(meta.get("points", 0)),
                                         result if first else None)
            cell.execution_count = None
            first = False
        return nb, resources

    def _grade(self, nb: NotebookNode, assignment: str, notebook: str) -> Result:
        options = Options(assignment=assignment, isolation=self.isolation,
                          solutions=Path(self.solutions) if self.solutions else None,
                          cell_timeout=self.cell_timeout, notebook_timeout=self.notebook_timeout,
                          memory_mb=self.memory_mb)
        with tempfile.TemporaryDirectory(prefix="nbgrader-sandbox-") as scratch:
            os.chmod(scratch, 0o700)
            path = Path(scratch) / f"{notebook}.ipynb"
            nbformat.write(nb, path)
            return grade(path, options)


def grade_outputs(function: str, cases: list[Case], cell_points: float,
                  whole: Result | None) -> list[NotebookNode]:
    """A grade cell's outputs: the feedback on stdout, then the score as a bare number.

    nbgrader reads the first ``execute_result`` that is a number as the cell's partial credit;
    nothing goes to stderr, which nbgrader would score as zero. Where the cell's points differ
    from the suites' (an instructor reweighed it in the gradebook), the score is scaled to them.
    """
    points = sum(c.points for c in cases)
    score = sum(c.score for c in cases)
    credit = cell_points * score / points if points else 0.0
    credit = round(min(max(credit, 0.0), cell_points), 6)
    lines = [f"{function}: {score:g} / {points:g} from the grader's tests"
             + (f" (worth {credit:g} / {cell_points:g} here)" if points != cell_points else "")]
    for case in cases:
        mark = "✓" if case.status == "passed" else "✗"
        visibility = "hidden" if case.hidden else "public"
        lines.append(f"  {mark} {case.name}  ({case.score:g}/{case.points:g}, {visibility})")
        if case.status != "passed" and case.message:
            lines.extend("      " + line for line in case.message.splitlines())
    if not cases:
        lines.append("  no test of the grader checks this function in this notebook")
    if whole is not None and whole.notes:
        lines += ["", "About the whole notebook:"] + [f"  - {note}" for note in whole.notes]
    return [
        nbformat.v4.new_output("stream", name="stdout", text="\n".join(lines) + "\n"),
        nbformat.v4.new_output("execute_result", data={"text/plain": repr(credit)},
                               execution_count=None),
    ]
