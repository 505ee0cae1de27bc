"""What the trainers' tests share, public and hidden: budgets, milestones, and playing `act`.

A trainer's points come from the grader's own play: it builds and seeds CartPole-v1, asks the
submission's ``act`` only for actions (:func:`autograder.rollout.play`), and averages the
returns of 100 episodes. The budgets and milestones here are what the public checks state.
"""

from __future__ import annotations

import numpy as np

from autograder.boundary import Env
from autograder.feedback import as_array, fail
from autograder.rollout import BadAction, play, random_returns

CARTPOLE = "CartPole-v1"
EVAL_EPISODES = 100
MILESTONES = (50, 100, 200, 400)  # the tutorial's, as averages over 100 episodes
SOLVED = 475  # CartPole-v1's threshold

REINFORCE_BUDGET = dict(n_episodes=1000, gamma=0.99, lr=0.01)
REINFORCE_MILESTONES = (*MILESTONES, SOLVED)
DQN_BUDGET = 10_000
DQN_MILESTONES = (50, 100)
TIME_LIMIT = 300  # seconds: a kill-switch only, many times what the reference needs


def train(student, function: str, seed: int, budget) -> tuple:
    """Call the trainer on the grader's seeded CartPole-v1: ``(act, episode_returns, case)``."""
    env = Env(CARTPOLE, seed=seed)
    if function == "train_reinforce":
        case = (f"CartPole-v1, n_episodes = {budget['n_episodes']}, γ = {budget['gamma']}, "
                f"lr = {budget['lr']}, seed = {seed}")
        result = student.train_reinforce(env, budget["n_episodes"], budget["gamma"],
                                         budget["lr"], seed)
        most = budget["n_episodes"]
    else:
        case = f"CartPole-v1, total_timesteps = {budget}, seed = {seed}"
        result = student.train_dqn(env, budget, seed)
        most = budget
    if not isinstance(result, tuple | list) or len(result) != 2:
        raise fail(function, case, "expected a tuple (act, episode_returns)")
    act, returns = result
    if not callable(act):
        raise fail(function, case, f"act is a {type(act).__name__}, expected a function "
                   "act(obs) -> int")
    returns = as_array(returns, function=function, case=case,
                       what="episode_returns, one return per training episode")
    if returns.ndim != 1 or returns.size > most or not np.all(np.isfinite(returns)):
        raise fail(function, case, f"episode_returns should be a 1-D array of at most {most} "
                   f"finite returns; got shape {returns.shape}")
    return act, returns, case


def evaluate(act, function: str, seed: int) -> np.ndarray:
    """The returns of the grader's 100 evaluation episodes of ``act`` (seeds from ``seed``)."""
    from autograder.submission import StudentError

    try:
        return play(act, CARTPOLE, EVAL_EPISODES, seed, function=f"{function}'s act",
                    timeout=120)
    except StudentError as error:
        raise fail(function, f"the grader's {EVAL_EPISODES} evaluation episodes of "
                   f"{CARTPOLE}", f"act(obs) raised {error.type_name}: {error.message}; the "
                   "grader passes each observation as the environment returns it (a float32 "
                   "array of 4)") from None
    except BadAction as error:
        raise fail(function, f"the grader's {EVAL_EPISODES} evaluation episodes of "
                   f"{CARTPOLE}", str(error)) from None


NEAR_ZERO = {"train_reinforce": (dict(REINFORCE_BUDGET, n_episodes=1), 100.0),
             "train_dqn": (100, 60.0)}
"""Per trainer: a budget too small to learn anything, and the average an untrained policy
stays below on at least one of the seeds tried."""


def require_learning(student, function: str, seeds: tuple[int, ...]) -> None:
    """Fail unless a near-zero budget plays like an untrained policy on one of ``seeds``: the
    milestones count only for a policy that learns, so a hand-coded controller earns nothing.

    A correct learner fails this only if an untrained policy of its own plays well on every
    seed: with probability p per seed, p ** len(seeds).
    """
    budget, bar = NEAR_ZERO[function]
    scores = []
    for seed in seeds:
        act, _, _ = train(student, function, seed, budget)
        scores.append(float(evaluate(act, function, 30_000 + seed).mean()))
    if min(scores) >= bar:
        what = "one episode" if function == "train_reinforce" else f"{budget} steps"
        raise fail(function, f"budgets of {what}, seeds {', '.join(map(str, seeds))}",
                   f"after {what} of training act already averages {min(scores):.1f} or more "
                   f"on every seed, above the {bar:g} an untrained policy stays below (random "
                   "play averages about 22): that is not learned. The milestones count only "
                   "for a policy that learns from its budget")


def curve(function: str, returns: np.ndarray, milestones: tuple, score: float) -> dict:
    """A learning-curve figure: the training returns and the milestones."""
    return {"kind": "curve", "title": f"{function}: training returns (greedy evaluation "
            f"{score:.1f} over {EVAL_EPISODES} episodes)", "xlabel": "episode",
            "ylabel": "return", "series": [{"label": "training episodes", "y": returns}],
            "milestones": [{"y": m, "label": str(m)} for m in milestones], "smooth": 20}


def milestone_message(function: str, case: str, score: float, milestones: tuple) -> str:
    """What the evaluation reached, beside what random play earns on the same episodes."""
    random_score = float(random_returns(CARTPOLE, EVAL_EPISODES, 0).mean())
    reached = [m for m in milestones if score >= m]
    missed = [m for m in milestones if score < m]
    text = (f"{function} on {case}: the grader's {EVAL_EPISODES} evaluation episodes of your act "
            f"averaged {score:.1f} (random play averages {random_score:.1f}); milestones "
            f"reached: {', '.join(map(str, reached)) or 'none'}; missed: "
            f"{', '.join(map(str, missed))}.")
    if score < milestones[0]:
        text += (" Likely mistake: the policy did not learn; check the sign of the loss "
                 "(gradient ascent on the return), and that act uses the trained network.")
    return text
