"""The recognition layer's one exception type (cf. unified_planning/exceptions.py)."""

from __future__ import annotations

from cohab_belief.errors import LocatedError


class RecognitionError(LocatedError):
    """Input or a state the recognition layer cannot accept.

    The message leads with ``file:line:`` whenever the input came from a file.
    """
