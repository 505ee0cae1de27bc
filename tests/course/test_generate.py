"""The student notebooks are nbgrader's ``generate_assignment`` of the solutions."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from autograder import course
from autograder.notebook import ASSIGNMENTS, SKIP_TAG

WITH_SOLUTIONS = [a for a in ASSIGNMENTS if course.solution_notebook(a).is_file()]
FIRST = "01_dynamic_programming"
STUB = ("# YOUR CODE HERE", "raise NotImplementedError()")


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text(encoding="utf-8"))["cells"]


def _source(cell: dict) -> str:
    source = cell["source"]
    return source if isinstance(source, str) else "".join(source)


def _nbgrader(cell: dict) -> dict:
    return cell["metadata"].get("nbgrader", {})


def _functions(source: str) -> dict[str, ast.FunctionDef]:
    return {node.name: node for node in ast.parse(source).body
            if isinstance(node, ast.FunctionDef)}


def _pair(assignment: str) -> list[tuple[dict, dict]]:
    solution = _cells(course.solution_notebook(assignment))
    student = _cells(course.student_notebook(assignment))
    assert [c.get("id") for c in solution] == [c.get("id") for c in student]
    return list(zip(solution, student, strict=True))


def test_generate_all_check_finds_no_drift():
    """Do the committed student notebooks match what nbgrader generates from the solutions?"""
    drifted = course.generate_all(check=True)
    assert drifted == [], (f"assignments/ is out of date for {', '.join(drifted)}: "
                           "run `autograder generate` and commit the result")


@pytest.mark.parametrize("assignment", WITH_SOLUTIONS)
def test_student_notebook_holds_no_solution_code(assignment):
    """Does each graded function in the student notebook keep its signature and docstring,
    with only nbgrader's stub for a body?"""
    text = course.student_notebook(assignment).read_text(encoding="utf-8")
    assert "BEGIN SOLUTION" not in text and "END SOLUTION" not in text
    n_functions = 0
    for solution_cell, student_cell in _pair(assignment):
        if not (_nbgrader(solution_cell).get("solution") and solution_cell["cell_type"] == "code"):
            continue
        source = _source(student_cell)
        assert STUB[0] in source, student_cell["id"]
        solved, stubbed = _functions(_source(solution_cell)), _functions(source)
        # Helpers written inside the solution block are solution code: they go with it.
        assert stubbed.keys() <= solved.keys(), student_cell["id"]
        graded = _nbgrader(solution_cell).get("grade_id")
        assert graded in stubbed or graded not in solved, student_cell["id"]
        for name, function in stubbed.items():
            body = function.body
            if ast.get_docstring(function) is not None:
                assert ast.get_docstring(function) == ast.get_docstring(solved[name])
                body = body[1:]
            assert [ast.unparse(statement) for statement in body] == [STUB[1]], name
            assert ast.dump(function.args) == ast.dump(solved[name].args), name
            assert _dump(function.returns) == _dump(solved[name].returns), name
            n_functions += 1
    assert n_functions > 0


def _dump(node: ast.AST | None) -> str | None:
    """An AST node as text; a missing one (no return annotation) as None."""
    return None if node is None else ast.dump(node)


@pytest.mark.parametrize("assignment", WITH_SOLUTIONS)
def test_student_notebook_keeps_skip_grading_tags(assignment):
    """Are exactly the solution's demo cells tagged ``skip-grading`` in the student notebook?"""
    pairs = _pair(assignment)
    tagged = [[SKIP_TAG in cell["metadata"].get("tags", []) for cell in notebook]
              for notebook in zip(*pairs, strict=True)]
    assert tagged[0] == tagged[1]
    assert any(tagged[1])


@pytest.mark.parametrize("assignment", WITH_SOLUTIONS)
def test_student_notebook_keeps_points_and_checksums(assignment):
    """Does every grade cell keep its points, and every grade, solution and locked cell carry
    the checksum nbgrader computes for it?"""
    import nbformat
    from nbgrader.utils import compute_checksum, is_grade, is_locked, is_solution

    solution = nbformat.read(course.solution_notebook(assignment), as_version=4)
    student = nbformat.read(course.student_notebook(assignment), as_version=4)
    n_grade_cells = 0
    for solution_cell, student_cell in zip(solution.cells, student.cells, strict=True):
        expected, metadata = _nbgrader(solution_cell), _nbgrader(student_cell)
        assert metadata.get("grade_id") == expected.get("grade_id")
        if expected.get("grade"):
            assert metadata["points"] == expected["points"], metadata["grade_id"]
            n_grade_cells += 1
        if is_grade(student_cell) or is_solution(student_cell) or is_locked(student_cell):
            assert metadata.get("checksum") == compute_checksum(student_cell), metadata["grade_id"]
    assert n_grade_cells > 0


def test_generate_student_notebook_is_deterministic(tmp_path):
    """Does generating the same solution twice give identical bytes?"""
    first = course.generate_student_notebook(FIRST, tmp_path / "first")
    second = course.generate_student_notebook(FIRST, tmp_path / "second")
    assert first.name == second.name == f"{FIRST}.ipynb"
    assert first.read_bytes() == second.read_bytes()


def _broken_solution(tmp_path: Path, monkeypatch, drop: str) -> None:
    """A copy of the first solution whose ``min_discount`` cell lost the lines holding ``drop``."""
    notebook = json.loads(course.solution_notebook(FIRST).read_text(encoding="utf-8"))
    (cell,) = [c for c in notebook["cells"] if _nbgrader(c).get("grade_id") == "min_discount"]
    cell["source"] = [line for line in cell["source"] if drop not in line]
    (tmp_path / "solutions" / FIRST).mkdir(parents=True)
    (tmp_path / "solutions" / FIRST / f"{FIRST}.ipynb").write_text(json.dumps(notebook))
    monkeypatch.setattr(course, "SOLUTIONS", tmp_path / "solutions")


def test_generate_reports_nbgrader_errors(tmp_path, monkeypatch):
    """Does a solution nbgrader refuses raise CourseError carrying nbgrader's own message?"""
    _broken_solution(tmp_path, monkeypatch, "### END SOLUTION")
    with pytest.raises(course.CourseError, match="no end solution statement found"):
        course.generate_student_notebook(FIRST, tmp_path / "out")
    assert not (tmp_path / "out" / f"{FIRST}.ipynb").exists()


def test_generate_refuses_solution_cell_without_markers(tmp_path, monkeypatch):
    """Is a solution cell without markers, which nbgrader would stub whole, refused?"""
    _broken_solution(tmp_path, monkeypatch, "SOLUTION")
    with pytest.raises(course.CourseError, match=r"cell \d+ \(min_discount\).*markers"):
        course.generate_student_notebook(FIRST, tmp_path / "out")


def test_generate_gives_missing_cell_ids_stable_values(tmp_path, monkeypatch):
    """Does a solution without cell ids, which nbformat would fill at random, still give the
    same student notebook on every run?"""
    notebook = json.loads(course.solution_notebook(FIRST).read_text(encoding="utf-8"))
    for cell in notebook["cells"]:
        del cell["id"]
    (tmp_path / "solutions" / FIRST).mkdir(parents=True)
    (tmp_path / "solutions" / FIRST / f"{FIRST}.ipynb").write_text(json.dumps(notebook))
    monkeypatch.setattr(course, "SOLUTIONS", tmp_path / "solutions")
    first = course.generate_student_notebook(FIRST, tmp_path / "first")
    second = course.generate_student_notebook(FIRST, tmp_path / "second")
    assert first.read_bytes() == second.read_bytes()
    ids = [cell["id"] for cell in _cells(first)]
    assert ids[0] == "title" and len(set(ids)) == len(ids)
