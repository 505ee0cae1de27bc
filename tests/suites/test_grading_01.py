"""The 01 notebooks graded through the real command line, and the points they show."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from helpers import REPO, SOLUTION_01, STUDENT_01, grade, scores_by_function

from autograder.points import function_points, markdown_table

HIDDEN_01 = REPO / "autograder" / "suites" / "01_dynamic_programming" / "hidden"


@pytest.fixture(scope="module")
def solution_results(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("solution")
    notebook = folder / SOLUTION_01.name
    notebook.write_bytes(SOLUTION_01.read_bytes())
    status, results, output = grade(notebook)
    assert status == 0, output
    return results


@pytest.fixture(scope="module")
def student_results(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("student")
    notebook = folder / STUDENT_01.name
    notebook.write_bytes(STUDENT_01.read_bytes())
    status, results, output = grade(notebook)
    assert status == 0, output
    return results


def test_solution_gets_full_marks(solution_results):
    """Does the reference solution earn every point, in Gradescope's results format?"""
    assert solution_results["score"] == 20
    for test in solution_results["tests"]:
        assert set(test) == {"name", "score", "max_score", "status", "output", "visibility"}
        assert test["status"] == "passed", test
        assert test["score"] == test["max_score"]


def test_student_notebook_scores_zero_and_says_not_implemented(student_results):
    """Does the stub notebook score zero, each failure saying the function is not implemented?"""
    assert student_results["score"] == 0
    assert student_results["tests"]
    for test in student_results["tests"]:
        function = test["name"].split(":", 1)[0]
        assert f"{function} is not implemented yet" in test["output"], test


def test_hidden_tests_are_hidden_until_published(student_results):
    """Are public tests visible and hidden ones shown only after publishing?"""
    visibility = {t["visibility"] for t in student_results["tests"]}
    assert visibility == {"visible", "after_published"}


def test_feedback_never_contains_hidden_test_code(tmp_path: Path):
    """Does the feedback of a wrong submission quote no line of the hidden suites?"""
    wrong = "import numpy as np\ndef q_iteration_step(mdp, Q, gamma):\n    return np.zeros((3,))\n"
    notebook = tmp_path / "01_dynamic_programming.ipynb"
    nb = nbformat.read(SOLUTION_01, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(wrong))
    nbformat.write(nb, notebook)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] < 20
    shown = json.dumps(results, ensure_ascii=False)
    code_lines = {line.strip() for path in HIDDEN_01.glob("*.py")
                  for line in path.read_text().splitlines()
                  if len(line.strip()) > 25 and not line.strip().startswith(('"""', "#"))
                  and '"""' not in line}
    leaked = [line for line in code_lines if line in shown]
    assert leaked == []


def test_select_matches_the_function_exactly(tmp_path: Path):
    """Does --select q_iteration grade q_iteration's tests and not q_iteration_step's?"""
    notebook = tmp_path / SOLUTION_01.name
    notebook.write_bytes(SOLUTION_01.read_bytes())
    status, results, _ = grade(notebook, "--select", "q_iteration")
    assert status == 0
    functions = {t["name"].split(":", 1)[0] for t in results["tests"]}
    assert functions == {"q_iteration"}
    assert results["score"] == function_points("01_dynamic_programming")["q_iteration"]


def test_text_report_is_a_table(tmp_path: Path):
    """Does --format text print one row per function and the total?"""
    notebook = tmp_path / SOLUTION_01.name
    notebook.write_bytes(SOLUTION_01.read_bytes())
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook),
                          "--format", "text"], capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    for function in function_points("01_dynamic_programming"):
        assert re.search(rf"^\s+{function}\s+\d", run.stdout, re.MULTILINE), function
    assert re.search(r"total\s+20 / 20", run.stdout)


def test_notebook_headings_show_the_suites_points():
    """Does each function's heading in the notebook show the points the suites give it?"""
    points = function_points("01_dynamic_programming")
    for path in (SOLUTION_01, STUDENT_01):
        text = "".join("".join(c["source"]) for c in nbformat.read(path, as_version=4).cells
                       if c["cell_type"] == "markdown")
        shown = {m.group(1): float(m.group(2))
                 for m in re.finditer(r"### `(\w+)` — ([\d.]+) points?", text)}
        assert shown == points, path


def test_grade_cells_carry_the_functions_points():
    """Does each nbgrader grade cell check one function and carry that function's points?"""
    points = function_points("01_dynamic_programming")
    cells = [c for c in nbformat.read(SOLUTION_01, as_version=4).cells
             if c["metadata"].get("nbgrader", {}).get("grade")]
    seen = {}
    for cell in cells:
        match = re.fullmatch(r'check\("(\w+)"\)', cell["source"].strip())
        assert match, cell["source"]
        seen[match.group(1)] = cell["metadata"]["nbgrader"]["points"]
    assert seen == points


def test_readme_points_table_matches_the_suites():
    """Is the README's points table the one `autograder points` prints?"""
    assert markdown_table() in (REPO / "README.md").read_text()


def test_scores_by_function_of_the_solution(solution_results):
    """Does each function of the solution earn exactly the points the suites give it?"""
    assert scores_by_function(solution_results) == function_points("01_dynamic_programming")


def test_grading_works_from_a_checkout_under_tmp(tmp_path: Path):
    """Under the sandbox's private /tmp, can a checkout that lives in /tmp still be graded?"""
    files = subprocess.run(["git", "ls-files", "-z"], capture_output=True, cwd=REPO,
                           check=True).stdout.decode().split("\0")
    checkout = tmp_path / "checkout"
    for name in filter(None, files):
        source = REPO / name
        if source.is_file():
            target = checkout / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(source.read_bytes())
    notebook = checkout / "solutions" / "01_dynamic_programming" / SOLUTION_01.name
    out = tmp_path / "r.json"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook),
                          "--format", "gradescope", "--out", str(out)],
                         capture_output=True, text=True, cwd=checkout,
                         env={**os.environ, "PYTHONPATH": str(checkout)})
    assert run.returncode == 0, run.stdout + run.stderr
    results = json.loads(out.read_text())
    assert results["score"] == 20, [t["output"] for t in results["tests"] if t["output"]]
