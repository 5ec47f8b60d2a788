"""Every cohab exception, under one base (cf. unified_planning/exceptions.py).

A caller that only needs to know "cohab refused this input" catches ``CohabError``; each layer
raises its own subclass. The message leads with ``file:line:`` when the input came from a file;
``reason`` is the message without the location.
"""

from __future__ import annotations


class CohabError(Exception):
    """An input or a state cohab cannot accept, with the file:line location when there is one."""

    def __init__(self, message: str, path: str | None = None, line: int | None = None) -> None:
        self.path = path
        self.line = line
        self.reason = message
        where = ''
        if path is not None:
            where = f'{path}:{line}: ' if line is not None else f'{path}: '
        super().__init__(where + message)


class BeliefModelError(CohabError):
    """A domain, problem, scenario or observation the model layer cannot accept."""


class ProfileError(CohabError):
    """A resource profile that violates its invariants (values, lengths, kinds)."""


class RecognitionError(CohabError):
    """Input or a state the recognition layer cannot accept."""


class PlanningError(CohabError):
    """A planning problem the planner cannot accept (bad horizon, profiles, resources)."""


class SimulationError(CohabError):
    """A world, action, fault or simulated human the simulator cannot accept."""


class EvaluationError(CohabError):
    """An instance set, instance or robot side the evaluation harness cannot run."""


SHOWN_LENGTH = 200
"""Characters of one value an error or log message shows (a 100 KB field is not echoed)."""


def clipped(value: object, limit: int = SHOWN_LENGTH) -> str:
    """``value`` as text (repr unless already a str), cut to ``limit`` characters with a note."""
    text = value if isinstance(value, str) else repr(value)
    if len(text) <= limit:
        return text
    return f'{text[:limit]}... ({len(text)} characters)'
