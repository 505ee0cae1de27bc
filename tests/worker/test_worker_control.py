"""``Control`` specs: the ``envs.control`` systems rebuilt in a real worker from what crossed."""

from pathlib import Path

import numpy as np
import pytest
from helpers import make_notebook

from autograder import boundary
from autograder.boundary import Control
from autograder.submission import Submission, Timeouts
from autograder.worker import build_spec

CELL = """
import numpy as np

def describe(system, x, u):
    return (type(system).__name__, system.f(x, u), system.f_x(x, u), system.l_T(x))
"""


@pytest.fixture
def submission(tmp_path: Path):
    notebook = make_notebook(tmp_path / "control.ipynb", [CELL])
    submission = Submission(notebook, timeouts=Timeouts(cell=10, notebook=30, call=10))
    yield submission
    submission.close()


def test_earth_moon_and_linear_quadratic_arrive_as_live_systems(submission):
    """Does a student's function receive a working EarthMoon and LinearQuadratic, built in
    the worker from the spec's name and arrays?"""
    from envs.control import EarthMoon, LinearQuadratic

    x0 = np.array([0.9, 0.1, 0.0, 1.05])
    name, f, f_x, l_T = submission.call(
        "describe", (Control("EarthMoon", {"x_target": x0, "alpha": 5.0}), x0 + 0.1,
                     np.array([0.2, -0.1])))
    here = EarthMoon(x0, alpha=5.0)
    assert name == "EarthMoon"
    np.testing.assert_array_equal(f, here.f(x0 + 0.1, [0.2, -0.1]))
    np.testing.assert_array_equal(f_x, here.f_x(x0 + 0.1, [0.2, -0.1]))
    assert l_T == here.l_T(x0 + 0.1)

    matrices = {"A": np.array([[0.0, 1.0], [-1.0, 0.0]]), "B": np.array([[0.0], [1.0]]),
                "Q": np.eye(2), "R": np.eye(1), "Q_T": 2 * np.eye(2)}
    name, f, f_x, l_T = submission.call(
        "describe", (Control("LinearQuadratic", matrices), np.array([1.0, 2.0]), np.array([3.0])))
    assert name == "LinearQuadratic"
    np.testing.assert_array_equal(f, LinearQuadratic(**matrices).f([1.0, 2.0], [3.0]))
    np.testing.assert_array_equal(f_x, matrices["A"])
    assert l_T == 5.0


def test_an_unknown_system_name_is_refused():
    """Is a Control spec naming anything but a system of envs.control refused by name?"""
    node = boundary.encode(Control("np", {}))
    with pytest.raises(boundary.BoundaryError, match="no system 'np'.*EarthMoon"):
        build_spec("control", node, {})
