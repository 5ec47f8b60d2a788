"""The agents' actions submitted for the coming world steps: what world_node applies (no rclpy).

An agent submits one action per step (``/world/actions`` or an ExecutePlanStep goal); a later
submission for the same step replaces an earlier one. A submission for a step already
applied, or more than ``FUTURE_STEPS`` ahead of the pending one, is refused; a goal must be
for the pending step itself (the world owns the clock: its results tell the executive).
"""

from __future__ import annotations

from collections.abc import Iterable

from .world import Action

FUTURE_STEPS = 100
"""Submissions for steps this far ahead of the pending one are refused."""


class Submissions:
    """Per step, each agent's latest submitted action."""

    def __init__(self, agents: Iterable[str]) -> None:
        self.agents = tuple(agents)
        self._by_step: dict[int, dict[str, Action]] = {}

    def add(self, agent: str, step: int, action: Action, current: int, *,
            pending_only: bool = False) -> str:
        """Take ``agent``'s action for ``step`` (the world is at ``current``); '' or why not."""
        pending = current + 1
        if agent not in self.agents:
            return f'agent {agent!r} is not one of {", ".join(self.agents)}'
        if pending_only and step != pending:
            return f'step {step}, but the world is at step {current} (pending step {pending})'
        if step < pending:
            return f'step {step} was already applied (pending step: {pending})'
        if step > pending + FUTURE_STEPS:
            return f'step {step} is too far ahead (pending step: {pending})'
        self._by_step.setdefault(step, {})[agent] = action
        return ''

    def withdraw(self, agent: str, step: int) -> None:
        """Drop ``agent``'s submission for ``step`` (a canceled goal)."""
        self._by_step.get(step, {}).pop(agent, None)

    def silent(self, step: int) -> list[str]:
        """The agents that have submitted nothing for ``step``, sorted."""
        return sorted(set(self.agents) - set(self._by_step.get(step, {})))

    def take(self, step: int) -> dict[str, Action]:
        """The actions of ``step``, removed (the world applies them)."""
        return self._by_step.pop(step, {})
