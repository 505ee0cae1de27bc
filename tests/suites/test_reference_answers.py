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
