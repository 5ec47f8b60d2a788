"""QoS profiles of the cohab topics, for the nodes, the runner and the test probes.

Node-side, like the ``*_node.py`` adapters: it imports rclpy, so the core modules never
import it. State topics (belief, goals, profiles, plan) are reliable and transient_local
("latched") on both ends, so late joiners get the latest sample; event streams
(observations, negotiation requests) are reliable and volatile (STYLE.md, QoS).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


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
