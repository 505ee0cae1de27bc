"""The grader's four speed figures, measured on the machine this runs on.

    .venv/bin/python benchmarks/course_speed.py [--repeat 3] [--students 20] [--quick]
        [--only course|nbgrader|call|class]

1. Whole course: the wall time to grade every solution notebook through the command line.
2. Against nbgrader: the wall time of ``autograder grade`` on the 01 solution, divided by that
   of plain nbgrader's ``nbgrader autograde`` of the same notebook (its cells run in a Jupyter
   kernel, without our preprocessor), in a throwaway nbgrader course.
3. Per call: the round trip of one call across the worker boundary with a small array, with
   the grader and the worker on one core, as ``grade-class`` places them (and, for
   comparison, on any core).
4. Class grading: the speed-up of ``grade-class --jobs 2`` over ``--jobs 1`` on a class of 20
   copies of the 01 solution (graded in the order 1, 2, 2, 1, so that a changing load on a
   shared machine weighs on both alike).

``--quick`` runs each measurement at its smallest, on a notebook of one function (min_discount)
standing in for both the submission and the solution, with two students and a few calls: it
shows the script works, not how fast anything is.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from autograder.progress import Progress  # noqa: E402


@dataclass(frozen=True)
class Subject:
    """What is graded: the notebooks, the function selected (if any), the solutions folder."""

    notebooks: tuple[Path, ...]
    select: str | None = None
    solutions: Path | None = None

    def grade_args(self) -> tuple[str, ...]:
        return ("--select", self.select) if self.select else ()

    def env(self) -> dict:
        env = {**os.environ}
        if self.solutions is not None:
            env["AUTOGRADER_SOLUTIONS"] = str(self.solutions)
        return env


def full_course() -> Subject:
    from autograder.grading import suite_dirs

    return Subject(tuple(nb for nb in sorted(REPO.glob("solutions/*/*.ipynb"))
                         if nb.parent.name == nb.stem and suite_dirs(nb.stem)))


def quick_subject(folder: Path) -> Subject:
    """A notebook of 01 with min_discount alone, as its own solution: grades in seconds."""
    import nbformat

    def cell(source: str, grade_id: str, **nbgrader) -> nbformat.NotebookNode:
        code = nbformat.v4.new_code_cell(source)
        code.metadata["nbgrader"] = {"grade_id": grade_id, "locked": False, "schema_version": 3,
                                     "solution": False, "grade": False, "task": False,
                                     **nbgrader}
        return code

    notebook = nbformat.v4.new_notebook()
    notebook.metadata["autograder"] = {"assignment": "01_dynamic_programming"}
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    notebook.cells = [
        cell("from autograder import check", "imports", locked=True),
        cell("def min_discount(horizon, weight):\n    ### BEGIN SOLUTION\n"
             "    return weight ** (1 / horizon)\n    ### END SOLUTION\n", "min_discount",
             solution=True),
        cell('check("min_discount")', "check_min_discount", grade=True, locked=True, points=1),
    ]
    path = folder / "01_dynamic_programming" / "01_dynamic_programming.ipynb"
    path.parent.mkdir(parents=True)
    nbformat.write(notebook, path)
    return Subject((path,), select="min_discount", solutions=folder)


MEASUREMENTS = ("course", "nbgrader", "call", "class")


@dataclass(frozen=True)
class Figure:
    name: str
    value: float
    unit: str
    goal: str
    met: bool
    detail: str


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs of each side of the nbgrader comparison (median)")
    parser.add_argument("--students", type=int, default=20)
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--quick", action="store_true",
                        help="the smallest run of each measurement, to check the script")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument("--only", action="append", choices=MEASUREMENTS,
                        help="measure only this figure (repeatable)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeat, args.students, args.calls = 1, 2, 50

    print(f"machine: {machine()}", flush=True)
    with tempfile.TemporaryDirectory() as scratch:
        subject = quick_subject(Path(scratch)) if args.quick else full_course()
        measure = {"course": lambda: whole_course(subject),
                   "nbgrader": lambda: against_nbgrader(subject, args.repeat),
                   "call": lambda: per_call(args.calls),
                   "class": lambda: class_grading(subject, args.students)}
        figures = [measure[name]() for name in MEASUREMENTS
                   if not args.only or name in args.only]
    print()
    print(table(figures))
    if args.json:
        args.json.write_text(json.dumps({"machine": machine(), "quick": args.quick,
                                         "figures": [f.__dict__ for f in figures]}, indent=2))
    return 0


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    gpu = "a GPU" if shutil.which("nvidia-smi") else "no GPU"
    return (f"{model}, {os.cpu_count()} cores, {gpu}, Python {platform.python_version()}, "
            f"{platform.system()} {platform.release()}")


def table(figures: list[Figure]) -> str:
    rows = [("figure", "measured", "goal", "met", "detail")]
    rows += [(f.name, f"{f.value:.3g} {f.unit}".strip(), f.goal, "yes" if f.met else "NO",
              f.detail) for f in figures]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = []
    for k, row in enumerate(rows):
        lines.append("  ".join(cell.ljust(w) for cell, w in zip(row[:4], widths, strict=True))
                     + "  " + row[4])
        if k == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 6)
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------
# The measurements.


def grade(subject: Subject, notebook: Path, out: Path) -> tuple[float, dict]:
    """``autograder grade`` through the command line: (wall seconds, results.json)."""
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook), "--format",
                    "gradescope", "--out", str(out), *subject.grade_args()], check=True,
                   capture_output=True, cwd=REPO, env=subject.env())
    return time.perf_counter() - started, json.loads(out.read_text())


def whole_course(subject: Subject) -> Figure:
    """Every solution notebook that has suites, graded one after the other."""
    notebooks = subject.notebooks
    bar = Progress(len(notebooks), label="whole course")
    times, short = {}, []
    with tempfile.TemporaryDirectory() as scratch:
        for notebook in notebooks:
            seconds, result = grade(subject, notebook, Path(scratch) / "r.json")
            points = sum(t["max_score"] for t in result["tests"])
            if result["score"] < points:
                short.append(f"{notebook.stem} {result['score']:g}/{points:g}")
            times[notebook.stem[:2]] = seconds
            bar.step(notebook.stem)
    bar.close()
    total = sum(times.values())
    detail = ", ".join(f"{k}: {v:.1f} s" for k, v in times.items())
    if short:
        detail += "; NOT FULL MARKS: " + ", ".join(short)
    return Figure(f"whole course ({len(notebooks)} notebooks)", total, "s", "≤ 300 s",
                  total <= 300 and not short, detail)


def against_nbgrader(subject: Subject, repeat: int) -> Figure:
    """Ours on the 01 solution against plain ``nbgrader autograde`` of the same notebook."""
    notebook = subject.notebooks[0]
    ours, theirs = [], []
    bar = Progress(2 * repeat, label="against nbgrader")
    with tempfile.TemporaryDirectory() as scratch:
        course = NbgraderCourse(Path(scratch) / "course", notebook)
        for _ in range(repeat):
            ours.append(grade(subject, notebook, Path(scratch) / "r.json")[0])
            bar.step("autograder grade")
            theirs.append(course.autograde())
            bar.step("nbgrader autograde")
    bar.close()
    mine, plain = statistics.median(ours), statistics.median(theirs)
    ratio = mine / plain
    return Figure(f"against nbgrader ({notebook.stem[:2]})", ratio, "×", "≤ 1.0", ratio <= 1.0,
                  f"autograder grade {mine:.1f} s, nbgrader autograde {plain:.1f} s "
                  f"(median of {repeat})")


class NbgraderCourse:
    """A throwaway nbgrader course holding one assignment, ``ps``, and one student."""

    def __init__(self, root: Path, notebook: Path):
        self.root = root
        bin_dir = Path(sys.executable).parent  # nbgrader runs `alembic` from PATH
        self.env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
        self.env.pop("AUTOGRADER_GRADING", None)
        self.nbgrader = [str(bin_dir / "nbgrader")] if (bin_dir / "nbgrader").exists() else [
            sys.executable, "-m", "nbgrader"]
        (root / "source" / "ps").mkdir(parents=True)
        (root / "nbgrader_config.py").write_text(
            "c = get_config()\n"
            f"c.CourseDirectory.root = {str(root)!r}\n"
            "c.CourseDirectory.course_id = 'speed'\n"
            f"c.Exchange.root = {str(root / 'exchange')!r}\n", encoding="utf-8")
        shutil.copy(notebook, root / "source" / "ps" / notebook.name)
        self._run("generate_assignment", "ps", "--force")
        submitted = root / "submitted" / "student" / "ps"
        submitted.mkdir(parents=True)
        shutil.copy(notebook, submitted / notebook.name)
        self.graded = root / "autograded" / "student" / "ps" / notebook.name

    def autograde(self) -> float:
        """Wall seconds of ``nbgrader autograde``: the notebook's cells in a kernel."""
        if self.graded.exists():
            self.graded.unlink()
        started = time.perf_counter()
        self._run("autograde", "ps", "--create", "--force")
        seconds = time.perf_counter() - started
        if not self.graded.exists():
            raise RuntimeError(f"nbgrader autograde wrote no {self.graded}")
        return seconds

    def _run(self, *args: str) -> None:
        run = subprocess.run([*self.nbgrader, *args], cwd=self.root, env=self.env,
                             capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"nbgrader {' '.join(args)} failed:\n{run.stderr[-3000:]}")


def per_call(calls: int) -> Figure:
    """The round trip of ``identity(x)`` for an array of 8 floats, in a sandboxed worker.

    Measured as ``grade-class`` places a grading (this process and the worker on one core),
    and as a lone ``autograder grade`` leaves them (anywhere), where on a virtual machine
    each call may have to wake the other core from idle.
    """
    import nbformat

    allowed = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    with tempfile.TemporaryDirectory() as scratch:
        notebook = nbformat.v4.new_notebook()
        notebook.cells = [nbformat.v4.new_code_cell("def identity(x):\n    return x\n")]
        path = Path(scratch) / "echo.ipynb"
        nbformat.write(notebook, path)
        pinned = _round_trips(path, calls, pin=allowed[:1])
        anywhere = _round_trips(path, calls, pin=allowed)
    median, mean, start_up, isolation = pinned
    return Figure("per call (8 floats)", median, "µs", "≤ 200 µs", median <= 200,
                  f"median of {calls}, grader and worker on one core as grade-class places "
                  f"them; mean {mean:.0f} µs; on any core (a lone autograder grade) "
                  f"{anywhere[0]:.0f} µs; isolation {isolation}; worker start and first call "
                  f"{start_up:.2f} s")


def _round_trips(path: Path, calls: int, pin: list[int]) -> tuple:
    """(median µs, mean µs, seconds to the first answer, isolation) of ``calls`` calls, this
    process (and so the worker it starts) on the cores ``pin``."""
    import numpy as np

    from autograder.submission import Submission

    before = os.sched_getaffinity(0) if pin else None
    if pin:
        os.sched_setaffinity(0, pin)
    submission = Submission(path)
    try:
        x = np.arange(8.0)
        started = time.perf_counter()
        submission.call("identity", (x,))
        start_up = time.perf_counter() - started
        for _ in range(min(100, calls)):  # warm up
            submission.call("identity", (x,))
        seconds = []
        for _ in range(calls):
            started = time.perf_counter()
            submission.call("identity", (x,))
            seconds.append(time.perf_counter() - started)
        isolation = submission.isolation_mode
    finally:
        submission.close()
        if before is not None:
            os.sched_setaffinity(0, before)
    return (statistics.median(seconds) * 1e6, statistics.fmean(seconds) * 1e6, start_up,
            isolation)


def class_grading(subject: Subject, students: int) -> Figure:
    """``grade-class`` on a class of ``students`` copies of the 01 solution, with --jobs 1
    and 2.

    The class is graded four times, in the order --jobs 1, 2, 2, 1, so that a load that
    changes on a shared machine weighs on both settings alike; each setting's time is the
    mean of its two runs.
    """
    notebook = subject.notebooks[0]
    times: dict[int, list[float]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory() as scratch:
        klass = Path(scratch) / "class"
        for k in range(students):
            folder = klass / f"student{k + 1:02d}"
            folder.mkdir(parents=True)
            shutil.copy(notebook, folder / notebook.name)
        for run, jobs in enumerate((1, 2, 2, 1)):
            print(f"class grading: {students} students, --jobs {jobs}", flush=True)
            out = Path(scratch) / f"results{run}"
            command = [sys.executable, "-m", "autograder.cli", "grade-class", str(klass),
                       "--out", str(out), "--jobs", str(jobs), *subject.grade_args()]
            started = time.perf_counter()
            subprocess.run(command, check=True, cwd=REPO, env=subject.env(),
                           stdout=subprocess.DEVNULL)
            times[jobs].append(time.perf_counter() - started)
            rows = (out / "grades.csv").read_text().splitlines()
            if len(rows) != students + 1:
                raise RuntimeError(f"grades.csv has {len(rows) - 1} rows, expected {students}")
    one, two = (statistics.mean(times[jobs]) for jobs in (1, 2))
    speed_up = one / two
    return Figure(f"class grading ({students} students)", speed_up, "×", "≥ 1.8×",
                  speed_up >= 1.8, f"--jobs 1 {one:.1f} s, --jobs 2 {two:.1f} s, means of "
                  "two runs each, in the order 1, 2, 2, 1")


if __name__ == "__main__":
    sys.exit(main())
