"""A worker's home and matplotlib's folder lie in its own /tmp, seeded with the grader's font
list so that matplotlib reads it instead of listing the system's fonts for every worker."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers import make_notebook

import autograder.submission as submission_module
from autograder.sandbox import Isolation, bubblewrap_works
from autograder.submission import Submission, matplotlib_cache

PROBE = """
import os
def probe():
    import matplotlib.font_manager as font_manager
    return (os.environ["HOME"], os.environ["MPLCONFIGDIR"],
            sorted(os.listdir(os.environ["MPLCONFIGDIR"])),
            getattr(font_manager.fontManager, "autograder_probe", None))
"""

MODES = ["none", pytest.param("bwrap", marks=pytest.mark.skipif(
    not bubblewrap_works(), reason="bubblewrap is not installed or cannot run here"))]


@pytest.mark.parametrize("mode", MODES)
def test_the_worker_reads_the_seeded_font_list(mode, tmp_path: Path, monkeypatch):
    """Does matplotlib in the worker load the font list the grader gave it, from a private
    folder, rather than build its own?"""
    found = matplotlib_cache()
    assert found, "the grader could not build matplotlib's font list"
    (name, source), = found.items()
    marked = json.loads(Path(source).read_text())
    marked["autograder_probe"] = "seeded"
    copy = tmp_path / Path(name).name
    copy.write_text(json.dumps(marked))
    monkeypatch.setattr(submission_module, "matplotlib_cache", lambda: {name: copy})

    submission = Submission(make_notebook(tmp_path / "probe.ipynb", [PROBE]),
                            isolation=Isolation(mode))
    try:
        home, config, names, probe = submission.call("probe")
    finally:
        submission.close()
    assert probe == "seeded", "matplotlib rebuilt its font list instead of reading the seed"
    assert names == [Path(name).name]
    assert config == f"{home}/.matplotlib"
    if mode == "bwrap":
        assert home == "/tmp"
    else:  # its own scratch folder, not the grader's /tmp that other workers share
        assert home != "/tmp" and Path(home).name.startswith("autograder-scratch-")
