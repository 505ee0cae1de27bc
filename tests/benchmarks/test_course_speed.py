"""The speed benchmark runs: its quick mode prints the four figures (no timing is asserted)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from helpers import REPO

pytestmark = pytest.mark.slow


def test_course_speed_quick_prints_the_four_figures(tmp_path):
    """Does `benchmarks/course_speed.py --quick` name the machine and print all four figures?"""
    out = tmp_path / "figures.json"
    run = subprocess.run([sys.executable, str(REPO / "benchmarks" / "course_speed.py"), "--quick",
                          "--json", str(out)], capture_output=True, text=True, cwd=REPO,
                         timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr[-3000:]
    data = json.loads(out.read_text())
    names = [figure["name"].split(" (")[0] for figure in data["figures"]]
    assert names == ["whole course", "against nbgrader", "per call", "class grading"]
    assert all(figure["value"] > 0 for figure in data["figures"])
    assert "cores" in data["machine"] and data["quick"] is True
    for name in names:
        assert name in run.stdout
    assert "goal" in run.stdout and "≤ 300 s" in run.stdout
