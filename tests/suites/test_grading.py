"""Every assignment's notebooks graded through the real command line, and the points shown."""

from __future__ import annotations

import re

import nbformat
import pytest
from helpers import REPO, grade, scores_by_function

from autograder.notebook import ASSIGNMENTS
from autograder.points import function_points, markdown_table

BUILT = [a for a in ASSIGNMENTS
         if (REPO / "solutions" / a / f"{a}.ipynb").exists()
         and (REPO / "autograder" / "suites" / a).is_dir()]


def solution(assignment: str):
    return REPO / "solutions" / assignment / f"{assignment}.ipynb"


def student(assignment: str):
    return REPO / "assignments" / assignment / f"{assignment}.ipynb"


@pytest.fixture(scope="module", params=BUILT)
def graded(request, tmp_path_factory) -> tuple[str, dict, dict]:
    """(assignment, the solution's results.json, the student notebook's results.json)."""
    assignment = request.param
    results = []
    for notebook in (solution(assignment), student(assignment)):
        copy = tmp_path_factory.mktemp(assignment) / notebook.name
        copy.write_bytes(notebook.read_bytes())
        status, result, output = grade(copy)
        assert status == 0, output
        results.append(result)
    return assignment, results[0], results[1]


def test_solution_gets_full_marks(graded):
    """Does the reference solution earn every point, in Gradescope's results format?"""
    assignment, solved, _ = graded
    points = function_points(assignment)
    assert solved["score"] == sum(points.values())
    assert scores_by_function(solved) == points
    for test in solved["tests"]:
        assert set(test) == {"name", "score", "max_score", "status", "output", "visibility"}
        assert test["status"] == "passed", test


def test_student_notebook_scores_zero_and_says_not_implemented(graded):
    """Does the stub notebook score zero, each failure saying the function is not implemented?"""
    _, _, stubs = graded
    assert stubs["score"] == 0
    assert stubs["tests"]
    for test in stubs["tests"]:
        function = test["name"].split(":", 1)[0]
        assert f"{function} is not implemented yet" in test["output"], test


def test_hidden_tests_are_hidden_until_published(graded):
    """Are public tests visible and hidden ones shown only after publishing?"""
    _, _, stubs = graded
    assert {t["visibility"] for t in stubs["tests"]} == {"visible", "after_published"}


@pytest.mark.parametrize("assignment", BUILT)
def test_notebook_headings_show_the_suites_points(assignment):
    """Does each function's heading in the notebook show the points the suites give it?"""
    points = function_points(assignment)
    for path in (solution(assignment), student(assignment)):
        text = "".join(c["source"] for c in nbformat.read(path, as_version=4).cells
                       if c["cell_type"] == "markdown")
        shown = {m.group(1): float(m.group(2))
                 for m in re.finditer(r"### `(\w+)` — ([\d.]+) points?", text)}
        assert shown == points, path


@pytest.mark.parametrize("assignment", BUILT)
def test_grade_cells_carry_the_functions_points(assignment):
    """Does each nbgrader grade cell check one function and carry that function's points?"""
    points = function_points(assignment)
    seen = {}
    for cell in nbformat.read(solution(assignment), as_version=4).cells:
        if cell["metadata"].get("nbgrader", {}).get("grade"):
            match = re.fullmatch(r'check\("(\w+)"\)', cell["source"].strip())
            assert match, cell["source"]
            seen[match.group(1)] = cell["metadata"]["nbgrader"]["points"]
    assert seen == points


def test_readme_points_table_matches_the_suites():
    """Is the README's points table the one `autograder points` prints?"""
    assert markdown_table() in (REPO / "README.md").read_text()
