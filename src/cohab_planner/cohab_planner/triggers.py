"""When the planner node re-plans: the latest profiles and the clock steps they wait for.

On the ``wall`` clock every profile update is solved, and so is every robot state that
leaves the plan in effect (``execution.replan_reason``); on the ``lockstep`` clock, once per
clock step, when the robot's state and the profiles of that step are both in. On both, once
every negotiation request asked has been answered. Each ``on_*`` method returns the profiles
to solve now, or None. The node's executor thread calls them while its worker and request
threads read ``latest``: one lock guards the state.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from cohab_core.profile import ProfileSet


class Triggers:
    """The latest valid profiles and the steps of the lockstep clock (module docstring)."""

    def __init__(self, lockstep: Callable[[], bool] = lambda: False) -> None:
        self._lockstep = lockstep
        self._lock = threading.Lock()
        self.clear()

    def clear(self) -> None:
        """Forget the profiles and the steps (the node was cleaned up)."""
        with self._lock:
            self._profiles: ProfileSet | None = None
            self._robot_step: int | None = None  # the step of the latest robot state
            self._solved_step: int | None = None  # lockstep: the clock step last planned at

    @property
    def lockstep(self) -> bool:
        """Whether the lockstep clock is in use (the node's ``clock`` parameter)."""
        return self._lockstep()

    @property
    def latest(self) -> ProfileSet | None:
        """The latest valid profiles (None before the first)."""
        with self._lock:
            return self._profiles

    def on_profiles(self, profiles: ProfileSet) -> ProfileSet | None:
        """New valid profiles: solved at once on the wall clock (the newest wins)."""
        with self._lock:
            self._profiles = profiles
        return self._ready() if self.lockstep else profiles

    def on_robot_state(self, step: int, reason: str) -> ProfileSet | None:
        """The robot's state at ``step``; ``reason``: why the plan in effect no longer holds."""
        with self._lock:
            self._robot_step = step
            profiles = self._profiles
        if self.lockstep:
            return self._ready()
        return profiles if reason else None

    def on_answers(self, awaiting: int) -> ProfileSet | None:
        """An answer came: the latest profiles once no request awaits an answer."""
        return self.latest if awaiting == 0 else None

    def _ready(self) -> ProfileSet | None:
        """Lockstep: the profiles once they and the robot's state are at the same new step."""
        with self._lock:
            profiles, step = self._profiles, self._robot_step
            if (profiles is None or step is None or profiles.origin_step != step
                    or self._solved_step == step):
                return None
            self._solved_step = step
            return profiles
