"""Grading a whole class: ``SUBMISSIONS/<student>/...`` → one result file each and grades.csv.

Each student's result is written atomically (a temporary file, then a rename), so a rerun
after an interruption, even ``kill -9``, finds every finished student intact and grades only
the others. ``--shard K/N`` grades a stable slice of the students, chosen by a hash of each
name, so that N machines can share a class and :func:`merge` can put their results together.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import os
import queue
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

from autograder.grading import GradingError, Options, grade
from autograder.notebook import ASSIGNMENTS
from autograder.progress import Progress
from autograder.results import Result
from autograder.runner import Preloaded

RESULT_SUFFIX = ".result.json"


def students_of(submissions: Path) -> list[str]:
    """The students: the folders of ``submissions``, in name order."""
    return sorted(p.name for p in submissions.iterdir() if p.is_dir() and
                  not p.name.startswith("."))


def in_shard(student: str, shard: tuple[int, int] | None) -> bool:
    """Whether ``student`` belongs to shard K of N (1-based), by a stable hash of the name."""
    if shard is None:
        return True
    k, n = shard
    digest = hashlib.sha256(student.encode("utf-8")).digest()
    return int.from_bytes(digest[:8], "big") % n == k - 1


def parse_shard(text: str) -> tuple[int, int]:
    try:
        k, n = (int(part) for part in text.split("/"))
    except ValueError:
        raise ValueError(f"--shard takes K/N, such as 2/5; got {text!r}") from None
    if not 1 <= k <= n:
        raise ValueError(f"--shard {text}: K must lie between 1 and N")
    return k, n


def result_path(out: Path, student: str) -> Path:
    return out / f"{student}{RESULT_SUFFIX}"


def write_atomically(path: Path, text: str) -> None:
    descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(descriptor, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def grade_student(folder: Path, options: Options, cores: queue.SimpleQueue | None = None
                  ) -> Result:
    """One student's notebooks; a folder that cannot be graded scores zero with the reason.

    With ``cores``, the grading takes a core from it for its time (and gives it back), so
    that students graded at once run on cores of their own.
    """
    core = cores.get() if cores is not None else None
    try:
        return grade(folder, options if core is None else replace(options, cpus=core))
    except GradingError as error:
        return Result(submission=str(folder), assignment=None, notes=[str(error)])
    finally:
        if core is not None:
            cores.put(core)


def core_slots(jobs: int) -> queue.SimpleQueue | None:
    """One slot per job, each a core of this process's own (shared round-robin where the jobs
    outnumber the cores); None where cores cannot be chosen."""
    if not hasattr(os, "sched_getaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    slots: queue.SimpleQueue = queue.SimpleQueue()
    for job in range(max(1, jobs)):
        slots.put((allowed[job % len(allowed)],))
    return slots


def grade_class(submissions: Path, out: Path, *, jobs: int = 1,
                shard: tuple[int, int] | None = None, options: Options | None = None,
                progress=sys.stderr, html: bool = False) -> list[str]:
    """Grade every student of ``submissions`` (of the shard) not yet graded; return them.

    With ``html``, each student also gets ``<student>.html``, the report to hand back.
    """
    options = options or Options()
    out.mkdir(parents=True, exist_ok=True)
    mine = [s for s in students_of(submissions) if in_shard(s, shard)]
    todo = [s for s in mine if not result_path(out, s).exists()]
    bar = Progress(len(todo), stream=progress, label=f"grading {len(todo)} of {len(mine)}")
    # The reference answers every student's tests alike: once asked, its answers are kept
    # for the whole class (in a folder only the grader can read, removed at the end).
    with tempfile.TemporaryDirectory(prefix="autograder-answers-") as answers:
        os.chmod(answers, 0o700)
        if options.reference_cache is None:
            options = replace(options, reference_cache=Path(answers))
        # Every student's pytest is forked from a server that imported pytest and the suites'
        # libraries once (a fresh interpreter spends most of a second on them).
        servers = Preloaded() if options.runner is None else None
        if servers is not None:
            options = replace(options, runner=servers)
        with servers or contextlib.nullcontext(), \
                ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            cores = core_slots(jobs) if options.cpus is None else None
            futures = {pool.submit(grade_student, submissions / s, options, cores): s
                       for s in todo}
            for future in as_completed(futures):
                student = futures[future]
                result = future.result()
                if html:
                    from autograder.reports import html as html_report

                    write_atomically(out / f"{student}.html", html_report(result))
                write_atomically(result_path(out, student), result.to_json())
                bar.step(student)
    bar.close()
    write_grades(out)
    return todo


def write_grades(*folders: Path, csv_path: Path | None = None) -> Path:
    """``grades.csv`` from every result file in ``folders``: a row per student."""
    results: dict[str, Result] = {}
    for folder in folders:
        for path in sorted(folder.glob(f"*{RESULT_SUFFIX}")):
            results[path.name[: -len(RESULT_SUFFIX)]] = Result.from_json(path.read_text())
    assignments = [a for a in ASSIGNMENTS
                   if any(c.assignment == a for r in results.values() for c in r.cases)]
    csv_path = csv_path or folders[0] / "grades.csv"
    rows = []
    for student in sorted(results):
        result = results[student]
        row = {"student": student}
        for assignment in assignments:
            cases = [c for c in result.cases if c.assignment == assignment]
            row[assignment] = f"{sum(c.score for c in cases):g}" if cases else ""
        row["total"] = f"{result.score:g}"
        row["notes"] = " | ".join(result.notes)[:500]
        rows.append(row)
    write_atomically(csv_path, _csv_text(["student", *assignments, "total", "notes"], rows))
    return csv_path


def _csv_text(fields: list[str], rows: list[dict]) -> str:
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


def merge(folders: list[Path], out: Path) -> Path:
    """Combine the result folders of several shards into one ``grades.csv`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    return write_grades(*folders, csv_path=out / "grades.csv")
