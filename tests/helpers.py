"""Helpers the repository's tests share: building notebooks and grading them for real."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

REPO = Path(__file__).resolve().parent.parent
SOLUTION_01 = REPO / "solutions" / "01_dynamic_programming" / "01_dynamic_programming.ipynb"
STUDENT_01 = REPO / "assignments" / "01_dynamic_programming" / "01_dynamic_programming.ipynb"
IN_CI = os.environ.get("CI") == "true"


def needs_bubblewrap() -> pytest.MarkDecorator:
    """Skip where bubblewrap cannot sandbox, except in CI, where it must."""
    from autograder.sandbox import bubblewrap_works

    works = bubblewrap_works()
    if not works and IN_CI:
        raise RuntimeError("bubblewrap is missing or cannot sandbox here; .ci/run installs it")
    return pytest.mark.skipif(not works, reason="bubblewrap (bwrap) is not installed or cannot "
                              "create a sandbox here; install it with `apt-get install "
                              "bubblewrap`")


def make_notebook(path: Path, cells: list[str], *, base: Path | None = None,
                  first: list[str] = ()) -> Path:
    """A notebook: ``base``'s cells (if any) with ``first`` cells before and ``cells`` after."""
    if base is not None:
        notebook = nbformat.read(base, as_version=4)
    else:
        notebook = nbformat.v4.new_notebook()
    notebook.cells = ([nbformat.v4.new_code_cell(s) for s in first] + notebook.cells
                      + [nbformat.v4.new_code_cell(s) for s in cells])
    nbformat.write(notebook, path)
    return path


def grade(path: Path, *args: str, timeout: float = 600) -> tuple[int, dict, str]:
    """Grade through the real command line; returns (exit status, results.json, stderr)."""
    out = path.with_suffix(".results.json")
    command = [sys.executable, "-m", "autograder.cli", "grade", str(path), "--format",
               "gradescope", "--out", str(out), *args]
    run = subprocess.run(command, capture_output=True, text=True, timeout=timeout, cwd=REPO)
    results = json.loads(out.read_text()) if out.exists() else {}
    return run.returncode, results, run.stdout + run.stderr


def scores_by_function(results: dict) -> dict[str, float]:
    totals: dict[str, float] = {}
    for test in results["tests"]:
        function = test["name"].split(":", 1)[0]
        totals[function] = totals.get(function, 0.0) + test["score"]
    return totals
