"""False-fail rates of 02_monte_carlo's empirically measured statistical tests.

    .venv/bin/python benchmarks/false_fail_02.py [--seeds 3000] [--impl reference|variant|both]
                                                 [--test mc_control|run_bandit|all]

Each seed reruns what one test does, with other seeds for the environment and the rng, for
two correct implementations: the reference (the solution notebook's code) and a correct variant
from ``tests/suites/variants_02.py`` that draws its actions in another order. The test's own
statistic decides pass or fail (``autograder/suites/hidden_lib/mc.py``, and the public test's
``lecture_control_error``). It prints the failures per test and implementation; 0 failures in
3000 seeds means ≤ 0.1% (rule of three, 95%).

The learners run on ``FastUnknownMDP``, which has the dynamics of ``rlcourse/UnknownMDP-v0``
(x₀ uniform over the start states, x' ~ P[x, u], termination w.p. end[x, u, x']) without
gymnasium's wrappers, so that 3000 seeds take minutes rather than hours. The statistics depend
on the environment only through these distributions.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat
import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(REPO), str(REPO / "tests" / "suites"),
                str(REPO / "autograder" / "suites" / "02_monte_carlo" / "public")]

import envs  # noqa: E402
from autograder.suites.hidden_lib import mc  # noqa: E402
from autograder.suites.hidden_lib.tabular import from_mdp  # noqa: E402


class _Discrete:
    def __init__(self, n: int):
        self.n = n


class FastUnknownMDP:
    """rlcourse/UnknownMDP-v0's dynamics, without gymnasium's wrappers."""

    def __init__(self, model, x0, seed: int):
        self.P, self.R, self.end = model.P, model.R, model.end
        self.cum = np.cumsum(self.P, axis=2)
        self.starts = tuple(x0)
        self.observation_space = _Discrete(self.P.shape[0])
        self.action_space = _Discrete(self.P.shape[1])
        self.rng = np.random.default_rng(seed)
        self.x = None

    def reset(self, *, seed=None, options=None):
        self.x = self.starts[int(self.rng.integers(len(self.starts)))]
        return self.x, {}

    def step(self, u):
        x = self.x
        y = min(int(np.searchsorted(self.cum[x, u], self.rng.random(), side="right")),
                self.P.shape[0] - 1)
        terminated = bool(self.rng.random() < self.end[x, u, y])
        self.x = None if terminated else y
        return y, float(self.R[x, u, y]), terminated, False, {}


def reference_namespace() -> dict:
    """The solution notebook's graded functions (every solution cell, executed in order)."""
    notebook = nbformat.read(REPO / "solutions" / "02_monte_carlo" / "02_monte_carlo.ipynb", 4)
    namespace: dict = {}
    exec("import numpy as np\nimport gymnasium as gym", namespace)
    for cell in notebook.cells:
        if cell.metadata.get("nbgrader", {}).get("solution"):
            exec(cell.source, namespace)
    return namespace


def variant_namespace(variant) -> dict:
    namespace: dict = {}
    exec(variant.source, namespace)
    return namespace


def count_mc_control(fn, seeds: int) -> dict[str, int]:
    from test_lecture import LECTURE_CONTROL, LECTURE_CONTROL_TOLERANCE, lecture_control_error

    failures = {"lecture (public)": 0, "averages (hidden)": 0, "constant-α (hidden)": 0}
    cleaning = from_mdp(envs.cleaning_robot_mdp())
    lecture = LECTURE_CONTROL
    for seed in range(seeds):
        env = FastUnknownMDP(cleaning, lecture["x0"], seed)
        Q = fn(env, lecture["n_episodes"], lecture["gamma"], lecture["epsilon"],
               np.random.default_rng(10**6 + seed))
        failures["lecture (public)"] += lecture_control_error(Q)[0] > LECTURE_CONTROL_TOLERANCE
        for key, alpha in (("averages (hidden)", None), ("constant-α (hidden)",
                                                         mc.CONTROL_ALPHA)):
            failed = False
            for i, case in enumerate(mc.control_cases(alpha)):
                env = FastUnknownMDP(case.model, case.x0, 7 * seed + i)
                Q = fn(env, case.n_episodes, case.gamma, case.epsilon,
                       np.random.default_rng(2 * 10**6 + 7 * seed + i), alpha=alpha)
                failed |= not mc.control_passes(Q, case)
            failures[key] += failed
        if (seed + 1) % 500 == 0:
            print(f"  mc_control after {seed + 1} seeds: {failures}", flush=True)
    return failures


def count_run_bandit(fn, seeds: int) -> dict[str, int]:
    setting = mc.BANDIT_BEST_ARM
    failures = 0
    for seed in range(seeds):
        runs = [fn(setting["true_means"], setting["n_steps"], setting["epsilon"],
                   np.random.default_rng(10**7 + seed * setting["n_runs"] + i))[1]
                for i in range(setting["n_runs"])]
        failures += mc.best_arm_fraction(runs) < setting["min_fraction"]
    return {"best arm (hidden)": failures}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3000)
    parser.add_argument("--impl", choices=("reference", "variant", "both"), default="both")
    parser.add_argument("--test", choices=("mc_control", "run_bandit", "all"), default="all")
    args = parser.parse_args()
    import variants_02

    reference = reference_namespace()
    impls = {
        "reference": {"mc_control": reference["mc_control"],
                      "run_bandit": reference["run_bandit"]},
        "variant": {"mc_control": variant_namespace(
            variants_02.MC_CONTROL_OTHER_DRAW_ORDER)["mc_control"],
            "run_bandit": variant_namespace(variants_02.RUN_BANDIT_OTHER_DRAW_ORDER)["run_bandit"]},
    }
    chosen = ("reference", "variant") if args.impl == "both" else (args.impl,)
    tests = {"mc_control": count_mc_control, "run_bandit": count_run_bandit}
    for test, count in tests.items():
        if args.test not in (test, "all"):
            continue
        for impl in chosen:
            started = time.perf_counter()
            failures = count(impls[impl][test], args.seeds)
            for key, value in failures.items():
                print(f"{test:<11} {key:<22} {impl:<10} {value} failures in {args.seeds} seeds "
                      f"({time.perf_counter() - started:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
