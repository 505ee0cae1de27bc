"""The student repository: what ``autograder release OUT`` writes, and what it must never hold.

It holds the student notebooks, ``envs/``, the public part of the grader (``check()``, the
public suites, the command line), a README for students, and a GitHub Actions workflow that
runs the public checks on every push and reports points to GitHub Classroom. It never holds
the solutions, the hidden suites or ``hidden_lib/``: :func:`leaks` looks for them, and
:func:`write_release` refuses to leave a release that has any.
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

from autograder.course import REPO, solution_notebook, student_notebook
from autograder.grading import SUITES
from autograder.notebook import ASSIGNMENTS

CONSTRAINTS = REPO / "constraints.txt"
TORCH_CPU_INDEX = "https://download.pytorch.org/whl/cpu"
_IGNORED = ("__pycache__", "*.pyc", ".ipynb_checkpoints", ".DS_Store", "*.results.json")


class ReleaseError(RuntimeError):
    """The release could not be written, or would hold what students must not see."""


def released_assignments() -> list[str]:
    """The assignments that have a student notebook, in course order."""
    return [a for a in ASSIGNMENTS if student_notebook(a).is_file()]


def write_release(out: Path) -> Path:
    """Write the student repository to ``out`` (a new or empty folder) and return it."""
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise ReleaseError(f"{out} exists and is not empty; give a new folder")
    assignments = released_assignments()
    if not assignments:
        raise ReleaseError("no assignment has a student notebook; run `autograder generate`")
    for assignment in assignments:
        public = SUITES / assignment / "public"
        hidden_marked = [p.name for p in public.glob("*.py")
                         if "mark.hidden" in p.read_text(encoding="utf-8")]
        if hidden_marked:
            raise ReleaseError(f"{assignment}'s public suite marks tests hidden "
                               f"({', '.join(hidden_marked)}); move them to hidden/")
    out.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns(*_IGNORED)
    for assignment in assignments:
        source = student_notebook(assignment).parent
        shutil.copytree(source, out / "assignments" / assignment, ignore=ignore)
        shutil.copytree(SUITES / assignment / "public",
                        out / "autograder" / "suites" / assignment / "public", ignore=ignore)
    shutil.copytree(REPO / "envs", out / "envs", ignore=ignore)
    for module in sorted((REPO / "autograder").glob("*.py")):
        shutil.copyfile(module, out / "autograder" / module.name)
    for name in ("__init__.py", "pytest.ini"):
        shutil.copyfile(SUITES / name, out / "autograder" / "suites" / name)
    shutil.copyfile(CONSTRAINTS, out / "constraints.txt")
    (out / "pyproject.toml").write_text(PYPROJECT, encoding="utf-8")
    (out / "README.md").write_text(student_readme(assignments), encoding="utf-8")
    (out / ".gitignore").write_text("__pycache__/\n.ipynb_checkpoints/\n*.egg-info/\n.venv/\n"
                                    "public-checks.json\n", encoding="utf-8")
    workflow = out / ".github" / "workflows" / "classroom.yml"
    workflow.parent.mkdir(parents=True)
    workflow.write_text(classroom_workflow(assignments), encoding="utf-8")
    found = leaks(out)
    if found:
        shutil.rmtree(out)
        raise ReleaseError("the release would hold what students must not see:\n  "
                           + "\n  ".join(found))
    return out


def public_sources() -> list[Path]:
    """The repository's files that a release copies: students may see every one of them."""
    files = [*(REPO / "envs").rglob("*.py"), *(REPO / "autograder").glob("*.py")]
    for assignment in released_assignments():
        files += [*(SUITES / assignment / "public").rglob("*.py"), student_notebook(assignment)]
    return files


def solution_lines() -> dict[str, str]:
    """``{line: assignment}``: the telling lines of the reference code, those inside
    ``### BEGIN/END SOLUTION`` markers that no public file holds.

    Short lines (``return Q``) and lines that public files hold anyway (a formula the lecture
    gives, an idiom of the environments) give nothing away and are left out.
    """
    import json

    public = "\n".join(_unescaped(p.read_text(encoding="utf-8")) for p in public_sources())
    lines: dict[str, str] = {}
    for assignment in ASSIGNMENTS:
        path = solution_notebook(assignment)
        if not path.is_file():
            continue
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            source = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
            for block in re.findall(r"### BEGIN SOLUTION\n(.*?)### END SOLUTION", source, re.S):
                for line in block.splitlines():
                    line = line.strip()
                    if len(line) >= 24 and not line.startswith("#") and line not in public:
                        lines.setdefault(line, assignment)
    return lines


def _unescaped(text: str) -> str:
    """A notebook's JSON text with its string escapes undone, so that code lines match."""
    return text.replace('\\"', '"').replace("\\\\", "\\")


def hidden_test_names() -> set[str]:
    """The names of the hidden tests, of every assignment."""
    names = set()
    for path in SUITES.glob("*/hidden/*.py"):
        names.update(re.findall(r"^def (test_\w+)", path.read_text(encoding="utf-8"), re.M))
    return names


def leaks(root: Path) -> list[str]:
    """What in ``root`` students must not see: solutions, hidden suites and their code."""
    found = []
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root)
        if path.is_dir() and (path.name in ("hidden", "hidden_lib", "solutions")):
            found.append(f"{relative}/: a folder of hidden material")
    secrets = solution_lines()
    tests = hidden_test_names()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        relative = path.relative_to(root)
        if path.suffix not in (".py", ".ipynb", ".md", ".txt", ".toml", ".yml", ".ini", ".json"):
            continue
        text = _unescaped(path.read_text(encoding="utf-8", errors="replace"))
        if path.suffix == ".ipynb" and "### BEGIN SOLUTION" in text:
            found.append(f"{relative}: holds solution code (### BEGIN SOLUTION)")
        for line, assignment in secrets.items():
            if line in text:
                found.append(f"{relative}: holds a line of {assignment}'s solution: {line!r}")
                break
        named = sorted(t for t in tests if re.search(rf"\b{t}\b", text))
        if named:
            found.append(f"{relative}: names hidden tests ({', '.join(named[:3])})")
    return found


PYPROJECT = """\
[build-system]
requires = ["setuptools>=68"]
build-backend = "setuptools.build_meta"

[project]
name = "rlcourse"
version = "0.1.0"
description = "The student side of an auto-graded course on reinforcement learning and control"
requires-python = ">=3.11"
# The notebooks and their public checks: pure Python, on Linux, macOS, Windows and Colab.
dependencies = [
    "numpy",
    "scipy",
    "matplotlib",
    "gymnasium",
    "ipython",
    "nbformat",
    "pytest",
    "psutil",
]

[project.optional-dependencies]
# Install torch from PyTorch's CPU-only index first (see the README), then `.[all]`.
torch = ["torch==2.13.0"]
mujoco = ["gymnasium[mujoco]"]
jupyter = ["jupyterlab", "ipykernel"]
all = ["rlcourse[torch,mujoco,jupyter]"]

[project.scripts]
autograder = "autograder.cli:main"

[tool.setuptools.packages.find]
include = ["envs*", "autograder*"]

[tool.setuptools.package-data]
autograder = ["suites/**/*.py", "suites/*.ini"]
"""


def student_readme(assignments: list[str]) -> str:
    first = assignments[0]
    notebooks = "\n".join(f"- `assignments/{a}/{a}.ipynb`" for a in assignments)
    return f"""# rlcourse: your assignments

One Jupyter notebook per lecture. Fill in the functions where it says `# YOUR CODE HERE`,
keeping their names and arguments.

{notebooks}

## Set up

You need Python 3.11 or newer. torch comes from PyTorch's CPU-only index, so that pip does
not fetch a CUDA build of several GB that a laptop or a CI runner cannot use:

```bash
python3 -m venv .venv
.venv/bin/pip install --index-url {TORCH_CPU_INDEX} torch==2.13.0
.venv/bin/pip install -c constraints.txt -e ".[all]"
.venv/bin/jupyter lab assignments/{first}/{first}.ipynb
```

(On Windows, `.venv\\Scripts\\pip` and `.venv\\Scripts\\jupyter`.) The assignments before
`05_reinforce` need neither torch nor MuJoCo: `pip install -c constraints.txt -e .` is
enough for them, and `-e ".[jupyter]"` adds JupyterLab. On Colab, clone this repository and
`pip install -e .` in the first cell.

## Checking your work

- The cell after each function, `check("name")`, runs its public checks and says what is
  wrong: the input, what was expected and what your function returned.
- `python -m autograder.public_checks run assignments/{first}/{first}.ipynb` runs the whole
  notebook and every public check, as this repository's GitHub Actions workflow does on each
  push (`.github/workflows/classroom.yml`). GitHub Classroom shows its points: a function's
  points once all its public checks pass.
- Cells tagged `skip-grading` (demos and plots) are not run when grading: your graded
  functions must not depend on them.

## How you are graded

Your grade comes from hidden tests that only the instructor has: random inputs, stopping
rules, edge cases. They never come into this repository, so the points GitHub Classroom
shows are a preview, and passing the public checks is a start, not a guarantee. The hidden
tests run your notebook in a sandbox: nothing it prints or writes changes a score.
"""


def classroom_workflow(assignments: list[str]) -> str:
    """The GitHub Actions workflow: the public checks, one Classroom test per function.

    GitHub Classroom's command grader counts whole points only, so a function worth 1.5 points
    is a test worth 2; its name says the function's exact points.
    """
    from autograder.points import function_points
    from autograder.public_checks import public_functions

    steps, runners = [], []
    for assignment in assignments:
        points = function_points(assignment)
        for function in public_functions(assignment):
            value = points.get(function, 0.0)
            runner = f"a{assignment[:2]}_{function}"
            runners.append(runner)
            steps.append(f"""\
      - name: {assignment} {function}
        id: {runner}
        uses: classroom-resources/autograding-command-grader@v1
        with:
          test-name: {assignment}/{function} ({value:g} points; public checks)
          command: >-
            python -m autograder.public_checks verdict public-checks.json
            {assignment} {function}
          timeout: 1
          max-score: {max(1, math.floor(value + 0.5))}
""")
    notebooks = " ".join(f"assignments/{a}/{a}.ipynb" for a in assignments)
    results = "".join(f'          {r.upper()}_RESULTS: "${{{{steps.{r}.outputs.result}}}}"\n'
                      for r in runners)
    return f"""\
# The public checks on every push, reported to GitHub Classroom. The hidden tests that grade
# the assignments stay with the instructor: they never run here.
name: Public checks
on:
  push:
  workflow_dispatch:
  repository_dispatch:
permissions:
  checks: write
  actions: read
  contents: read
jobs:
  public-checks:
    runs-on: ubuntu-latest
    if: github.actor != 'github-classroom[bot]'
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install (torch from PyTorch's CPU-only index)
        run: |
          python -m pip install --index-url {TORCH_CPU_INDEX} torch==2.13.0
          python -m pip install -c constraints.txt -e ".[all]"
      - name: Run every notebook and its public checks
        continue-on-error: true
        run: python -m autograder.public_checks run {notebooks} --out public-checks.json
{"".join(steps)}      - name: Autograding Reporter
        uses: classroom-resources/autograding-grading-reporter@v1
        env:
{results}        with:
          runners: {",".join(runners)}
"""
