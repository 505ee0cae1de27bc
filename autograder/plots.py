"""Figures for feedback: a figure is a spec (plain data), drawn here with matplotlib.

A suite attaches a spec to its test (:func:`autograder.plugin.attach_figure`); the spec travels
in the result as JSON; the HTML report and ``check()`` in a notebook draw it with
:func:`render_png`. Every spec is a dict with a ``kind`` and a ``title``:

``heatmap``: a table of numbers beside another, such as a Q-table beside the expected one::

    {"kind": "heatmap", "title": "Q*(x, u) on the cleaning robot",
     "student": [[...]], "reference": [[...]],          # 2-D, or 1-D for V(x)
     "student_label": "yours", "reference_label": "the lecture's",
     "row_labels": ["x = 0", ...], "col_labels": ["left", "right"]}

``curve``: learning curves and the milestones they should reach::

    {"kind": "curve", "title": "...", "xlabel": "episode", "ylabel": "return",
     "series": [{"label": "yours", "y": [...], "x": [...]}],      # x optional
     "milestones": [{"y": 195, "label": "solved"}, {"x": 300, "y": 195, "label": "by 300"}],
     "smooth": 20}                                                # optional moving average

``policy``: a policy drawn on the grid, one action per cell, beside the expected one (or any
grid of symbols, such as a tic-tac-toe board with ``"arrows": {"1": "X", "-1": "O"}``)::

    {"kind": "policy", "title": "...", "student": [[0, 1, ...], ...],   # 2-D or 1-D
     "reference": [[...]], "arrows": {"0": "←", "1": "→"},
     "mask": [[true, ...], ...]}          # false where the action does not matter

``trajectory``: paths in the plane, with the bodies they move between::

    {"kind": "trajectory", "title": "Earth–Moon transfer", "equal": true,
     "paths": [{"label": "yours", "x": [...], "y": [...]}],
     "bodies": [{"label": "Earth", "x": 0, "y": 0, "radius": 0.02}],
     "xlabel": "x", "ylabel": "y"}

:func:`clean` checks a spec and makes it JSON (numpy arrays become lists; long curves and
paths are thinned to :data:`MAX_POINTS`). Drawing needs matplotlib, imported only here.
"""

from __future__ import annotations

import base64
import io
import math
import textwrap
from typing import Any

import numpy as np

KINDS = ("heatmap", "curve", "policy", "trajectory")
MAX_POINTS = 2000
MAX_CELLS = 400
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


class FigureError(ValueError):
    """A figure spec that cannot be drawn: says which field is wrong."""


def clean(spec: dict) -> dict:
    """``spec`` as plain JSON data, checked, with long series thinned."""
    if not isinstance(spec, dict) or spec.get("kind") not in KINDS:
        raise FigureError(f"a figure spec is a dict whose 'kind' is one of {', '.join(KINDS)}")
    data = _plain(spec)
    kind = data["kind"]
    if kind in ("heatmap", "policy"):
        for key in ("student", "reference"):
            if key in data and data[key] is not None:
                table = np.asarray(data[key], dtype=float)
                if table.ndim not in (1, 2) or table.size > MAX_CELLS:
                    raise FigureError(f"a {kind}'s {key} is a 1-D or 2-D table of at most "
                                      f"{MAX_CELLS} entries")
        if data.get("student") is None:
            raise FigureError(f"a {kind} needs 'student'")
    elif kind == "curve":
        series = data.get("series")
        if not isinstance(series, list) or not series:
            raise FigureError("a curve needs 'series': [{'label': ..., 'y': [...]}]")
        data["series"] = [_thin(s, ("x", "y")) for s in series]
    elif kind == "trajectory":
        paths = data.get("paths")
        if not isinstance(paths, list) or not paths:
            raise FigureError("a trajectory needs 'paths': [{'label': ..., 'x': [...], "
                              "'y': [...]}]")
        data["paths"] = [_thin(p, ("x", "y")) for p in paths]
    return data


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        value = float(value)
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, int | str):
        return value
    raise FigureError(f"a figure spec holds only numbers, strings and lists, not "
                      f"{type(value).__name__}")


def _thin(series: dict, keys: tuple[str, ...]) -> dict:
    if not isinstance(series, dict) or "y" not in series:
        raise FigureError("each series or path is a dict with 'y' (and 'x')")
    length = len(series["y"])
    if length <= MAX_POINTS:
        return series
    keep = np.unique(np.linspace(0, length - 1, MAX_POINTS).round().astype(int))
    thinned = dict(series)
    for key in keys:
        if key in series and series[key] is not None:
            thinned[key] = [series[key][i] for i in keep]
    if "x" not in series:
        thinned["x"] = keep.tolist()
    return thinned


# ----------------------------------------------------------------------------------------
# Drawing.


def render_png(spec: dict, *, dpi: int = 90) -> bytes:
    """The figure of ``spec`` as PNG bytes."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    spec = clean(spec)
    draw = {"heatmap": _heatmap, "curve": _curve, "policy": _policy,
            "trajectory": _trajectory}[spec["kind"]]
    figure = draw(Figure, spec)
    if spec.get("title"):
        figure.suptitle(textwrap.fill(str(spec["title"]), 72), fontsize=11)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    return buffer.getvalue()


def data_uri(spec: dict) -> str:
    """``data:image/png;base64,...`` of the figure, for an ``<img src>``."""
    return "data:image/png;base64," + base64.b64encode(render_png(spec)).decode("ascii")


def show(spec: dict) -> None:
    """Display the figure in a notebook (or do nothing outside one)."""
    try:
        from IPython import get_ipython
        from IPython.display import Image, display
    except ImportError:  # pragma: no cover - IPython is a dependency
        return
    if get_ipython() is None:
        return
    display(Image(data=render_png(spec)))


def _tables(spec: dict) -> list[tuple[str, np.ndarray]]:
    tables = [(spec.get("student_label", "yours"), spec["student"])]
    if spec.get("reference") is not None:
        tables.append((spec.get("reference_label", "expected"), spec["reference"]))
    return [(label, np.atleast_2d(np.asarray(t, dtype=float))) for label, t in tables]


def _ticks(axes, shape: tuple[int, int], spec: dict) -> None:
    rows, cols = shape
    row_labels = spec.get("row_labels")
    col_labels = spec.get("col_labels")
    axes.set_yticks(range(rows), row_labels if row_labels and len(row_labels) == rows
                    else [str(i) for i in range(rows)], fontsize=8)
    axes.set_xticks(range(cols), col_labels if col_labels and len(col_labels) == cols
                    else [str(j) for j in range(cols)], fontsize=8)
    if spec.get("xlabel"):
        axes.set_xlabel(spec["xlabel"], fontsize=9)
    if spec.get("ylabel"):
        axes.set_ylabel(spec["ylabel"], fontsize=9)


def _panel_size(shape: tuple[int, int]) -> tuple[float, float]:
    rows, cols = shape
    return min(1.2 + 0.55 * cols, 7.0), min(1.0 + 0.4 * rows, 7.0)


def _heatmap(Figure, spec: dict):
    tables = _tables(spec)
    shape = tables[0][1].shape
    width, height = _panel_size(shape)
    figure = Figure(figsize=(width * len(tables) + 0.8, height + 0.6), layout="constrained")
    finite = np.concatenate([t[np.isfinite(t)] for _, t in tables]) if tables else []
    low, high = (float(np.min(finite)), float(np.max(finite))) if len(finite) else (0.0, 1.0)
    if low == high:
        low, high = low - 1, high + 1
    axes_list = figure.subplots(1, len(tables), squeeze=False)[0]
    image = None
    for axes, (label, table) in zip(axes_list, tables, strict=True):
        image = axes.imshow(table, cmap="viridis", vmin=low, vmax=high, aspect="auto")
        axes.set_title(label, fontsize=10)
        _ticks(axes, table.shape, spec)
        if table.size <= 60:
            middle = (low + high) / 2
            for (i, j), value in np.ndenumerate(table):
                if np.isfinite(value):
                    axes.text(j, i, f"{value:.3g}", ha="center", va="center", fontsize=7,
                              color="black" if value > middle else "white")
        if len(tables) == 2 and table is tables[0][1] and tables[1][1].shape == table.shape:
            wrong = ~np.isclose(table, tables[1][1], atol=float(spec.get("atol", 1e-6)),
                                rtol=float(spec.get("rtol", 1e-6)))
            for i, j in zip(*np.nonzero(wrong), strict=True):
                axes.add_patch(_box(i, j))
    figure.colorbar(image, ax=list(axes_list), shrink=0.9)
    return figure


def _box(i: int, j: int):
    from matplotlib.patches import Rectangle

    return Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="#ff3030", linewidth=2)


def _curve(Figure, spec: dict):
    figure = Figure(figsize=(6.4, 3.6), layout="constrained")
    axes = figure.subplots()
    window = int(spec.get("smooth") or 0)
    for index, series in enumerate(spec["series"]):
        y = np.asarray([np.nan if v is None else v for v in series["y"]], dtype=float)
        x = np.asarray(series.get("x") or range(len(y)), dtype=float)
        colour = _COLOURS[index % len(_COLOURS)]
        if window > 1 and len(y) > window:
            axes.plot(x, y, color=colour, alpha=0.25, linewidth=0.8)
            kernel = np.ones(window) / window
            axes.plot(x[window - 1:], np.convolve(y, kernel, mode="valid"), color=colour,
                      label=f"{series.get('label', '')} (mean of {window})")
        else:
            axes.plot(x, y, color=colour, label=series.get("label", ""))
    for milestone in spec.get("milestones", []):
        x, y, label = milestone.get("x"), milestone.get("y"), milestone.get("label", "")
        if x is not None and y is not None:
            axes.plot([x], [y], marker="*", markersize=12, color="#ff7f0e", linestyle="none",
                      label=label)
        elif y is not None:
            axes.axhline(y, color="#555555", linestyle="--", linewidth=1, label=label)
        elif x is not None:
            axes.axvline(x, color="#555555", linestyle=":", linewidth=1, label=label)
    axes.set_xlabel(spec.get("xlabel", ""), fontsize=9)
    axes.set_ylabel(spec.get("ylabel", ""), fontsize=9)
    axes.grid(alpha=0.3)
    if axes.get_legend_handles_labels()[1]:
        axes.legend(fontsize=8, loc="best")
    return figure


def _policy(Figure, spec: dict):
    from matplotlib.colors import ListedColormap

    tables = _tables(spec)
    shape = tables[0][1].shape
    width, height = _panel_size(shape)
    figure = Figure(figsize=(width * len(tables) + 0.4, height + 0.6), layout="constrained")
    arrows = {str(k): str(v) for k, v in (spec.get("arrows") or {}).items()}
    mask = spec.get("mask")
    mask = np.ones(shape, dtype=bool) if mask is None else np.atleast_2d(
        np.asarray(mask, dtype=bool))
    if mask.shape != shape:
        raise FigureError(f"a policy's mask has shape {mask.shape}, its table {shape}")
    axes_list = figure.subplots(1, len(tables), squeeze=False)[0]
    expected = tables[1][1] if len(tables) == 2 else None
    for axes, (label, table) in zip(axes_list, tables, strict=True):
        wrong = np.zeros(shape, dtype=bool)
        if expected is not None and table is tables[0][1] and expected.shape == shape:
            wrong = (table != expected) & mask
        shade = np.where(mask, np.where(wrong, 2, 1), 0)
        axes.imshow(shade, cmap=ListedColormap(["#eeeeee", "#c9f2c7", "#ffb3b3"]), vmin=0,
                    vmax=2, aspect="auto")
        for (i, j), action in np.ndenumerate(table):
            if not mask[i, j]:
                continue
            key = str(int(action)) if np.isfinite(action) else "?"
            axes.text(j, i, arrows.get(key, key), ha="center", va="center", fontsize=14)
        axes.set_title(label, fontsize=10)
        _ticks(axes, shape, spec)
        axes.set_xticks(np.arange(-0.5, shape[1]), minor=True)
        axes.set_yticks(np.arange(-0.5, shape[0]), minor=True)
        axes.grid(which="minor", color="white", linewidth=2)
        axes.tick_params(which="minor", length=0)
    return figure


def _trajectory(Figure, spec: dict):
    figure = Figure(figsize=(5.6, 5.0), layout="constrained")
    axes = figure.subplots()
    for index, path in enumerate(spec["paths"]):
        colour = _COLOURS[index % len(_COLOURS)]
        axes.plot(path["x"], path["y"], color=colour, linewidth=1.2,
                  label=path.get("label", ""))
        if path["x"]:
            axes.plot(path["x"][0], path["y"][0], "o", color=colour, markersize=4)
    from matplotlib.patches import Circle

    for body in spec.get("bodies", []):
        radius = float(body.get("radius") or 0.0)
        if radius > 0:
            axes.add_patch(Circle((body["x"], body["y"]), radius, color="#777777",
                                  alpha=0.6))
        else:
            axes.plot(body["x"], body["y"], "o", color="#444444")
        axes.annotate(body.get("label", ""), (body["x"], body["y"]), fontsize=8,
                      xytext=(4, 4), textcoords="offset points")
    if spec.get("equal", True):
        axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel(spec.get("xlabel", ""), fontsize=9)
    axes.set_ylabel(spec.get("ylabel", ""), fontsize=9)
    axes.grid(alpha=0.3)
    if axes.get_legend_handles_labels()[1]:
        axes.legend(fontsize=8, loc="best")
    return figure
