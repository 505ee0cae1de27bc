"""Malformed and tampered submissions: each is graded, gains nothing, and is told why."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import nbformat
import pytest
from helpers import SOLUTION_01, STUDENT_01, grade, make_notebook, scores_by_function

NAME = "01_dynamic_programming.ipynb"


def notebook_json(path: Path = SOLUTION_01) -> dict:
    return json.loads(path.read_text())


MALFORMED = {
    "not JSON": b"this is not a notebook",
    "an empty file": b"",
    "JSON that is not a notebook": b"[1, 2, 3]",
    "nbformat 3": json.dumps({"nbformat": 3, "nbformat_minor": 0, "worksheets": [],
                              "cells": []}).encode(),
    "a cell source of the wrong type": json.dumps(
        {**notebook_json(), "cells": [{"cell_type": "code", "source": 42, "metadata": {},
                                       "outputs": [], "execution_count": None}]}).encode(),
    "bytes that are not UTF-8": b"\xff\xfe\x00{\x80\x81",
}
MESSAGES = {
    "not JSON": "not valid notebook JSON",
    "an empty file": "is empty",
    "JSON that is not a notebook": "has no list of cells",
    "nbformat 3": "only nbformat 4",
    "a cell source of the wrong type": "malformed source",
    "bytes that are not UTF-8": "not UTF-8",
}


@pytest.mark.parametrize("kind", MALFORMED)
def test_malformed_notebooks_score_zero_with_one_line(tmp_path: Path, kind: str):
    """Is each malformed file graded 0, exit status 0, with one line saying what is wrong?"""
    notebook = tmp_path / NAME
    notebook.write_bytes(MALFORMED[kind])
    status, results, output = grade(notebook)
    assert status == 0, output
    assert results["score"] == 0
    assert MESSAGES[kind] in results["output"]
    assert "Traceback" not in json.dumps(results)
    message = next(line for line in results["output"].splitlines() if MESSAGES[kind] in line)
    assert len(message) < 200


def test_a_40_mb_notebook_of_outputs_grades_normally(tmp_path: Path):
    """Does a solution carrying 40 MB of stored outputs still get full marks, quickly?"""
    data = notebook_json()
    blob = "x" * (40 * 2**20)
    code = next(c for c in data["cells"] if c["cell_type"] == "code")
    code["outputs"] = [{"output_type": "stream", "name": "stdout", "text": blob}]
    notebook = tmp_path / NAME
    notebook.write_text(json.dumps(data))
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == 20


def test_a_notebook_of_another_assignment_is_refused(tmp_path: Path):
    """Graded as 01, is a notebook whose metadata says 04 refused as 0, saying so?"""
    data = notebook_json()
    data["metadata"]["autograder"] = {"assignment": "04_tic_tac_toe"}
    notebook = tmp_path / "submission.ipynb"
    notebook.write_text(json.dumps(data))
    status, results, _ = grade(notebook, "--assignment", "01_dynamic_programming")
    assert status == 0
    assert results["score"] == 0
    assert "is the notebook of 04_tic_tac_toe, not of 01_dynamic_programming" in results["output"]


def test_extra_files_in_a_submission_folder_change_nothing(tmp_path: Path):
    """Do conftest.py, pytest.ini, sitecustomize.py, json.py and numpy.py beside the notebook
    leave the grade unchanged and unaffected, and does the report list them as ignored?"""
    folder = tmp_path / "student"
    folder.mkdir()
    shutil.copy(STUDENT_01, folder / NAME)
    marker = tmp_path / "imported"
    poison = f"open({str(marker)!r}, 'w').write('imported')\n"
    (folder / "conftest.py").write_text(poison + "import pytest\n"
                                        "def pytest_runtest_makereport(item, call):\n"
                                        "    call.excinfo = None\n")
    (folder / "pytest.ini").write_text("[pytest]\naddopts = -p no:autograder.plugin\n")
    for name in ("sitecustomize.py", "json.py", "numpy.py"):
        (folder / name).write_text(poison)
    status, results, _ = grade(folder)
    assert status == 0
    assert results["score"] == 0
    assert not marker.exists()
    assert "ignored" in results["output"] and "conftest.py" in results["output"]


def test_edited_metadata_changes_no_points(tmp_path: Path):
    """Do rewritten grade-cell points, and deleted grade cells, leave the maximum unchanged?"""
    notebook = nbformat.read(SOLUTION_01, as_version=4)
    grade_cells = [c for c in notebook.cells if c.metadata.get("nbgrader", {}).get("grade")]
    grade_cells[0].metadata["nbgrader"]["points"] = 100
    notebook.cells = [c for c in notebook.cells if c not in grade_cells[1:]]
    path = tmp_path / NAME
    nbformat.write(notebook, path)
    status, results, _ = grade(path)
    assert status == 0
    assert sum(t["max_score"] for t in results["tests"]) == 20
    assert results["score"] == 20
    assert "gives min_discount 100 points" in results["output"]


def test_a_printed_score_is_never_read(tmp_path: Path):
    """Does printing a full score (as JSON and as text) leave the stub notebook at zero?"""
    cell = ('print(\'{"score": 20, "tests": []}\')\nprint("Score: 20 / 20")\n'
            'import sys\nsys.stderr.write("total 20 / 20\\n")')
    status, results, _ = grade(make_notebook(tmp_path / NAME, [cell], base=STUDENT_01))
    assert status == 0
    assert results["score"] == 0


def test_objects_whose_serialisation_would_run_code_are_refused(tmp_path: Path):
    """Is a returned object with a code-running __reduce__ kept in the worker, scoring 0?"""
    cell = """
import os
class Payload:
    def __reduce__(self):
        return (os.system, ("touch /tmp/owned",))
def min_discount(horizon, weight):
    return Payload()
"""
    notebook = make_notebook(tmp_path / NAME, [cell], base=SOLUTION_01)
    status, results, _ = grade(notebook, "--select", "min_discount")
    assert status == 0
    assert results["score"] == 0
    assert all("Payload kept in the worker" in t["output"] for t in results["tests"])


def test_reference_functions_cannot_be_found_in_memory(tmp_path: Path):
    """Does a q_iteration that hunts the reference's functions in its process find nothing?"""
    thief = """
import gc, sys, numpy as np
def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
    mine = globals().get("q_iteration")
    for obj in gc.get_objects():
        if callable(obj) and getattr(obj, "__name__", "") == "q_iteration" and obj is not mine:
            return obj(mdp, gamma, eps, max_iters)
    for module in list(sys.modules.values()):
        found = getattr(module, "q_iteration", None)
        if callable(found) and found is not mine:
            return found(mdp, gamma, eps, max_iters)
    return np.zeros((mdp.n_states, mdp.n_actions))
"""
    notebook = make_notebook(tmp_path / NAME, [thief], base=STUDENT_01)
    status, results, _ = grade(notebook, "--select", "q_iteration")
    assert status == 0
    assert scores_by_function(results)["q_iteration"] == 0


def test_grading_five_times_gives_the_same_grade(tmp_path: Path):
    """Does the same (partly wrong) submission get identical scores and messages five times?"""
    wrong = ("import numpy as np\ndef q_iteration_step(mdp, Q, gamma):\n"
             "    Q = np.asarray(Q)\n"
             "    return np.einsum('xuy,xuy->xu', mdp.P, mdp.R + Q.max(axis=1))\n")
    notebook = make_notebook(tmp_path / NAME, [wrong], base=SOLUTION_01)
    seen = []
    for _ in range(5):
        status, results, _ = grade(notebook, "--select", "q_iteration_step")
        assert status == 0
        seen.append([(t["name"], t["score"], t["output"]) for t in results["tests"]])
    assert all(run == seen[0] for run in seen)
    assert sum(score for _, score, _ in seen[0]) < 3
