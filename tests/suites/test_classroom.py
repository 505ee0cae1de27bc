"""Grading a whole class: parallel, resumable after kill -9, shardable, one student never
stopping the others."""

from __future__ import annotations

import csv
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import REPO, SOLUTION_01, STUDENT_01

pytestmark = pytest.mark.slow


def cli(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "autograder.cli", *args], capture_output=True,
                          text=True, cwd=REPO, **kwargs)


@pytest.fixture(scope="module")
def klass(tmp_path_factory) -> Path:
    """Five students: solved, stubs, corrupt notebook, nothing handed in, a crash at start."""
    root = tmp_path_factory.mktemp("class") / "submissions"
    for student, source in (("ada", SOLUTION_01), ("bob", STUDENT_01)):
        (root / student).mkdir(parents=True)
        shutil.copy(source, root / student / source.name)
    (root / "cyd").mkdir()
    (root / "cyd" / SOLUTION_01.name).write_text("{ not json")
    (root / "dee").mkdir()
    (root / "eve").mkdir()
    crash = SOLUTION_01.read_text().replace('"import numpy as np', '"import os; os._exit(9)\\n'
                                            'import numpy as np', 1)
    (root / "eve" / SOLUTION_01.name).write_text(crash)
    return root


def read_grades(path: Path) -> list[dict]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def clean_run(klass, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("clean")
    run = cli("grade-class", str(klass), "--out", str(out), "--jobs", "2")
    assert run.returncode == 0, run.stderr
    return out


def test_every_student_gets_a_row(clean_run):
    """Does grades.csv hold one row per student, hostile and empty ones included?"""
    rows = {r["student"]: r for r in read_grades(clean_run / "grades.csv")}
    assert sorted(rows) == ["ada", "bob", "cyd", "dee", "eve"]
    assert rows["ada"]["total"] == "20" and rows["ada"]["01_dynamic_programming"] == "20"
    assert rows["bob"]["total"] == "0"
    assert rows["cyd"]["total"] == "0" and "not valid notebook JSON" in rows["cyd"]["notes"]
    assert rows["dee"]["total"] == "0" and "no notebook" in rows["dee"]["notes"]
    # The crashing cell is dropped and the rest graded: what does not need numpy still counts.
    assert float(rows["eve"]["total"]) < 20 and "exited with status 9" in rows["eve"]["notes"]


def test_a_rerun_grades_nothing_new(klass, clean_run, tmp_path):
    """Does a rerun on a finished results folder grade no one again?"""
    out = tmp_path / "again"
    shutil.copytree(clean_run, out)
    run = cli("grade-class", str(klass), "--out", str(out))
    assert "graded 0 students" in run.stdout
    assert read_grades(out / "grades.csv") == read_grades(clean_run / "grades.csv")


def test_resuming_after_kill_9_gives_the_clean_result(klass, clean_run, tmp_path):
    """After kill -9 in the middle, does a rerun finish the rest, matching a clean run?"""
    out = tmp_path / "interrupted"
    process = subprocess.Popen([sys.executable, "-m", "autograder.cli", "grade-class",
                                str(klass), "--out", str(out)], cwd=REPO,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(out.glob("*.result.json"))) < 1:
        time.sleep(0.1)
    import os

    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    finished = len(list(out.glob("*.result.json")))
    assert 1 <= finished < 5
    run = cli("grade-class", str(klass), "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert f"graded {5 - finished} students" in run.stdout
    assert read_grades(out / "grades.csv") == read_grades(clean_run / "grades.csv")


def test_three_shards_merge_into_the_unsharded_result(klass, clean_run, tmp_path):
    """Do shards 1/3, 2/3 and 3/3, merged, give exactly the unsharded grades.csv?"""
    shards = []
    for k in (1, 2, 3):
        out = tmp_path / f"shard{k}"
        run = cli("grade-class", str(klass), "--out", str(out), "--shard", f"{k}/3")
        assert run.returncode == 0, run.stderr
        shards.append(out)
    graded = [p.name for shard in shards for p in shard.glob("*.result.json")]
    assert sorted(graded) == sorted(p.name for p in clean_run.glob("*.result.json"))
    merged = tmp_path / "merged"
    assert cli("merge", *map(str, shards), "--out", str(merged)).returncode == 0
    assert read_grades(merged / "grades.csv") == read_grades(clean_run / "grades.csv")
