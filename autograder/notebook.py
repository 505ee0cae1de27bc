"""Reading a notebook and deciding what to run. Nothing here executes a submission's code."""

from __future__ import annotations

import ast
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

ASSIGNMENTS = (
    "01_dynamic_programming",
    "02_monte_carlo",
    "03_temporal_difference",
    "04_tic_tac_toe",
    "05_reinforce",
    "06_ppo_sac",
    "07_adjoint_shooting",
)
SKIP_TAG = "skip-grading"
MAX_NOTEBOOK_BYTES = 50 * 1024 * 1024

# Magics that run programs outside Python; they are refused while grading.
SHELL_CELL_MAGICS = frozenset(
    {"bash", "sh", "script", "system", "perl", "ruby", "python", "python2", "python3", "pypy",
     "sx", "svg", "js", "javascript", "html", "writefile", "file", "capture"}
)
SHELL_LINE_MAGICS = frozenset(
    {"sx", "system", "pip", "conda", "mamba", "micromamba", "uv", "run", "load", "writefile",
     "cd", "env", "set_env", "bookmark", "alias", "unalias", "rehashx", "store", "load_ext"}
)


class NotebookError(ValueError):
    """The file is not a notebook the grader can read; the message says why."""


@dataclass(frozen=True)
class Cell:
    """One code cell to run: its 1-based position in the notebook and its source."""

    index: int
    source: str
    defines: tuple[str, ...] = ()
    shell_escapes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Plan:
    """What the worker will run: the code cells in order, less those tagged ``skip-grading``."""

    assignment: str | None
    cells: tuple[Cell, ...]
    skipped: tuple[int, ...]
    #: the points nbgrader's grade cells claim per checked function; never used for scoring
    claimed_points: dict = field(default_factory=dict)

    def defining_cell(self, name: str) -> Cell | None:
        """The last cell that defines ``name`` at top level, if any."""
        for cell in reversed(self.cells):
            if name in cell.defines:
                return cell
        return None


def read_notebook(path: str | Path) -> dict:
    """Read and minimally validate a notebook file (nbformat 4) as plain JSON."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as error:
        raise NotebookError(f"cannot read {path}: {error.strerror}") from None
    if size == 0:
        raise NotebookError(f"{path.name} is empty (0 bytes): was it saved?")
    if size > MAX_NOTEBOOK_BYTES:
        raise NotebookError(f"{path.name} is {size} bytes; notebooks over "
                            f"{MAX_NOTEBOOK_BYTES // 2**20} MiB are not graded")
    try:
        notebook = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise NotebookError(f"{path.name} is not UTF-8 text, so it is not a notebook") from None
    except json.JSONDecodeError as error:
        raise NotebookError(
            f"{path.name} is not valid notebook JSON (line {error.lineno}: {error.msg}); "
            "was it saved completely?"
        ) from None
    if not isinstance(notebook, dict) or not isinstance(notebook.get("cells"), list):
        raise NotebookError(f"{path.name} has no list of cells, so it is not a notebook")
    if notebook.get("nbformat") != 4:
        raise NotebookError(f"{path.name} is nbformat {notebook.get('nbformat')!r}; "
                            "only nbformat 4 notebooks are graded")
    for position, cell in enumerate(notebook["cells"], start=1):
        if not isinstance(cell, dict) or cell.get("cell_type") not in ("code", "markdown", "raw"):
            raise NotebookError(f"cell {position} of {path.name} is malformed")
        cell["source"] = _source_text(cell.get("source", ""), position, path)
        if not isinstance(cell.get("metadata", {}), dict):
            raise NotebookError(f"cell {position} of {path.name} has malformed metadata")
    return notebook


def _source_text(source, position: int, path: Path) -> str:
    if isinstance(source, str):
        return source
    if isinstance(source, list) and all(isinstance(line, str) for line in source):
        return "".join(source)
    raise NotebookError(f"cell {position} of {path.name} has a malformed source")


def assignment_of(notebook: dict, path: str | Path) -> str | None:
    """The assignment id from the notebook's metadata, or else from its file name."""
    meta = notebook.get("metadata", {})
    declared = meta.get("autograder", {}).get("assignment") if isinstance(meta, dict) else None
    if declared in ASSIGNMENTS:
        return declared
    stem = Path(path).stem
    for assignment in ASSIGNMENTS:
        if stem == assignment or stem.startswith(assignment):
            return assignment
    for assignment in ASSIGNMENTS:
        if assignment in str(path):
            return assignment
    return None


def plan(notebook: dict, path: str | Path = "notebook.ipynb") -> Plan:
    """Decide which cells run, in which order, and note what each defines."""
    cells, skipped, claimed = [], [], {}
    for position, cell in enumerate(notebook["cells"], start=1):
        if cell["cell_type"] != "code":
            continue
        grading = cell.get("metadata", {}).get("nbgrader", {})
        check = _CHECK.fullmatch(cell["source"].strip())
        if isinstance(grading, dict) and grading.get("grade") and check:
            points = grading.get("points")
            if isinstance(points, int | float) and not isinstance(points, bool):
                claimed[check.group(1)] = float(points)
        tags = cell.get("metadata", {}).get("tags", [])
        if isinstance(tags, list) and SKIP_TAG in tags:
            skipped.append(position)
            continue
        source = cell["source"]
        python = _as_python(source)
        cells.append(Cell(position, source, _top_level_names(python), _shell_escapes(python)))
    return Plan(assignment_of(notebook, path), tuple(cells), tuple(skipped), claimed)


_CHECK = re.compile(r"""check\(["'](\w+)["']\)""")


def _as_python(source: str) -> str:
    """The cell as IPython would run it: magics and ``!`` escapes become calls."""
    try:
        ast.parse(source)
        return source  # plain Python, which IPython runs as it is
    except (SyntaxError, ValueError):
        pass
    try:
        from IPython.core.inputtransformer2 import TransformerManager
    except ImportError:  # pragma: no cover - IPython is a dependency
        return source
    try:
        return TransformerManager().transform_cell(source)
    except Exception:  # noqa: BLE001 - a cell IPython cannot parse runs and fails in the worker
        return source


def _top_level_names(python: str) -> tuple[str, ...]:
    try:
        tree = ast.parse(python)
    except SyntaxError:
        return ()
    names = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.append(node.name)
        elif isinstance(node, ast.Assign):
            names.extend(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.AnnAssign | ast.AugAssign) and isinstance(node.target, ast.Name):
            names.append(node.target.id)
    return tuple(names)


_ESCAPE = re.compile(
    r"get_ipython\(\)\.(system|getoutput)\((?P<command>.*?)\)\s*$"
    r"|get_ipython\(\)\.run_(?:cell|line)_magic\('(?P<magic>[\w]+)'",
    re.MULTILINE,
)


def _shell_escapes(python: str) -> tuple[str, ...]:
    found = []
    for match in _ESCAPE.finditer(python):
        magic = match.group("magic")
        if magic is None:
            found.append("!" + match.group("command").strip("'\""))
        elif magic in SHELL_CELL_MAGICS or magic in SHELL_LINE_MAGICS:
            found.append("%" + magic)
    return tuple(found)
