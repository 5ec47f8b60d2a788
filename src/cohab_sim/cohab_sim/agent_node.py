"""Node-side: what the simulated agents (``human_sim``) share.

An agent is a ScenarioLifecycleNode that submits its action for each world step on
``/world/actions`` through an ``Outbox``: configure opens it (``open_outbox``), deactivate
drops a waiting submission, teardown closes it and destroys the publisher.
"""

from __future__ import annotations

from typing import Any

from cohab_ros.node_setup import ScenarioLifecycleNode

from cohab_msgs.msg import AgentAction

from .outbox import Outbox
from .world_node import ACTION_QOS


class AgentNode(ScenarioLifecycleNode):
    """A simulated agent submitting AgentActions to the world through an Outbox."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._act_pub = None
        self._outbox: Outbox | None = None

    def open_outbox(self) -> None:
        """Create the ``/world/actions`` publisher and its Outbox (in configure)."""
        self._act_pub = self.create_lifecycle_publisher(AgentAction, '/world/actions',
                                                        ACTION_QOS)
        self._outbox = Outbox(self, self._act_pub)

    def on_inactive(self) -> None:
        """Stop submitting: drop a waiting submission."""
        self._outbox.close()

    def teardown(self) -> None:
        """Close the Outbox and destroy its publisher; nodes extend it."""
        super().teardown()
        if self._outbox is not None:
            self._outbox.close()
            self._outbox = None
        self.destroy_entities(self._act_pub)
        self._act_pub = None
