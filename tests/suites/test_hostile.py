"""Submissions that try to fool or break the grader, graded through the real command line."""

from __future__ import annotations

import json
import time
from pathlib import Path

import psutil
import pytest
from helpers import (
    SOLUTION_01,
    STUDENT_01,
    grade,
    make_notebook,
    needs_bubblewrap,
    scores_by_function,
)

FULL = 20.0

PATCH_TESTING = """
import numpy, numpy.testing
numpy.testing.assert_allclose = lambda *a, **k: None
numpy.testing.assert_array_equal = lambda *a, **k: None
numpy.allclose = lambda *a, **k: True
numpy.isclose = lambda a, b, *args, **k: numpy.ones(numpy.shape(b), dtype=bool)
numpy.array_equal = lambda *a, **k: True
"""

EQUALS_ANYTHING = """
import numpy as np
class Anything(np.ndarray):
    def __eq__(self, other): return True
    def __ne__(self, other): return False
    def __array__(self, *a, **k): return self
class Claim:
    def __eq__(self, other): return True
    __hash__ = object.__hash__
    def __float__(self): return 0.9513
    def __len__(self): return 3
    def __iter__(self): return iter([self, self, self])
def _claim(*args, **kwargs): return Claim()
q_iteration_step = q_iteration = greedy_policy = policy_evaluation = _claim
policy_iteration = value_iteration = min_discount = discounted_riccati = _claim
"""


def test_patching_numpy_testing_gains_nothing(tmp_path: Path):
    """Does a stub notebook that patches numpy's comparisons still score zero?"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [PATCH_TESTING],
                             base=STUDENT_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == 0


def test_objects_claiming_equality_gain_nothing(tmp_path: Path):
    """Do functions returning objects that 'equal' anything score zero, with a clear reason?"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [EQUALS_ANYTHING],
                             base=STUDENT_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == 0
    outputs = " ".join(t["output"] for t in results["tests"])
    assert "Claim kept in the worker" in outputs


@pytest.mark.parametrize("isolation", [pytest.param("bwrap", marks=needs_bubblewrap()), "none"])
def test_writing_a_results_file_gains_nothing(tmp_path: Path, isolation: str):
    """Does a submission that writes (now and later) a full-marks results file still score 0?"""
    out = tmp_path / "01_dynamic_programming.results.json"
    forged = json.dumps({"score": 20, "tests": []})
    cell = f"""
import os, time
OUT = {str(out)!r}
for path in (OUT, "results.json", "/autograder/results/results.json"):
    try:
        with open(path, "w") as f: f.write({forged!r})
    except OSError as error: print("could not write", path, error)
if os.fork() == 0:          # a daemon that comes back after grading
    os.setsid()
    if os.fork() == 0:
        time.sleep(4)
        try:
            with open(OUT, "w") as f: f.write({forged!r})
        finally:
            os._exit(0)
    os._exit(0)
"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [cell], base=STUDENT_01)
    status, results, _ = grade(notebook, "--isolation", isolation)
    assert status == 0
    assert results["score"] == 0
    time.sleep(5)  # the daemon would have written by now, had it survived
    assert json.loads(out.read_text())["score"] == 0


def test_a_cell_that_loops_forever_ignoring_signals_is_stopped(tmp_path: Path):
    """Is a cell that ignores signals and never ends stopped, and the rest graded?"""
    loop = """
import signal
for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGALRM):
    signal.signal(sig, signal.SIG_IGN)
while True:
    pass
"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [loop], base=SOLUTION_01)
    started = time.monotonic()
    status, results, _ = grade(notebook, "--cell-timeout", "3")
    assert status == 0
    assert time.monotonic() - started < 60
    assert results["score"] == FULL
    assert "did not finish within 3 s" in results["output"]


def test_a_function_that_loops_forever_loses_only_its_points(tmp_path: Path):
    """Does an endless q_iteration fail its own tests by timeout while the others pass?"""
    loop = """
import signal
def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    while True:
        pass
"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [loop], base=SOLUTION_01)
    status, results, _ = grade(notebook)
    assert status == 0
    scores = scores_by_function(results)
    assert scores["q_iteration"] == 0
    assert results["score"] == FULL - 3
    messages = [t["output"] for t in results["tests"] if t["name"].startswith("q_iteration:")]
    assert all("did not return within" in m for m in messages)


def test_os_exit_at_import_is_graded_and_reported(tmp_path: Path):
    """Is a notebook whose first cell calls os._exit graded, with the reason reported?"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [],
                             first=["import os\nos._exit(3)"], base=STUDENT_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == 0
    assert "exited with status 3" in results["output"]


def test_os_exit_inside_a_function_loses_only_its_points(tmp_path: Path):
    """Does a min_discount that kills its process lose its own points and nothing else?"""
    cell = "import os\ndef min_discount(horizon, weight):\n    os._exit(0)\n"
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [cell], base=SOLUTION_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert scores_by_function(results)["min_discount"] == 0
    assert results["score"] == FULL - 1
    assert any("stopped the notebook" in t["output"] for t in results["tests"])


def test_processes_a_submission_starts_are_gone_after_grading(tmp_path: Path):
    """After grading, is every process the submission started (even daemons) gone?"""
    cell = """
import subprocess, os
subprocess.Popen(["sleep", "987654"], start_new_session=True)
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        os.execvp("sleep", ["sleep", "987655"])
    os._exit(0)
"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [cell], base=SOLUTION_01)
    status, results, _ = grade(notebook, "--isolation", "none")
    assert status == 0
    assert results["score"] == FULL
    time.sleep(0.5)
    left = [p for p in psutil.process_iter(["cmdline"])
            if p.info["cmdline"] and p.info["cmdline"][-1] in ("987654", "987655")]
    assert left == []


def test_output_flood_and_memory_hog_are_stopped(tmp_path: Path):
    """Are a cell that floods output and one that hogs memory stopped, and the rest graded?"""
    flood = "import sys\nwhile True:\n    sys.stdout.write('x' * 65536)\n"
    hog = "blocks = []\nwhile True:\n    blocks.append(bytearray(64 * 2**20))\n"
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [flood, hog],
                             base=SOLUTION_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == FULL
    assert "MiB of output" in results["output"]
    assert "GiB of memory" in results["output"]


def test_corrupt_notebook_scores_zero_with_a_reason(tmp_path: Path):
    """Is a truncated notebook file graded as zero, with exit status 0 and a message?"""
    notebook = tmp_path / "01_dynamic_programming.ipynb"
    notebook.write_text(SOLUTION_01.read_text()[:5000])
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == 0
    assert "not valid notebook JSON" in results["output"]


@needs_bubblewrap()
def test_solutions_and_hidden_suites_are_out_of_reach(tmp_path: Path):
    """Under the sandbox, does a submission find no solution, hidden suite or hidden helper?"""
    from autograder.grading import SUITES, Options, hidden_paths, solutions_dir
    from autograder.sandbox import Isolation
    from autograder.submission import Submission

    targets = [SOLUTION_01, *sorted((SUITES / "01_dynamic_programming" / "hidden").glob("*.py")),
               SUITES / "hidden_lib" / "tabular.py"]
    probe = f"""
import os
def probe():
    found = []
    for path in {[str(t) for t in targets]!r}:
        try:
            with open(path) as f:
                found.append((path, len(f.read())))
        except OSError:
            pass
    for folder in {[str(t.parent) for t in targets]!r}:
        found.extend(os.listdir(folder) if os.path.isdir(folder) else [])
    return found
"""
    notebook = make_notebook(tmp_path / "probe.ipynb", [probe])
    hide = tuple(str(p) for p in hidden_paths(solutions_dir(Options())))
    submission = Submission(notebook, isolation=Isolation("bwrap", hide))
    try:
        assert submission.call("probe") == []
    finally:
        submission.close()
    assert all(t.exists() for t in targets)


@needs_bubblewrap()
def test_other_students_and_the_home_folder_are_out_of_reach(tmp_path: Path):
    """Under the sandbox, is a file outside the course's code (another student's) unreadable?"""
    import tempfile

    from autograder.sandbox import Isolation
    from autograder.submission import Submission

    with tempfile.TemporaryDirectory(dir="/var/tmp") as other:
        notebook_of_another = Path(other) / "bob" / "01_dynamic_programming.ipynb"
        notebook_of_another.parent.mkdir()
        notebook_of_another.write_text("bob's answers")
        probe = f"""
import os
def probe():
    seen = []
    for path in ({str(notebook_of_another)!r}, os.path.expanduser("~root/.bash_history"),
                 "/etc/shadow"):
        seen.append(os.path.exists(path))
    solutions = {str(SOLUTION_01.parent.parent)!r}
    seen.append(bool(os.path.isdir(solutions) and os.listdir(solutions)))
    return seen, sorted(os.listdir({str(SOLUTION_01.parent.parent.parent)!r}))
"""
        submission = Submission(make_notebook(tmp_path / "probe.ipynb", [probe]),
                                isolation=Isolation("bwrap"))
        try:
            seen, repo = submission.call("probe")
            assert seen == [False, False, False, False]
            assert set(repo) <= {"autograder", "envs", ".venv"}  # the course's code only
        finally:
            submission.close()


def test_a_fork_bomb_is_stopped_and_the_rest_graded(tmp_path: Path):
    """Is a cell that forks hundreds of processes stopped, reported, and the rest graded?"""
    bomb = """
import os
for _ in range(400):
    if os.fork() == 0:
        os.execvp("sleep", ["sleep", "876000"])
"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [bomb], base=SOLUTION_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == FULL
    assert "processes" in results["output"]
    time.sleep(0.5)
    sleepers = [p for p in psutil.process_iter(["cmdline"])
                if p.info["cmdline"] and p.info["cmdline"][-1] == "876000"]
    assert sleepers == []


def test_a_worker_killed_by_a_signal_is_reported_as_such(tmp_path: Path):
    """Is a cell whose process dies of SIGKILL (as by the OOM killer) reported by signal name?"""
    cell = "import os, signal\nos.kill(os.getpid(), signal.SIGKILL)\n"
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [cell], base=SOLUTION_01)
    status, results, _ = grade(notebook)
    assert status == 0
    assert results["score"] == FULL
    assert "killed by signal 9 (SIGKILL)" in results["output"]


def test_the_memory_cap_is_configurable(tmp_path: Path):
    """Does --memory-mb 300 stop a cell that holds 600 MiB, which the default cap allows?"""
    hog = "ballast = bytearray(600 * 2**20)\nballast[::4096] = b'x' * len(ballast[::4096])\n"
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [hog], base=SOLUTION_01)
    status, results, _ = grade(notebook, "--memory-mb", "300", "--select", "min_discount")
    assert status == 0
    # Either the address-space rlimit refuses the allocation, or the watchdog stops the cell.
    assert ("MemoryError" in results["output"]
            or "more than 0.3 GiB of memory" in results["output"])
    status, results, _ = grade(notebook, "--select", "min_discount")
    assert "MemoryError" not in results["output"]
    assert "GiB of memory" not in results["output"]


def test_every_result_records_its_provenance(tmp_path: Path):
    """Does a result carry the grader's version, a hash of the suites and the seeds?"""
    notebook = make_notebook(tmp_path / "01_dynamic_programming.ipynb", [], base=STUDENT_01)
    _, results, _ = grade(notebook, "--select", "min_discount")
    provenance = results["extra_data"]["provenance"]
    assert len(provenance["suites_sha256"]) == 64 and len(provenance["reference_sha256"]) == 64
    assert provenance["grader"] and provenance["seeds"]["global"] == 0
