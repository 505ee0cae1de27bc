"""Rendering a :class:`~autograder.results.Result`: the formats differ only here."""

from __future__ import annotations

import json

from autograder.results import Result

FORMATS = ("gradescope", "text")


def render(result: Result, fmt: str) -> str:
    if fmt == "gradescope":
        return gradescope(result)
    if fmt == "text":
        return text(result)
    raise ValueError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")


def gradescope(result: Result) -> str:
    """Gradescope's ``results.json``: public tests visible, hidden ones after publishing."""
    tests = [
        {
            "name": case.name,
            "score": case.score,
            "max_score": case.points,
            "status": case.status,
            "output": case.message,
            "visibility": "after_published" if case.hidden else "visible",
        }
        for case in result.cases
    ]
    return json.dumps(
        {
            "score": result.score,
            "execution_time": round(result.seconds, 3),
            "output": _overview(result),
            "visibility": "visible",
            "stdout_visibility": "hidden",
            "tests": tests,
        },
        indent=2,
        ensure_ascii=False,
    )


def _overview(result: Result) -> str:
    lines = [f"Score: {_pts(result.score)} / {_pts(result.max_score)}"]
    lines += [f"Note: {note}" for note in result.notes]
    return "\n".join(lines)


def text(result: Result) -> str:
    """A table for people: one row per function, then what failed and why."""
    rows = result.by_function()
    width = max([len("function"), *map(len, rows)])
    lines = [f"{result.submission}" + (f"  ({result.assignment})" if result.assignment else ""),
             "", f"  {'function':<{width}}  {'score':>12}"]
    lines.append(f"  {'-' * width}  {'-' * 12}")
    for function, (score, points) in rows.items():
        mark = "✓" if score >= points else "✗"
        lines.append(f"  {function:<{width}}  {_pts(score):>5} / {_pts(points):<4} {mark}")
    lines.append(f"  {'-' * width}  {'-' * 12}")
    lines.append(f"  {'total':<{width}}  {_pts(result.score):>5} / {_pts(result.max_score)}")
    failed = [c for c in result.cases if c.status != "passed"]
    if failed:
        lines += ["", "What to look at:"]
        order = {function: i for i, function in enumerate(result.by_function())}
        failed.sort(key=lambda c: order.get(c.function, len(order)))
        shown: set[str] = set()
        for case in failed:
            lines.append(f"  ✗ {case.name}  ({_pts(case.score)}/{_pts(case.points)})")
            if case.message in shown:
                lines.append("      (the same as above)")
                continue
            shown.add(case.message)
            lines.extend("      " + line for line in case.message.splitlines())
    if result.notes:
        lines += ["", "Notes:"] + [f"  - {note}" for note in result.notes]
    if result.errors:
        lines += ["", "Grader errors:"] + [f"  ! {error}" for error in result.errors]
    lines += ["", f"graded in {result.seconds:.1f} s, isolation: {result.isolation or 'n/a'}"]
    return "\n".join(lines)


def _pts(value: float) -> str:
    return f"{value:g}"
