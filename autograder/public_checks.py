"""The public checks of whole notebooks, in plain Python: what a student's CI runs.

``python -m autograder.public_checks run NOTEBOOK... --out checks.json`` runs each notebook's
code cells in this process (those tagged ``skip-grading`` excepted, as the grader does), then
``check(f)`` for every function its public suite checks, prints each summary and writes the
verdicts. ``python -m autograder.public_checks verdict checks.json ASSIGNMENT FUNCTION`` exits
0 when all of that function's public checks passed: one GitHub Classroom test per function.

Nothing here is a sandbox: it runs the student's own code on the student's own machine or
runner, and the hidden suites are not involved. The instructor's grade comes from the grader.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import os
import re
import sys
import types
from pathlib import Path

import autograder
from autograder.notebook import NotebookError, assignment_of, plan, read_notebook

# What a figure that a check displays prints outside Jupyter.
_DISPLAYED = re.compile(r"<IPython\.core\.display\.\w+ object>")
_FUNCTION_MARK = re.compile(r"""mark\.function\(\s*["'](\w+)["']""")


def _checks() -> types.ModuleType:
    """The module ``autograder.check``, leaving ``from autograder import check`` the function.

    Importing a submodule binds its name in the package, which would shadow the ``check``
    function that the notebooks import from ``autograder``.
    """
    function = vars(autograder).get("check")
    module = importlib.import_module("autograder.check")
    if function is not None and not isinstance(function, types.ModuleType):
        autograder.check = function
    return module


def public_functions(assignment: str) -> list[str]:
    """The functions the public suite of ``assignment`` checks, in the order it checks them."""
    found: dict[str, None] = {}
    for path in sorted((_checks().SUITES / assignment / "public").glob("test_*.py")):
        for name in _FUNCTION_MARK.findall(path.read_text(encoding="utf-8")):
            found.setdefault(name, None)
    return list(found)


def run_notebook(path: Path) -> tuple[str | None, dict, list[str]]:
    """Run the planned cells of ``path``; returns (assignment, namespace, problems)."""
    from IPython.core.interactiveshell import InteractiveShell

    notebook = read_notebook(path)
    planned = plan(notebook, path)
    shell = InteractiveShell.instance(colors="nocolor")
    shell.reset(new_session=True)
    shell.enable_gui = lambda gui=None: None
    problems = []
    os.environ["AUTOGRADER_GRADING"] = "1"  # the notebook's own check() cells do nothing
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        for cell in planned.cells:
            result = shell.run_cell(cell.source, store_history=False)
            error = result.error_before_exec or result.error_in_exec
            if error is not None:
                problems.append(f"cell {cell.index} raised {type(error).__name__}: {error}")
    finally:
        os.environ.pop("AUTOGRADER_GRADING", None)
    return assignment_of(notebook, path) or planned.assignment, shell.user_ns, problems


def check_notebook(path: Path) -> dict:
    """Run ``path`` and every public check of its assignment: ``{assignment, functions}``."""
    try:
        assignment, namespace, problems = run_notebook(path)
    except NotebookError as error:
        return {"notebook": str(path), "assignment": None, "problems": [str(error)],
                "functions": {}}
    checks = _checks()
    verdicts = {}
    for function in public_functions(assignment) if assignment else []:
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            try:
                checks.check(function, assignment=assignment, namespace=namespace)
                passed = True
            except checks.CheckFailed:
                passed = False
            except Exception as error:  # noqa: BLE001 - a check that cannot run fails
                print(f"✗ {function}: the public checks could not run: {error}")
                passed = False
        summary = "\n".join(line for line in printed.getvalue().strip().splitlines()
                            if not _DISPLAYED.fullmatch(line))
        verdicts[function] = {"passed": passed, "summary": summary}
    if assignment is None:
        problems.append(f"{path.name} does not say which assignment it is")
    return {"notebook": str(path), "assignment": assignment, "problems": problems,
            "functions": verdicts}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m autograder.public_checks",
                                     description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run notebooks and their public checks")
    run.add_argument("notebooks", type=Path, nargs="+")
    run.add_argument("--out", type=Path, help="write the verdicts here (JSON)")
    verdict = commands.add_parser("verdict", help="exit 0 when a function's checks passed")
    verdict.add_argument("results", type=Path)
    verdict.add_argument("assignment")
    verdict.add_argument("function")
    args = parser.parse_args(argv)

    if args.command == "verdict":
        return _verdict(args.results, args.assignment, args.function)
    reports = {}
    for notebook in args.notebooks:
        report = check_notebook(notebook)
        reports[report["assignment"] or str(notebook)] = report
        for problem in report["problems"]:
            print(f"{notebook}: {problem}")
        for entry in report["functions"].values():
            print(entry["summary"])
    if args.out:
        args.out.write_text(json.dumps(reports, indent=2, ensure_ascii=False), encoding="utf-8")
    failed = [f for r in reports.values() for f, v in r["functions"].items() if not v["passed"]]
    print(f"public checks: {'all passed' if not failed else 'failed: ' + ', '.join(failed)}")
    return 1 if failed else 0


def _verdict(results: Path, assignment: str, function: str) -> int:
    if not results.is_file():
        print(f"{results} is missing: the step that runs the public checks did not finish")
        return 1
    entry = json.loads(results.read_text(encoding="utf-8")).get(assignment, {})
    found = entry.get("functions", {}).get(function)
    for problem in entry.get("problems", []):
        print(problem)
    if found is None:
        print(f"no public check of {function} ran for {assignment}")
        return 1
    print(found["summary"])
    return 0 if found["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
