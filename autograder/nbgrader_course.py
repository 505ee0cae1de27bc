"""An nbgrader course laid out from ``solutions/``: ``nbgrader_config.py`` and ``source/<id>/``.

After ``autograder nbgrader-course DIR``, nbgrader's own commands work in ``DIR`` unchanged
(``generate_assignment``, ``autograde``, ``generate_feedback``, ``export``). Each grade cell,
``check("function")``, carries that function's points over the public and hidden suites, and
``nbgrader autograde`` scores it with :class:`~autograder.nbgrader_preprocessor.GradeInSandbox`:
the notebook is graded by the grader, in its sandbox, instead of being executed in a kernel
that the student's code controls.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

from autograder.course import _IGNORED, CourseError, _prepare_source, solution_notebook
from autograder.grading import Options
from autograder.notebook import ASSIGNMENTS, SKIP_TAG

CONFIG_NAME = "nbgrader_config.py"
COURSE_ID = "rlcourse"
_CHECK = re.compile(r"""\s*check\(\s*["'](\w+)["']\s*\)\s*;?\s*""")


def checked_function(source: str) -> str | None:
    """The function a grade cell checks, from its source ``check("name")``; None otherwise."""
    match = _CHECK.fullmatch(source)
    return match.group(1) if match else None


def build_course(root: Path, assignments: list[str] | None = None, *,
                 db_url: str | None = None, options: Options | None = None) -> list[str]:
    """Lay out the nbgrader course at ``root``; returns the assignments written.

    ``source/<id>/`` is a copy of ``solutions/<id>/`` whose grade cells carry the suites'
    points; a course that is already there is updated in place (its gradebook and students'
    files are kept). ``db_url`` is the gradebook (default: ``gradebook.db``, sqlite, inside the
    course); ``options`` are the grader's limits that ``nbgrader autograde`` uses.
    """
    from autograder.points import function_points

    options = options or Options()
    chosen = list(assignments) if assignments else [
        a for a in ASSIGNMENTS if solution_notebook(a).is_file()]
    for assignment in chosen:
        if assignment not in ASSIGNMENTS:
            raise CourseError(f"unknown assignment {assignment!r}; the course has "
                              f"{', '.join(ASSIGNMENTS)}")
        if not solution_notebook(assignment).is_file():
            raise CourseError(f"{assignment} has no solution notebook: "
                              f"{solution_notebook(assignment)} does not exist")
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    for assignment in chosen:
        solution = solution_notebook(assignment)
        target = root / "source" / assignment
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(solution.parent, target, ignore=shutil.ignore_patterns(*_IGNORED))
        notebook = target / solution.name
        _prepare_source(notebook, solution)
        set_grade_points(notebook, function_points(assignment), solution)
    (root / CONFIG_NAME).write_text(config_text(db_url, options), encoding="utf-8")
    return chosen


def set_grade_points(notebook: Path, points: dict[str, float], solution: Path) -> None:
    """Give each grade cell ``check("f")`` the points of ``f`` in the suites.

    Refused, with the reason: a duplicate ``grade_id`` (nbgrader needs them unique), a code
    grade cell that is not a ``check`` call (nbgrader would give it full marks for running), a
    check of a function the suites do not grade, and a graded function without a grade cell.
    """
    content = json.loads(notebook.read_text(encoding="utf-8"))
    seen_ids: dict[str, int] = {}
    checked: dict[str, int] = {}
    for index, cell in enumerate(content["cells"], start=1):
        meta = cell.get("metadata", {}).get("nbgrader")
        if not meta:
            continue
        grade_id = meta.get("grade_id")
        if grade_id in seen_ids:
            raise CourseError(f"{solution}: cells {seen_ids[grade_id]} and {index} share the "
                              f"grade_id {grade_id!r}; nbgrader needs each one unique")
        seen_ids[grade_id] = index
        if not meta.get("grade") or cell["cell_type"] != "code" or meta.get("solution"):
            continue
        source = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
        function = checked_function(source)
        if function is None:
            raise CourseError(f"{solution}: grade cell {index} ({grade_id}) is not "
                              "`check(\"function\")`; only the suites give points")
        if function not in points:
            raise CourseError(f"{solution}: grade cell {index} checks {function!r}, which no "
                              "test of the suites is marked with")
        if function in checked:
            raise CourseError(f"{solution}: cells {checked[function]} and {index} both check "
                              f"{function!r}; its points would count twice")
        checked[function] = index
        meta["points"] = _number(points[function])
    missing = [f for f in points if f not in checked]
    if missing:
        raise CourseError(f"{solution}: no grade cell checks {', '.join(missing)}; add a "
                          "locked grade cell `check(\"<function>\")` for each")
    notebook.write_text(json.dumps(content, indent=1, ensure_ascii=False) + "\n",
                        encoding="utf-8")


def _number(value: float) -> int | float:
    return int(value) if float(value).is_integer() else value


def config_text(db_url: str | None, options: Options) -> str:
    """The course's ``nbgrader_config.py``."""
    gradebook = (repr(db_url) if db_url else
                 '"sqlite:///" + os.path.join(HERE, "gradebook.db")')
    memory = "None" if options.memory_mb is None else str(options.memory_mb)
    return f'''"""nbgrader configuration of the course, written by `autograder nbgrader-course`.

`nbgrader autograde` does not execute the notebooks in a kernel: GradeInSandbox grades each
one with the course's grader (its sandbox, the public and hidden suites) and writes each
function's points into its grade cell, where nbgrader's SaveAutoGrades reads them.
"""

import os

from nbconvert.preprocessors import ClearMetadataPreprocessor
from nbgrader.preprocessors import (AssignLatePenalties, CheckCellMetadata, IgnorePattern,
                                    LimitOutput, SaveAutoGrades)

from autograder.nbgrader_preprocessor import GradeInSandbox

HERE = os.path.dirname(os.path.abspath(__file__))
c = get_config()  # noqa: F821 - given by nbgrader when it loads this file

c.CourseDirectory.root = HERE
c.CourseDirectory.course_id = {COURSE_ID!r}
# The gradebook; a PostgreSQL one reads "postgresql://user:password@host:5432/dbname".
c.CourseDirectory.db_url = os.environ.get("RLCOURSE_DB_URL", {gradebook})

# Autograding: the grader replaces nbgrader's Execute; nbgrader's other steps stay as they are.
c.Autograde.autograde_preprocessors = [
    GradeInSandbox,
    IgnorePattern,
    ClearMetadataPreprocessor,
    LimitOutput,
    SaveAutoGrades,
    AssignLatePenalties,
    CheckCellMetadata,
]
# The reference solutions are the course's own source notebooks.
c.GradeInSandbox.solutions = os.path.join(HERE, "source")
c.GradeInSandbox.isolation = {options.isolation!r}
c.GradeInSandbox.cell_timeout = {options.cell_timeout!r}
c.GradeInSandbox.notebook_timeout = {options.notebook_timeout!r}
c.GradeInSandbox.memory_mb = {memory}

# Where nbgrader itself runs a notebook (`nbgrader validate`): the grader's cell timeout
# rather than nbgrader's 30 s, and the demo cells tagged {SKIP_TAG} are not run.
c.Execute.timeout = {int(options.cell_timeout)}
c.Execute.skip_cells_with_tag = {SKIP_TAG!r}
'''
