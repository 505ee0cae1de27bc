"""The repository's own code style, as pyproject.toml configures it."""

import subprocess
import sys

from helpers import REPO


def test_ruff_finds_nothing():
    """Is the code ruff-clean (E, F, I, UP, B; D for envs/)?"""
    run = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(REPO)],
                         capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stdout + run.stderr
