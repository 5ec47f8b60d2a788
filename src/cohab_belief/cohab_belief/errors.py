"""The belief layer's one exception type (cf. unified_planning/exceptions.py)."""

from __future__ import annotations


class LocatedError(Exception):
    """An error about some input; the message leads with ``file:line:`` when it has one.

    Base of each layer's own exception type (BeliefModelError here, RecognitionError in
    cohab_recognition): ``reason`` is the message without the location.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None) -> None:
        self.path = path
        self.line = line
        self.reason = message
        where = ''
        if path is not None:
            where = f'{path}:{line}: ' if line is not None else f'{path}: '
        super().__init__(where + message)


class BeliefModelError(LocatedError):
    """A domain, problem, scenario or observation the belief layer cannot accept."""
