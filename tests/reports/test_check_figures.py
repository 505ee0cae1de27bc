"""`check()` in a real kernel draws the figures of the public checks under its summary."""

from __future__ import annotations

import base64

import nbformat
from helpers import REPO
from nbclient import NotebookClient

GREEDY = """
import numpy as np
from autograder import check

def greedy_policy(Q):
    return np.argmin(Q, axis=1)   # the worst action: the check fails, with a figure
"""


def test_check_draws_the_policy_beside_the_lectures_in_the_notebook(tmp_path):
    """Does a failing check print its summary and then show the policy figure as a PNG?"""
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [nbformat.v4.new_code_cell(GREEDY),
                      nbformat.v4.new_code_cell('check("greedy_policy", "01_dynamic_programming")')]
    client = NotebookClient(notebook, timeout=120, kernel_name="python3", allow_errors=True,
                            resources={"metadata": {"path": str(REPO)}})
    client.execute()
    outputs = notebook.cells[1].outputs
    text = "".join(o.get("text", "") for o in outputs)
    images = [o["data"]["image/png"] for o in outputs if "image/png" in o.get("data", {})]
    assert "✗ greedy_policy" in text
    assert len(images) == 1
    assert base64.b64decode(images[0]).startswith(b"\x89PNG\r\n\x1a\n")
    assert any(o.get("ename") == "CheckFailed" for o in outputs)
