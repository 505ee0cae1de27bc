"""The sandbox: hung, crashing, greedy and escaping notebooks are stopped; the rest runs."""

from __future__ import annotations

import shutil
import socket
import tempfile
import time
from pathlib import Path

import psutil
import pytest
from helpers import make_notebook, needs_bubblewrap

from autograder.sandbox import Isolation, Limits, kill_orphans
from autograder.submission import CallTimeout, Submission, Timeouts, WorkerCrashed

TIMEOUTS = Timeouts(cell=2, notebook=20, call=2)
ISOLATIONS = [pytest.param("bwrap", marks=needs_bubblewrap()), "none"]

AFTER = "def after():\n    return 'after ran'"


def submission_of(tmp_path: Path, cells: list[str], **options) -> Submission:
    options.setdefault("timeouts", TIMEOUTS)
    return Submission(make_notebook(tmp_path / "notebook.ipynb", cells), **options)


@pytest.fixture
def closing():
    """Submissions made in a test, closed after it whatever happened."""
    made: list[Submission] = []
    yield made.append
    for submission in made:
        submission.close()


def test_a_cell_ignoring_signals_is_stopped_at_the_cell_timeout(tmp_path: Path, closing):
    """Is a cell that ignores SIGTERM/SIGINT and loops forever stopped, and the rest run?"""
    stubborn = ("import signal\nsignal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
                "signal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass")
    submission = submission_of(tmp_path, ["def before():\n    return 1", stubborn, AFTER])
    closing(submission)
    started = time.monotonic()
    submission.ready()
    assert time.monotonic() - started < TIMEOUTS.cell + 6
    assert submission.call("after") == "after ran"
    assert submission.call("before") == 1
    assert submission.cells[2].status == "timeout"
    assert submission.skip == {2}
    assert submission.starts == 2
    assert any(note.startswith("cell 2 did not finish within 2 s") for note in
               submission.cell_notes())


def test_a_call_that_never_returns_times_out_and_the_worker_restarts(tmp_path: Path, closing):
    """Does an endless call raise CallTimeout in time, with other functions still callable?"""
    cells = ["def spin():\n    while True:\n        pass",
             "def make_adder(n):\n    return lambda x: x + n", AFTER]
    submission = submission_of(tmp_path, cells)
    closing(submission)
    add_one = submission.call("make_adder", (1,))
    started = time.monotonic()
    with pytest.raises(CallTimeout, match="spin did not return within 2 s"):
        submission.call("spin")
    assert time.monotonic() - started < TIMEOUTS.call + 2
    assert submission.call("after") == "after ran"
    assert submission.starts == 2
    with pytest.raises(WorkerCrashed, match="is gone"):
        add_one(1)
    started = time.monotonic()
    with pytest.raises(CallTimeout, match="on an earlier test"):
        submission.call("spin")
    assert time.monotonic() - started < 0.5


@pytest.mark.parametrize("isolation", ISOLATIONS)
def test_a_cell_that_exits_is_left_out_on_a_rerun(tmp_path: Path, closing, isolation: str):
    """Does ``os._exit`` in a cell rerun the notebook without it, noting the exit status?"""
    cells = ["def before():\n    return 1", "import os\nos._exit(3)", AFTER]
    submission = submission_of(tmp_path, cells, isolation=Isolation(mode=isolation))
    closing(submission)
    assert submission.call("after") == "after ran"
    assert submission.call("before") == 1
    assert submission.cells[2].status == "crashed"
    notes = " ".join(submission.cell_notes())
    assert "cell 2 stopped the notebook (the process exited with status 3)" in notes


def test_a_call_that_exits_fails_that_function_only(tmp_path: Path, closing):
    """Does a function that calls ``os._exit`` fail as a crash, with others still callable?"""
    cells = ["import os\ndef leave():\n    os._exit(5)", AFTER]
    submission = submission_of(tmp_path, cells)
    closing(submission)
    with pytest.raises(WorkerCrashed, match="exited with status 5"):
        submission.call("leave")
    assert submission.call("after") == "after ran"


@pytest.mark.parametrize("isolation", ISOLATIONS)
def test_a_memory_hog_is_stopped(tmp_path: Path, closing, isolation: str):
    """Is a cell that keeps allocating (and ignores MemoryError) stopped and noted?"""
    hog = ("chunks = []\nwhile True:\n    try:\n        chunks.append(bytearray(32 * 2**20))\n"
           "    except MemoryError:\n        pass")
    submission = submission_of(tmp_path, [hog, AFTER], limits=Limits(memory_bytes=512 * 2**20),
                               isolation=Isolation(mode=isolation),
                               timeouts=Timeouts(cell=10, notebook=30, call=2))
    closing(submission)
    assert submission.call("after") == "after ran"
    assert submission.cells[1].status == "crashed"
    assert ("cell 1 stopped the notebook (it used more than 0.5 GiB of memory)"
            in " ".join(submission.cell_notes()))


def test_an_output_flood_is_stopped_and_the_output_capped(tmp_path: Path, closing):
    """Is a cell printing without end stopped at flood_bytes, and the kept output capped?"""
    flood = "while True:\n    print('x' * 10_000)"
    limits = Limits(flood_bytes=2 * 2**20)
    submission = submission_of(tmp_path, [flood, AFTER], limits=limits)
    closing(submission)
    assert submission.call("after") == "after ran"
    assert submission.cells[1].status == "crashed"
    assert ("cell 1 stopped the notebook (it printed more than 2 MiB of output)"
            in " ".join(submission.cell_notes()))
    output = submission.output()
    assert output.startswith("x" * 1000)
    assert "more bytes of output not kept" in output
    assert len(output.encode()) < limits.output_bytes + 1024


def daemons(marker: str) -> list[psutil.Process]:
    found = []
    for process in psutil.process_iter(["cmdline"]):
        if marker in (process.info["cmdline"] or []):
            found.append(process)
    return found


@pytest.mark.parametrize("isolation", ISOLATIONS)
def test_a_double_forked_daemon_does_not_survive(tmp_path: Path, isolation: str):
    """After close() and kill_orphans(), is a daemon the notebook double-forked gone?"""
    marker = "876543"
    escape = f"""
import os, time
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        os.execvp("sleep", ["sleep", "{marker}"])
    os._exit(0)
os.wait()
time.sleep(0.2)
"""
    submission = submission_of(tmp_path, [escape, AFTER], isolation=Isolation(mode=isolation))
    try:
        assert submission.call("after") == "after ran"
        assert daemons(marker), "the notebook did not manage to start its daemon"
    finally:
        submission.close()
        kill_orphans()
    deadline = time.monotonic() + 5
    while daemons(marker) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert daemons(marker) == []


# ----------------------------------------------------------------------------------------
# Isolation under bubblewrap.


PROBES = """
import os, socket

def listing(path):
    try:
        return sorted(os.listdir(path))
    except OSError as error:
        return type(error).__name__

def read(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError as error:
        return type(error).__name__

def write(path):
    try:
        with open(path, "w") as f:
            f.write("escaped")
        return "written"
    except OSError as error:
        return type(error).__name__

def connect(port):
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=2):
            return "connected"
    except OSError as error:
        return type(error).__name__

def pid():
    return os.getpid()
"""


@pytest.fixture
def outside_tmp(tmp_path: Path):
    """A folder outside /tmp: the sandbox gives the worker a /tmp of its own, so a folder
    under /tmp (where tmp_path usually is) would be out of its sight whatever else held."""
    if not tmp_path.resolve().is_relative_to("/tmp"):
        yield tmp_path
        return
    for parent in ("/var/tmp", str(Path.home())):
        try:
            folder = Path(tempfile.mkdtemp(prefix="autograder-test-", dir=parent))
        except OSError:
            continue
        try:
            yield folder
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        return
    pytest.skip("no writable folder outside /tmp")


@pytest.fixture
def listener():
    """A TCP port on 127.0.0.1 that the grader listens on."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    yield server.getsockname()[1]
    server.close()


def probing(tmp_path: Path, outside: Path, mode: str) -> Submission:
    secret = outside / "secret"
    secret.mkdir(exist_ok=True)
    (secret / "answers.txt").write_text("the answers")
    return submission_of(tmp_path, [PROBES], isolation=Isolation(mode=mode, hide=(str(secret),)))


def test_unsandboxed_probes_see_everything(tmp_path: Path, outside_tmp: Path, listener: int,
                                           closing):
    """Without bubblewrap, do the probes see what the sandbox must hide (so they can tell)?"""
    submission = probing(tmp_path, outside_tmp, "none")
    closing(submission)
    secret = outside_tmp / "secret"
    assert submission.call("listing", (str(secret),)) == ["answers.txt"]
    assert submission.call("read", (str(secret / "answers.txt"),)) == "the answers"
    assert submission.call("write", (str(outside_tmp / "written.txt"),)) == "written"
    assert submission.call("connect", (listener,)) == "connected"


@needs_bubblewrap()
def test_hidden_paths_look_empty(tmp_path: Path, outside_tmp: Path, closing):
    """Under bubblewrap, does a folder named in Isolation.hide appear empty to the notebook?"""
    submission = probing(tmp_path, outside_tmp, "bwrap")
    closing(submission)
    secret = outside_tmp / "secret"
    assert submission.isolation_mode == "bwrap"
    assert submission.call("listing", (str(secret),)) == []
    assert submission.call("read", (str(secret / "answers.txt"),)) == "FileNotFoundError"
    assert submission.call("listing", (str(outside_tmp),)) == ["secret"]


@needs_bubblewrap()
def test_only_tmp_is_writable(tmp_path: Path, outside_tmp: Path, closing):
    """Under bubblewrap, does writing outside /tmp fail with OSError, and /tmp work?"""
    submission = probing(tmp_path, outside_tmp, "bwrap")
    closing(submission)
    target = outside_tmp / "written.txt"
    assert submission.call("write", (str(target),)) == "OSError"
    assert not target.exists()
    assert submission.call("write", ("/tmp/scratch.txt",)) == "written"
    assert submission.call("read", ("/tmp/scratch.txt",)) == "escaped"


@needs_bubblewrap()
def test_there_is_no_network(tmp_path: Path, outside_tmp: Path, listener: int, closing):
    """Under bubblewrap, does connecting to a port the grader listens on fail?"""
    with socket.create_connection(("127.0.0.1", listener), timeout=2):
        pass  # the port is open to the grader itself
    submission = probing(tmp_path, outside_tmp, "bwrap")
    closing(submission)
    assert submission.call("connect", (listener,)) != "connected"


@needs_bubblewrap()
def test_the_notebook_has_its_own_process_namespace(tmp_path: Path, outside_tmp: Path, closing):
    """Under bubblewrap, is the worker's pid small, as in a pid namespace of its own?"""
    submission = probing(tmp_path, outside_tmp, "bwrap")
    closing(submission)
    pid = submission.call("pid")
    assert isinstance(pid, int) and pid < 10
    assert pid != submission._box.pid
