"""The one name validator and the size bounds of every message conversion.

A name (agent, action, object, predicate, resource) read from a message is stripped and
lower-cased; it is a name when it is not empty, has at most MAX_NAME_LENGTH characters and
no blank or parenthesis. Sizes are bounded before anything is built: an action or atom has
at most MAX_ARGUMENTS arguments, a profile or plan at most MAX_PROFILE_STEPS values or steps,
a perceived state at most MAX_ATOMS atoms.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from cohab_core.errors import MessageError, clipped

MAX_NAME_LENGTH = 256
"""The longest name (agent, action, object, predicate, resource) a message may carry."""
MAX_ARGUMENTS = 64
"""The most arguments of one action or atom in a message."""
MAX_PROFILE_STEPS = 100_000
"""The most values of one resource profile (and the most steps of one plan) in a message."""
MAX_ATOMS = 100_000
"""The most atoms of one perceived state in a message."""
SHOWN_LENGTH = 60
"""The most characters of a bad value quoted in an error message."""


def shown(text: str) -> str:
    """``repr(text)``, cut to SHOWN_LENGTH characters (with the full length) if longer."""
    return clipped(repr(text), SHOWN_LENGTH)


def is_name(text: str) -> bool:
    """Whether a lower-cased, stripped text can be a PDDL name (no blanks, no parentheses)."""
    return bool(text) and len(text) <= MAX_NAME_LENGTH and \
        not any(c.isspace() or c in '()' for c in text)


def name(text: str, what: str, where: str, blank: str = '') -> str:
    """A name read from the message field ``where``, stripped and lower-cased.

    MessageError if it is not a name; ``blank``, if given, is the message for an empty or
    blank one.
    """
    value = text.strip().lower()
    if blank and not value:
        raise MessageError(f'{where}: {blank}')
    if not is_name(value):
        longer = f' (more than {MAX_NAME_LENGTH} characters)' if \
            len(value) > MAX_NAME_LENGTH else ''
        raise MessageError(f'{where}: {shown(text)} is not {what}{longer}')
    return value


def optional_name(text: str, what: str, where: str) -> str:
    """A name, or '' for an empty or blank field."""
    return name(text, what, where) if text.strip() else ''


def arguments(texts: Sequence[str], where: str) -> tuple[str, ...]:
    """The arguments of an action or atom: object names, at most MAX_ARGUMENTS of them."""
    bounded(texts, MAX_ARGUMENTS, where, 'arguments')
    return tuple(name(t, 'an object name', f'{where}[{i}]') for i, t in enumerate(texts))


def bounded(items: Sequence[Any], limit: int, where: str, what: str) -> None:
    """MessageError if the field ``where`` holds more than ``limit`` items."""
    if len(items) > limit:
        raise MessageError(f'{where}: {len(items)} {what}, at most {limit}')


def fraction(value: float, where: str) -> float:
    """A value in [0, 1] (a probability, weight or priority); MessageError otherwise."""
    if math.isnan(value) or not 0.0 <= value <= 1.0:
        raise MessageError(f'{where}: {value!r} is not in [0, 1]')
    return float(value)

