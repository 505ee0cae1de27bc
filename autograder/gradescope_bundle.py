"""The Gradescope autograder: ``autograder gradescope-bundle OUT.zip`` and what runs inside it.

The zip holds ``setup.sh`` (Gradescope runs it once, when it builds the image: it installs
the pinned dependencies, torch from PyTorch's CPU-only index), ``run_autograder`` (run for each
submission: it grades ``/autograder/submission`` and writes
``/autograder/results/results.json``) and what grading needs: the grader with its public and
hidden suites, ``envs/``, the reference solutions and ``constraints.txt``. Hidden tests are
``after_published``, public ones ``visible``.

``AUTOGRADER_ROOT`` (default ``/autograder``) and ``AUTOGRADER_PYTHON`` move the tree and the
interpreter, so that the bundle can be tried outside Gradescope.
"""

from __future__ import annotations

import json
import os
import sys
import zipfile
from pathlib import Path

from autograder.course import REPO, solution_notebook
from autograder.notebook import ASSIGNMENTS
from autograder.release import TORCH_CPU_INDEX

# What grading needs, no more: the versions come from constraints.txt.
REQUIREMENTS = ("numpy", "scipy", "matplotlib", "gymnasium[mujoco]", "ipython", "nbformat",
                "pytest", "psutil")
_SKIPPED = ("__pycache__", ".ipynb_checkpoints")

SETUP_SH = f"""\
#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image.
set -euo pipefail
ROOT="${{AUTOGRADER_ROOT:-/autograder}}"
cd "$ROOT/source"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# bubblewrap sandboxes each submission; where it cannot run, the grader uses the user nobody.
apt-get install -y -qq bubblewrap >/dev/null || true
PYTHON=$(command -v python3.12 || command -v python3.11 || true)
if [ -z "$PYTHON" ]; then
  apt-get install -y -qq python3.11 python3.11-venv >/dev/null
  PYTHON=python3.11
fi
"$PYTHON" -m venv "$ROOT/venv"
# torch from the CPU-only index: the default one would bring a CUDA build of several GB.
"$ROOT/venv/bin/pip" install -q --index-url {TORCH_CPU_INDEX} "torch==$(
  sed -n 's/^torch==//p' constraints.txt)"
"$ROOT/venv/bin/pip" install -q -c constraints.txt -r requirements.txt
"$ROOT/venv/bin/python" -c "import autograder.grading, envs" # the grader imports
"""

RUN_AUTOGRADER = """\
#!/usr/bin/env bash
# Gradescope runs this for each submission: grade the submission, write results.json.
set -uo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
PYTHON="${AUTOGRADER_PYTHON:-$ROOT/venv/bin/python}"
cd "$ROOT/source"
PYTHONPATH="$ROOT/source" exec "$PYTHON" -m autograder.gradescope_bundle "$ROOT" \\
  $(cat "$ROOT/source/assignment.txt" 2>/dev/null)
"""


def write_bundle(out: Path, assignment: str | None = None) -> Path:
    """Write the autograder zip to ``out``; ``assignment`` fixes which notebook it grades."""
    out = Path(out)
    if assignment is not None and assignment not in ASSIGNMENTS:
        raise ValueError(f"unknown assignment {assignment!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as bundle:
        _add_text(bundle, "setup.sh", SETUP_SH, executable=True)
        _add_text(bundle, "run_autograder", RUN_AUTOGRADER, executable=True)
        _add_text(bundle, "requirements.txt", "\n".join(REQUIREMENTS) + "\n")
        if assignment:
            _add_text(bundle, "assignment.txt", f"--assignment {assignment}\n")
        bundle.write(REPO / "constraints.txt", "constraints.txt")
        for folder in ("autograder", "envs"):
            for path in sorted((REPO / folder).rglob("*")):
                if path.is_file() and not set(path.parts) & set(_SKIPPED) \
                        and path.suffix in (".py", ".ini", ".json"):
                    bundle.write(path, path.relative_to(REPO).as_posix())
        for name in ASSIGNMENTS:
            solution = solution_notebook(name)
            if solution.is_file() and (assignment is None or name == assignment):
                for path in sorted(solution.parent.rglob("*")):
                    if path.is_file() and not set(path.parts) & set(_SKIPPED):
                        bundle.write(path, path.relative_to(REPO).as_posix())
    return out


def _add_text(bundle: zipfile.ZipFile, name: str, text: str, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o100755 if executable else 0o100644) << 16
    bundle.writestr(info, text)


def run_autograder(root: Path, assignment: str | None = None) -> dict:
    """Grade ``root/submission`` and write ``root/results/results.json``; returns it.

    A results file is written whatever happens: a submission that cannot be graded (no
    notebook of the assignment in it) scores zero, with the reason in the output.
    """
    from autograder.grading import GradingError, Options, grade
    from autograder.reports import render

    submission = root / "submission"
    results = root / "results"
    results.mkdir(parents=True, exist_ok=True)
    try:
        result = grade(submission, Options(assignment=assignment))
        data = json.loads(render(result, "gradescope"))
        data["output"] = summary(result)
    except GradingError as error:
        data = {"score": 0, "output": f"Not graded: {error}. Upload the assignment's notebook "
                f"({assignment + '.ipynb' if assignment else 'the .ipynb file'}).",
                "visibility": "visible", "tests": []}
    path = results / "results.json"
    path.write_text(json.dumps(data, indent=2, ensure_ascii=False), encoding="utf-8")
    return data


def summary(result) -> str:
    """Gradescope's top-level output: the score, then each function's, then the notes."""
    lines = [f"Score: {result.score:g} / {result.max_score:g}", ""]
    for function, (score, points) in result.by_function().items():
        lines.append(f"{'✓' if score >= points else '✗'} {function}: {score:g} / {points:g}")
    hidden = sum(c.hidden for c in result.cases)
    if hidden:
        lines += ["", f"{hidden} of the {len(result.cases)} tests are hidden: their results "
                  "appear once the grades are published."]
    if result.notes:
        lines += ["", "Notes:"] + [f"- {note}" for note in result.notes]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m autograder.gradescope_bundle",
                                     description="grade ROOT/submission as Gradescope does")
    parser.add_argument("root", type=Path, nargs="?",
                        default=Path(os.environ.get("AUTOGRADER_ROOT", "/autograder")))
    parser.add_argument("--assignment", choices=ASSIGNMENTS)
    args = parser.parse_args(argv)
    data = run_autograder(args.root, args.assignment)
    print(data["output"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
