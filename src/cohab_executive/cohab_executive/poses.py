"""Where a move ends, as a 2-D pose on the scenario's map (no rclpy): the example server's core.

``move robot A B`` ends at B's position in the scenario's ``layout`` (metres, the map frame),
facing the way it came from A (yaw = the direction A -> B; 0 when A has no position or is B).
The destination is the action's last argument, the origin the one before it, as in the
bundled domains' ``move ?a ?from ?to``.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

from cohab_core.errors import ExecutiveError
from cohab_core.execution import StepGoal


@dataclass(frozen=True)
class Pose2D:
    """A position (x, y) in metres and a heading ``yaw`` in radians, in the map frame."""

    x: float
    y: float
    yaw: float = 0.0

    def quaternion(self) -> tuple[float, float, float, float]:
        """The heading as a quaternion (x, y, z, w), a rotation about the z axis."""
        return 0.0, 0.0, math.sin(self.yaw / 2), math.cos(self.yaw / 2)


MOVES = ('move', 'move_reverse')
"""The move schemas of the bundled domains."""


def move_pose(layout: Mapping[str, tuple[float, float]], goal: StepGoal,
              moves: Collection[str] = MOVES) -> Pose2D:
    """The pose that ends ``goal``'s move; ExecutiveError when it cannot be placed."""
    if goal.action not in moves or len(goal.args) < 2:
        raise ExecutiveError(f'{goal.label} is not a move ({", ".join(moves)} with an origin '
                             'and a destination)')
    origin, destination = goal.args[-2:]
    if destination not in layout:
        raise ExecutiveError(f'{goal.label}: {destination!r} has no position in the '
                             "scenario's layout")
    x, y = layout[destination]
    yaw = 0.0
    if origin in layout and origin != destination:
        ox, oy = layout[origin]
        if (ox, oy) != (x, y):
            yaw = math.atan2(y - oy, x - ox)
    return Pose2D(float(x), float(y), yaw)
