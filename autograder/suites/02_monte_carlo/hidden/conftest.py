"""What the hidden suites of 02_monte_carlo share: partial credit over many inputs."""

import pytest

from autograder.feedback import GradingFailure
from autograder.submission import NotImplementedInSubmission, SubmissionError


def grade_each(cases, check, credit) -> None:
    """Run ``check(case)`` on every case; keep partial credit; report the first failure."""
    failures = []
    for case in cases:
        try:
            check(case)
        except (AssertionError, SubmissionError) as failure:
            failures.append(failure)
    credit.award(len(cases) - len(failures), len(cases))
    if failures:
        if all(isinstance(f, NotImplementedInSubmission) for f in failures):
            raise failures[0]
        raise GradingFailure(f"{failures[0]}\n({len(failures)} of {len(cases)} inputs wrong)")


@pytest.fixture
def each(credit):
    """``each(cases, check)``: partial credit over many inputs."""
    return lambda cases, check: grade_each(cases, check, credit)
