"""A progress bar without dependencies, for long work: class grading, benchmarks, training.

    from autograder.progress import track
    for episode in track(range(n_episodes), label="training"):
        ...

On a terminal (and in Jupyter, which honours the carriage return) the bar redraws one line
with the elapsed time and an estimate of what is left; elsewhere, such as in CI logs, it
prints at most :attr:`Progress.lines` plain lines, so that a long loop cannot flood a log.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


class Progress:
    """``bar.step(name)`` after each of ``total`` items; ``bar.close()`` at the end."""

    width = 30
    lines = 20  # plain lines at most, where the stream is not a terminal

    def __init__(self, total: int, *, stream=None, label: str = "", every: float = 0.1):
        self.total, self.done, self.label = total, 0, label
        self.stream = sys.stderr if stream is None else stream
        self.started = self._drawn = time.monotonic()
        self.every = every
        self.tty = _redraws(self.stream)
        self._printed = 0

    def step(self, name: str = "") -> None:
        self.done += 1
        now = time.monotonic()
        last = self.done >= self.total
        if self.tty:
            if now - self._drawn >= self.every or last:
                self._drawn = now
                print("\r" + self.line(name), end="", file=self.stream, flush=True)
        elif last or self.done * self.lines // max(self.total, 1) > self._printed:
            self._printed += 1
            print(self.line(name), file=self.stream, flush=True)

    def line(self, name: str = "") -> str:
        elapsed = time.monotonic() - self.started
        eta = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        filled = int(self.width * self.done / max(self.total, 1))
        text = (f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
                f"{self.done}/{self.total}  {elapsed:.0f}s elapsed, ETA {eta:.0f}s")
        return text + (f"  ({name})" if name else "")

    def close(self) -> None:
        if self.tty and self.total:
            print(file=self.stream, flush=True)


def track(items: Iterable[T], *, label: str = "", total: int | None = None,
          stream=None) -> Iterator[T]:
    """``items``, one by one, drawing a progress bar as they go."""
    if total is None:
        total = len(items) if hasattr(items, "__len__") else 0
    bar = Progress(total, stream=stream, label=label)
    try:
        for item in items:
            yield item
            bar.step()
    finally:
        bar.close()


def _redraws(stream) -> bool:
    if hasattr(stream, "isatty") and stream.isatty():
        return True
    try:  # a Jupyter kernel's streams are not terminals, but redraw on "\r"
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:  # pragma: no cover - IPython is a dependency
        return False
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"
