"""The Gradescope autograder, run as Gradescope runs it, in a simulated ``/autograder`` tree."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest
from helpers import REPO, grade

pytestmark = pytest.mark.slow

ASSIGNMENT = "03_temporal_difference"
SOLUTION = REPO / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
WRONG_TD0_UPDATE = """\
def td0_update(V, x, r, x_next, terminated, alpha, gamma):
    V[x] += alpha * (r + gamma * V[x_next] - V[x])
    return V
"""


@pytest.fixture(scope="module")
def bundle(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("gradescope") / "autograder.zip"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "gradescope-bundle", str(out),
                          "--assignment", ASSIGNMENT], capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    return out


def _autograder_tree(bundle: Path, root: Path, submission: Path | None) -> Path:
    """What Gradescope lays out: the zip in source/, run_autograder beside it, the upload."""
    with zipfile.ZipFile(bundle) as archive:
        archive.extractall(root / "source")
        for info in archive.infolist():  # zipfile drops the executable bits
            mode = info.external_attr >> 16
            if mode & stat.S_IXUSR:
                os.chmod(root / "source" / info.filename, mode & 0o777)
    shutil.copy2(root / "source" / "run_autograder", root / "run_autograder")
    (root / "submission").mkdir()
    if submission is not None:
        shutil.copy(submission, root / "submission" / submission.name)
    return root


def _run_autograder(root: Path) -> dict:
    env = {**os.environ, "AUTOGRADER_ROOT": str(root), "AUTOGRADER_PYTHON": sys.executable}
    env.pop("PYTHONPATH", None)
    run = subprocess.run([str(root / "run_autograder")], capture_output=True, text=True,
                         cwd=root, env=env, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    return json.loads((root / "results" / "results.json").read_text())


def test_bundle_holds_setup_run_autograder_solutions_and_hidden_suites(bundle):
    """Does the zip hold setup.sh and run_autograder at its root, the reference solution, the
    hidden suites and envs, with setup.sh installing the pinned versions and CPU-only torch?"""
    with zipfile.ZipFile(bundle) as archive:
        names = set(archive.namelist())
        setup = archive.read("setup.sh").decode()
    assert {"setup.sh", "run_autograder", "constraints.txt", "requirements.txt",
            f"solutions/{ASSIGNMENT}/{ASSIGNMENT}.ipynb", "envs/__init__.py",
            "autograder/suites/hidden_lib/td.py"} <= names
    assert any(n.startswith(f"autograder/suites/{ASSIGNMENT}/hidden/test_") for n in names)
    assert "-c constraints.txt" in setup and "download.pytorch.org/whl/cpu" in setup
    assert subprocess.run(["bash", "-n", "-c", setup]).returncode == 0


def test_run_autograder_grades_the_submission_as_autograder_grade(bundle, tmp_path):
    """In a simulated /autograder, does run_autograder write results.json with the score of
    `autograder grade`, hidden tests after_published, public ones visible, and a top-level
    output that sums up each function?"""
    notebook = nbformat.read(SOLUTION, as_version=4)
    notebook.cells.append(nbformat.v4.new_code_cell(WRONG_TD0_UPDATE))
    submitted = tmp_path / "upload" / f"{ASSIGNMENT}.ipynb"
    submitted.parent.mkdir()
    nbformat.write(notebook, submitted)
    results = _run_autograder(_autograder_tree(bundle, tmp_path / "autograder", submitted))

    # graded by the bundle's own copy of the grader, which has no git checkout around it
    provenance = results["extra_data"]["provenance"]["assignments"][ASSIGNMENT]
    assert provenance["grader_commit"] is None and provenance["suites_sha256"]
    code, expected, output = grade(submitted)
    assert code == 0, output
    assert results["score"] == expected["score"] < 21
    visibility = {t["name"]: t["visibility"] for t in results["tests"]}
    assert visibility == {t["name"]: t["visibility"] for t in expected["tests"]}
    assert {"visible", "after_published"} == set(visibility.values())
    assert all(t["visibility"] == "after_published" for t in results["tests"]
               if "random" in t["name"].lower())
    assert f"Score: {expected['score']:g} / 21" in results["output"]
    assert "✗ td0_update: " in results["output"] and "✓ sarsa: 4 / 4" in results["output"]
    assert "hidden" in results["output"]


def test_run_autograder_without_a_notebook_scores_zero_with_the_reason(bundle, tmp_path):
    """With nothing of the assignment uploaded, is results.json still written: zero, and why?"""
    results = _run_autograder(_autograder_tree(bundle, tmp_path / "autograder", None))
    assert results["score"] == 0 and results["tests"] == []
    assert "Not graded" in results["output"] and f"{ASSIGNMENT}.ipynb" in results["output"]
