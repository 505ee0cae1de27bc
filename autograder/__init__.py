"""The course's grader. In a notebook, ``from autograder import check`` runs the public checks."""

from __future__ import annotations


def check(function: str, assignment: str | None = None):
    """Run the public checks of ``function`` here, in the kernel, and print a summary."""
    from autograder.check import check as run_check

    return run_check(function, assignment=assignment)


__all__ = ["check"]
