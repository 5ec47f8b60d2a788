"""Node-side: an agent's submissions to ``/world/actions`` that wait for the world to listen.

An agent answers the world's WorldStep at once. A node that has just come up (or whose
world has) can receive the latched WorldStep before its own ``/world/actions`` publisher has
matched the world's subscription, and a volatile message published then reaches nobody: the
agent would lose a step. So a submission made while the publisher has no subscription is
kept (a newer one replaces it) and published as soon as one matches, polled every
``POLL`` seconds. Any subscription counts, so a recorder of ``/world/actions`` started
before the world defeats the wait.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

POLL = 0.02
"""Seconds between two checks for a matched subscription."""


class Outbox:
    """Publish now if someone listens, else as soon as someone does (newest message wins)."""

    def __init__(self, node: Node, publisher: Any) -> None:
        self._node = node
        self._pub = publisher
        self._waiting: Any = None
        self._timer = None

    def send(self, msg: Any) -> bool:
        """Publish ``msg``, or keep it until a subscription matches; True if published now."""
        if self._pub.get_subscription_count() > 0:
            self._cancel()
            self._pub.publish(msg)
            return True
        self._waiting = msg
        if self._timer is None:
            self._timer = self._node.create_timer(POLL, self._retry)
        return False

    def _retry(self) -> None:
        if self._waiting is not None and self._pub.get_subscription_count() > 0:
            msg, self._waiting = self._waiting, None
            self._pub.publish(msg)
            self._cancel()

    def _cancel(self) -> None:
        self._waiting = None
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
            self._timer = None

    def close(self) -> None:
        """Drop a waiting message and the poll timer."""
        self._cancel()
