"""The reference answers each distinct call once: per grading, and per class with a folder."""

from __future__ import annotations

import numpy as np

from autograder.boundary import Handle, Rng
from autograder.plugin import RememberedReference


class Counting:
    """A stand-in for the reference's worker: doubles its argument, counting the calls."""

    def __init__(self, path):
        self.path = path
        self.calls = 0

    def call(self, name, args=(), kwargs=None, *, timeout=None, grad=None, keep=False):
        self.calls += 1
        if keep:
            return Handle(self, self.calls, "function", 1)
        if isinstance(args[0], Handle):
            return [args[0].id]
        return {"doubled": 2 * np.asarray(args[0]), "name": name, "pair": (1, 2.5)}


def test_a_repeated_call_runs_once_and_returns_a_fresh_copy(tmp_path):
    """Does the same call reach the reference once, each answer a copy the test may change?"""
    (tmp_path / "ref.ipynb").write_text("{}")
    worker = Counting(tmp_path / "ref.ipynb")
    reference = RememberedReference(worker, None)
    first = reference.call("f", (np.arange(3.0),), {"rng": Rng(3)})
    first["doubled"][0] = 99.0
    again = reference.call("f", (np.arange(3.0),), {"rng": Rng(3)})
    assert worker.calls == 1
    assert again["doubled"].tolist() == [0.0, 2.0, 4.0] and again["pair"] == (1, 2.5)
    reference.call("f", (np.arange(3.0),), {"rng": Rng(4)})
    reference.call("g", (np.arange(3.0),), {"rng": Rng(3)})
    assert worker.calls == 3


def test_kept_values_and_handles_always_reach_the_worker(tmp_path):
    """Are calls that keep a value, or pass a handle, never answered from memory?"""
    (tmp_path / "ref.ipynb").write_text("{}")
    worker = Counting(tmp_path / "ref.ipynb")
    reference = RememberedReference(worker, None)
    handle = reference.call("f", (1,), keep=True)
    reference.call("f", (1,), keep=True)
    assert worker.calls == 2
    reference.call("g", (handle,))
    reference.call("g", (handle,))
    assert worker.calls == 4


def test_a_folder_shares_answers_between_gradings_of_the_same_reference(tmp_path):
    """With a folder, does a later grading get the answers without asking the worker, and
    does another reference notebook not see them?"""
    (tmp_path / "ref.ipynb").write_text("{}")
    (tmp_path / "other.ipynb").write_text('{"other": 1}')
    folder = tmp_path / "answers"
    first = RememberedReference(Counting(tmp_path / "ref.ipynb"), folder)
    assert not first.warm()
    first.call("f", (np.ones(2),))
    later_worker = Counting(tmp_path / "ref.ipynb")
    later = RememberedReference(later_worker, folder)
    assert later.warm()
    assert later.call("f", (np.ones(2),))["doubled"].tolist() == [2.0, 2.0]
    assert later_worker.calls == 0
    other_worker = Counting(tmp_path / "other.ipynb")
    other = RememberedReference(other_worker, folder)
    assert not other.warm()
    other.call("f", (np.ones(2),))
    assert other_worker.calls == 1


class Slow(Counting):
    """A stand-in whose answers take a while, as a reference that is still running its cells;
    it fails for an input of zero."""

    def call(self, name, args=(), kwargs=None, **options):
        import time

        time.sleep(0.3)
        if not options.get("keep") and np.all(np.asarray(args[0]) == 0):
            self.calls += 1
            raise ValueError("zero")
        return super().call(name, args, kwargs, **options)


def test_a_grading_beside_the_warming_one_waits_for_its_answers(tmp_path):
    """In a class, does the first grading claim the warming, and does one that starts beside
    it take its answers instead of asking a reference of its own?"""
    import threading

    (tmp_path / "ref.ipynb").write_text("{}")
    folder = tmp_path / "answers"
    first = RememberedReference(Slow(tmp_path / "ref.ipynb"), folder)
    beside = RememberedReference(Slow(tmp_path / "ref.ipynb"), folder)
    assert first.claim() and not beside.claim()
    answers = {}
    thread = threading.Thread(target=lambda: answers.update(first=first.call("f", (3.0,))))
    thread.start()
    answers["beside"] = beside.call("f", (3.0,))
    thread.join()
    assert answers["beside"]["doubled"] == answers["first"]["doubled"] == 6.0
    assert (first.submission.calls, beside.submission.calls) == (1, 0)

    # A call that fails for the warming grading is not waited for: the other asks its own.
    thread = threading.Thread(target=lambda: _raises(first, "f", (0.0,)))
    thread.start()
    _raises(beside, "f", (0.0,))
    thread.join()
    assert beside.submission.calls == 1

    # Once the warming grading ends, nobody waits: an unknown call goes to the worker at once.
    first.release()
    import time

    started = time.monotonic()
    beside.call("g", (1.0,))
    assert time.monotonic() - started < 1.0 and beside.submission.calls == 2
    later = RememberedReference(Slow(tmp_path / "ref.ipynb"), folder)
    assert later.warm() and not later.claim()


def test_a_warming_grading_that_died_is_not_waited_for(tmp_path):
    """Does a grading stop waiting as soon as the warming one is gone (its pid dead), and
    does the next one take the warming over?"""
    import subprocess
    import time

    (tmp_path / "ref.ipynb").write_text("{}")
    folder = tmp_path / "answers"
    beside = RememberedReference(Counting(tmp_path / "ref.ipynb"), folder)
    process = subprocess.Popen(["true"])
    process.wait()
    beside.folder.mkdir(parents=True)
    (beside.folder / RememberedReference.WARMING).write_text(str(process.pid))
    started = time.monotonic()
    beside.call("f", (1.0,))
    assert time.monotonic() - started < 1.0 and beside.submission.calls == 1
    # and a grading that starts later takes the warming over
    later = RememberedReference(Counting(tmp_path / "ref.ipynb"), tmp_path / "other")
    later.folder.mkdir(parents=True)
    (later.folder / RememberedReference.WARMING).write_text(str(process.pid))
    assert later.claim()


def _raises(reference, name, args):
    try:
        reference.call(name, args)
    except ValueError:
        return
    raise AssertionError("the call should have failed")
