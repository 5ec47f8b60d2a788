"""The shared step clock as the recognition node sees it: idle humans and lockstep rounds.

``robot/state`` (RobotState) carries the clock. A human whose belief is more than one step
behind it has been seen doing nothing (an observation may arrive up to one step late, so the
first step of silence is not counted): he is recognised again at every clock step with
``idle`` = the steps of silence beyond that one (``Recognizer.posterior``: waiting speaks
against the goals he has not achieved), and his profiles start at the clock. Without a
RobotState (open loop) nobody idles.

The lockstep clock (simulation, docs/closed_loop.md): recognition runs once per clock step t,
for every human at once, when the RobotState of step t has arrived, and the WorldStep of
step t, and the belief of every human the world saw act at step t has heard of that step
(``BeliefSnapshot.heard_step``). Nothing arrives late on that clock, so every step of
silence counts: ``idle`` = t minus the step of his last observation.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from cohab_core.human import BeliefSnapshot
from cohab_core.world_step import StepRecord

KEPT_STEPS = 64
"""World steps whose observed humans the lockstep clock remembers."""


class RecognitionClock:
    """The clock step, the humans seen acting at each world step, the last round run."""

    def __init__(self, humans: Iterable[str] = (), lockstep: bool = False) -> None:
        self.humans = tuple(humans)
        self.lockstep = lockstep
        self.step = 0
        self._observed: dict[int, frozenset[str]] = {}  # lockstep: world step -> humans seen
        self._recognised: int | None = None  # lockstep: the clock step last recognised

    def tick(self, step: int) -> bool:
        """The robot's state is at ``step``: whether that moves the clock."""
        if step == self.step and (step or not self.lockstep):
            return False
        self.step = step
        return True

    def idle(self, snapshot: BeliefSnapshot) -> int:
        """Wall clock: steps of silence of a human beyond the first (module docstring)."""
        return max(0, self.step - snapshot.step - 1)

    def idle_humans(self, latest: Mapping[str, BeliefSnapshot]) -> dict[str, BeliefSnapshot]:
        """Wall clock: the beliefs to recognise again at a new clock step (silent humans')."""
        return {agent: b for agent, b in latest.items() if self.idle(b) > 0}

    def round_jobs(self, step: int, latest: Mapping[str, BeliefSnapshot]
                   ) -> list[tuple[BeliefSnapshot, int]]:
        """Lockstep: every human's belief and ``idle`` (every step of silence) at ``step``."""
        return [(latest[h], step - latest[h].step) for h in self.humans]

    def world_step(self, record: StepRecord) -> None:
        """A world step: the humans whose action of that step succeeded (and was no NOOP)."""
        self._observed[record.step] = frozenset(
            o.agent for o in record.outcomes
            if o.succeeded and not o.noop and o.agent in self.humans)
        while len(self._observed) > KEPT_STEPS:
            self._observed.pop(min(self._observed))

    def round(self, latest: Mapping[str, BeliefSnapshot]) -> int | None:
        """Lockstep: the clock step to recognise every human at now (once), or None."""
        t = self.step
        seen = self._observed.get(t)
        if self._recognised == t or seen is None:
            return None
        if any(h not in latest for h in self.humans):
            return None
        if any(latest[agent].heard_step < t for agent in seen):
            return None
        self._recognised = t
        return t
