"""Wrong and correct-but-different implementations of every assignment, graded through the
command line: each wrong one must lose points, each correct one must keep them all."""

from __future__ import annotations

import importlib
from concurrent.futures import ThreadPoolExecutor

import pytest
from helpers import REPO, grade, make_notebook

pytestmark = pytest.mark.slow

SETS = {
    "01_dynamic_programming": "variants_01",
    "02_monte_carlo": "variants_02",
    "03_temporal_difference": "variants_03",
    "04_tic_tac_toe": "variants_04",
    "05_reinforce": "variants_05",
    "06_ppo_sac": "variants_06",
    "07_adjoint_shooting": "variants_07",
}
CASES = [(assignment, variant) for assignment, module in SETS.items()
         for variant in importlib.import_module(module).VARIANTS]


def _ids(case) -> str:
    assignment, variant = case
    return f"{assignment[:2]}-{variant.name}"


@pytest.fixture(scope="session")
def graded(tmp_path_factory):
    """``graded(assignment)``: its variants graded once each, two at a time, on their own
    function's tests (the solution notebook with the variant's cell appended)."""
    cache: dict[str, dict[str, dict]] = {}

    def results(assignment: str) -> dict[str, dict]:
        if assignment not in cache:
            folder = tmp_path_factory.mktemp(assignment)
            solution = REPO / "solutions" / assignment / f"{assignment}.ipynb"
            variants = [v for a, v in CASES if a == assignment]

            def run(variant) -> tuple[str, dict]:
                path = folder / variant.name / f"{assignment}.ipynb"
                path.parent.mkdir()
                make_notebook(path, [variant.source], base=solution)
                status, result, output = grade(path, "--select", variant.function)
                assert status == 0, output
                return variant.name, result

            with ThreadPoolExecutor(max_workers=2) as pool:
                cache[assignment] = dict(pool.map(run, variants))
        return cache[assignment]

    return results


def _score(result: dict) -> tuple[float, float]:
    tests = result["tests"]
    return sum(t["score"] for t in tests), sum(t["max_score"] for t in tests)


@pytest.mark.parametrize("case", [c for c in CASES if c[1].correct], ids=_ids)
def test_correct_but_different_keeps_full_marks(graded, case):
    """Does a legitimately different correct implementation keep every point?"""
    assignment, variant = case
    result = graded(assignment)[variant.name]
    score, points = _score(result)
    failures = [f"{t['name']}: {t['output']}" for t in result["tests"] if t["status"] != "passed"]
    assert points > 0
    assert score == points, "\n".join(failures)


@pytest.mark.parametrize("case", [c for c in CASES if not c[1].correct], ids=_ids)
def test_wrong_implementation_loses_points(graded, case):
    """Does each classic mistake lose points, with feedback that names the function?"""
    assignment, variant = case
    result = graded(assignment)[variant.name]
    score, points = _score(result)
    assert points > 0
    assert score < points, f"{variant.name} ({variant.mistake}) kept full marks"
    failed = [t for t in result["tests"] if t["status"] != "passed"]
    assert all(t["output"].startswith(variant.function) for t in failed), [
        t["output"] for t in failed]
