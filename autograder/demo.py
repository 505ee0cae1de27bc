"""The main job: grade every reference solution and every student notebook, print a table."""

from __future__ import annotations

import time

from autograder.grading import REPO, Options, grade, suite_dirs
from autograder.notebook import ASSIGNMENTS


def run_demo(isolation: str = "auto") -> int:
    rows = []
    for assignment in ASSIGNMENTS:
        if not suite_dirs(assignment):
            continue
        for kind, folder in (("solution", "solutions"), ("student", "assignments")):
            notebook = REPO / folder / assignment / f"{assignment}.ipynb"
            if not notebook.exists():
                continue
            started = time.monotonic()
            print(f"grading {notebook.relative_to(REPO)} …", flush=True)
            result = grade(notebook, Options(assignment=assignment, isolation=isolation))
            rows.append((assignment, kind, result, time.monotonic() - started))
    print()
    print(f"{'assignment':<26} {'notebook':<9} {'score':>13} {'seconds':>8}  isolation")
    print(f"{'-' * 26} {'-' * 9} {'-' * 13} {'-' * 8}  {'-' * 9}")
    problems = []
    for assignment, kind, result, seconds in rows:
        score = f"{result.score:g} / {result.max_score:g}"
        print(f"{assignment:<26} {kind:<9} {score:>13} {seconds:8.1f}  {result.isolation}")
        if kind == "solution" and result.score < result.max_score:
            lost = [c for c in result.cases if c.status != "passed"][:3]
            problems.append(f"the {assignment} solution lost points: "
                            + "; ".join(c.message.splitlines()[0] for c in lost))
        if kind == "student" and result.score > 0:
            problems.append(f"the {assignment} student notebook scored above zero")
        problems.extend(result.errors)
    for problem in problems:
        print(f"problem: {problem}")
    return 1 if problems else 0
