"""The belief layer's one exception type (cf. unified_planning/exceptions.py)."""

from __future__ import annotations


class BeliefModelError(Exception):
    """A domain, problem, scenario or observation the belief layer cannot accept.

    The message leads with ``file:line:`` whenever the input came from a file.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None) -> None:
        self.path = path
        self.line = line
        self.reason = message
        where = ''
        if path is not None:
            where = f'{path}:{line}: ' if line is not None else f'{path}: '
        super().__init__(where + message)
