"""Rendering a :class:`~autograder.results.Result`: the formats differ only here."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

from autograder.results import Result

FORMATS = ("gradescope", "junit", "github", "text")


def render(result: Result, fmt: str) -> str:
    renderers = {"gradescope": gradescope, "junit": junit, "github": github, "text": text}
    if fmt not in renderers:
        raise ValueError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    return renderers[fmt](result)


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
            "extra_data": {"provenance": result.provenance, "isolation": result.isolation},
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
    suites = result.provenance.get("suites_sha256")
    if suites:
        lines.append(f"grader {result.provenance.get('grader')}, suites {suites[:12]}")
    return "\n".join(lines)


def _pts(value: float) -> str:
    return f"{value:g}"


def junit(result: Result) -> str:
    """JUnit XML, one testsuite per assignment; points travel as properties."""
    root = ET.Element("testsuites", name=result.submission, tests=str(len(result.cases)),
                      failures=str(sum(c.status != "passed" for c in result.cases)),
                      time=f"{result.seconds:.3f}")
    suites: dict[str, ET.Element] = {}
    for case in result.cases:
        name = case.assignment or result.assignment or "submission"
        if name not in suites:
            suites[name] = ET.SubElement(root, "testsuite", name=name)
        element = ET.SubElement(suites[name], "testcase", classname=f"{name}.{case.function}",
                                name=case.name, time=f"{case.seconds:.3f}")
        properties = ET.SubElement(element, "properties")
        for key, value in (("points", case.points), ("score", case.score),
                           ("visibility", "hidden" if case.hidden else "visible")):
            ET.SubElement(properties, "property", name=key, value=f"{value:g}"
                          if isinstance(value, float) else value)
        if case.status != "passed":
            first = case.message.splitlines()[0] if case.message else "failed"
            failure = ET.SubElement(element, "failure", message=first)
            failure.text = case.message
    for suite in suites.values():
        cases = list(suite)
        suite.set("tests", str(len(cases)))
        suite.set("failures", str(sum(c.find("failure") is not None for c in cases)))
    if result.notes:
        ET.SubElement(root, "system-out").text = "\n".join(result.notes)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")


def github(result: Result) -> str:
    """GitHub Actions: an annotation per failing test, then a Markdown job summary."""
    lines = []
    for case in result.cases:
        if case.status != "passed":
            title = _gh_escape(f"{case.function}: {_pts(case.score)}/{_pts(case.points)}")
            lines.append(f"::error title={title}::{_gh_escape(case.name + ': ' + case.message)}")
    lines.append(f"::notice title=Score::{_pts(result.score)} / {_pts(result.max_score)}")
    lines += ["", summary_markdown(result)]
    return "\n".join(lines)


def summary_markdown(result: Result) -> str:
    lines = [f"### {result.assignment or result.submission}: "
             f"{_pts(result.score)} / {_pts(result.max_score)}", "",
             "| function | score | points |", "| --- | ---: | ---: |"]
    for function, (score, points) in result.by_function().items():
        lines.append(f"| `{function}` | {_pts(score)} | {_pts(points)} |")
    failed = [c for c in result.cases if c.status != "passed"]
    if failed:
        lines += ["", "<details><summary>What failed</summary>", ""]
        for case in failed:
            first = case.message.splitlines()[0] if case.message else ""
            lines.append(f"- **{case.name}**: {first}")
        lines += ["", "</details>"]
    return "\n".join(lines)


def _gh_escape(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
