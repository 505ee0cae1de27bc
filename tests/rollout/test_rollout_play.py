"""Playing a trained ``act`` on the grader's own environments, through the worker boundary."""

import numpy as np
import pytest
from helpers import make_notebook

from autograder.rollout import BadAction, play, random_returns
from autograder.submission import StudentError, Submission, Timeouts

CELL = """
import numpy as np

def train(kind):
    if kind == "lean":    # CartPole: push the way the pole leans (a decent hand-made policy)
        return (lambda obs: int(obs[2] + 0.5 * obs[3] > 0)), [1.0]
    if kind == "left":
        return (lambda obs: 0), [1.0]
    if kind == "float":
        return (lambda obs: np.float32(1.0)), [1.0]
    if kind == "bad":
        return (lambda obs: 7), [1.0]
    if kind == "raise":
        def act(obs):
            raise ValueError("no action today")
        return act, [1.0]
    if kind == "box":
        return (lambda obs: [5.0]), [1.0]
"""


@pytest.fixture(scope="module")
def submission(tmp_path_factory):
    notebook = make_notebook(tmp_path_factory.mktemp("rollout") / "act.ipynb", [CELL])
    submission = Submission(notebook, timeouts=Timeouts(cell=20, notebook=60, call=20))
    yield submission
    submission.close()


def trained(submission, kind):
    act, _ = submission.call("train", (kind,))
    return act


def test_a_handle_batch_equals_one_call_each(submission):
    """Does ``act.map`` give, in one exchange, what one call per observation gives?"""
    act = trained(submission, "lean")
    observations = [np.array([0.0, 0.0, s, 0.0]) for s in (-0.1, 0.05, 0.2)]
    assert act.map([(o,) for o in observations]) == [act(o) for o in observations] == [0, 1, 1]


def test_play_scores_the_handle_like_the_same_policy_run_here(submission):
    """Does playing a kept policy give the returns of the same policy played in this process,
    episode by episode (the grader adds the rewards up itself)?"""
    remote = play(trained(submission, "lean"), "CartPole-v1", 10, seed=5)
    local = play(lambda obs: int(obs[2] + 0.5 * obs[3] > 0), "CartPole-v1", 10, seed=5)
    np.testing.assert_array_equal(remote, local)
    assert remote.mean() > 100  # the hand-made policy balances for a while
    always_left = play(trained(submission, "left"), "CartPole-v1", 10, seed=5)
    assert always_left.max() < 20


def test_play_accepts_an_integral_float_and_clips_box_actions(submission):
    """Is np.float32(1.0) taken as action 1, and an out-of-range Box action clipped?"""
    assert play(trained(submission, "float"), "CartPole-v1", 2, seed=0).min() > 0
    returns = play(trained(submission, "box"), "Pendulum-v1", 2, seed=0)
    assert returns.shape == (2,) and np.all(np.isfinite(returns))


def test_play_refuses_what_is_not_an_action(submission):
    """Does an action outside the space stop the play with a message naming episode and step?"""
    with pytest.raises(BadAction, match="train_reinforce on episode 1, step 1 returned 7"):
        play(trained(submission, "bad"), "CartPole-v1", 3, seed=0, function="train_reinforce")


def test_an_error_in_act_is_the_students(submission):
    """Does an exception raised by ``act`` come back as the student's error?"""
    with pytest.raises(StudentError, match="no action today"):
        play(trained(submission, "raise"), "CartPole-v1", 3, seed=0)


def test_random_play_is_repeatable():
    """Are random returns (the baseline a policy that never learns earns) seeded?"""
    first = random_returns("CartPole-v1", 20, seed=3)
    np.testing.assert_array_equal(first, random_returns("CartPole-v1", 20, seed=3))
    assert 10 < first.mean() < 40  # CartPole-v1's random play lasts about 22 steps


def test_play_runs_a_plain_callable_for_public_checks():
    """In a student's kernel ``act`` is a plain function: does play take it as it is?"""
    returns = play(lambda obs: 1, "CartPole-v1", 3, seed=1)
    assert returns.shape == (3,) and returns.max() < 20
