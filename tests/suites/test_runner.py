"""Where a grading's pytest runs: a fresh interpreter, or a child of the preloaded fork server
that grade-class uses. Both must grade alike and report a pytest that could not run."""

from __future__ import annotations

import os
import textwrap
from concurrent.futures import ThreadPoolExecutor

import pytest
from helpers import REPO

from autograder.grading import Options, grade
from autograder.runner import Preloaded, fresh


@pytest.fixture(scope="module")
def preloaded():
    with Preloaded() as servers:
        yield servers


@pytest.fixture(params=["fresh", "preloaded"])
def runner(request, preloaded):
    return fresh if request.param == "fresh" else preloaded


def write_test(folder, body: str) -> str:
    path = folder / "test_probe.py"
    path.write_text(textwrap.dedent(body))
    return str(path)


def test_the_child_gets_the_environment_and_folder_it_is_given(runner, tmp_path):
    """Does pytest see exactly the grading's environment and working folder?"""
    probe = write_test(tmp_path, """
        import os
        def test_env():
            assert os.environ["AUTOGRADER_PROBE"] == "42"
            assert "AUTOGRADER_NOT_PASSED" not in os.environ
            assert os.getcwd() == os.environ["EXPECTED_CWD"]
            print("probe ran")
    """)
    os.environ["AUTOGRADER_NOT_PASSED"] = "1"
    try:
        env = {"PATH": os.environ["PATH"], "AUTOGRADER_PROBE": "42",
               "EXPECTED_CWD": str(tmp_path), "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
        status, output = runner([probe, "-q", "-s", "-p", "no:cacheprovider"], env,
                                str(tmp_path))
    finally:
        del os.environ["AUTOGRADER_NOT_PASSED"]
    assert status == 0, output
    assert "probe ran" in output and "1 passed" in output


def test_a_failing_run_reports_its_status_and_output(runner, tmp_path):
    """Do pytest's own exit statuses and messages come back (usage error, failed test)?"""
    env = {"PATH": os.environ["PATH"], "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
    status, output = runner(["--no-such-option"], env, str(tmp_path))
    assert status == 4 and "--no-such-option" in output
    probe = write_test(tmp_path, "def test_fails():\n    assert 1 == 2\n")
    status, output = runner([probe, "-q", "-p", "no:cacheprovider"], env, str(tmp_path))
    assert status == 1 and "1 failed" in output


def test_a_child_killed_by_a_signal_is_reported(preloaded, tmp_path):
    """Does a pytest that dies of a signal come back as a failure to run, saying so?"""
    probe = write_test(tmp_path, """
        import os, signal
        def test_dies():
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    status, output = preloaded([probe, "-q", "-p", "no:cacheprovider"],
                               {"PATH": os.environ["PATH"]}, str(tmp_path))
    assert status not in (0, 1, 5)
    assert "killed by signal 9" in output


def test_several_threads_grade_at_once(preloaded, tmp_path):
    """Can grade-class's threads run their pytests through the servers at once?"""
    probe = write_test(tmp_path, "import time\ndef test_waits():\n    time.sleep(0.5)\n")
    env = {"PATH": os.environ["PATH"], "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = list(pool.map(lambda _: preloaded([probe, "-q", "-p", "no:cacheprovider"],
                                                 env, str(tmp_path)), range(4)))
    assert [status for status, _ in runs] == [0, 0, 0, 0], runs


def test_a_preloaded_grading_equals_a_fresh_one(preloaded, tmp_path):
    """Does a notebook graded in a forked pytest get the same cases as in a fresh one?"""
    notebook = tmp_path / "01_dynamic_programming.ipynb"
    notebook.write_bytes((REPO / "solutions" / "01_dynamic_programming" /
                          "01_dynamic_programming.ipynb").read_bytes())
    results = [grade(notebook, Options(select="policy_evaluation", runner=runner))
               for runner in (None, preloaded)]
    assert [(c.name, c.score, c.points, c.status) for c in results[0].cases] == \
           [(c.name, c.score, c.points, c.status) for c in results[1].cases]
    assert results[1].cases and results[1].score == results[1].max_score


def test_closing_leaves_no_server_running(tmp_path):
    """Are the servers gone once the class is graded (closed), with nothing left behind?"""
    import psutil

    before = {p.pid for p in psutil.Process().children(recursive=True)}
    probe = write_test(tmp_path, "def test_passes():\n    pass\n")
    env = {"PATH": os.environ["PATH"], "PYTEST_DISABLE_PLUGIN_AUTOLOAD": "1"}
    with Preloaded() as servers:
        status, output = servers([probe, "-q", "-p", "no:cacheprovider"], env, str(tmp_path))
        during = {p.pid for p in psutil.Process().children(recursive=True)}
    assert status == 0, output
    assert during - before, "no server was started"
    after = {p.pid for p in psutil.Process().children(recursive=True)}
    assert after <= before


def test_a_grading_runs_on_the_cores_it_is_given(tmp_path):
    """Does a grading given a core run its notebook's worker on that core alone, and does
    grade-class hand students graded at once cores of their own?"""
    from helpers import make_notebook

    from autograder.classroom import core_slots

    allowed = sorted(os.sched_getaffinity(0))
    core = allowed[-1]
    notebook = make_notebook(
        tmp_path / "01_dynamic_programming.ipynb",
        ["import os\nprint('AFFINITY', sorted(os.sched_getaffinity(0)))\n"],
        base=REPO / "solutions" / "01_dynamic_programming" / "01_dynamic_programming.ipynb")
    result = grade(notebook, Options(select="min_discount", cpus=(core,)))
    assert f"AFFINITY [{core}]" in result.output
    assert result.cases and result.score == result.max_score
    unpinned = grade(notebook, Options(select="min_discount"))
    assert f"AFFINITY {allowed}" in unpinned.output

    slots = core_slots(len(allowed))
    taken = [slots.get() for _ in allowed]
    assert sorted(core for (core,) in taken) == allowed
