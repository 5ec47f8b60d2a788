"""What the cohab lifecycle nodes share: guarded base classes, the worker, ``run_node``.

Node-side, like the ``*_node.py`` adapters: it imports rclpy, so the core modules never
import it; every cohab node builds on it.

- ``GuardedLifecycleNode``: a LifecycleNode that answers a transition request that is
  invalid in its current state with failure (logged) instead of dying on it, and whose
  lifecycle services queue every request (``lifecycle_interface``); cleanup and shutdown
  both end in ``teardown``; parameter sets are checked one parameter at a time; a
  transition callback that raises is logged, not only turned into ERROR, and ``on_error``
  tears down what it had made.
- ``CoalescingWorker``: the input of a node handled by one worker thread with one pending
  slot per key (newest wins), taken only while the node is active (``node_setup``'s
  ``ScenarioLifecycleNode`` runs it).
- ``run_node``: the ``main()`` of every node; SIGINT and SIGTERM
  end it cleanly, exit status 0, whatever it is doing (``cohab_ros.shutdown``). A parameter
  value given at start that the node refuses (``checked_node``: out of its declared range,
  of the wrong type, or refused by its ``_bad_param``) is one line on stderr, exit status 2.

Their parameter helpers are in ``params``, their QoS profiles in ``qos``.
"""

from __future__ import annotations

import sys
import threading
import traceback
from collections.abc import Callable, Hashable, Mapping
from pathlib import Path
from typing import Any

import rclpy
from cohab_core.errors import clipped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.lifecycle.publisher import LifecyclePublisher
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.service import Service
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from .lifecycle_interface import LifecycleInterface
from .params import ParameterValueError, allowed, refused
from .rclpy_internals import parameter_overrides, state_machine
from .shutdown import SignalWatch

# -- the node classes ---------------------------------------------------------------------
_SHUTDOWNS = (Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
              Transition.TRANSITION_INACTIVE_SHUTDOWN, Transition.TRANSITION_ACTIVE_SHUTDOWN)
_TRIGGERS = {
    Transition.TRANSITION_CONFIGURE: 'trigger_configure',
    Transition.TRANSITION_CLEANUP: 'trigger_cleanup',
    Transition.TRANSITION_ACTIVATE: 'trigger_activate',
    Transition.TRANSITION_DEACTIVATE: 'trigger_deactivate',
    **{shutdown: 'trigger_shutdown' for shutdown in _SHUTDOWNS},
}
"""The transitions a request may ask for in a primary state -> the public method taking it."""
TRANSITION_CALLBACKS = ('on_configure', 'on_cleanup', 'on_shutdown', 'on_activate',
                        'on_deactivate', 'on_error')
"""rclpy's transition callbacks, each registered for its transition state."""


class GuardedLifecycleNode(LifecycleNode):
    """A LifecycleNode that refuses an invalid transition instead of dying on it.

    In rclpy 7.1.5 (Jazzy; checked against the installed ros-rclpy 7.1.6 wheel), a
    transition that is not valid in the current state (e.g. a second configure, re-sent by
    ``LifecycleClient.change`` after the answer to the first was lost) makes the state
    machine's ``trigger_transition_by_id`` raise ``RCLError``; from the ``change_state``
    service callback the error reaches the executor and the node's process dies
    (ros2/rclpy#1209; later rclpy checks first, ros2/rclpy#1319). The guard needs no
    private rclpy name: the public ``trigger_*`` methods check the transition against the
    state machine's available transitions before calling rclpy's, and the node's
    ``change_state`` service (its own, ``LifecycleInterface``) is served by
    ``_on_change_state``, which resolves the request to a
    transition, checks it the same way and calls the matching ``trigger_*``. An invalid
    request is logged and answered ``success=False`` (``FAILURE``), the state stays.

    Cleanup and shutdown both end in ``teardown``, which destroys what configure made
    (``destroy_entities`` helps); shutdown and ``finish`` (the process ends) first call
    ``interrupt``, which ends long work at hand. ``_check_params`` is an on-set-parameters
    callback refusing a set with the reason ``_bad_param`` gives for its first bad
    parameter; a node registers it after declaring its parameters (callbacks also run on
    declare).

    rclpy turns an exception in a transition callback into ERROR without a word (its
    ``__execute_callback``: "TODO log sth here"). rclpy's constructor registers the
    callbacks it finds as ``self.on_configure`` and so on; before it runs, each is set on
    the instance as its ``_logged`` version, which logs the exception's type, text and where
    it was raised, then returns ERROR. The state machine is read through
    ``rclpy_internals`` (rclpy has no public getter of the state).
    """

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        for name in TRANSITION_CALLBACKS:  # found by rclpy's constructor, which registers them
            setattr(self, name, self._logged(getattr(self, name)))
        super().__init__(node_name, enable_communication_interface=False, **kwargs)
        self.lifecycle_interface = LifecycleInterface(self, self._on_change_state)

    def _logged(self, callback: Callable[[LifecycleState], TransitionCallbackReturn],
                ) -> Callable[[LifecycleState], TransitionCallbackReturn]:
        """``callback``, an exception it raises logged (type, text, file:line) as ERROR."""
        name = callback.__name__

        def run(state: LifecycleState) -> TransitionCallbackReturn:
            try:
                return callback(state)
            except Exception as err:  # noqa: BLE001 - rclpy would swallow it silently
                frame = traceback.extract_tb(err.__traceback__)[-1]
                self.get_logger().error(
                    f'{name}: {type(err).__name__}: {clipped(str(err))} (at {frame.filename}:'
                    f'{frame.lineno}); transition result ERROR')
                return TransitionCallbackReturn.ERROR

        return run

    def declare_parameter(self, name: str, value: Any = None, descriptor: Any = None,
                          ignore_override: bool = False) -> Parameter:
        """rclpy's, but an integer override of a double parameter is that number as a double.

        ``-p beta:=10`` reaches the node as an INTEGER override; rclpy refuses it for a
        parameter declared with a float default (InvalidParameterTypeException, which would end
        the node). An integer is a valid double, so it is coerced (rclpy keeps overrides in
        ``rclpy_internals.parameter_overrides``).

        An override rclpy refuses (out of the descriptor's range, of another type) is a
        ParameterValueError naming the node, the parameter, the value and what it takes.
        """
        overrides = parameter_overrides(self)
        given = overrides.get(name)
        if (isinstance(value, float) and given is not None
                and given.type_ is Parameter.Type.INTEGER):
            overrides[name] = given = Parameter(name, Parameter.Type.DOUBLE, float(given.value))
        try:
            return super().declare_parameter(name, value, descriptor, ignore_override)
        except (InvalidParameterValueException, InvalidParameterTypeException):
            kind = value if isinstance(value, Parameter.Type) else \
                Parameter.Type.from_parameter_value(value)
            raise refused(self.get_fully_qualified_name(), name,
                          given.value if given is not None else value,
                          'expected ' + allowed(descriptor or ParameterDescriptor(),
                                                kind.value)) from None

    def start_problem(self) -> ParameterValueError | None:
        """The first declared value ``_bad_param`` refuses, as an error; None if none does.

        What the node would refuse to be set to later, it refuses at start (``checked_node``).
        """
        for name, param in self.get_parameters_by_prefix('').items():
            reason = self._bad_param(param)
            if reason:
                return refused(self.get_fully_qualified_name(), name, param.value, reason)
        return None

    # -- transitions, checked before rclpy sees them ----------------------------------
    def trigger_configure(self) -> TransitionCallbackReturn:
        """Configure, or FAILURE (logged) when configure is not valid now."""
        if self._refused(Transition.TRANSITION_CONFIGURE):
            return TransitionCallbackReturn.FAILURE
        return super().trigger_configure()

    def trigger_cleanup(self) -> TransitionCallbackReturn:
        """Clean up, or FAILURE (logged) when cleanup is not valid now."""
        if self._refused(Transition.TRANSITION_CLEANUP):
            return TransitionCallbackReturn.FAILURE
        return super().trigger_cleanup()

    def trigger_activate(self) -> TransitionCallbackReturn:
        """Activate, or FAILURE (logged) when activate is not valid now."""
        if self._refused(Transition.TRANSITION_ACTIVATE):
            return TransitionCallbackReturn.FAILURE
        return super().trigger_activate()

    def trigger_deactivate(self) -> TransitionCallbackReturn:
        """Deactivate, or FAILURE (logged) when deactivate is not valid now."""
        if self._refused(Transition.TRANSITION_DEACTIVATE):
            return TransitionCallbackReturn.FAILURE
        return super().trigger_deactivate()

    def trigger_shutdown(self) -> TransitionCallbackReturn:
        """Shut down from the current primary state, or FAILURE (logged) when finalized."""
        if self._refused(*_SHUTDOWNS):
            return TransitionCallbackReturn.FAILURE
        return super().trigger_shutdown()

    def finish(self) -> None:
        """Before the process ends: deactivate if active (publishers off), ``interrupt``."""
        if (self.context.ok()
                and state_machine(self).current_state[0] == State.PRIMARY_STATE_ACTIVE):
            self.trigger_deactivate()
        self.interrupt()

    def interrupt(self) -> None:
        """End long work at hand early, for good: the node is going (default: nothing)."""

    def _refused(self, *transition_ids: int) -> bool:
        """Whether none of the transitions is valid now; a refusal is logged."""
        machine = state_machine(self)
        if {t[0] for t in machine.available_transitions} & set(transition_ids):
            return False
        state_id, state = machine.current_state
        transition_id = transition_ids[0]
        label = next((t[1] for t in machine.transition_graph if t[0] == transition_id),
                     'unknown')
        self.get_logger().warning(
            f'change_state: transition {transition_id} ({label}) is not valid in state '
            f'{state} ({state_id}); refused, state kept')
        return True

    def _on_change_state(self, request: ChangeState.Request,
                         response: ChangeState.Response) -> ChangeState.Response:
        """The change_state service: a transition by id, or by label when one is given."""
        transition_id = request.transition.id
        if request.transition.label:
            # rclpy resolves a label among the transitions of the current state only
            machine = state_machine(self)
            ids = [t[0] for t in machine.available_transitions
                   if t[1] == request.transition.label]
            if not ids:
                state_id, state = machine.current_state
                self.get_logger().warning(
                    f'change_state: no transition {request.transition.label!r} in state '
                    f'{state} ({state_id}); refused, state kept')
                response.success = False
                return response
            transition_id = ids[0]
        trigger = _TRIGGERS.get(transition_id)
        if self._refused(transition_id):
            response.success = False
        elif trigger is None:
            self.get_logger().warning(
                f'change_state: transition {transition_id} is not one of the public '
                f'trigger_* transitions; refused, state kept')
            response.success = False
        else:
            result = getattr(self, trigger)()
            response.success = result == TransitionCallbackReturn.SUCCESS
        return response

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy what configure made and forget the configuration."""
        self.teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """End the work at hand (``interrupt``), destroy everything (any primary state)."""
        self.interrupt()
        self.teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """A transition callback raised: destroy what was made (``teardown``), unconfigured.

        rclpy's default only returns SUCCESS, which leaves what a half-finished configure
        created (publishers, threads) beside what the next configure creates. A teardown that
        raises in turn is logged (``_logged``) and the node ends finalized.
        """
        self.teardown()
        return TransitionCallbackReturn.SUCCESS

    def teardown(self) -> None:
        """Destroy what on_configure made; nodes extend it (the default has nothing to do).

        Also called after a configure that failed or raised part way: it must undo whatever
        part was made (entities still None are skipped by ``destroy_entities``).
        """

    def destroy_entities(self, *entities: object) -> None:
        """Destroy lifecycle publishers, subscriptions and services; None is skipped."""
        for entity in entities:
            if isinstance(entity, LifecyclePublisher):
                self.destroy_lifecycle_publisher(entity)
            elif isinstance(entity, Subscription):
                self.destroy_subscription(entity)
            elif isinstance(entity, Service):
                self.destroy_service(entity)
            elif entity is not None:
                raise TypeError(f'cannot destroy {entity!r}')

    def _check_params(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            reason = self._bad_param(p)
            if reason:
                return SetParametersResult(successful=False, reason=f'{p.name}: {reason}')
        return SetParametersResult(successful=True)

    def _bad_param(self, param: Parameter) -> str:
        """Why ``param`` may not be set now; '' if it may (the default: always)."""
        return ''


# -- the worker -----------------------------------------------------------------------------
class CoalescingWorker:
    """A worker thread with one pending slot per key: the newest item for a key wins.

    Items put while the worker is busy wait in their key's slot, a newer item replacing
    the waiting one; slots are taken oldest key first, and only while active. An exception
    of ``work`` is logged (``failure(key, item)``: what failed) and the worker goes on:
    it must survive any input.
    """

    def __init__(self, name: str, work: Callable[[Hashable, Any], None],
                 failure: Callable[[Hashable, Any], str], log_error: Callable[[str], object],
                 stop_timeout: Callable[[], float] = lambda: 30.0) -> None:
        self._name = name
        self._work = work
        self._failure = failure
        self._log_error = log_error
        self._stop_timeout = stop_timeout
        self._cond = threading.Condition()
        self._pending: dict[Hashable, Any] = {}
        self._active = False
        self._stop = False
        self._thread: threading.Thread | None = None

    @property
    def active(self) -> bool:
        """Whether items are being taken (the node is active)."""
        return self._active

    def start(self) -> None:
        """Start the thread (inactive: items wait until set_active(True))."""
        with self._cond:
            self._stop = False
        self._thread = threading.Thread(target=self._run, name=self._name, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """End the thread after the item at hand, dropping the pending ones; idempotent."""
        with self._cond:
            self._stop, self._active = True, False
            self._pending.clear()
            self._cond.notify()
        if self._thread is not None:
            self._thread.join(timeout=self._stop_timeout())
            self._thread = None

    def set_active(self, active: bool) -> None:
        """Take items (True) or let them wait (False)."""
        with self._cond:
            self._active = active
            self._cond.notify()

    def put(self, item: Any, key: Hashable = None) -> None:
        """Put an item in its key's slot, replacing one waiting there."""
        self.put_all({key: item})

    def put_all(self, items: Mapping[Hashable, Any]) -> None:
        """Put several items, each in its key's slot."""
        with self._cond:
            self._pending.update(items)
            self._cond.notify()

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._stop or (self._active and self._pending))
                if self._stop:
                    return
                key = next(iter(self._pending))
                item = self._pending.pop(key)
            try:
                self._work(key, item)
            except Exception as err:  # noqa: BLE001 - the worker must survive any input
                self._log_error(f'{self._failure(key, item)}: {type(err).__name__}: {err}')


# -- main -----------------------------------------------------------------------------------
SHUTDOWN_WAIT = 2.0
"""Seconds ``run_node`` waits for callbacks still running when the node goes."""


def usage(node_cls: Callable[[], Node], argv: list[str]) -> str | None:
    """The ``--help`` text of a node's executable if ``argv`` asks for it (before --ros-args)."""
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    if not {'-h', '--help'} & set(own):
        return None
    module = sys.modules.get(getattr(node_cls, '__module__', ''), None)
    doc = (getattr(module, '__doc__', None) or node_cls.__doc__ or '').strip()
    name = Path(argv[0]).name if argv else node_cls.__name__
    return (f'usage: {name} [--ros-args [-p NAME:=VALUE]... [-r FROM:=TO]... '
            f'[--params-file FILE] [--log-level LEVEL]]\n\n{doc.split(chr(10) * 2)[0]}\n\n'
            'A lifecycle node: configure and activate it through its lifecycle services '
            '(./cohab graph does).\n')


def checked_node(node_cls: Callable[..., Node], **kwargs: Any) -> Node:
    """``node_cls(**kwargs)``, its start values checked: ParameterValueError if one is refused.

    The declarations refuse a value out of range or of another type; a GuardedLifecycleNode
    also checks every value as a later set would (``start_problem``).
    """
    node = node_cls(**kwargs)
    problem = node.start_problem() if isinstance(node, GuardedLifecycleNode) else None
    if problem is not None:
        node.destroy_node()
        raise problem
    return node


def run_node(node_cls: Callable[[], Node], args: list[str] | None = None) -> None:
    """Init rclpy, spin one node until SIGINT, SIGTERM or shutdown, clean up.

    ``--help`` (before any ``--ros-args``) prints the node's usage and returns.

    A single-threaded executor: long work runs in the node's CoalescingWorker thread, and
    Jazzy's MultiThreadedExecutor busy-loops with the GIL held (ros2/rclpy#1547). The
    signals are taken by a ``SignalWatch`` (rclpy installs no handler): the first one is
    logged (``SIGINT: shutting down``); a lifecycle node then ``finish``-es (deactivates,
    interrupts its work) before it is destroyed and rclpy shut down; the function returns.
    """
    text = usage(node_cls, sys.argv if args is None else args)
    if text is not None:
        print(text, end='')
        return
    watch = SignalWatch()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = checked_node(node_cls)
    except ParameterValueError as err:
        watch.close()
        rclpy.try_shutdown()
        print(err, file=sys.stderr, flush=True)
        raise SystemExit(2) from None
    spinner = SingleThreadedExecutor()
    spinner.add_node(node)
    watch.attach(node, node.interrupt if isinstance(node, GuardedLifecycleNode) else None)
    try:
        while not watch.received:
            spinner.spin_once()
        node.get_logger().info(f'{watch.received}: shutting down')
    except ExternalShutdownException:
        pass
    finally:
        watch.close()
        if isinstance(node, GuardedLifecycleNode):
            node.finish()
        spinner.shutdown(timeout_sec=SHUTDOWN_WAIT)  # a pending coroutine (a plan request)
        # would hold an unbounded shutdown for ever: nobody spins the executor any more
        node.destroy_node()
        try:
            rclpy.try_shutdown()
        except RuntimeError as err:  # rclpy's RCLError: the context was shut down meanwhile
            if 'already called' not in str(err):
                raise
