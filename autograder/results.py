"""One result model for a graded submission; ``reports`` renders it in each format."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Case:
    """One graded test: what it checks, what it is worth, and what it earned."""

    name: str
    function: str
    points: float
    score: float
    status: str  # "passed" or "failed"
    hidden: bool
    message: str = ""
    seconds: float = 0.0
    assignment: str = ""
    #: figure specs (:mod:`autograder.plots`) the test attached; a hidden test's only if it failed
    figures: list = field(default_factory=list)


@dataclass
class Result:
    """Everything grading a submission produced."""

    submission: str
    assignment: str | None
    cases: list[Case] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    output: str = ""
    seconds: float = 0.0
    isolation: str = ""
    #: problems of the grader's own, such as a reference solution that fails
    errors: list[str] = field(default_factory=list)
    #: what a regrade needs to reproduce this one: grader version, suite hash, seeds
    provenance: dict = field(default_factory=dict)

    @property
    def score(self) -> float:
        return round(sum(c.score for c in self.cases), 6)

    @property
    def max_score(self) -> float:
        return round(sum(c.points for c in self.cases), 6)

    def by_function(self) -> dict[str, tuple[float, float]]:
        """``{function: (score, points)}`` in the order the functions were graded."""
        totals: dict[str, list[float]] = {}
        for case in self.cases:
            key = f"{case.assignment}/{case.function}" if self._several() else case.function
            entry = totals.setdefault(key, [0.0, 0.0])
            entry[0] += case.score
            entry[1] += case.points
        return {k: (round(s, 6), round(p, 6)) for k, (s, p) in totals.items()}

    def _several(self) -> bool:
        return len({c.assignment for c in self.cases}) > 1

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)

    @classmethod
    def from_json(cls, text: str) -> Result:
        data = json.loads(text)
        cases = [Case(**c) for c in data.pop("cases")]
        return cls(cases=cases, **data)

    def write(self, path: str | Path) -> None:
        Path(path).write_text(self.to_json(), encoding="utf-8")

    def merge(self, other: Result) -> None:
        self.cases.extend(other.cases)
        self.notes.extend(other.notes)
        self.output = "\n".join(p for p in (self.output, other.output) if p)
        self.seconds += other.seconds
        self.isolation = self.isolation or other.isolation
        self.errors.extend(other.errors)
        if other.provenance:
            self.provenance.setdefault("assignments", {})[other.assignment] = other.provenance
