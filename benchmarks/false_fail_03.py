"""False-fail rates of 03_temporal_difference's statistical hidden tests, measured.

    .venv/bin/python benchmarks/false_fail_03.py [--seeds 3000] [--tests sarsa q_learning ...]
        [--impls reference variant]

Each statistical test of ``autograder/suites/03_temporal_difference/hidden`` decides pass or
fail with a statistic from ``autograder/suites/hidden_lib/td.py``; this script runs that same
decision for ``--seeds`` seeds (the environment's and the ``rng``'s) for two correct
implementations: the solution notebook's functions (``reference``) and a correct variant from
``tests/suites/variants_03.py`` that draws its random numbers in another order (``variant``).
It prints, per test and implementation, how many seeds failed and the worst statistics seen.
With 0 failures in n seeds the rate is below 3/n at 95% (the rule of three).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import nbformat
import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests" / "suites"))

import envs  # noqa: E402,F401 - registers the course environments
from autograder.suites.hidden_lib import td  # noqa: E402

SOLUTION = REPO / "solutions" / "03_temporal_difference" / "03_temporal_difference.ipynb"
LEARNERS = ("sarsa", "q_learning", "n_step_sarsa")
TESTS = ("td0_prediction_random_walk", *LEARNERS)


def reference_functions() -> dict:
    """The solution notebook's functions: every non-demo code cell but the grade cells."""
    namespace: dict = {}
    for cell in nbformat.read(SOLUTION, as_version=4).cells:
        meta = cell["metadata"]
        if (cell["cell_type"] != "code" or "skip-grading" in meta.get("tags", [])
                or meta.get("nbgrader", {}).get("grade")):
            continue
        exec(compile(cell["source"], cell.get("id", "cell"), "exec"), namespace)
    return namespace


def variant_functions() -> dict:
    """The reference's functions, with the variants named in FALSE_FAIL_VARIANTS on top."""
    from variants_03 import FALSE_FAIL_VARIANTS, VARIANTS

    namespace = reference_functions()
    by_name = {v.name: v for v in VARIANTS}
    for name in FALSE_FAIL_VARIANTS.values():
        exec(compile(by_name[name].source, name, "exec"), namespace)
    return namespace


def make_env(env_id: str, kwargs: dict, seed: int):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env


def learner_seed_passes(fns: dict, kind: str, seed: int, worst: dict) -> bool:
    ok = True
    for i, case in enumerate(td.cases_for(kind)):
        s = td.case_seed(seed, i)
        env = make_env(case.env_id, case.env_kwargs(), s)
        rng = np.random.default_rng(s)
        if kind == "n_step_sarsa":
            Q, returns = fns[kind](env, td.N_STEP, case.n_episodes, case.alpha, case.epsilon,
                                   case.gamma, rng)
        else:
            Q, returns = fns[kind](env, case.n_episodes, case.alpha, case.epsilon, case.gamma,
                                   rng)
        stats = td.learner_statistic(Q, returns, case, td.learner_target(kind, case))
        for key in ("q_error", "return_error"):
            worst[(i, key)] = max(worst.get((i, key), 0.0), stats[key])
        worst[(i, "|bias|")] = max(worst.get((i, "|bias|"), 0.0), abs(stats["bias"]))
        ok = td.learner_passes(stats, case) and ok
    return ok


def prediction_seed_passes(fns: dict, cases, seed: int, worst: dict) -> bool:
    ok = True
    for i, case in cases:
        s = td.case_seed(seed, i)
        env = make_env(case.env_id, case.env_kwargs(), s)
        V = fns["td0_prediction"](env, case.policy_probs, case.n_episodes, case.alpha,
                                  case.gamma, np.random.default_rng(s), v_init=case.v_init)
        error = td.prediction_error(V, case)
        worst[(i, "v_error")] = max(worst.get((i, "v_error"), 0.0), error)
        ok = error <= case.v_atol and ok
    return ok


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3000)
    parser.add_argument("--first-seed", type=int, default=10_000)
    parser.add_argument("--tests", nargs="+", default=list(TESTS), choices=TESTS)
    parser.add_argument("--impls", nargs="+", default=["reference", "variant"],
                        choices=["reference", "variant"])
    args = parser.parse_args()
    impls = {"reference": reference_functions, "variant": variant_functions}
    cases = list(enumerate(td.PREDICTION_CASES))
    for impl in args.impls:
        fns = impls[impl]()
        for test in args.tests:
            started, failures, worst = time.perf_counter(), 0, {}
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                if test in LEARNERS:
                    ok = learner_seed_passes(fns, test, seed, worst)
                else:
                    ok = prediction_seed_passes(fns, cases, seed, worst)
                failures += not ok
            shown = ", ".join(f"case {i} max {k} {v:.3f}" for (i, k), v in sorted(worst.items()))
            print(f"{test:<28} {impl:<10} {failures} failures in {args.seeds} seeds "
                  f"({time.perf_counter() - started:.0f} s); {shown}", flush=True)


if __name__ == "__main__":
    main()
