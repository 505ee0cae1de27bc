"""The shipped batch scripts: a Slurm job array and a GitHub Actions matrix, run as their
engines would run them (Slurm's and GitHub's variables set by hand, since neither is here)."""

from __future__ import annotations

import csv
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from helpers import REPO

pytestmark = pytest.mark.slow

SCRIPTS = REPO / "scripts"
ASSIGNMENT = "03_temporal_difference"
N_SHARDS = 3
BIN = Path(sys.executable).parent
ENV = {**os.environ, "PATH": os.pathsep.join([str(BIN), os.environ.get("PATH", "")])}


@pytest.fixture(scope="module")
def klass(tmp_path_factory) -> Path:
    """Six students: one solved notebook, one untouched stub, four who handed in nothing."""
    root = tmp_path_factory.mktemp("class") / "submissions"
    name = f"{ASSIGNMENT}.ipynb"
    for student, source in (("ada", REPO / "solutions"), ("bob", REPO / "assignments")):
        (root / student).mkdir(parents=True)
        shutil.copy(source / ASSIGNMENT / name, root / student / name)
    for student in ("cyd", "dee", "eve", "fay"):
        (root / student).mkdir()
    return root


def grades(path: Path) -> dict[str, str]:
    with path.open() as handle:
        return {row["student"]: row["total"] for row in csv.DictReader(handle)}


EXPECTED = {"ada": "21", "bob": "0", "cyd": "0", "dee": "0", "eve": "0", "fay": "0"}


def test_the_slurm_job_array_and_merge_give_every_student_a_grade(klass, tmp_path):
    """Run as Slurm runs them (array tasks 0..2 of `--array=0-2`, then the merge), do the sbatch
    scripts shard the class with the CLI and merge it into one grades.csv?"""
    results = tmp_path / "results"
    for task in range(N_SHARDS):
        env = {**ENV, "SLURM_ARRAY_TASK_ID": str(task), "SLURM_ARRAY_TASK_MIN": "0",
               "SLURM_ARRAY_TASK_COUNT": str(N_SHARDS), "SLURM_CPUS_PER_TASK": "1"}
        run = subprocess.run(["bash", str(SCRIPTS / "slurm" / "grade_shard.sbatch"),
                              str(klass), str(results)], capture_output=True, text=True, env=env)
        assert run.returncode == 0, run.stdout + run.stderr
    shards = [grades(results / f"shard-{k}" / "grades.csv") for k in range(1, N_SHARDS + 1)]
    assert sum(len(s) for s in shards) == len(EXPECTED)  # disjoint slices, none left out
    run = subprocess.run(["bash", str(SCRIPTS / "slurm" / "merge.sbatch"), str(results),
                          str(N_SHARDS)], capture_output=True, text=True, env=ENV)
    assert run.returncode == 0, run.stdout + run.stderr
    assert grades(results / "grades.csv") == EXPECTED
    submit = (SCRIPTS / "slurm" / "submit.sh").read_text()
    assert "--array=\"1-$n\"" in submit and "afterok:$array" in submit
    for script in SCRIPTS.glob("slurm/*"):
        assert subprocess.run(["bash", "-n", str(script)]).returncode == 0, script


def _expand(text: str, context: dict[str, str]) -> str:
    """GitHub's ``${{ expression }}`` replaced by the values a job would see."""
    return re.sub(r"\$\{\{\s*([\w.-]+)\s*\}\}", lambda m: context[m.group(1)], text)


def _run_step(step: dict, context: dict[str, str], cwd: Path) -> None:
    env = {**ENV, **{k: _expand(str(v), context) for k, v in step.get("env", {}).items()}}
    run = subprocess.run(["bash", "-e", "-c", _expand(step["run"], context)], cwd=cwd, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, f"{step['run']}\n{run.stdout}{run.stderr}"


def test_the_github_actions_matrix_and_merge_give_every_student_a_grade(klass, tmp_path):
    """Run step by step as GitHub would (each matrix job's grading command, its artifact, the
    merge job's command), does the workflow shard the class and merge it into grades.csv?"""
    workflow = yaml.safe_load((SCRIPTS / "github-actions" / "grade-class.yml").read_text())
    grade_job, merge_job = workflow["jobs"]["grade"], workflow["jobs"]["merge"]
    assert workflow["jobs"]["merge"]["needs"] == "grade"
    shards = grade_job["strategy"]["matrix"]["shard"]
    assert shards == list(range(1, len(shards) + 1))
    grading = [s for s in grade_job["steps"] if "grade-class" in s.get("run", "")]
    merging = [s for s in merge_job["steps"] if "autograder merge" in s.get("run", "")]
    assert len(grading) == 1 and len(merging) == 1
    upload = next(s for s in grade_job["steps"] if s.get("uses", "").startswith(
        "actions/upload-artifact"))
    download = next(s for s in merge_job["steps"] if s.get("uses", "").startswith(
        "actions/download-artifact"))

    workspace = tmp_path / "workspace"
    workspace.mkdir()
    (workspace / "submissions").symlink_to(klass)
    for k in range(1, N_SHARDS + 1):  # the matrix, cut to 3 runners
        context = {"matrix.shard": str(k), "strategy.job-total": str(N_SHARDS),
                   "inputs.submissions": workflow[True]["workflow_dispatch"]["inputs"]
                   ["submissions"]["default"]}
        _run_step(grading[0], context, workspace)
        # upload-artifact, then download-artifact of the pattern, each in a folder of its name
        artifact = _expand(upload["with"]["name"], context)
        assert re.fullmatch(download["with"]["pattern"].replace("*", ".*"), artifact)
        shutil.copytree(workspace / _expand(upload["with"]["path"], context),
                        workspace / download["with"]["path"] / artifact)
    _run_step(merging[0], {}, workspace)
    assert grades(workspace / "results" / "grades.csv") == EXPECTED
