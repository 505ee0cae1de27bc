"""Values a test asks the worker to keep, and pass back by reference."""

from pathlib import Path

import pytest
from helpers import make_notebook

from autograder.boundary import Handle
from autograder.submission import Submission, Timeouts, WorkerCrashed

CELL = """
def table(n):
    return {(i, i + 1): float(i) for i in range(n)}

def lookup(values, key):
    return values[key]

def size(values):
    return len(values)
"""


@pytest.fixture
def submission(tmp_path: Path):
    notebook = make_notebook(tmp_path / "keep.ipynb", [CELL])
    submission = Submission(notebook, timeouts=Timeouts(cell=10, notebook=30, call=10))
    yield submission
    submission.close()


def test_a_kept_value_is_passed_back_by_reference(submission):
    """Does a kept dict stay in the worker, and arrive whole when passed to another function?"""
    kept = submission.call("table", (5000,), keep=True)
    assert isinstance(kept, Handle)
    assert submission.call("size", (kept,)) == 5000
    assert submission.call("lookup", (kept, (7, 8))) == 7.0


def test_a_handle_from_another_worker_is_refused(tmp_path: Path, submission):
    """Is a handle kept by one worker refused by another, with a message saying why?"""
    other = Submission(make_notebook(tmp_path / "other.ipynb", [CELL]))
    try:
        kept = other.call("table", (3,), keep=True)
        with pytest.raises(WorkerCrashed, match="kept by another worker"):
            submission.call("size", (kept,))
    finally:
        other.close()
