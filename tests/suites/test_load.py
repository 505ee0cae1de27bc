"""A load test: fifty submissions through grade-class, and the grader stays flat."""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import psutil
import pytest
from helpers import STUDENT_01

from autograder.classroom import grade_class
from autograder.grading import Options

pytestmark = pytest.mark.slow


def footprint() -> tuple[float, int, int, set[int]]:
    me = psutil.Process()
    return (me.memory_info().rss / 2**20, me.num_fds(), me.num_threads(),
            {child.pid for child in me.children(recursive=True)})


def test_fifty_submissions_leave_the_grader_flat(tmp_path: Path):
    """With --jobs 2, do the grader's memory, open files, threads and children stay flat?"""
    submissions = tmp_path / "submissions"
    for i in range(50):
        folder = submissions / f"student{i:02d}"
        folder.mkdir(parents=True)
        shutil.copy(STUDENT_01, folder / STUDENT_01.name)
    out = tmp_path / "results"
    options = Options(select="min_discount")
    *_, children_before = footprint()  # what earlier tests in this process may have left
    first = submissions.parent / "first"
    first.mkdir()
    for i in range(10):
        shutil.copytree(submissions / f"student{i:02d}", first / f"student{i:02d}")
    grade_class(first, out, jobs=2, options=options, progress=io.StringIO())
    rss_warm, fds_warm, threads_warm, children_warm = footprint()
    graded = grade_class(submissions, out, jobs=2, options=options, progress=io.StringIO())
    rss, fds, threads, children = footprint()
    assert len(graded) == 40
    assert len(list(out.glob("*.result.json"))) == 50
    assert (fds, threads) == (fds_warm, threads_warm)
    assert children == children_warm == children_before  # nothing left running, no zombies
    assert rss - rss_warm < 30, f"the grader grew by {rss - rss_warm:.1f} MiB over 40 gradings"
