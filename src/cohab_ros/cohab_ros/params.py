"""Parameter helpers of the cohab nodes: the ``scenario`` parameter, string choices, errors.

Node-side, like the ``*_node.py`` adapters (descriptors are rcl_interfaces messages): the
core modules never import it. A ``*_problem``/``one_of`` helper returns why a value is
refused, '' if it is not, for a node's ``_bad_param`` (see ``lifecycle``). A value given at
start that a node cannot declare is a ``ParameterValueError`` whose one line names the
parameter, the value and what is allowed (``refused``).
"""

from __future__ import annotations

from collections.abc import Iterable

from cohab_core.errors import BeliefModelError, CohabError, clipped
from cohab_core.scenario import resolve
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.exceptions import InvalidTopicNameException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.validate_topic_name import validate_topic_name

CLOCKS = ('wall', 'lockstep')
"""The step clocks of the closed loop (docs/closed_loop.md): wall time, or lockstep."""

STEP_ACTION = '/robot/execute_step'
"""The ExecutePlanStep action server of the robot's plan steps: the simulated world serves it,
and the plan executive sends every schema not mapped elsewhere to it."""

RECONFIGURE = 'set while inactive or unconfigured (takes effect on the next configure)'
"""When a parameter refused while the node is active may be set."""

UNCONFIGURED = 'set while unconfigured (takes effect on the next configure)'
"""When a parameter refused while the node is configured may be set."""


def scenario_descriptor(when: str = UNCONFIGURED) -> ParameterDescriptor:
    """The ``scenario`` parameter's descriptor; ``when`` says when it may be set."""
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING,
        description='scenario: path to scenario.yaml or its folder, or a bundled name; '
                    + when)


def scenario_problem(value: str, configured: bool = False) -> str:
    """Why ``value`` cannot be the scenario now ('' if it can): configured, or unreadable."""
    if configured:
        return 'cannot change while configured; clean up first'
    try:
        resolve(value)
    except BeliefModelError as err:
        return str(err)
    return ''


def action_name_problem(value: str) -> str:
    """Why ``value`` cannot name an action server ('' if it can), in one line."""
    try:
        validate_topic_name(value)
    except InvalidTopicNameException as err:
        return f'{value!r}: ' + str(err).splitlines()[0].strip()
    return ''


def integer_descriptor(text: str, low: int, high: int) -> ParameterDescriptor:
    """An integer parameter in [low, high]."""
    return ParameterDescriptor(type=ParameterType.PARAMETER_INTEGER, description=text,
                               integer_range=[IntegerRange(from_value=low, to_value=high,
                                                           step=1)])


def double_descriptor(text: str, low: float, high: float) -> ParameterDescriptor:
    """A floating-point parameter in [low, high]."""
    return ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE, description=text,
                               floating_point_range=[FloatingPointRange(from_value=low,
                                                                        to_value=high)])


def choice_descriptor(choices: Iterable[str], text: str) -> ParameterDescriptor:
    """A string parameter that is one of ``choices``."""
    return ParameterDescriptor(type=ParameterType.PARAMETER_STRING, description=text,
                               additional_constraints='one of: ' + ', '.join(choices))


def one_of(value: object, choices: Iterable[str]) -> str:
    """'' if value is one of choices, else the reason it is refused."""
    choices = tuple(choices)
    return '' if value in choices else f'{value!r} is not one of {", ".join(choices)}'


def string_array(node: Node, name: str) -> list[str]:
    """A string-array parameter's value; [] while it is unset.

    An empty list cannot be a typed default (rclpy makes ``[]`` a byte array, and
    ``-p name:=[]`` leaves the parameter unset), so such parameters are declared by type
    (``Parameter.Type.STRING_ARRAY``) and may be uninitialized.
    """
    try:
        return list(node.get_parameter(name).value or [])
    except ParameterUninitializedException:
        return []


class ParameterValueError(CohabError):
    """A parameter value given to a node at start that the node refuses (one line)."""

    def __init__(self, message: str, parameter: str = '') -> None:
        super().__init__(message)
        self.parameter = parameter
        """The parameter's name."""


_TYPES = {ParameterType.PARAMETER_BOOL: 'a bool', ParameterType.PARAMETER_INTEGER: 'an integer',
          ParameterType.PARAMETER_DOUBLE: 'a number', ParameterType.PARAMETER_STRING: 'a string',
          ParameterType.PARAMETER_BYTE_ARRAY: 'a list of bytes',
          ParameterType.PARAMETER_BOOL_ARRAY: 'a list of bools',
          ParameterType.PARAMETER_INTEGER_ARRAY: 'a list of integers',
          ParameterType.PARAMETER_DOUBLE_ARRAY: 'a list of numbers',
          ParameterType.PARAMETER_STRING_ARRAY: 'a list of strings'}


def allowed(descriptor: ParameterDescriptor, type_: int | None = None) -> str:
    """What a parameter takes, from its descriptor (``type_`` if it names no type).

    E.g. ``a number in [0, 1000]``, ``an integer in 0..200``, ``a string (one of: exact,
    fast)``.
    """
    kind = descriptor.type or type_ or ParameterType.PARAMETER_NOT_SET
    text = _TYPES.get(kind, 'a value')
    for r in descriptor.floating_point_range:
        text += f' in [{r.from_value:g}, {r.to_value:g}]'
    for r in descriptor.integer_range:
        text += f' in {r.from_value}..{r.to_value}'
    if descriptor.additional_constraints:
        text += f' ({descriptor.additional_constraints})'
    return text


def refused(node: str, name: str, value: object, why: str) -> ParameterValueError:
    """The error naming node, parameter, value and ``why`` (what is allowed, or the reason)."""
    return ParameterValueError(f'{node}: parameter {name}: {clipped(repr(value))} refused: '
                               f'{why}', name)
