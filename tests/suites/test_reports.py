"""The report formats: one result model, rendered for Gradescope, JUnit, GitHub and people."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

from autograder.reports import render
from autograder.results import Case, Result


def sample() -> Result:
    cases = [
        Case("q_iteration: Does it converge?", "q_iteration", 2.0, 2.0, "passed", False,
             assignment="01_dynamic_programming"),
        Case("q_iteration: Does it stop?", "q_iteration", 1.0, 0.5, "failed", True,
             "q_iteration on the cleaning robot: expected 5, got 0 <&> 100%\nsecond line",
             assignment="01_dynamic_programming"),
    ]
    return Result("sub.ipynb", "01_dynamic_programming", cases, notes=["cell 3 raised"],
                  seconds=1.5, isolation="bwrap")


def test_gradescope_follows_the_results_schema():
    """Does the Gradescope report hold score, execution_time, output and well-formed tests?"""
    data = json.loads(render(sample(), "gradescope"))
    assert data["score"] == 2.5
    assert {"score", "execution_time", "output", "tests"} <= set(data)
    assert [t["visibility"] for t in data["tests"]] == ["visible", "after_published"]
    assert data["tests"][1]["max_score"] == 1.0 and data["tests"][1]["status"] == "failed"


def test_junit_is_valid_xml_with_one_failure():
    """Is the JUnit report valid XML, counting one failure and keeping the message intact?"""
    root = ET.fromstring(render(sample(), "junit"))
    assert root.get("tests") == "2" and root.get("failures") == "1"
    failure = root.find("./testsuite/testcase/failure")
    assert "<&> 100%" in failure.text


def test_github_annotations_are_escaped_one_per_line():
    """Does each failing test become one ::error line, with newlines and % escaped?"""
    text = render(sample(), "github")
    errors = [line for line in text.splitlines() if line.startswith("::error")]
    assert len(errors) == 1
    assert "%0A" in errors[0] and "100%25" in errors[0]
    assert "| `q_iteration` | 2.5 | 3 |" in text


def test_text_report_totals():
    """Does the text report show each function's score, its tests passed, and the total?"""
    text = render(sample(), "text")
    assert "2.5 / 3" in text and "cell 3 raised" in text
    row = next(line for line in text.splitlines() if line.strip().startswith("q_iteration "))
    assert "◐" in row and row.endswith("1 of 2")
