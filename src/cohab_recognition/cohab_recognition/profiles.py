"""Resource profiles from predicted plans (section 2.3), in ``cohab_core.profile`` types.

For a predicted plan π = <a_1..a_m> from "now" with states s_0..s_m (s_t = s_m for
t > m, the human stays in his final state), the step convention of
``cohab_core.profile`` gives

- usage  G^λ_π(t) = 1 iff λ is in use in s_{t−1} or in s_t (t >= 1), in s_0 for t = 0;
  "in use" means some atom of ``ResourceSpec.usage_patterns(λ, agent)`` holds;
- fluent G^f_π(t) = 1 iff f holds in s_{t−1} and in s_t (t >= 1), in s_0 for t = 0,
  for every ground fluent f of the human's task matching Γ(λ);

The ``paper`` convention (``convention='paper'``) is the one of the authors' evaluation
code (docs/evaluation.md), which indexes a plan's actions from 0: G^λ_π(t) = [λ in use in
s_{t+1}], 1 from the index of the pick-up action a_{t+1} up to the index before the
drop-off's (s_m from t = m on), and G^f_π(t) = [f in s_t], where a resource in use by the
human is where he is: a fluent of Γ(λ) naming λ, with λ replaced by the human, holding in
s_t makes it hold ((at mk1 L) is 1 where he is while he carries mk1, 0 elsewhere).

G(t) = sum_π G_π(t) l(π) with the likelihoods of ``prediction`` (they sum to 1, so
the 1/|Ψ^P| of section 2.3 is absorbed into the normalisation and G(t) is a probability).
Profiles cover t = 0..L+1, L the longest predicted plan, so the last value is the
stationary one that ``ResourceProfile.at`` repeats; the set's origin step is the clock
step of the believed state (the human's step of "now").

Several humans (section 2.3, notes on usefulness): each human's profiles carry
``source_agent``, ``priority`` and ``zero_conflict``; ``merge`` keeps them side by side
(the planner weighs each by its priority, and forbids overlap with zero-conflict ones),
``combine`` folds them into one profile per resource and fluent with
``cohab_core.profile.priority_mean``, the average weighted by normalised priority
w_α = priority_α / sum priorities (zero_conflict if any source has it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from cohab_core.cache import IdentityCache
from cohab_core.errors import RecognitionError
from cohab_core.profile import (
    ProfileKind,
    ProfileSet,
    ResourceProfile,
    make_set,
    priority_mean,
)
from cohab_core.scenario import ResourceSpec
from cohab_core.task import Fact, GroundTask, State, matches
from cohab_core.transition import run_plan

from .prediction import GoalPrediction

CONVENTIONS = ('live', 'paper')
"""How a profile step reads the predicted states (module docstring)."""


def step_values(states: Sequence[State], mask: int, length: int, usage: bool,
                convention: str = 'live', carried: tuple[int, int] = (0, 0)) -> list[int]:
    """G_π(t) for t = 0..length−1 (usage: any of ``mask`` in s_{t−1} or s_t; fluent: in both).

    ``paper``: usage ``mask`` in s_{t+1}; fluents ``mask`` in s_t, or both masks of
    ``carried`` = (the human's usage atoms of λ, the fluent with λ replaced by the human).
    """
    last = len(states) - 1
    use, where = carried
    held = [bool(s & mask) or (bool(s & use) and bool(s & where))
            for s in (states[min(t, last)] for t in range(length + 1))]
    if convention == 'paper':
        return [int(h) for h in (held[1:] if usage else held[:-1])]
    out = [int(held[0])]
    for t in range(1, length):
        out.append(int(held[t - 1] or held[t]) if usage else int(held[t - 1] and held[t]))
    return out


def resource_facts(task: GroundTask, resources: ResourceSpec, resource: str,
                   agent: str) -> tuple[int, list[Fact]]:
    """(mask of the "in use" atoms of λ for ``agent``, ground fluents of Γ(λ)) in the task."""
    return _resource_table(task, resources, agent)[resource]


TABLES_KEPT = 32
_TABLES: IdentityCache[dict[str, tuple[int, list[Fact]]]] = IdentityCache(TABLES_KEPT)


def _resource_table(task: GroundTask, resources: ResourceSpec,
                    agent: str) -> dict[str, tuple[int, list[Fact]]]:
    """``resource_facts`` of every λ, in one pass over the facts (cached per task)."""
    found = _TABLES.get(task, (resources, agent))
    if found is not None:
        return found
    patterns = {r: (resources.usage_patterns(r, agent), resources.fluent_patterns(r))
                for r in resources.objects}
    # each pattern filed under its predicate and its first argument that is not a variable
    filed: dict[tuple, list[tuple[str, bool, Fact]]] = {}
    for r, (usage, fluents) in patterns.items():
        for is_usage, group in ((True, usage), (False, fluents)):
            for pattern in group:
                fixed = next(((k, a) for k, a in enumerate(pattern.args)
                              if not a.startswith('?')), None)
                filed.setdefault((pattern.predicate, fixed), []).append((r, is_usage, pattern))
    positions: dict[str, set[int]] = {}
    for predicate, fixed in filed:
        if fixed is not None:
            positions.setdefault(predicate, set()).add(fixed[0])
    table: dict[str, tuple[int, list[Fact]]] = {r: (0, []) for r in resources.objects}
    for i, fact in enumerate(task.facts):
        hits = {}
        keys = [(fact.predicate, None)] + [(fact.predicate, (k, fact.args[k]))
                                            for k in positions.get(fact.predicate, ())
                                            if k < len(fact.args)]
        for r, is_usage, pattern in (c for key in keys for c in filed.get(key, ())):
            if matches(pattern, fact):
                hits.setdefault(r, set()).add(is_usage)
        for r, kinds in hits.items():
            mask, facts = table[r]
            table[r] = (mask | (1 << i) if True in kinds else mask,
                        [*facts, fact] if False in kinds else facts)
    return _TABLES.put(task, table, (resources, agent))


def resource_profiles(task: GroundTask, resources: ResourceSpec, agent: str,
                      predictions: Sequence[GoalPrediction], origin_step: int, *,
                      priority: float = 1.0, zero_conflict: bool = False,
                      convention: str = 'live') -> ProfileSet:
    """G^λ and G^{f^λ} of section 2.3 for every λ in Λ, from the weighted predicted plans.

    ``convention``: one of CONVENTIONS (module docstring).
    """
    if convention not in CONVENTIONS:
        raise RecognitionError(f'unknown profile convention {convention!r} '
                               f'(known: {", ".join(CONVENTIONS)})')
    paper = convention == 'paper'
    plans = [plan for g in predictions for plan in g.plans if plan.weight > 0.0]
    if not plans or not resources.objects:
        return ProfileSet(origin_step, ())
    total = math.fsum(p.weight for p in plans)
    if not math.isclose(total, 1.0, rel_tol=1e-9, abs_tol=1e-9):
        raise RecognitionError(f'plan likelihoods sum to {total}, not 1')
    length = max(len(p.actions) for p in plans) + 2
    trajectories = []
    for p in plans:
        run = run_plan(p.actions, p.start)
        if not run.ok:
            raise RecognitionError(f'predicted plan {" ".join(p.labels)} does not apply')
        trajectories.append((run.states, p.weight))
    out: list[ResourceProfile] = []
    table = _resource_table(task, resources, agent)
    fluents = None if paper else _FluentSteps(trajectories, length)
    for resource in resources.objects:
        mask, facts = table[resource]
        out.append(ResourceProfile(resource, ProfileKind.USAGE,
                                   _expect(trajectories, mask, length, True, convention),
                                   None, agent, priority, zero_conflict))
        for fact in facts:
            if fluents is not None:
                values = fluents.values(task.index[fact])
            else:
                carried = (mask, _carrier_mask(task, fact, resource, agent))
                values = _expect(trajectories, 1 << task.index[fact], length, False,
                                 convention, carried)
            out.append(ResourceProfile(resource, ProfileKind.FLUENT, values, fact, agent,
                                       priority, zero_conflict))
    return ProfileSet(origin_step, tuple(out))


class _FluentSteps:
    """Fluent profiles (``live``) of every fact from one pass over the trajectories.

    G^f_π(t) reads f in s_{t−1} & s_t (s_0 at t = 0): those bit sets are formed once per
    plan and step; a fact in none of them has the zero profile, a fact in all of them
    the one profile, and only the others are summed (``_expect``'s values, faster).
    """

    def __init__(self, trajectories: Sequence[tuple[list[State], float]], length: int) -> None:
        self.length = length
        self.steps: list[tuple[list[int], float]] = []
        some, every = 0, -1
        for states, weight in trajectories:
            last = len(states) - 1
            held = [states[min(t, last)] for t in range(length)]
            both = [held[0]] + [held[t - 1] & held[t] for t in range(1, length)]
            self.steps.append((both, weight))
            for b in both:
                some |= b
                every &= b
        self.some, self.every = some, every if trajectories else 0
        self.zeros = (0.0,) * length
        self.ones = (1.0,) * length

    def values(self, i: int) -> tuple[float, ...]:
        """Σ_π G_π(t) l(π) of fact ``i``; exactly 1 where every plan has it."""
        if not self.some >> i & 1:
            return self.zeros
        if self.every >> i & 1:
            return self.ones
        sums = [0.0] * self.length
        all_plans = [True] * self.length
        for both, weight in self.steps:
            for t, b in enumerate(both):
                if b >> i & 1:
                    sums[t] += weight
                else:
                    all_plans[t] = False
        return tuple(1.0 if a else min(1.0, max(0.0, v)) for v, a in zip(sums, all_plans,
                                                                          strict=True))


def _carrier_mask(task: GroundTask, fact: Fact, resource: str, agent: str) -> int:
    """Bit of ``fact`` with ``resource`` replaced by ``agent`` ((at mk1 L) -> (at human L))."""
    if resource not in fact.args:
        return 0
    moved = Fact(fact.predicate, tuple(agent if a == resource else a for a in fact.args))
    i = task.index.get(moved)
    return 0 if i is None else 1 << i


def _expect(trajectories: Sequence[tuple[list[State], float]], mask: int, length: int,
            usage: bool, convention: str = 'live',
            carried: tuple[int, int] = (0, 0)) -> tuple[float, ...]:
    """Σ_π G_π(t) l(π); exactly 1 where every plan has it (no rounding of Σ l(π) = 1)."""
    sums = [0.0] * length
    every = [True] * length
    if mask:
        for states, weight in trajectories:
            for t, v in enumerate(step_values(states, mask, length, usage, convention,
                                              carried)):
                if v:
                    sums[t] += weight
                else:
                    every[t] = False
    else:
        every = [False] * length
    return tuple(1.0 if all_plans and trajectories else min(1.0, max(0.0, v))
                 for v, all_plans in zip(sums, every, strict=True))


def merge(sets: Sequence[ProfileSet]) -> ProfileSet:
    """All humans' profiles in one set, padded to a common length (origin: the latest).

    Every set's step 0 is "now"; ``origin_step`` of the result is the largest one.
    """
    return make_set(max((s.origin_step for s in sets), default=0),
                    [p for s in sets for p in s.profiles])


def combine(sets: Sequence[ProfileSet], agent: str = 'humans') -> ProfileSet:
    """One profile per (resource, kind, fluent): ``priority_mean`` of the humans' profiles.

    w_α = priority_α / the sum over the humans with a profile for that key (equal weights
    if they are all 0) — the same rule the planner applies; the result has the largest
    priority of its sources and is zero_conflict if any of them is.
    """
    merged = merge(sets)
    groups: dict[tuple, list[ResourceProfile]] = {}
    for p in merged.profiles:
        groups.setdefault(p.key, []).append(p)
    out = [ResourceProfile(resource, kind, priority_mean(group, merged.length), fluent, agent,
                           max(p.priority for p in group), any(p.zero_conflict for p in group))
           for (resource, kind, fluent), group in groups.items()]
    return ProfileSet(merged.origin_step, tuple(out))
