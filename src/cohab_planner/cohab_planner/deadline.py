"""The wall-clock deadline of one solve, checked while the encodings build their models.

A solve's time limit covers model building and search: :class:`Deadline` is created when
the solve starts; builders call ``check`` between units of work (a batch of states, one
step of a model) and CP-SAT gets what is ``left``. A passed deadline raises
:class:`OutOfTimeError`, which the encodings turn into an UNKNOWN result. ``work`` counts what
was built (states explored, model steps added), for the model-size estimates and tests.
CP-SAT is given ``SEARCH_SHARE`` of the time left (loading a large model and presolve
come first) and is stopped at the deadline whatever it is doing (``stopping_at``).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from cohab_core.errors import OutOfTimeError

SEARCH_SHARE = 0.9
"""The share of the time left that a CP-SAT search is given as its own time limit."""


@dataclass
class Deadline:
    """A point in time (``time.perf_counter``) after which model building stops."""

    at: float = math.inf
    start: float = field(default_factory=time.perf_counter)
    work: dict[str, int] = field(default_factory=dict)
    """Units built so far by stage name, e.g. ``{'states': 2404, 'factored steps': 40}``."""

    @classmethod
    def after(cls, seconds: float | None) -> Deadline:
        """A deadline ``seconds`` from now (None: never)."""
        now = time.perf_counter()
        return cls(math.inf if seconds is None else now + seconds, now)

    def left(self) -> float:
        """Seconds until the deadline (negative once passed)."""
        return self.at - time.perf_counter()

    def elapsed(self) -> float:
        """Seconds since the solve started."""
        return time.perf_counter() - self.start

    def check(self, stage: str, done: int | None = None) -> None:
        """Record ``done`` units of ``stage``; raise OutOfTimeError if the deadline has passed."""
        if done is not None:
            self.work[stage] = done
        if time.perf_counter() > self.at:
            raise OutOfTimeError(stage)

    def search_limit(self) -> float:
        """CP-SAT's own time limit: ``SEARCH_SHARE`` of the time left (at least 1 ms)."""
        return max(0.001, SEARCH_SHARE * self.left())


@contextmanager
def stopping_at(deadline: Deadline, solver: Any) -> Iterator[None]:
    """Call ``solver.stop_search()`` at the deadline while the block runs."""
    timer = threading.Timer(max(0.0, deadline.left()), solver.stop_search)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
