"""Rendering a :class:`~autograder.results.Result`: the formats differ only here."""

from __future__ import annotations

import html as _html
import json
import xml.etree.ElementTree as ET

from autograder.results import Case, Result

FORMATS = ("gradescope", "junit", "github", "html", "text")


def render(result: Result, fmt: str) -> str:
    renderers = {"gradescope": gradescope, "junit": junit, "github": github, "html": html,
                 "text": text}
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
    passed: dict[str, list[int]] = {}
    for case in result.cases:
        key = f"{case.assignment}/{case.function}" if result._several() else case.function
        counts = passed.setdefault(key, [0, 0])
        counts[0] += case.status == "passed"
        counts[1] += 1
    width = max([len("function"), *map(len, rows)])
    rule = f"  {'-' * width}  {'-' * 14}  {'-' * 12}"
    lines = [f"{result.submission}" + (f"  ({result.assignment})" if result.assignment else ""),
             "", f"  {'function':<{width}}  {'score':^14}  {'tests passed':>12}", rule]
    for function, (score, points) in rows.items():
        mark = "✓" if score >= points else ("◐" if score > 0 else "✗")
        ok, total = passed.get(function, (0, 0))
        lines.append(f"  {function:<{width}}  {_pts(score):>5} / {_pts(points):<4} {mark}  "
                     f"{f'{ok} of {total}':>12}")
    ok = sum(c.status == "passed" for c in result.cases)
    lines += [rule, f"  {'total':<{width}}  {_pts(result.score):>5} / {_pts(result.max_score):<4}"
                    f"    {f'{ok} of {len(result.cases)}':>12}"]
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


# ----------------------------------------------------------------------------------------
# HTML: one self-contained page per submission (styles inline, figures as data: URIs).

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto;
       max-width: 62rem; padding: 0 1rem; color: #1d1d1f; line-height: 1.45; }
h1 { font-size: 1.5rem; margin-bottom: .2rem; } h2 { margin-top: 2rem; font-size: 1.2rem; }
h3 { font-size: 1rem; margin: 1.4rem 0 .4rem; }
.total { font-size: 1.1rem; } .muted { color: #666; font-size: .9rem; }
.bar { background: #e5e5ea; border-radius: 4px; height: .6rem; width: 16rem; }
.bar > span { display: block; height: 100%; border-radius: 4px; background: #34c759; }
table.scores { border-collapse: collapse; margin: .5rem 0 1rem; min-width: 24rem; }
table.scores th, table.scores td { border-bottom: 1px solid #ddd; padding: .3rem .8rem;
                                   text-align: left; }
table.scores td.num, table.scores th.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.full td.mark { color: #1a7f37; } tr.partial td.mark { color: #b35900; }
tr.none td.mark { color: #cf222e; } tfoot td { font-weight: 600; }
.case { border-left: 4px solid #cf222e; padding: .3rem .8rem; margin: .6rem 0;
        background: #fff8f8; }
.case.passed { border-left-color: #1a7f37; background: #f6fff8; }
.case .name { font-weight: 600; } .badge { font-size: .75rem; padding: 0 .4rem;
  border-radius: 3px; background: #eee; color: #555; margin-left: .4rem; }
pre { white-space: pre-wrap; background: #f6f8fa; padding: .5rem .7rem; border-radius: 4px;
      font-size: .85rem; overflow-x: auto; }
figure { margin: .6rem 0; } figure img { max-width: 100%; height: auto; }
figcaption { font-size: .85rem; color: #555; }
ul.notes li { margin: .2rem 0; }
"""


def html(result: Result) -> str:
    """A page for a student: the score of each part, what failed and why, and figures."""
    e = _html.escape
    title = result.assignment or result.submission
    share = result.score / result.max_score if result.max_score else 0.0
    body = [f"<h1>{e(title)}</h1>",
            f"<p class='muted'>{e(result.submission)}</p>",
            f"<p class='total'>Score: <strong id='score'>{_pts(result.score)}</strong> / "
            f"{_pts(result.max_score)}</p>",
            f"<div class='bar' role='img' aria-label='{share:.0%}'>"
            f"<span style='width: {100 * share:.1f}%'></span></div>"]
    if result.notes:
        body += ["<h2>Notes</h2>", "<ul class='notes'>",
                 *[f"<li>{e(note)}</li>" for note in result.notes], "</ul>"]
    if result.errors:
        body += ["<h2>Grader errors</h2>", "<ul class='notes'>",
                 *[f"<li>{e(error)}</li>" for error in result.errors], "</ul>"]
    groups = _by_assignment(result)
    for assignment, cases in groups.items():
        body.append(f"<h2>{e(assignment)}</h2>" if len(groups) > 1 else "<h2>Scores</h2>")
        body.append(_score_table(cases))
        failed = [c for c in cases if c.status != "passed"]
        if failed:
            body.append("<h3>What to look at</h3>")
            shown: set[str] = set()
            for case in failed:
                body.append(_case_block(case, repeated=case.message in shown))
                shown.add(case.message)
        pictured = [c for c in cases if c.status == "passed" and c.figures]
        if pictured:
            body.append("<h3>Figures of passed checks</h3>")
            body += [_case_block(c) for c in pictured]
    footer = f"graded in {result.seconds:.1f} s, isolation: {result.isolation or 'n/a'}"
    suites = result.provenance.get("suites_sha256")
    if suites:
        footer += f"; grader {result.provenance.get('grader')}, suites {suites[:12]}"
    body.append(f"<p class='muted'>{e(footer)}</p>")
    return ("<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>\n"
            f"<title>{e(title)}: {_pts(result.score)} / {_pts(result.max_score)}</title>\n"
            f"<style>{_CSS}</style>\n</head>\n<body>\n" + "\n".join(body)
            + "\n</body>\n</html>")


def _by_assignment(result: Result) -> dict[str, list[Case]]:
    groups: dict[str, list[Case]] = {}
    for case in result.cases:
        groups.setdefault(case.assignment or result.assignment or "", []).append(case)
    return groups


def _score_table(cases: list[Case]) -> str:
    e = _html.escape
    totals: dict[str, list[float]] = {}
    for case in cases:
        entry = totals.setdefault(case.function, [0.0, 0.0])
        entry[0] += case.score
        entry[1] += case.points
    rows = []
    for function, (score, points) in totals.items():
        kind = "full" if score >= points - 1e-9 else ("partial" if score > 0 else "none")
        mark = {"full": "✓", "partial": "◐", "none": "✗"}[kind]
        rows.append(f"<tr class='{kind}'><td><code>{e(function)}</code></td>"
                    f"<td class='num'>{_pts(round(score, 6))}</td>"
                    f"<td class='num'>{_pts(round(points, 6))}</td>"
                    f"<td class='mark'>{mark}</td></tr>")
    score = round(sum(c.score for c in cases), 6)
    points = round(sum(c.points for c in cases), 6)
    return ("<table class='scores'><thead><tr><th>function</th><th class='num'>score</th>"
            "<th class='num'>points</th><th></th></tr></thead><tbody>" + "".join(rows)
            + f"</tbody><tfoot><tr><td>total</td><td class='num'>{_pts(score)}</td>"
            f"<td class='num'>{_pts(points)}</td><td></td></tr></tfoot></table>")


def _case_block(case: Case, repeated: bool = False) -> str:
    """One test: its name, its message and its figures; never its code."""
    e = _html.escape
    badge = "<span class='badge'>hidden</span>" if case.hidden else ""
    parts = [f"<div class='case {'passed' if case.status == 'passed' else 'failed'}'>",
             f"<div class='name'>{e(case.name)} ({_pts(case.score)}/{_pts(case.points)})"
             f"{badge}</div>"]
    if case.message and repeated:
        parts.append("<p class='muted'>(the same message as above)</p>")
    elif case.message:
        parts.append(f"<pre>{e(case.message)}</pre>")
    for spec in case.figures:
        parts.append(_figure(spec))
    parts.append("</div>")
    return "\n".join(parts)


def _figure(spec: dict) -> str:
    from autograder.plots import data_uri

    e = _html.escape
    title = str(spec.get("title") or spec.get("kind", "figure"))
    try:
        source = data_uri(spec)
    except Exception as error:  # noqa: BLE001 - a figure that cannot be drawn never stops the report
        return f"<p class='muted'>(the figure “{e(title)}” could not be drawn: {e(str(error))})</p>"
    return f"<figure><img alt='{e(title, quote=True)}' src='{source}'></figure>"
