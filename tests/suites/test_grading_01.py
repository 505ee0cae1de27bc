"""01 graded through the real command line: --select, the text table, what feedback shows."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
from helpers import REPO, SOLUTION_01, grade

from autograder.points import function_points

HIDDEN_01 = REPO / "autograder" / "suites" / "01_dynamic_programming" / "hidden"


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
