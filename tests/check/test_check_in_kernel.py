"""`check(...)` in a real Jupyter kernel, as a student runs it."""

from __future__ import annotations

import nbformat
import pytest
from helpers import REPO, SOLUTION_01, STUDENT_01
from nbclient import NotebookClient


def execute(path, tmp_path):
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(notebook, timeout=120, kernel_name="python3", allow_errors=True,
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    return notebook


def grade_cells(notebook):
    return [c for c in notebook.cells
            if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("grade")]


def text_of(cell) -> str:
    parts = []
    for output in cell.get("outputs", []):
        parts.append(output.get("text", ""))
        parts.extend(output.get("traceback", []))
        parts.append(output.get("evalue", ""))
    return "\n".join(parts)


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    return execute(SOLUTION_01, tmp_path_factory.mktemp("solved"))


def test_solution_notebook_runs_clean_in_a_kernel(solved):
    """Does the whole solution notebook, demos included, run in a kernel without an error?"""
    errors = [c.source[:60] for c in solved.cells if c.cell_type == "code"
              and any(o.get("output_type") == "error" for o in c.get("outputs", []))]
    assert errors == []


def test_check_passes_on_the_solution(solved):
    """Does every grade cell's check print a passing summary on the solution?"""
    cells = grade_cells(solved)
    assert len(cells) == 8
    for cell in cells:
        assert "✓" in text_of(cell), cell.source


def test_check_fails_on_the_stubs_with_a_short_message(tmp_path):
    """On the stubs, does each check fail, say 'not implemented' and show no traceback noise?"""
    notebook = execute(STUDENT_01, tmp_path)
    cells = grade_cells(notebook)
    assert len(cells) == 8
    for cell in cells:
        text = text_of(cell)
        assert "is not implemented yet" in text, text
        errors = [o for o in cell.outputs if o.get("output_type") == "error"]
        assert errors and errors[0]["ename"] == "CheckFailed"
        assert "site-packages" not in text and str(REPO) not in text
