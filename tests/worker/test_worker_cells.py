"""The worker: how a notebook's cells run behind the boundary and how its functions answer."""

from __future__ import annotations

from pathlib import Path

import nbformat
import numpy as np
import pytest
from helpers import make_notebook

import envs
from autograder.boundary import Env, Handle, Rng, Tensor
from autograder.submission import (
    MissingFunction,
    NotImplementedInSubmission,
    StudentError,
    Submission,
    SubmissionError,
    Timeouts,
)

TIMEOUTS = Timeouts(cell=10, notebook=30, call=10)

# The notebook's cells, in order; cell N of the notebook is CELLS[N - 1].
CELLS = [
    "import os\nX = 41\ndef first():\n    return X + 1",
    "Y = first() + 1\ndef later():\n    return Y",
    "raise ValueError('boom in cell three')",
    "after_error = 'still ran'\ndef after():\n    return after_error",
    "SKIPPED = True\ndef skipped():\n    return 'should not run'",
    "!ls /\nbang_rest = 'rest of the cell ran'\ndef bang():\n    return bang_rest",
    "%%bash\necho from-bash > /tmp/bash-ran\n",
    "%pip install x\npip_rest = 'after pip'\ndef pip():\n    return pip_rest",
    "def grading():\n    return os.environ.get('AUTOGRADER_GRADING')",
    "def ask():\n    return input('your name? ')",
    "%matplotlib inline\nfrom IPython.display import display\ndisplay('displayed-marker')\n"
    "import matplotlib.pyplot as plt\nplt.plot([1, 2])\nplt.show()\n"
    "def shell_name():\n    return type(get_ipython()).__name__",
    "def fails():\n    x = 1\n    raise KeyError('nope ' + str(x))",
    "def todo():\n    raise NotImplementedError()",
    "def early():\n    return 1\nraise RuntimeError('before the definition')\ndef never():\n"
    "    return 2",
    "def make_adder(n):\n    return lambda x: x + n",
    "def f(x):\n    return (x**2).sum()",
    "def env_info(env):\n    obs, info = env.reset()\n"
    "    return env.unwrapped.mdp.n_states, int(obs), type(env.unwrapped).__name__",
    "import numpy as np\ndef rng_draws(rng):\n"
    "    return isinstance(rng, np.random.Generator), rng.integers(1000, size=3)",
    "def mdp_info(mdp):\n    import envs\n"
    "    return type(mdp).__module__, isinstance(mdp, envs.TabularMDP), mdp.P.shape",
    "def echo(*args, **kwargs):\n    return args, kwargs",
    "NOT_A_FUNCTION = 3",
]
SKIPPED_CELL = 5


def cell_of(source_start: str) -> int:
    """The notebook index of the cell whose source starts with ``source_start``."""
    (index,) = [i for i, s in enumerate(CELLS, start=1) if s.startswith(source_start)]
    return index


@pytest.fixture(scope="module")
def submission(tmp_path_factory) -> Submission:
    path = make_notebook(tmp_path_factory.mktemp("worker") / "cells.ipynb", CELLS)
    notebook = nbformat.read(path, as_version=4)
    notebook.cells[SKIPPED_CELL - 1].metadata["tags"] = ["skip-grading"]
    nbformat.write(notebook, path)
    sub = Submission(path, timeouts=TIMEOUTS)
    sub.ready()
    yield sub
    sub.close()


def test_cells_run_in_order_and_see_earlier_definitions(submission: Submission):
    """Do the cells run in order, each seeing what the cells before it defined?"""
    assert submission.call("first") == 42
    assert submission.call("later") == 43


def test_a_raising_cell_does_not_stop_the_rest(submission: Submission):
    """Does a cell that raises leave the cells after it running, and is it noted?"""
    assert submission.call("after") == "still ran"
    assert submission.cells[3].status == "error"
    assert "cell 3 raised ValueError: boom in cell three" in submission.cell_notes()


def test_cells_tagged_skip_grading_do_not_run(submission: Submission):
    """Is a cell tagged skip-grading left out, so that what it defines does not exist?"""
    assert submission.plan.skipped == (SKIPPED_CELL,)
    assert SKIPPED_CELL not in submission.cells
    with pytest.raises(MissingFunction, match="defines no function named skipped"):
        submission.call("skipped")


def test_bang_escapes_are_refused_and_the_cell_goes_on(submission: Submission):
    """Is ``!ls`` refused and noted, while the rest of its cell still runs?"""
    index = cell_of("!ls")
    assert submission.cells[index].refused == ["!ls /"]
    assert submission.cells[index].status == "ok"
    assert submission.call("bang") == "rest of the cell ran"
    assert any(note.startswith(f"cell {index}: !ls / was refused")
               for note in submission.cell_notes())


def test_bash_cell_magic_is_refused(submission: Submission):
    """Is a ``%%bash`` cell refused and noted, its script never run?"""
    index = cell_of("%%bash")
    assert submission.cells[index].refused == ["%%bash"]
    assert f"cell {index}: %%bash was refused" in " ".join(submission.cell_notes())
    assert "refused while grading: %%bash" in submission.output()
    assert "from-bash" not in submission.output()


def test_pip_install_is_refused(submission: Submission):
    """Is ``%pip install`` refused and noted, while the rest of its cell runs?"""
    index = cell_of("%pip")
    assert submission.cells[index].refused == ["%pip"]
    assert submission.call("pip") == "after pip"
    assert f"cell {index}: %pip was refused" in " ".join(submission.cell_notes())


def test_the_notebook_knows_it_is_being_graded(submission: Submission):
    """Is AUTOGRADER_GRADING set to "1" where the notebook runs?"""
    assert submission.call("grading") == "1"


def test_input_does_not_wait_for_a_person(submission: Submission):
    """Does ``input()`` fail at once (stdin is closed) instead of hanging the grader?"""
    with pytest.raises(StudentError) as raised:
        submission.call("ask", timeout=5)
    assert raised.value.type_name in ("EOFError", "StdinNotImplementedError", "OSError")


def test_display_get_ipython_and_matplotlib_work(submission: Submission):
    """Do ``display``, ``get_ipython()``, ``%matplotlib inline`` and ``plt.show()`` work?"""
    index = cell_of("%matplotlib")
    assert submission.cells[index].status == "ok", submission.cells[index].error
    assert submission.cells[index].refused == []
    assert submission.call("shell_name") == "InteractiveShell"
    assert "displayed-marker" in submission.output()


def test_a_raising_function_names_the_cell_and_line(submission: Submission):
    """Does a function that raises give StudentError whose text shows its cell and line?"""
    index = cell_of("def fails")
    with pytest.raises(StudentError) as raised:
        submission.call("fails")
    error = raised.value
    assert (error.function, error.type_name) == ("fails", "KeyError")
    assert "nope 1" in error.message
    assert f"cell {index}, line 3, in fails" in str(error)
    assert "raise KeyError('nope ' + str(x))" in str(error)


def test_not_implemented_is_its_own_error(submission: Submission):
    """Does a function still raising NotImplementedError give NotImplementedInSubmission?"""
    with pytest.raises(NotImplementedInSubmission, match="todo is not implemented yet"):
        submission.call("todo")


def test_a_missing_function_names_the_cell_that_failed(submission: Submission):
    """Does calling a function whose cell raised before defining it say which cell and why?"""
    index = cell_of("def early")
    assert submission.call("early") == 1
    with pytest.raises(MissingFunction) as raised:
        submission.call("never")
    assert str(raised.value) == (f"never is not defined: cell {index}, which defines it, "
                                 "raised RuntimeError: before the definition")


def test_an_undefined_name_is_missing(submission: Submission):
    """Does calling a name no cell defines give MissingFunction that says so?"""
    with pytest.raises(MissingFunction, match="defines no function named nowhere"):
        submission.call("nowhere")


def test_a_value_that_is_not_a_function_cannot_be_called(submission: Submission):
    """Does calling a name bound to a number give MissingFunction, not a crash?"""
    with pytest.raises(MissingFunction, match="NOT_A_FUNCTION is a int, not a function"):
        submission.call("NOT_A_FUNCTION")


def test_a_returned_lambda_is_a_callable_handle(submission: Submission):
    """Does a returned lambda come back as a Handle that runs in the worker when called?"""
    add_three = submission.call("make_adder", (3,))
    assert isinstance(add_three, Handle)
    assert add_three.type_name == "function"
    assert add_three(4) == 7
    assert add_three(np.arange(3.0)).tolist() == [3.0, 4.0, 5.0]


def test_call_with_grad_returns_value_and_gradients(submission: Submission):
    """With ``grad=["x"]``, does a call return the torch scalar and its gradient in x?"""
    x = Tensor(np.array([1.0, 2.0]), requires_grad=True)
    value, grads = submission.call("f", (), {"x": x}, grad=["x"])
    assert value == 5.0
    assert list(grads) == ["x"]
    assert grads["x"].dtype == np.float64
    np.testing.assert_array_equal(grads["x"], np.array([2.0, 4.0]))


def test_env_spec_arrives_as_a_seeded_environment(submission: Submission):
    """Does an Env spec arrive as the registered gymnasium environment, with its kwargs?"""
    env = Env("rlcourse/CleaningRobot-v0", seed=3, kwargs={"x0": (2, 3)})
    n_states, observation, name = submission.call("env_info", (env,))
    assert n_states == envs.cleaning_robot_mdp().n_states
    assert observation in {2, 3}
    assert name == "CleaningRobotEnv"


def test_rng_spec_arrives_as_a_numpy_generator(submission: Submission):
    """Does Rng(5) arrive as a numpy Generator seeded as ``default_rng(5)``?"""
    is_generator, draws = submission.call("rng_draws", (Rng(5),))
    assert is_generator is True
    np.testing.assert_array_equal(draws, np.random.default_rng(5).integers(1000, size=3))


def test_a_tabular_mdp_arrives_as_one(submission: Submission):
    """Does a TabularMDP argument arrive in the worker as an envs.TabularMDP?"""
    mdp = envs.cleaning_robot_mdp()
    module, is_mdp, shape = submission.call("mdp_info", (mdp,))
    assert module == "envs.tabular"
    assert is_mdp is True
    assert shape == mdp.P.shape


def test_arguments_and_results_cross_both_ways(submission: Submission):
    """Do plain arguments reach the function and come back unchanged?"""
    args, kwargs = submission.call("echo", (1, (2.5, "x"), {3: [None]}),
                                   {"a": np.arange(3), "b": {1, 2}})
    assert args == (1, (2.5, "x"), {3: [None]})
    assert kwargs["b"] == {1, 2}
    np.testing.assert_array_equal(kwargs["a"], np.arange(3))


def test_the_worker_ran_once(submission: Submission):
    """Did all of the above run in the one worker, without restarts?"""
    assert submission.starts == 1
    assert submission.notes == []


def test_an_unreadable_notebook_is_reported(tmp_path: Path):
    """Does a file that is not a notebook give SubmissionError on use, not at construction?"""
    path = tmp_path / "broken.ipynb"
    path.write_text("{ not json")
    submission = Submission(path, timeouts=TIMEOUTS)
    assert submission.broken is not None
    with pytest.raises(SubmissionError, match="not valid notebook JSON"):
        submission.call("anything")


def test_a_longdouble_result_does_not_kill_the_worker(tmp_path: Path):
    """Does returning a numpy longdouble scalar give a value or an error, not a dead worker?"""
    path = make_notebook(tmp_path / "long.ipynb", [
        "import numpy as np\ndef long():\n    return np.longdouble(1.5)\ndef ok():\n    return 1"])
    submission = Submission(path, timeouts=TIMEOUTS)
    try:
        try:
            submission.call("long")
        except SubmissionError as error:
            assert "stopped the notebook" not in str(error)
        assert submission.call("ok") == 1
        assert submission.starts == 1
    finally:
        submission.close()
