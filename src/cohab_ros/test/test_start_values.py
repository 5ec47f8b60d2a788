"""A value given at start that a node refuses is one ParameterValueError line (checked_node).

In-process, on a context of its own (``make test`` runs it in a free ROS domain): rclpy's
own refusals (a range, a type) and the node's ``_bad_param`` both name the node, the
parameter, the value and what is allowed.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from cohab_ros.lifecycle import GuardedLifecycleNode, checked_node
from cohab_ros.node_setup import own_context
from cohab_ros.params import ParameterValueError, choice_descriptor, one_of
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter


class Ranged(GuardedLifecycleNode):
    """A double in [0, 10] and a string choice."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('ranged', **kwargs)
        self.declare_parameter('gain', 1.0, ParameterDescriptor(
            type=ParameterType.PARAMETER_DOUBLE,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=10.0)]))
        self.declare_parameter('mode', 'a', choice_descriptor(('a', 'b'), 'a mode'))

    def _bad_param(self, param: Parameter) -> str:
        return one_of(param.value, ('a', 'b')) if param.name == 'mode' else ''


@pytest.fixture
def context() -> Iterator[rclpy.Context]:
    with own_context() as context:
        yield context


def build(context: rclpy.Context, **values: object) -> GuardedLifecycleNode:
    return checked_node(Ranged, context=context, parameter_overrides=[
        Parameter(k, value=v) for k, v in values.items()])


@pytest.mark.parametrize(('values', 'message'), [
    ({'gain': -1.0}, '/ranged: parameter gain: -1.0 refused: expected a number in [0, 10]'),
    ({'gain': 'abc'}, "/ranged: parameter gain: 'abc' refused: expected a number in [0, 10]"),
    ({'mode': 'c'}, "/ranged: parameter mode: 'c' refused: 'c' is not one of a, b"),
])
def test_a_refused_start_value_is_one_line(context, values, message):
    with pytest.raises(ParameterValueError) as caught:
        build(context, **values)
    assert str(caught.value) == message
    assert caught.value.parameter == next(iter(values))


def test_good_start_values_make_the_node(context):
    node = build(context, gain=10, mode='b')  # an integer is a valid double
    try:
        assert node.get_parameter('gain').value == 10.0
    finally:
        node.destroy_node()
