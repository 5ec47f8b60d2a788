"""QoS profiles of the cohab topics, for the nodes, the runner and the test probes.

Node-side, like the ``*_node.py`` adapters: it imports rclpy, so the core modules never
import it. State topics (belief, goals, profiles, plan) are reliable and transient_local
("latched") on both ends, so late joiners get the latest sample; the observation stream is
reliable and volatile; the negotiation topics are latched with a history
(``NEGOTIATION_QOS``), so that no request or answer is lost to a reader matched late.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def state_qos(depth: int = 1) -> QoSProfile:
    """Latched: reliable, transient_local; ``depth`` > 1 keeps one sample per publisher."""
    return QoSProfile(depth=max(1, depth), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def event_qos(depth: int = 10) -> QoSProfile:
    """An event stream: reliable, volatile, ``depth`` messages of history."""
    return QoSProfile(depth=max(1, depth), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


STATE_QOS = state_qos()
"""A state topic with one publisher: the latest sample only."""

EVENT_QOS = event_qos()
"""An event stream of moderate rate."""

OBSERVATION_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)
"""The observation stream (``human/observations``): reliable, volatile, keep_all.

Subscribed so by the belief node, whose reader then keeps every sample it has not taken
(up to the DDS resource limits, then the publisher resends): a keep_last reader of depth d
overwrote what a burst of more than d samples brought in before the node took them. Any
reliable publisher matches it; one that must lose nothing at any rate uses it too (a keep_last
writer of depth d drops its unacknowledged samples past d; a keep_all one blocks instead).
"""


STEP_HISTORY = 64
"""WorldSteps world_node keeps (latched) for a reader that wants every step, ``sim``'s
record: with a history of 1 a step not yet acknowledged when the next one is published is
lost. The agents read with depth 1 (the latest step)."""


NEGOTIATION_HISTORY = 16
"""Requests (answers) a negotiation publisher keeps for a reader matched after it wrote."""

NEGOTIATION_QOS = state_qos(NEGOTIATION_HISTORY)
"""``/robot/negotiation`` and ``/human/negotiation_response``: reliable, transient_local,
depth ``NEGOTIATION_HISTORY``, on both ends: a request or answer written before its reader
was discovered still reaches it (on the lockstep clock an unanswered request stops the
robot). A volatile publisher does not match these readers: a human interface publishes its
answers so too. Readers take a repeat as the same
request (answer): the human answers it the same, the planner counts an answer once."""
