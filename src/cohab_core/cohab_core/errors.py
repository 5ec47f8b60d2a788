"""Every cohab exception, under one base (cf. unified_planning/exceptions.py).

A caller that only needs to know "cohab could not do this" catches ``CohabError``. Errors are
named by kind:

- ``InputError``: an input cohab cannot accept (a file, a message, a parameter value); each
  layer raises its own subclass (``BeliefModelError`` for the model and scenario files,
  ``ProfileError``, ``RecognitionError``, ``PlanningError``, ``SimulationError``,
  ``ExecutiveError``, ``EvaluationError``), and a malformed message is a ``MessageError``;
- ``UsageError``: a command line or a request that asks for something impossible;
- ``OutOfTimeError``: a time limit passed (``stage`` says where);
- ``NodeError``: a node that is missing, does not answer or refused a transition.

The message leads with ``file:line:`` when the input came from a file; ``reason`` is the
message without the location.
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


class InputError(CohabError):
    """An input (file, message, parameter value) cohab cannot accept."""


class BeliefModelError(InputError):
    """A domain, problem, scenario or observation the model layer cannot accept."""


class MessageError(BeliefModelError):
    """A malformed message: the text names the message and its field."""


class ProfileError(InputError):
    """A resource profile that violates its invariants (values, lengths, kinds)."""


class RecognitionError(InputError):
    """Input or a state the recognition layer cannot accept."""


class PlanningError(InputError):
    """A planning problem the planner cannot accept (bad horizon, profiles, resources)."""


class SimulationError(InputError):
    """A world, action, fault or simulated human the simulator cannot accept."""


class ExecutiveError(InputError):
    """A plan executive's setting, or a plan step a robot server cannot take."""


class EvaluationError(InputError):
    """An instance set, instance or robot side the evaluation harness cannot run."""


class UsageError(CohabError):
    """A command line or request asking for something impossible."""


class OutOfTimeError(CohabError):
    """A time limit passed; ``stage`` says in which stage of the work."""

    def __init__(self, stage: str) -> None:
        super().__init__(stage)
        self.stage = stage


class NodeError(CohabError):
    """A node that is missing, does not answer, or refused a lifecycle transition."""


SHOWN_LENGTH = 200
"""Characters of one value an error or log message shows (a 100 KB field is not echoed)."""


def clipped(value: object, limit: int = SHOWN_LENGTH) -> str:
    """``value`` as text (repr unless already a str), cut to ``limit`` characters with a note."""
    text = value if isinstance(value, str) else repr(value)
    if len(text) <= limit:
        return text
    return f'{text[:limit]}... ({len(text)} characters)'
