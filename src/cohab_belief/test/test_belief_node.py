"""belief_node as a process: no observation lost, steps applied in order, far-ahead refused.

The node runs in a ROS domain of its own (``domain_coordinator``, the scheme of
``cohab_bringup.harness.free_domain``, which this package cannot import: cohab_bringup is
above it), localhost-only; a probe node of the test process configures and activates it,
publishes on ``/human/observations`` and reads the latched ``/belief/state`` and the node's
log. Each test starts from a reset belief.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import rclpy
from ament_index_python.packages import get_package_prefix
from cohab_core.scenario import resolve
from cohab_ros.qos import STATE_QOS, event_qos
from domain_coordinator import domain_id
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from cohab_msgs.msg import BeliefState, HumanAction
from cohab_msgs.srv import ResetBelief

pytestmark = pytest.mark.ros

USAR = str(resolve('usar').parent)
CYCLE = (('move', ['commander', 'room8', 'room5']),
         ('move_reverse', ['commander', 'room5', 'room8']))
"""Back and forth between room8 and room5: the action of step k is CYCLE[(k - 1) % 2]."""
TIMEOUT = 120.0
"""Seconds to wait for what the node must do (a loaded 2-core machine is slow)."""


@dataclass
class BeliefProcess:
    """The running node, its output, and the probe's publisher and received beliefs."""

    proc: subprocess.Popen
    executor: SingleThreadedExecutor
    node: Any
    lines: list[str] = field(default_factory=list)
    beliefs: list[BeliefState] = field(default_factory=list)

    @property
    def output(self) -> str:
        return '\n'.join(self.lines)

    def spin_until(self, done: Callable[[], object], what: str) -> Any:
        deadline = time.monotonic() + TIMEOUT
        while not (value := done()):
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise AssertionError(f'{what}: not reached; node output:\n'
                                     + '\n'.join(self.lines[-30:]))
            self.executor.spin_once(timeout_sec=0.05)
        return value

    def call(self, srv_type: type, name: str, request: Any) -> Any:
        client = self.node.create_client(srv_type, name)
        try:
            self.spin_until(client.service_is_ready, f'service {name}')
            future = client.call_async(request)
            self.spin_until(future.done, f'answer of {name}')
            return future.result()
        finally:
            self.node.destroy_client(client)

    def reset(self) -> None:
        self.beliefs.clear()
        assert self.call(ResetBelief, '/belief_node/reset', ResetBelief.Request()).success
        self.spin_until(lambda: self.beliefs and self.beliefs[-1].step == 0, 'reset belief')

    def log_line(self, fragment: str) -> str:
        return self.spin_until(lambda: next((ln for ln in self.lines if fragment in ln), None),
                               f'log line {fragment!r}')


def action(step: int, publish_step: int | None = None) -> HumanAction:
    name, args = CYCLE[(step - 1) % 2]
    return HumanAction(agent='commander', action=name, arguments=args,
                       step=step if publish_step is None else publish_step)


@pytest.fixture(scope='module')
def belief() -> Iterator[BeliefProcess]:
    exe = Path(get_package_prefix('cohab_belief')) / 'lib' / 'cohab_belief' / 'belief_node'
    with domain_id() as domain:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED='1',
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', RCUTILS_COLORIZED_OUTPUT='0')
        proc = subprocess.Popen([str(exe), '--ros-args', '-p', f'scenario:={USAR}'], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
        context = Context()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node('belief_test_probe', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        running = BeliefProcess(proc, executor, node)
        threading.Thread(target=lambda: running.lines.extend(ln.rstrip() for ln in proc.stdout),
                         daemon=True).start()
        node.create_subscription(BeliefState, '/belief/state', running.beliefs.append, STATE_QOS)
        try:
            for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
                answer = running.call(ChangeState, '/belief_node/change_state',
                                      ChangeState.Request(transition=Transition(id=transition)))
                assert answer.success, running.output
            yield running
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(15.0)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(5.0)


@pytest.fixture
def publish(belief: BeliefProcess) -> Callable[[HumanAction], None]:
    """A publisher of the issue's test stream (keep_last 2000), matched with the node."""
    belief.reset()
    pub = belief.node.create_publisher(HumanAction, '/human/observations', event_qos(2000))
    belief.spin_until(lambda: pub.get_subscription_count() > 0, 'subscription matched')
    yield pub.publish
    belief.node.destroy_publisher(pub)


SUMMARY = re.compile(r'(\d+) received, (\d+) accepted in the belief \(step (\d+)\), '
                     r'(\d+) pending, .* not applied: (\d+) ')
"""The node's summary line: received, accepted, step, pending, ..., not applied."""


def counts(lines: list[str]) -> tuple[int, ...]:
    """The numbers of the last summary line (zeros before the first)."""
    found = [m for ln in lines if (m := SUMMARY.search(ln))]
    return tuple(int(x) for x in found[-1].groups()) if found else (0, 0, 0, 0, 0)


def test_a_burst_of_1000_observations_is_all_accepted(belief, publish) -> None:
    received, _, _, _, rejected = counts(belief.lines)
    for step in range(1, 1001):  # as fast as rclpy publishes: well under a second
        publish(action(step))
    final = belief.spin_until(lambda: belief.beliefs and belief.beliefs[-1].step == 1000 and
                              belief.beliefs[-1], 'belief at step 1000')
    assert [o.step for o in final.observations] == list(range(1, 1001))
    after = belief.spin_until(lambda: counts(belief.lines)[0] == received + 1000 and
                              counts(belief.lines), 'summary line counting the burst')
    assert after == (received + 1000, 1000, 1000, 0, rejected)


def test_out_of_order_observations_are_applied_in_step_order(belief, publish) -> None:
    for step in (2, 1, 4, 3):  # 2 cannot apply before 1, nor 4 before 3
        publish(action(step))
    final = belief.spin_until(lambda: belief.beliefs and belief.beliefs[-1].step == 4 and
                              belief.beliefs[-1], 'belief at step 4')
    assert [(o.step, o.action) for o in final.observations] == [
        (1, 'move'), (2, 'move_reverse'), (3, 'move'), (4, 'move_reverse')]
    assert {(f.predicate, *f.arguments) for f in final.state} >= {('at', 'commander', 'room8')}
    belief.log_line('step 4 (move_reverse commander room5 room8) applied: step 3')


def test_a_step_far_ahead_is_rejected_naming_the_field(belief, publish) -> None:
    publish(action(1, publish_step=4_294_967_295))
    publish(action(1))
    line = belief.log_line('step 4294967295')
    assert ('/human/observations: step 4294967295 of HumanAction (move commander room8 room5) '
            "rejected: more than 1000000 steps after the belief's step 0") in line
    final = belief.spin_until(lambda: belief.beliefs and belief.beliefs[-1].step == 1 and
                              belief.beliefs[-1], 'belief at step 1')
    assert [o.step for o in final.observations] == [1]
