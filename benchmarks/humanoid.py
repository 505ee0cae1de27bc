"""Train the reference PPO and SAC of 06_ppo_sac on Humanoid-v5: logs, a plot, steps/s.

    .venv/bin/python benchmarks/humanoid.py --steps 1000000 [--algos ppo sac sac-v2]
        [--seed 0] [--eval-episodes 10] [--out benchmarks/results/humanoid]

The trainers are the solution notebook's own ``train_ppo`` and ``train_sac`` (its graded code
cells are run here, the demos and checks are not). Three algorithms:

- ``ppo``: PPO with GAE, CleanRL's hyperparameters for MuJoCo (2048-step rollouts, 10 epochs
  of 64-sample minibatches, lr 3e-4 annealed, observation normalisation, reward scaling);
- ``sac``: the lecture's SAC, with a value network V_ψ and its target V_ψ̄, twin Qs, fixed
  α = 0.2, 256-unit networks, batch 256;
- ``sac-v2``: the later SAC that CleanRL and RL Zoo report: no value network, target twin Qs,
  α tuned automatically towards the entropy −17.

Each run shows a progress bar and writes, under ``--out``:

- ``<algo>_episodes.csv``: one row per training episode (step, return, length, seconds);
- ``summary.csv``: per algorithm the steps, seconds, steps per second (of wall time, and
  per CPU second, which a shared machine does not distort) and the final evaluation return
  (mean and standard deviation over ``--eval-episodes`` seeded episodes of the deterministic
  policy);
- ``learning_curves.png``: the training episode returns against environment steps;
- with ``--video STEPS``, ``<algo>.gif``: the trained policy for that many steps, rendered
  headless (``MUJOCO_GL=egl`` unless set otherwise), which the notebook shows.

Torch uses ``--threads`` threads (1 by default, as in grading; a GPU is not used).
"""

from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import nbformat
import numpy as np

REPO = Path(__file__).resolve().parent.parent
SOLUTION = REPO / "solutions" / "06_ppo_sac" / "06_ppo_sac.ipynb"
ENV_ID = "Humanoid-v5"

HYPERPARAMETERS = {
    "ppo": {"n_steps": 2048, "n_epochs": 10, "minibatch_size": 64, "lr": 3e-4, "hidden": 64,
            "c2": 0.0},
    "sac": {"hidden": 256, "batch_size": 256, "lr": 3e-4, "tau": 0.005, "alpha": 0.2,
            "value_network": True, "autotune": False},
    "sac-v2": {"hidden": 256, "batch_size": 256, "lr": 3e-4, "tau": 0.005, "alpha": 0.2,
               "value_network": False, "autotune": True},
}


def load_reference() -> dict:
    """The solution notebook's namespace: its code cells, less demos and check cells."""
    notebook = nbformat.read(SOLUTION, as_version=4)
    namespace: dict = {"__name__": "reference_06"}
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type != "code" or "skip-grading" in cell.metadata.get("tags", []):
            continue
        if cell.metadata.get("nbgrader", {}).get("grade"):
            continue  # check("…") cells: the public tests, not needed here
        exec(compile(cell.source, f"{SOLUTION.name}[{index}]", "exec"), namespace)
    return namespace


def StepCounter(env):
    """``env``, counting its steps in ``.steps`` (PPO takes whole rollouts only)."""
    import gymnasium as gym

    class Counter(gym.Wrapper):
        steps = 0

        def step(self, action):
            self.steps += 1
            return super().step(action)

    return Counter(env)


def evaluate(act, n_episodes: int, seed: int) -> np.ndarray:
    import gymnasium as gym

    env = gym.make(ENV_ID)
    returns = []
    for i in range(n_episodes):
        obs, _ = env.reset(seed=seed + i)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return np.array(returns)


def run(algo: str, reference: dict, steps: int, seed: int, eval_episodes: int,
        out: Path, video: int = 0) -> dict:
    import gymnasium as gym

    kwargs = dict(HYPERPARAMETERS[algo])
    if algo.startswith("sac"):
        kwargs["learning_starts"] = min(5_000, max(1, steps // 20))
    trainer = reference["train_ppo"] if algo == "ppo" else reference["train_sac"]
    episodes = out / f"{algo}_episodes.csv"
    start, cpu_start = time.perf_counter(), time.process_time()
    with episodes.open("w", newline="") as file:
        writer = csv.DictWriter(file, ["step", "episode_return", "episode_length", "seconds"])
        writer.writeheader()

        def log(entry: dict) -> None:
            writer.writerow({**entry, "seconds": round(time.perf_counter() - start, 2)})

        env = StepCounter(gym.make(ENV_ID))
        env.reset(seed=seed)
        env.action_space.seed(seed)
        act = trainer(env, steps, seed, log=log, **kwargs)
    seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu_start
    returns = evaluate(act, eval_episodes, seed=10_000 + seed)
    if video:
        record(act, video, out / f"{algo}.gif", seed=20_000 + seed)
    return {"algo": algo, "env": ENV_ID, "steps": env.steps, "seed": seed,
            "seconds": round(seconds, 1), "steps_per_s": round(env.steps / seconds, 1),
            "cpu_seconds": round(cpu_seconds, 1),
            "steps_per_cpu_s": round(env.steps / cpu_seconds, 1),
            "eval_mean": round(float(returns.mean()), 1),
            "eval_std": round(float(returns.std()), 1), "eval_episodes": eval_episodes}


def record(act, steps: int, path: Path, seed: int) -> None:
    """A GIF of ``act`` on the Humanoid for ``steps`` steps (every second frame)."""
    import gymnasium as gym
    import imageio.v2 as imageio

    env = gym.make(ENV_ID, render_mode="rgb_array", width=320, height=240)
    obs, _ = env.reset(seed=seed)
    frames = []
    for t in range(steps):
        obs, _, terminated, truncated, _ = env.step(act(obs))
        if t % 2 == 0:
            frames.append(env.render())
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    imageio.mimsave(path, frames, duration=2 * 1000 * env.unwrapped.dt, loop=0)


def plot(algos: list[str], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    for algo in algos:
        with (out / f"{algo}_episodes.csv").open() as file:
            rows = list(csv.DictReader(file))
        if not rows:
            continue
        steps = np.array([float(r["step"]) for r in rows])
        returns = np.array([float(r["episode_return"]) for r in rows])
        window = max(1, len(returns) // 50)
        smooth = np.convolve(returns, np.ones(window) / window, mode="valid")
        ax.plot(steps[window - 1:], smooth, label=algo)
    ax.set(xlabel="environment steps", ylabel="training episode return",
           title=f"{ENV_ID}: the reference trainers of 06_ppo_sac")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--algos", nargs="+", default=["ppo", "sac", "sac-v2"],
                        choices=sorted(HYPERPARAMETERS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--video", type=int, default=0, metavar="STEPS",
                        help="render the trained policy for STEPS steps into <algo>.gif")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "humanoid")
    args = parser.parse_args()

    os.environ.pop("AUTOGRADER_GRADING", None)  # keep the progress bars
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, read when mujoco loads
    import torch

    torch.set_num_threads(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    reference = load_reference()
    summary = []
    for algo in args.algos:
        result = run(algo, reference, args.steps, args.seed, args.eval_episodes, args.out,
                     args.video)
        print(f"{algo}: {result['steps']} steps in {result['seconds']} s "
              f"({result['steps_per_s']} steps/s; {result['steps_per_cpu_s']} per CPU second), "
              "evaluation return "
              f"{result['eval_mean']} ± {result['eval_std']}", flush=True)
        summary.append(result)
    with (args.out / "summary.csv").open("w", newline="") as file:
        writer = csv.DictWriter(file, list(summary[0]))
        writer.writeheader()
        writer.writerows(summary)
    plot(args.algos, args.out)
    print(f"wrote {args.out / 'summary.csv'} and {args.out / 'learning_curves.png'}")


if __name__ == "__main__":
    main()
