"""The nbgrader course: nbgrader's own commands, unchanged, grade as ``autograder grade`` does.

Each test drives the real ``nbgrader`` command line in a course laid out by
``autograder nbgrader-course``: ``generate_assignment``, ``autograde``, ``generate_feedback``
and ``export``, with the default sqlite gradebook and with a PostgreSQL one on a real server.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

import nbformat
import pytest
from helpers import IN_CI, REPO, grade, scores_by_function

from autograder.nbgrader_course import checked_function
from autograder.points import function_points

pytestmark = pytest.mark.slow

ASSIGNMENT = "03_temporal_difference"
SOLUTION = REPO / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
BIN = Path(sys.executable).parent
ENV = {**os.environ, "PATH": os.pathsep.join([str(BIN), os.environ.get("PATH", "")])}
ENV.pop("RLCOURSE_DB_URL", None)

# A mistake that keeps the public check but loses hidden points: partial credit in one cell.
WRONG_SARSA_UPDATE = """\
import numpy as np


def sarsa_update(Q, x, u, r, x_next, u_next, terminated, alpha, gamma):
    Q = np.array(Q, dtype=float)
    Q[x, u] += alpha * (r + gamma * Q[x_next, u_next] - Q[x, u])
    return Q
"""
# nbgrader zeroes a grade cell that writes to stderr; here nothing the student prints counts.
NOISE = 'import sys, warnings\nwarnings.warn("a warning")\nprint("noise", file=sys.stderr)'


def cli(*args: str, cwd: Path = REPO, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(list(args), capture_output=True, text=True, cwd=cwd, env=ENV,
                          timeout=timeout)


def nbgrader(course: Path, *args: str) -> subprocess.CompletedProcess:
    run = cli(str(BIN / "nbgrader"), *args, cwd=course)
    assert run.returncode == 0, f"nbgrader {' '.join(args)} failed:\n{run.stdout}{run.stderr}"
    return run


def postgres_server() -> str:
    """The URL of a PostgreSQL server to make gradebooks on; skips (fails in CI) without one."""
    url = os.environ.get("RLCOURSE_TEST_POSTGRES_URL")
    problem = None
    if not url:
        problem = "RLCOURSE_TEST_POSTGRES_URL is not set"
    else:
        try:
            import psycopg

            psycopg.connect(url, connect_timeout=5).close()
        except Exception as error:  # noqa: BLE001 - any failure means no server to use
            problem = f"cannot connect to {url}: {str(error).strip()}"
    if problem:
        message = (f"no PostgreSQL server for the gradebook test ({problem}); .ci/run installs "
                   "and starts one, or set RLCOURSE_TEST_POSTGRES_URL=postgresql://user@host:"
                   "port/db")
        if IN_CI:
            pytest.fail(message)
        pytest.skip(message)
    return url


@pytest.fixture(scope="module")  # before the other module fixtures, so a skip costs nothing
def gradebook_url(request):
    """The gradebook's db_url: None for the course's sqlite, or a new PostgreSQL database."""
    if request.param == "sqlite":
        yield None
        return
    import psycopg

    server = postgres_server()
    name = f"rlcourse_gradebook_{uuid.uuid4().hex[:12]}"
    admin = psycopg.connect(server, autocommit=True)
    with admin.cursor() as cursor:
        cursor.execute(f'CREATE DATABASE "{name}"')
    parts = urlsplit(server)
    yield urlunsplit(parts._replace(path=f"/{name}"))
    with admin.cursor() as cursor:
        cursor.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
    admin.close()


@pytest.fixture(scope="module")
def submissions(tmp_path_factory) -> dict[str, Path]:
    """Two students' notebooks: a partly wrong, noisy solution, and the untouched stubs."""
    root = tmp_path_factory.mktemp("handed-in")
    partly = nbformat.read(SOLUTION, as_version=4)
    hang = nbformat.v4.new_code_cell("while True:\n    pass")
    hang.metadata["tags"] = ["skip-grading"]
    partly.cells[3:3] = [nbformat.v4.new_code_cell(NOISE), hang]
    partly.cells.append(nbformat.v4.new_code_cell(WRONG_SARSA_UPDATE))
    (root / "ada").mkdir()
    nbformat.write(partly, root / "ada" / SOLUTION.name)
    (root / "bob").mkdir()
    shutil.copy(REPO / "assignments" / ASSIGNMENT / SOLUTION.name, root / "bob" / SOLUTION.name)
    return {student: root / student / SOLUTION.name for student in ("ada", "bob")}


@pytest.fixture(scope="module")
def expected(submissions) -> dict[str, dict[str, float]]:
    """What ``autograder grade`` gives each student, per function."""
    scores = {}
    for student, notebook in submissions.items():
        code, results, output = grade(notebook)
        assert code == 0, output
        scores[student] = scores_by_function(results)
    return scores


@pytest.fixture(scope="module")
def course_dir(tmp_path_factory) -> Path:
    course = tmp_path_factory.mktemp("nbgrader") / "course"
    run = cli(sys.executable, "-m", "autograder.cli", "nbgrader-course", str(course),
              "--assignment", ASSIGNMENT)
    assert run.returncode == 0, run.stderr
    return course


def test_source_grade_cells_carry_the_suites_points(course_dir):
    """Does each grade cell of the course's source notebook carry its function's points over
    the public and hidden suites, with nbgrader's config replacing Execute by the sandbox?"""
    source = course_dir / "source" / ASSIGNMENT / SOLUTION.name
    cells = json.loads(source.read_text())["cells"]
    points = {c["source"] if isinstance(c["source"], str) else "".join(c["source"]):
              c["metadata"]["nbgrader"]["points"]
              for c in cells if c["metadata"].get("nbgrader", {}).get("grade")}
    assert points == {f'check("{f}")': p for f, p in function_points(ASSIGNMENT).items()}
    config = (course_dir / "nbgrader_config.py").read_text()
    assert "GradeInSandbox" in config and "Execute.skip_cells_with_tag = 'skip-grading'" in config


def test_nbgrader_validate_skips_the_cells_tagged_skip_grading(course_dir, tmp_path):
    """Where nbgrader runs a notebook itself (`nbgrader validate`, in a kernel), are the cells
    tagged skip-grading left out, so that a demo that would outlast the timeout costs nothing,
    and do the check() cells pass without writing to stderr?"""
    notebook = nbformat.read(SOLUTION, as_version=4)
    demo = nbformat.v4.new_code_cell("import time\ntime.sleep(600)")
    demo.metadata["tags"] = ["skip-grading"]
    notebook.cells.insert(3, demo)
    path = tmp_path / SOLUTION.name
    nbformat.write(notebook, path)
    run = nbgrader(course_dir, "validate", str(path))
    assert "Success! Your notebook passes all the tests." in run.stdout + run.stderr


def test_a_grade_cell_that_is_no_check_is_refused(tmp_path, monkeypatch):
    """Is a solution whose code grade cell is not ``check(...)`` refused, since nbgrader would
    give such a cell full marks for running?"""
    from autograder import course, nbgrader_course

    solutions = tmp_path / "solutions"
    notebook = nbformat.read(SOLUTION, as_version=4)
    graded = next(c for c in notebook.cells if c.metadata.get("nbgrader", {}).get("grade"))
    graded.source = "assert True"
    (solutions / ASSIGNMENT).mkdir(parents=True)
    nbformat.write(notebook, solutions / ASSIGNMENT / SOLUTION.name)
    monkeypatch.setattr(course, "SOLUTIONS", solutions)
    with pytest.raises(course.CourseError, match="is not `check"):
        nbgrader_course.build_course(tmp_path / "c", [ASSIGNMENT])


@pytest.mark.parametrize("gradebook_url", ["sqlite", "postgresql"], indirect=True)
def test_nbgrader_commands_grade_as_autograder_grade(gradebook_url, submissions, expected,
                                                     tmp_path):
    """Do generate_assignment, autograde, generate_feedback and export work unchanged, and
    does each student get per grade cell exactly the points of ``autograder grade``?"""
    from nbgrader.api import Gradebook

    course = tmp_path / "course"
    args = ["--db-url", gradebook_url] if gradebook_url else []
    run = cli(sys.executable, "-m", "autograder.cli", "nbgrader-course", str(course),
              "--assignment", ASSIGNMENT, *args)
    assert run.returncode == 0, run.stderr
    nbgrader(course, "generate_assignment", ASSIGNMENT)
    released = course / "release" / ASSIGNMENT / SOLUTION.name
    student = REPO / "assignments" / ASSIGNMENT / SOLUTION.name
    assert released.read_bytes() == student.read_bytes()

    for name, notebook in submissions.items():
        folder = course / "submitted" / name / ASSIGNMENT
        folder.mkdir(parents=True)
        shutil.copy(notebook, folder / notebook.name)
    nbgrader(course, "autograde", ASSIGNMENT)

    url = gradebook_url or f"sqlite:///{course / 'gradebook.db'}"
    source = nbformat.read(course / "source" / ASSIGNMENT / SOLUTION.name, as_version=4)
    function_of = {c.metadata.nbgrader.grade_id: checked_function(c.source)
                   for c in source.cells if c.metadata.get("nbgrader", {}).get("grade")}
    with Gradebook(url) as gradebook:
        for name in submissions:
            got = {function_of[g.name]: g.auto_score for g in gradebook.find_submission_notebook(
                ASSIGNMENT, ASSIGNMENT, name).grades}
            assert got == pytest.approx(expected[name]), name
            assert not any(g.needs_manual_grade for g in gradebook.find_submission_notebook(
                ASSIGNMENT, ASSIGNMENT, name).grades)
    assert 0 < sum(expected["ada"].values()) < sum(function_points(ASSIGNMENT).values())
    assert expected["ada"]["sarsa_update"] > 0  # partial credit within one grade cell
    assert sum(expected["bob"].values()) == 0

    nbgrader(course, "generate_feedback", ASSIGNMENT)
    feedback = (course / "feedback" / "ada" / ASSIGNMENT / f"{ASSIGNMENT}.html").read_text()
    assert "sarsa_update: " in feedback and "hidden" in feedback

    nbgrader(course, "export")
    with (course / "grades.csv").open() as handle:
        rows = {r["student_id"]: r for r in csv.DictReader(handle)}
    for name in submissions:
        assert float(rows[name]["raw_score"]) == pytest.approx(sum(expected[name].values()))
