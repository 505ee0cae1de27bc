"""The student release: no solution and no hidden test in it; it installs and its checks run."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import yaml
from helpers import REPO, SOLUTION_01, STUDENT_01

from autograder import release

pytestmark = pytest.mark.slow

FILLED = "q_iteration_step"
GRADER = "classroom-resources/autograding-command-grader@v1"
REPORTER = "classroom-resources/autograding-grading-reporter@v1"


@pytest.fixture(scope="module")
def released(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("release") / "student-repo"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "release", str(out)],
                         capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    return out


def test_release_holds_no_solution_and_no_hidden_test(released):
    """Does the release hold the student notebooks and public suites, and no solution, no
    hidden suite, no hidden_lib, no hidden test's name?"""
    files = [p for p in released.rglob("*") if p.is_file()]
    folders = {p.name for p in released.rglob("*") if p.is_dir()}
    assert not folders & {"solutions", "hidden", "hidden_lib"}
    hidden_tests = set()
    for path in (REPO / "autograder" / "suites").glob("*/hidden/*.py"):
        hidden_tests |= set(re.findall(r"^def (test_\w+)", path.read_text(), re.M))
    assert hidden_tests
    for path in files:
        text = path.read_text(errors="replace")
        if path.suffix == ".ipynb":
            assert "BEGIN SOLUTION" not in text, path
        assert not [t for t in hidden_tests if t in text], path
    for assignment in release.released_assignments():
        name = f"{assignment}/{assignment}.ipynb"
        assert ((released / "assignments" / name).read_bytes()
                == (REPO / "assignments" / name).read_bytes())
        assert list((released / "autograder" / "suites" / assignment / "public").glob("test_*"))
    workflow = (released / ".github" / "workflows" / "classroom.yml").read_text()
    assert "classroom-resources/autograding-command-grader@v1" in workflow
    assert "classroom-resources/autograding-grading-reporter@v1" in workflow
    assert "download.pytorch.org/whl/cpu" in (released / "README.md").read_text()
    assert "never come into this repository" in (released / "README.md").read_text()


def test_leaks_finds_a_solution_or_a_hidden_suite_slipped_in(released, tmp_path):
    """Does the leak check, which every release passes, find a solution notebook, a solution
    pasted into a student notebook, and a hidden suite?"""
    assert release.leaks(released) == []
    copy = tmp_path / "copy"
    shutil.copytree(released, copy)
    shutil.copy(SOLUTION_01, copy / "answers.ipynb")
    shutil.copytree(REPO / "autograder" / "suites" / "hidden_lib", copy / "autograder" / "lib")
    found = "\n".join(release.leaks(copy))
    assert "answers.ipynb: holds solution code" in found
    assert "autograder/lib/" in found and "01_dynamic_programming's solution" in found


def _filled_notebook(path: Path) -> Path:
    """The student notebook with FILLED written in, as a student would: the solution's body."""
    solution = nbformat.read(SOLUTION_01, as_version=4)
    student = nbformat.read(STUDENT_01, as_version=4)
    body = next(c.source for c in solution.cells
                if c.metadata.get("nbgrader", {}).get("grade_id") == FILLED)
    cell = next(c for c in student.cells
                if c.metadata.get("nbgrader", {}).get("grade_id") == FILLED)
    cell.source = "\n".join(line for line in body.splitlines() if "SOLUTION" not in line)
    nbformat.write(student, path)
    return path


def test_release_installs_in_a_fresh_venv_and_its_public_checks_run(released, tmp_path):
    """In a fresh virtual environment with only the release installed, do the public checks of
    a student notebook with one function filled in pass for it and fail for the others, as
    the GitHub Classroom steps read them?"""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    install = subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-compile", "-c",
         str(released / "constraints.txt"), "-e", str(released)],
        capture_output=True, text=True, timeout=900)
    assert install.returncode == 0, install.stdout + install.stderr
    notebook = _filled_notebook(released / "assignments" / "01_dynamic_programming"
                                / "01_dynamic_programming.ipynb")
    outside = tmp_path / "elsewhere"
    outside.mkdir()  # not the repository: only what the venv installed can be imported
    env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(tmp_path)}
    run = subprocess.run([str(python), "-m", "autograder.public_checks", "run", str(notebook),
                          "--out", str(outside / "public-checks.json")],
                         capture_output=True, text=True, cwd=outside, timeout=600, env=env)
    assert run.returncode == 1, run.stdout + run.stderr
    assert f"✓ {FILLED}: " in run.stdout and "✗ q_iteration: " in run.stdout
    verdicts = json.loads((outside / "public-checks.json").read_text())["01_dynamic_programming"]
    assert verdicts["problems"] == []
    assert {f for f, v in verdicts["functions"].items() if v["passed"]} == {FILLED}
    where = subprocess.run([str(python), "-c", "import autograder; print(autograder.__file__)"],
                           capture_output=True, text=True, cwd=outside)
    assert Path(where.stdout.strip()).is_relative_to(released)

    # The workflow's own Classroom steps for this notebook, run as GitHub would run them.
    workflow = yaml.safe_load((released / ".github" / "workflows" / "classroom.yml").read_text())
    steps = workflow["jobs"]["public-checks"]["steps"]
    graders = [s for s in steps if s.get("uses") == GRADER]
    reporter = next(s for s in steps if s.get("uses") == REPORTER)
    ids = [s["id"] for s in graders]
    assert reporter["with"]["runners"].split(",") == ids
    assert set(reporter["env"]) == {f"{i.upper()}_RESULTS" for i in ids}
    ran = {}
    for step in graders:
        if " 01_dynamic_programming " in f" {step['with']['command']} ":
            verdict = subprocess.run(["bash", "-c", step["with"]["command"]], cwd=outside,
                                     env=env, capture_output=True, text=True)
            ran[step["with"]["command"].split()[-1]] = verdict.returncode
            assert int(step["with"]["max-score"]) >= 1
    assert ran == {f: 0 if f == FILLED else 1 for f in verdicts["functions"]}


def test_the_public_checks_import_without_unix_only_modules():
    """Do check() and the public checks import where Python has no ``resource``, ``fcntl`` or
    ``termios`` (Windows), since the student path never sandboxes?"""
    code = ("import sys, psutil\n"  # psutil brings its own per-platform code
            "for name in ('resource', 'fcntl', 'termios'):\n"
            "    sys.modules[name] = None\n"
            "import autograder.check, autograder.public_checks\n"
            "print('imported')")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert run.stdout.strip() == "imported", run.stderr
