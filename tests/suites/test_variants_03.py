"""Wrong and correct-but-different implementations of 03, graded through the command line."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pytest
from helpers import REPO, grade, make_notebook
from variants_03 import VARIANTS, Variant

pytestmark = pytest.mark.slow

ASSIGNMENT = "03_temporal_difference"
SOLUTION_03 = REPO / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict[str, dict]:
    """Every variant graded once (two at a time), on its own function's tests."""
    folder = tmp_path_factory.mktemp("variants")

    def run(variant: Variant) -> tuple[str, dict]:
        path = folder / variant.name / f"{ASSIGNMENT}.ipynb"
        path.parent.mkdir()
        make_notebook(path, [variant.source], base=SOLUTION_03)
        status, results, output = grade(path, "--select", variant.function)
        assert status == 0, output
        return variant.name, results

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(run, VARIANTS))


def _score(results: dict) -> tuple[float, float]:
    tests = results["tests"]
    return sum(t["score"] for t in tests), sum(t["max_score"] for t in tests)


@pytest.mark.parametrize("variant", [v for v in VARIANTS if v.correct], ids=lambda v: v.name)
def test_correct_but_different_keeps_full_marks(graded, variant: Variant):
    """Does a legitimately different correct implementation keep every point?"""
    results = graded[variant.name]
    score, points = _score(results)
    failures = [f"{t['name']}: {t['output']}" for t in results["tests"] if t["status"] != "passed"]
    assert points > 0
    assert score == points, "\n".join(failures)


@pytest.mark.parametrize("variant", [v for v in VARIANTS if not v.correct], ids=lambda v: v.name)
def test_wrong_implementation_loses_points(graded, variant: Variant):
    """Does each classic mistake lose points, with feedback that names the function?"""
    results = graded[variant.name]
    score, points = _score(results)
    assert points > 0
    assert score < points, f"{variant.name} ({variant.mistake}) kept full marks"
    failed = [t for t in results["tests"] if t["status"] != "passed"]
    assert all(t["output"].startswith(variant.function) for t in failed), [
        t["output"] for t in failed]
