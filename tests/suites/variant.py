"""What every ``variants_<NN>.py`` is made of: alternative implementations of graded functions."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass


@dataclass(frozen=True)
class Variant:
    """One alternative implementation of one graded function."""

    name: str
    function: str
    correct: bool
    source: str
    mistake: str = ""


def cell(text: str) -> str:
    """A notebook cell's source from an indented triple-quoted block."""
    return textwrap.dedent(text).strip() + "\n"


def edit(source: str, old: str, new: str) -> str:
    """``source`` with ``old`` (which must occur) replaced by ``new``: one variant's change."""
    assert old in source, old
    return source.replace(old, new)
