"""The HTML report: one self-contained page per submission, with figures, checked in Chromium.

One wrong notebook (the 01 solution with a Q-iteration that stops after one backup and a
greedy policy that picks the worst action) is graded once through the real command line; the
tests read the page it wrote, and a real headless Chromium loads it.
"""

from __future__ import annotations

import base64
import html
import json
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from helpers import IN_CI, REPO, SOLUTION_01, make_notebook

from autograder.plots import MAX_POINTS, FigureError, clean, render_png

WRONG = [
    textwrap.dedent("""
        import numpy as np

        def q_iteration(mdp, gamma, eps=1e-8, max_iters=10_000):
            Q = np.zeros((mdp.n_states, mdp.n_actions))
            return q_iteration_step(mdp, Q, gamma)
    """),
    textwrap.dedent("""
        import numpy as np

        def greedy_policy(Q):
            return np.argmin(Q, axis=1)
    """),
]
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> tuple[Path, dict]:
    """The wrong notebook graded twice: as an HTML page and as Gradescope's JSON."""
    folder = tmp_path_factory.mktemp("html")
    notebook = make_notebook(folder / "01_dynamic_programming.ipynb", WRONG, base=SOLUTION_01)
    page = folder / "report.html"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook),
                          "--format", "html", "--out", str(page)],
                         capture_output=True, text=True, cwd=REPO, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    results = folder / "results.json"
    subprocess.run([sys.executable, "-m", "autograder.cli", "grade", str(notebook), "--format",
                    "gradescope", "--out", str(results)], check=True, capture_output=True,
                   cwd=REPO, timeout=600)
    return page, json.loads(results.read_text())


def images_of(page: str) -> list[bytes]:
    return [base64.b64decode(data) for data in
            re.findall(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", page)]


def test_html_report_scores_each_part_and_says_what_failed(graded):
    """Does the page give each function's score, the total, and each failing test's message?"""
    path, results = graded
    page = path.read_text(encoding="utf-8")
    total = sum(t["max_score"] for t in results["tests"])
    assert f"<strong id='score'>{results['score']:g}</strong> / {total:g}" in page
    for function in ("q_iteration", "greedy_policy", "policy_iteration", "discounted_riccati"):
        assert f"<td><code>{function}</code></td>" in page
    failed = [t for t in results["tests"] if t["status"] == "failed"]
    assert failed and results["score"] < total
    for test in failed:
        first = test["output"].splitlines()[0]
        assert html.escape(first) in page


def test_html_report_is_self_contained(graded):
    """Does the page load nothing from elsewhere: no scripts, no links, only embedded PNGs?"""
    page = graded[0].read_text(encoding="utf-8")
    assert "<script" not in page and "<link" not in page
    sources = re.findall(r"src='([^']*)'", page)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    assert all(image.startswith(PNG) for image in images_of(page))


def test_html_report_draws_the_q_table_beside_the_lectures(graded):
    """Is the public check's Q-table drawn beside the lecture's, and the policy on the grid?"""
    page = graded[0].read_text(encoding="utf-8")
    assert "alt='Q*(x, u) on the cleaning robot, γ = 0.5'" in page
    assert "alt='h(x) greedy in the lecture&#x27;s Q*, on the cleaning robot'" in page


def test_html_report_shows_no_test_code_and_no_hidden_figure_of_a_passed_test(graded):
    """Do hidden tests show only names and messages: no code, no figures when they pass?"""
    path, results = graded
    page = path.read_text(encoding="utf-8")
    for code in ("def test_", "expect_close(", "dp.q_star", "reference.", "@pytest"):
        assert code not in page
    passed_hidden = [t["name"] for t in results["tests"]
                     if t["visibility"] == "after_published" and t["status"] == "passed"]
    assert passed_hidden
    for block in page.split("<div class='case ")[1:]:
        status = block.split("'", 1)[0]
        if "<span class='badge'>hidden</span>" in block and status == "passed":
            assert "<img" not in block


def test_grade_class_html_writes_a_page_per_student(tmp_path):
    """Does `grade-class --html` write each student's page beside their result?"""
    folder = tmp_path / "submissions" / "alice"
    folder.mkdir(parents=True)
    make_notebook(folder / "01_dynamic_programming.ipynb", WRONG, base=SOLUTION_01)
    out = tmp_path / "results"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade-class",
                          str(tmp_path / "submissions"), "--out", str(out), "--html",
                          "--select", "greedy_policy"],
                         capture_output=True, text=True, cwd=REPO, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    page = (out / "alice.html").read_text(encoding="utf-8")
    cases = json.loads((out / "alice.result.json").read_text())["cases"]
    score = sum(case["score"] for case in cases)
    assert cases and score < sum(case["points"] for case in cases)
    assert f"<strong id='score'>{score:g}</strong>" in page
    assert "<td><code>greedy_policy</code></td>" in page and "<img" in page


def test_html_report_of_a_folder_has_a_table_per_assignment():
    """For a folder of two assignments, does the page give each its own table and total, and
    say a repeated message once?"""
    from autograder.reports import render
    from autograder.results import Case, Result

    stub = "q_iteration is not implemented yet"
    cases = [Case("q_iteration: A?", "q_iteration", 2, 0, "failed", False, stub,
                  assignment="01_dynamic_programming"),
             Case("q_iteration: B?", "q_iteration", 1, 0, "failed", True, stub,
                  assignment="01_dynamic_programming"),
             Case("sarsa: C?", "sarsa", 3, 3, "passed", False,
                  assignment="03_temporal_difference")]
    page = render(Result("student/", None, cases), "html")
    assert "<h2>01_dynamic_programming</h2>" in page and "<h2>03_temporal_difference</h2>" in page
    assert page.count("<table class='scores'>") == 2
    assert "<strong id='score'>3</strong> / 6" in page
    assert page.count(stub) == 1 and "(the same message as above)" in page


def test_every_figure_kind_draws_a_png():
    """Do the four kinds of figure (heatmap, curve, policy, trajectory) each draw a PNG?"""
    t = np.linspace(0, 2 * np.pi, 300)
    specs = [
        {"kind": "heatmap", "title": "V", "student": [1.0, 2.0, 3.0], "reference": [1, 2, 4]},
        {"kind": "curve", "title": "returns", "series": [{"label": "yours", "y": list(t)}],
         "milestones": [{"y": 3, "label": "goal"}, {"x": 100, "y": 2, "label": "by 100"},
                        {"x": 50, "label": "start"}], "smooth": 10},
        {"kind": "policy", "title": "h", "student": [[0, 1], [1, 0]], "reference": [[0, 1],
         [0, 0]], "arrows": {"0": "←", "1": "→"}, "mask": [[True, True], [True, False]]},
        {"kind": "trajectory", "title": "orbit", "paths": [{"x": np.cos(t), "y": np.sin(t)}],
         "bodies": [{"label": "Earth", "x": 0, "y": 0, "radius": 0.1},
                    {"label": "Moon", "x": 1, "y": 0}]},
    ]
    for spec in specs:
        assert render_png(spec).startswith(PNG), spec["kind"]


def test_figure_specs_are_checked_and_thinned():
    """Is a wrong spec refused with what is wrong, and a long curve thinned to plain data?"""
    with pytest.raises(FigureError, match="kind"):
        clean({"kind": "pie"})
    with pytest.raises(FigureError, match="student"):
        clean({"kind": "heatmap", "reference": [1, 2]})
    with pytest.raises(FigureError, match="only numbers"):
        clean({"kind": "curve", "series": [{"y": [object()]}]})
    spec = clean({"kind": "curve", "series": [{"y": np.arange(10 * MAX_POINTS)}]})
    series = spec["series"][0]
    assert len(series["y"]) == len(series["x"]) <= MAX_POINTS
    assert series["x"][0] == 0 and series["x"][-1] == 10 * MAX_POINTS - 1
    json.dumps(spec)


# ----------------------------------------------------------------------------------------
# In a real browser.

CHROMIUM = next((shutil.which(name) for name in ("chromium", "chromium-browser",
                                                  "google-chrome") if shutil.which(name)), None)
if CHROMIUM is None and IN_CI:
    raise RuntimeError("Chromium is missing; .ci/run installs Debian's chromium")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="Chromium is not installed: `apt-get install chromium` to check the "
    "HTML report in a real browser")

# Appended to a copy of the page for the test only: measures what the browser rendered.
PROBE = """<script>
window.addEventListener('load', () => {
  const box = e => e.getBoundingClientRect();
  const out = document.createElement('pre');
  out.id = 'probe';
  out.textContent = JSON.stringify({
    images: [...document.images].map(i => ({alt: i.alt, complete: i.complete,
      naturalWidth: i.naturalWidth, naturalHeight: i.naturalHeight, width: box(i).width})),
    tables: [...document.querySelectorAll('table')].map(t => ({rows: t.rows.length,
      width: box(t).width, height: box(t).height})),
  });
  document.body.appendChild(out);
});
</script>"""


def chromium(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                           "--hide-scrollbars", "--window-size=1200,2000", *args],
                          capture_output=True, text=True, timeout=120)


@needs_chromium
def test_chromium_renders_every_image_and_table(graded, tmp_path):
    """Loaded in headless Chromium, is every image decoded and every table laid out?"""
    page = graded[0].read_text(encoding="utf-8")
    probed = tmp_path / "probed.html"
    probed.write_text(page.replace("</body>", PROBE + "</body>"), encoding="utf-8")
    run = chromium("--dump-dom", probed.as_uri())
    found = re.search(r'<pre id="probe">(.*?)</pre>', run.stdout, re.S)
    assert found, run.stderr[-2000:]
    probe = json.loads(html.unescape(found.group(1)))
    assert len(probe["images"]) == len(images_of(page)) >= 2
    for image in probe["images"]:
        assert image["complete"] and image["naturalWidth"] > 100 and image["width"] > 100, image
    assert probe["tables"] and all(t["rows"] >= 3 and t["height"] > 40 for t in probe["tables"])


@needs_chromium
def test_chromium_screenshot_is_not_blank(graded, tmp_path):
    """Does a screenshot of the page in headless Chromium show text, colour and figures?"""
    from PIL import Image

    shot = tmp_path / "report.png"
    run = chromium(f"--screenshot={shot}", graded[0].as_uri())
    assert shot.exists(), run.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert pixels.shape[0] >= 1000 and pixels.shape[1] >= 1000
    ink = np.any(pixels < 200, axis=2)
    colour = np.ptp(pixels, axis=2) > 60
    assert ink.mean() > 0.02, "the screenshot is almost blank"
    assert colour.mean() > 0.01, "the screenshot shows no colour: no figure was drawn"
