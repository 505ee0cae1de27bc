"""Run every solution notebook whole, demos included, in a real Jupyter kernel, as a student
would: the seconds each takes, its slowest cells, and every cell that raised.

    .venv/bin/python benchmarks/run_notebooks.py [ASSIGNMENT ...] [--timeout 1800]

The grader never runs the cells tagged ``skip-grading`` (demos, plots, long training runs);
students do. This checks that they run, and says how long a student waits for them.
Exit status 1 if a cell raised.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from autograder.progress import Progress  # noqa: E402


class TimedClient(NotebookClient):
    """A client that notes how long each cell took and shows a progress bar."""

    def __init__(self, *args, bar: Progress, **kwargs):
        super().__init__(*args, **kwargs)
        self.bar = bar
        self.seconds: dict[int, float] = {}

    async def async_execute_cell(self, cell, cell_index, *args, **kwargs):
        started = time.perf_counter()
        try:
            return await super().async_execute_cell(cell, cell_index, *args, **kwargs)
        finally:
            self.seconds[cell_index] = time.perf_counter() - started
            self.bar.step(f"cell {cell_index}")


def run(path: Path, timeout: float) -> tuple[float, list[tuple[float, int, str]], list[str]]:
    """(seconds, the slowest cells as (seconds, index, first line), the errors)."""
    notebook = nbformat.read(path, as_version=4)
    bar = Progress(len(notebook.cells), label=path.stem)
    client = TimedClient(notebook, timeout=timeout, kernel_name="python3", allow_errors=True,
                         resources={"metadata": {"path": str(path.parent)}}, bar=bar)
    started = time.perf_counter()
    client.execute()
    seconds = time.perf_counter() - started
    bar.close()
    errors = []
    for index, cell in enumerate(notebook.cells):
        for output in cell.get("outputs", []) if cell.cell_type == "code" else []:
            if output.get("output_type") == "error":
                errors.append(f"cell {index} ({cell.source.splitlines()[0][:60]!r}): "
                              f"{output.get('ename')}: {output.get('evalue', '')[:300]}")
    slowest = sorted(((s, i, notebook.cells[i].source.splitlines()[0][:60])
                      for i, s in client.seconds.items()), reverse=True)[:3]
    return seconds, slowest, errors


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("assignments", nargs="*", help="ids such as 06_ppo_sac (default: all)")
    parser.add_argument("--timeout", type=float, default=1800, help="seconds per cell")
    args = parser.parse_args(argv)
    paths = sorted(p for p in REPO.glob("solutions/*/*.ipynb") if p.parent.name == p.stem
                   and (not args.assignments or p.stem in args.assignments))
    failed = False
    rows = []
    for path in paths:
        seconds, slowest, errors = run(path, args.timeout)
        failed |= bool(errors)
        rows.append((path.stem, seconds, slowest, errors))
        print(f"{path.stem}: {seconds:.0f} s, {'no error' if not errors else 'ERRORS'}; "
              "slowest cells: " + ", ".join(f"{i} {first!r} {s:.0f} s"
                                           for s, i, first in slowest), flush=True)
        for error in errors:
            print(f"  {error}", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
