"""What the humans actually did, as the 0/1 profiles a clairvoyant robot would plan with.

After an episode the humans' actions are known. Replaying only them (the robot left out)
from the world's initial state, with the same faults, gives the world the robot shares
when it keeps out of the way: for every step where each resource is and who demands it
(``cohab_sim.world``'s rules 1 and 2). ``actual_profiles`` turns that into profiles on the
robot's step axis (index i = absolute step ``start + i``) that a planning problem reads
as hard constraints (``zero_conflict``):

- usage G^λ(i) = 1 when some human demands λ at world step start + i or start + i + 1: the
  robot's g_{λ,i} = 1 means it holds λ in s_{start+i}, so it demands λ at both of those
  steps (at start + i by picking it up or holding it, at start + i + 1 by holding it), and
  two agents demanding λ at one step is an actual conflict;
- fluent G^f(i) = 1 when f, a fluent of the robot's task that some λ influences, holds in
  s_{start+i}: the robot's action at plan step i + 1 is applied to that state.

A human action that succeeded in the episode but fails in the replay (it needed something
the robot did) makes the replay differ from the episode; ``HumanTimeline.consistent`` says so.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.task import Fact

from .world import Action, World


@dataclass(frozen=True)
class HumanTimeline:
    """The humans-only replay of an episode: states, demands, and whether it matches."""

    states: tuple[tuple[Fact, ...], ...]
    """The robot's view of s_0..s_n: its task's fluents true in the humans-only world."""
    demands: tuple[frozenset[str], ...]
    """Index t (1..n; index 0 empty): the resources some human demands at step t."""
    consistent: bool
    """Every human action that succeeded in the episode succeeded in the replay too."""

    @property
    def steps(self) -> int:
        """Steps replayed."""
        return len(self.states) - 1


def human_timeline(world: World, actions: Sequence[Mapping[str, Action | None]]) -> HumanTimeline:
    """Replay the humans' successful actions of each step (``actions[t-1]``: step t).

    ``world`` is reset before and after; the robot does NOOP at every step.
    """
    robot = world.robot
    world.reset()
    consistent = True
    try:
        states = [world.view(robot)]
        demands: list[frozenset[str]] = [frozenset()]
        for done in actions:
            humans = {a: act for a, act in done.items() if a in world.humans}
            record = world.step(humans)
            consistent &= all(o.succeeded for o in record.outcomes if o.agent in humans
                              and humans[o.agent] is not None)
            demands.append(frozenset(r for r, agents in record.demands.items()
                                     if any(a in world.humans for a in agents)))
            states.append(world.view(robot))
    finally:
        world.reset()
    return HumanTimeline(tuple(states), tuple(demands), consistent)


def actual_profiles(world: World, timeline: HumanTimeline, start: int,
                    length: int) -> ProfileSet:
    """The timeline as 0/1 zero-conflict profiles from absolute step ``start`` (module doc).

    ``length`` values per profile (the robot's T + 1); past the replay the last state and no
    demand persist (the humans are done).
    """
    robot_task = world.agent_task(world.robot)
    resources = world.resources
    last = timeline.steps

    def demanded(step: int, lam: str) -> bool:
        return 1 <= step <= last and lam in timeline.demands[step]

    def state(step: int) -> frozenset[Fact]:
        return frozenset(timeline.states[min(step, last)])

    profiles = []
    for lam in resources.objects:
        values = [float(demanded(start + i, lam) or demanded(start + i + 1, lam))
                  for i in range(length)]
        profiles.append(ResourceProfile(lam, ProfileKind.USAGE, tuple(values),
                                        zero_conflict=True))
    for fact in robot_task.facts:
        lam = resources.influenced(fact)
        if lam is None:
            continue
        values = [float(fact in state(start + i)) for i in range(length)]
        profiles.append(ResourceProfile(lam, ProfileKind.FLUENT, tuple(values), fact,
                                        zero_conflict=True))
    return ProfileSet(start, tuple(profiles))

