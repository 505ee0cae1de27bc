"""False-fail rates and margins of assignment 05's statistical tests, measured.

    python benchmarks/false_fail_05.py lqr            # 3000 seeds of the contract's LQR update
    python benchmarks/false_fail_05.py untrained      # p: how often an untrained policy plays well
    python benchmarks/false_fail_05.py margins [N] [train_dqn]  # the reference trainers, N seeds

``lqr`` simulates the contract's update θ ← θ + lr Σ_t (u_t − θx_t)x_t/σ² G_t on the default
rlcourse/LinearQuadratic-v0 (Δt = 0.2, 5 steps, x₀ = 1), 3000 independent runs at once with the
hidden test's budget (10 000 episodes, σ = 0.5, lr = 0.005), and prints the distributions of
the two statistics the hidden tests bound: the final error and the first tenth's average.

``untrained`` and ``margins`` run the solution notebook's trainers in this process (they are
the reference) and play them with the grader's own :func:`autograder.rollout.play`.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from autograder.suites.hidden_lib import lqr  # noqa: E402

EPISODES, SIGMA, LR, RUNS = 10_000, 0.5, 0.005, 3000
TOLERANCE, PACE = 0.6, (-1.6, -0.45)


def simulate_lqr(runs: int = RUNS, seed: int = 0, dt: float = 0.2, horizon: int = 5):
    """θ after each update of ``runs`` independent runs (EPISODES, runs), vectorised."""
    rng = np.random.default_rng(seed)
    theta = np.zeros(runs)
    history = np.zeros((EPISODES, runs))
    for n in range(EPISODES):
        x = np.ones(runs)
        xs, us, rs = (np.zeros((horizon, runs)) for _ in range(3))
        for t in range(horizon):
            u = theta * x + SIGMA * rng.standard_normal(runs)
            xs[t], us[t], rs[t] = x, u, -(x * x + 0.1 * u * u) * dt
            x = x + dt * u
        returns = np.cumsum(rs[::-1], axis=0)[::-1]
        theta = theta + LR * np.sum((us - theta * xs) * xs / SIGMA**2 * returns, axis=0)
        history[n] = theta
    return history


def report_lqr() -> None:
    history = simulate_lqr()
    best = lqr.best_gain(SIGMA)
    error = np.abs(history[-EPISODES // 10:].mean(axis=0) - best)
    first = history[:EPISODES // 10].mean(axis=0)
    print(f"best gain {best:.4f}; {RUNS} runs of {EPISODES} episodes, σ = {SIGMA}, lr = {LR}")
    print(f"final |θ̄ − best|: median {np.median(error):.3f}, 99.9th percentile "
          f"{np.quantile(error, 0.999):.3f}, max {error.max():.3f}; tolerance {TOLERANCE}; "
          f"failures {int(np.sum(error > TOLERANCE))}/{RUNS}")
    print(f"first tenth's average: min {first.min():.3f}, median {np.median(first):.3f}, "
          f"max {first.max():.3f}; band {PACE}; failures "
          f"{int(np.sum((first < PACE[0]) | (first > PACE[1])))}/{RUNS}")


def reference_namespace() -> dict:
    """The solution notebook's code cells that define functions, run in this process."""
    import nbformat

    notebook = nbformat.read(ROOT / "solutions/05_reinforce/05_reinforce.ipynb", as_version=4)
    namespace: dict = {}
    for cell in notebook.cells:
        if cell.cell_type == "code" and "skip-grading" not in cell.metadata.get("tags", []) \
                and "check(" not in cell.source:
            exec(compile(cell.source, "<solution>", "exec"), namespace)  # noqa: S102
    return namespace


def report_untrained(n_seeds: int = 300) -> None:
    import gymnasium as gym

    from autograder.progress import track
    from autograder.rollout import play

    ns = reference_namespace()
    for name, budget, bar in (("train_reinforce", 1, 100.0), ("train_dqn", 100, 60.0)):
        scores = []
        for seed in track(range(n_seeds), label=name):
            env = gym.make("CartPole-v1")
            env.reset(seed=seed)
            if name == "train_reinforce":
                act, _ = ns[name](env, budget, 0.99, 0.01, seed)
            else:
                act, _ = ns[name](env, budget, seed)
            scores.append(play(act, "CartPole-v1", 100, 30_000 + seed).mean())
        scores = np.array(scores)
        p = float(np.mean(scores >= bar))
        print(f"{name}, budget {budget}: untrained average median {np.median(scores):.1f}, "
              f"max {scores.max():.1f}; p = P(average ≥ {bar:g}) = {p:.3f} over {n_seeds} "
              f"seeds; the near-zero check's false-fail rate p⁵ = {p**5:.2e}")


def report_margins(n_seeds: int = 20, names: tuple[str, ...] = ("train_reinforce", "train_dqn")
                   ) -> None:
    import time

    import gymnasium as gym

    from autograder.progress import track
    from autograder.rollout import play
    from autograder.training import DQN_BUDGET

    ns = reference_namespace()
    for name in names:
        scores, seconds, lengths = [], [], []
        first = int(os.environ.get("FIRST_SEED", 1000))
        for seed in track(range(first, first + n_seeds), label=name):
            env = gym.make("CartPole-v1")
            env.reset(seed=seed)
            started = time.process_time()
            if name == "train_reinforce":
                act, returns = ns[name](env, 1000, 0.99, 0.01, seed)
            else:
                act, returns = ns[name](env, DQN_BUDGET, seed)
            seconds.append(time.process_time() - started)
            lengths.append(len(returns) if name == "train_reinforce" else int(np.sum(returns)))
            scores.append(play(act, "CartPole-v1", 100, 40_000 + seed).mean())
        scores = np.array(scores)
        unit = "episodes" if name == "train_reinforce" else "steps"
        print(f"{name}: evaluation average over {n_seeds} seeds: median "
              f"{np.median(scores):.1f}, worst {scores.min():.1f}, all {np.round(scores, 1)}; "
              f"{unit} used: median {int(np.median(lengths))}, range {min(lengths)}–"
              f"{max(lengths)}; CPU seconds per run: median {np.median(seconds):.1f}")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "lqr"
    if what == "lqr":
        report_lqr()
    elif what == "untrained":
        report_untrained()
    else:
        report_margins(int(sys.argv[2]) if len(sys.argv) > 2 else 20,
                       tuple(sys.argv[3:]) or ("train_reinforce", "train_dqn"))
