"""How long grading takes: each notebook graded several times through the command line.

    .venv/bin/python benchmarks/grade_speed.py [--repeat 5] [--isolation auto]

Prints the minimum, median and maximum wall time per notebook, and the time the grader
itself reports (pytest, both workers, every test).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--isolation", default="auto")
    args = parser.parse_args()
    notebooks = [*sorted(REPO.glob("solutions/*/*.ipynb")),
                 *sorted(REPO.glob("assignments/*/*.ipynb"))]
    print(f"{'notebook':<62} {'score':>9} {'min s':>7} {'median s':>9} {'max s':>7} "
          f"{'reported s':>11}")
    for notebook in notebooks:
        walls, reported, score = [], [], ""
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as scratch:
                out = Path(scratch) / "r.json"
                started = time.perf_counter()
                subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook),
                                "--format", "gradescope", "--out", str(out), "--isolation",
                                args.isolation], check=True, capture_output=True, cwd=REPO)
                walls.append(time.perf_counter() - started)
                result = json.loads(out.read_text())
                reported.append(result["execution_time"])
                points = sum(t["max_score"] for t in result["tests"])
                score = f"{result['score']:g}/{points:g}"
        name = str(notebook.relative_to(REPO))
        print(f"{name:<62} {score:>9} {min(walls):7.2f} {statistics.median(walls):9.2f} "
              f"{max(walls):7.2f} {statistics.median(reported):11.2f}")


if __name__ == "__main__":
    main()
