"""The points of every graded function, as the suites define them."""

from __future__ import annotations

import io
from contextlib import redirect_stdout

from autograder.grading import SUITES, suite_dirs
from autograder.notebook import ASSIGNMENTS


class _Points:
    def __init__(self):
        self.points: dict[str, float] = {}

    def pytest_collection_modifyitems(self, items) -> None:
        for item in items:
            function = item.get_closest_marker("function").args[0]
            points = float(item.get_closest_marker("points").args[0])
            self.points[function] = self.points.get(function, 0.0) + points


def function_points(assignment: str) -> dict[str, float]:
    """``{function: points}`` over the public and hidden suites of ``assignment``."""
    import pytest

    dirs = suite_dirs(assignment)
    if not dirs:
        return {}
    collector = _Points()
    with redirect_stdout(io.StringIO()):
        code = pytest.main([*map(str, dirs), "-c", str(SUITES / "pytest.ini"), "--rootdir",
                            str(SUITES), "--collect-only", "-q", "-p", "autograder.plugin"],
                           plugins=[collector])
    if code != 0:
        raise RuntimeError(f"the suites of {assignment} could not be collected (exit {code})")
    return collector.points


def markdown_table() -> str:
    lines = ["| assignment | function | points |", "| --- | --- | ---: |"]
    for assignment in ASSIGNMENTS:
        points = function_points(assignment)
        for function, value in points.items():
            lines.append(f"| {assignment} | `{function}` | {value:g} |")
        if points:
            lines.append(f"| {assignment} | **total** | **{sum(points.values()):g}** |")
    return "\n".join(lines)
