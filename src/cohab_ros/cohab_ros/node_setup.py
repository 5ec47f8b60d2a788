"""What the scenario-driven cohab lifecycle nodes set up alike, on top of ``lifecycle``.

Node-side, like the ``*_node.py`` adapters: it imports rclpy, so the core modules never
import it.

- ``ScenarioLifecycleNode``: the base of every cohab node. It declares the ``scenario``
  parameter (and an ``agent`` one), loads on configure (a CohabError is a logged FAILURE),
  keeps an ``_active`` flag across activate/deactivate/teardown, runs the node's
  ``CoalescingWorker`` when it has one, and decodes messages with ``decode`` (a malformed
  one is logged and dropped).
- ``scenario_logged``: load a scenario, logging its PDDL quirk warnings once.
- ``own_context``: an rclpy context of its own, initialised and shut down around a block.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

import rclpy
from cohab_core.errors import SHOWN_LENGTH, CohabError, clipped
from cohab_core.scenario import Scenario, load_scenario
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.lifecycle import LifecycleState, TransitionCallbackReturn

from .lifecycle import CoalescingWorker, GuardedLifecycleNode
from .params import UNCONFIGURED, scenario_descriptor

T = TypeVar('T')


def scenario_logged(node: Any, name: str) -> Scenario:
    """The scenario ``name``, each PDDL quirk it was read with logged as a warning."""
    scenario = load_scenario(name)
    for warning in scenario.warnings:
        node.get_logger().warning(clipped(str(warning)))
    return scenario


class ScenarioLifecycleNode(GuardedLifecycleNode):
    """A GuardedLifecycleNode configured from a scenario.

    The constructor declares ``scenario`` (default 'usar') and, when ``agent`` describes it,
    the string parameter ``agent`` (default ''), both settable ``when``; the node registers
    ``_check_params`` after declaring its own. ``on_configure`` calls ``configure(name)``
    with the scenario parameter: it loads, creates the entities and returns what was
    configured, for the log line ``configured: ...``; a CohabError it raises is logged as
    ``configure: scenario 'name': ...``, what configure had made is torn down
    (``teardown``) and the transition fails. Activate sets ``_active`` and calls
    ``on_active``; deactivate clears it and calls ``on_inactive``; teardown clears it (nodes
    extend teardown).

    A node given ``work`` handles its input in ``self.worker``, a CoalescingWorker:
    ``work(key, item)`` handles one item, ``failure(key, item)`` says what failed when it
    raised. ``configure`` starts it when all else is set up; it takes items while the node
    is active (after activate has enabled the lifecycle publishers, until deactivate, which
    stops it before disabling them); teardown and destroy_node stop the thread.
    """

    def __init__(self, node_name: str, *, when: str = UNCONFIGURED, agent: str | None = None,
                 work: Callable[[Hashable, Any], None] | None = None,
                 failure: Callable[[Hashable, Any], str] = lambda key, item: 'work failed',
                 stop_timeout: Callable[[], float] = lambda: 30.0, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._active = False
        self.worker = None if work is None else CoalescingWorker(
            node_name, work, failure, self.get_logger().error, stop_timeout)
        self.declare_parameter('scenario', 'usar', scenario_descriptor(when))
        if agent is not None:
            self.declare_parameter('agent', '', ParameterDescriptor(
                type=ParameterType.PARAMETER_STRING, description=f'{agent}; {when}'))

    # -- configure --------------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load the scenario and create the entities (``configure``); FAILURE on bad input."""
        name = self.get_parameter('scenario').value
        try:
            what = self.configure(name)
        except CohabError as err:
            self.get_logger().error(f'configure: scenario {name!r}: {err}')
            self.teardown()  # what configure made before it failed
            return TransitionCallbackReturn.FAILURE
        self.get_logger().info(f'configured: {what}')
        return TransitionCallbackReturn.SUCCESS

    def configure(self, scenario: str) -> str:
        """Load ``scenario`` (the parameter's value), create the entities; say what was made.

        Raise CohabError on input the node cannot accept (nodes override it).
        """
        raise NotImplementedError

    def agent_param(self) -> str:
        """The ``agent`` parameter, stripped and lower-cased ('' = the scenario's default)."""
        return self.get_parameter('agent').value.strip().lower()

    # -- the active flag --------------------------------------------------------------------
    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Enable the lifecycle publishers, then start (``on_active``)."""
        result = super().on_activate(state)
        self._active = True
        if self.worker is not None:
            self.worker.set_active(True)  # items received while inactive are handled now
        self.on_active()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop (``on_inactive``), then disable the lifecycle publishers."""
        self._active = False
        if self.worker is not None:
            self.worker.set_active(False)  # new items keep being stored
        self.on_inactive()
        return super().on_deactivate(state)

    def on_active(self) -> None:
        """What the node does once active (the default: nothing)."""

    def on_inactive(self) -> None:
        """What the node stops when deactivated (the default: nothing)."""

    def teardown(self) -> None:
        """No longer active, the worker stopped (items pending are dropped); nodes extend it."""
        self._active = False
        if self.worker is not None:
            self.worker.stop()

    def destroy_node(self) -> None:
        """Stop the worker thread before the node goes."""
        if self.worker is not None:
            self.worker.stop()
        super().destroy_node()

    # -- input ------------------------------------------------------------------------------
    def decode(self, convert: Callable[[Any], T], msg: Any, what: str) -> T | None:
        """``convert(msg)``; None, logged as ``{what} rejected: ...``, if it raises CohabError."""
        try:
            return convert(msg)
        except CohabError as err:
            self.get_logger().error(f'{what} rejected: {clipped(str(err))}')
            return None


LOG_VALUE_LIMIT = SHOWN_LENGTH
"""Characters of one value a log line shows (a 100 KB field is not echoed into the log)."""


class Throttle:
    """Per-key log throttling: ``due(key)`` is True at most once per ``period`` seconds a key.

    rclpy's ``throttle_duration_sec`` throttles a call site; this one throttles each value
    (each unknown agent is reported), remembering at most ``keys`` of them.
    """

    def __init__(self, period: float, keys: int = 1000) -> None:
        self.period = period
        self.keys = keys
        self._last: dict[str, float] = {}

    def due(self, key: str) -> bool:
        """Whether ``key`` may be logged now (and if so, note that it was)."""
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            return False
        if len(self._last) >= self.keys:
            self._last.clear()
        self._last[key] = now
        return True


@contextmanager
def own_context() -> Iterator[rclpy.Context]:
    """An initialised rclpy context of its own, shut down when the block ends."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)
