"""The robot's planning problem Π = <D_R, π_R, Λ, {G^λ}, {G^{f^λ}}> of section 2.4.

This module fixes the *semantics* every encoding (factored CP-SAT, state-graph CP-SAT)
and the oracle share; they differ only in how they search.

Steps: the robot's action t (t = 1..T) leads from state y_{t-1} to y_t; profile step t
is aligned with robot step t (step 0 = the profiles' origin = now).

Resources. Λ are the shared resources; ξ the robot fluents some λ influences (Γ). The
robot's *usage* of λ is its in-use atom u_λ (e.g. ``(has robot mk1)``): Ω^+_λ are the
operators adding u_λ (they lock λ), Ω^-_λ those deleting it (they free it). The paper
indexes g by fluent; a lock is a property of the resource, so there is one g_{λ,t}
per resource, computed by (10) from Ω^±_λ, with g_{λ,0} = [u_λ ∈ I_R].

Preconditions on ξ fluents are *demands* (5): they are read against the human's world,
G^{f}(t-1) ≥ ε (11, read as "h = 1 ⇒ G^f ≥ ε"), not against y. The robot's own
changes to ξ fluents are tracked in y (y_{f,0} = 0 for f ∈ ξ, (2)): a medkit the robot
drops is where the robot dropped it, which is what goals (3) and restoration (5a) read.
Every λ is locked at most once (9), so the robot never relies on the world for a
resource it has moved itself. Negative preconditions on ξ fluents are not supported.

Objective (real-valued; encodings scale it, see ``SCALE``)::

    k1 Σ_t C_a x_{a,t}                     cost
  + k2 Σ_λ Σ_{t=1..T} g_{λ,t} G^λ(t)         conflict   (H^λ(t) instead of G^λ(t) when negotiating)
  - k3 Σ_{f∈ξ} Σ_{t=0..T-1} h_{f,t} G^f(t)   demand
  + c_h Σ_{f∈ξ} Σ_{t=0..T-1} h_{f,t}          demand steps (``demand_cost``; 0 by default)
  + c_y Σ_{f∈ξ} Σ_{t=0..T} y_{f,t}            robot-placed fluents (``placed_cost``; 0 by default)
  + k4 Σ_λ Σ_{t=0..T} (G^λ(t) - H^λ(t))      deviation  (negotiation only; H ≤ G by (17))

With several humans, G^λ(t) = Σ_i w_i G_i^λ(t) with w_i the normalised priorities
(section 2.3, notes on usefulness) and G^f(t) the same weighted mean; a step where a
``zero_conflict`` source has G_i^λ(t) ≥ ε forbids g_{λ,t} = 1 (a hard constraint; below ε a
use is as impossible as a fluent below ε is for (11)).
Negotiation: H^λ(t) ∈ [0, G^λ(t)] (16, 17) enters the objective linearly, so an optimum
takes H^λ(t) ∈ {0, G^λ(t)}: encodings may use one boolean n_{λ,t} ("ask the human to
leave λ at t") with H = G (1 - n); and (5a): every demanded ξ fluent holds at T.
Ties are broken towards acting early: among optimal plans the one with the smallest
Σ_t t·[action t is not NOOP] is preferred (a lexicographic second objective).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from cohab_core.cache import IdentityCache
from cohab_core.errors import PlanningError
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile, priority_mean
from cohab_core.scenario import ResourceSpec, Scenario
from cohab_core.task import Fact, GroundTask, Operator, bits, matches

SCALE = 10_000
"""Integer scale of weights x profile values in CP-SAT (coefficients are rounded)."""
WEIGHTS = ('k1', 'k2', 'k3', 'k4', 'epsilon', 'demand_cost', 'usage_limit')
"""The real-valued weights of :class:`Weights`, settable by name (CLI, node parameters)."""
MAX_WEIGHT = 1e6
"""The largest weight: SCALE x weight x the tie-break factor must stay far inside int64."""
WEIGHT_TEXTS = {
    'k1': 'weight of action cost', 'k2': 'weight of conflicts',
    'k3': 'reward of demanded resource fluents', 'k4': 'weight of negotiation deviation G - H',
    'epsilon': 'least G^f(t) a demanded fluent needs (11), <= 1',
    'demand_cost': "cost of each demand h_{f,t} = 1 (the authors' evaluation code: 0.01)",
    'usage_limit': 'the robot never holds λ where G^λ(t) >= this (a chance constraint on '
                   'conflicts), <= 1; 0 = none'}
"""What each weight of WEIGHTS is (the planner node's parameter descriptions)."""


def weight_problem(name: str, value: float) -> str:
    """Why ``value`` cannot be the weight ``name`` ('' if it can; -1 = the preset's value)."""
    if math.isnan(value) or (value < 0 and value != -1.0):
        return f'{value!r} must be >= 0, or -1 for the preset value'
    if name in ('epsilon', 'usage_limit') and value > 1:
        return f'{value!r} must be in [0, 1], or -1 for the preset value'
    return ''


def tiebreak_weight(horizon: int) -> int:
    """M = T (T + 1) / 2 + 1 > the largest tie-break value Σ_t t."""
    return horizon * (horizon + 1) // 2 + 1


@dataclass(frozen=True)
class Weights:
    """k1..k4 and ε of section 2.4 / 3.3, and whether H^λ variables exist.

    ``demand_cost`` c_h and ``placed_cost`` c_y are not in the paper's text (0 here).
    c_y is the authors' evaluation code's 0.01 per step on each ξ fluent the robot's own
    state holds, y_{f,t} = 1 (a medkit it has put down): as every λ is locked at most once
    (9), a ξ fluent a robot action adds at step t holds to T, so it costs c_y (T - t + 1),
    charged to that action (``PlanningProblem.placed_steps``).
    ``usage_limit`` δ is a chance constraint on conflicts, the usage counterpart of ε (11):
    the robot may not hold λ at a step t with G^λ(t) >= δ (0: no limit). It makes
    compromise (3.1) preserve every use of a resource the human is likely to make, however
    much the detour costs, and leaves the objective as it is.
    """

    k1: float = 1.0
    k2: float = 10.0
    k3: float = 0.1
    k4: float = 0.0
    epsilon: float = 0.01
    demand_cost: float = 0.0
    placed_cost: float = 0.0
    usage_limit: float = 0.0
    negotiate: bool = False

    def demand_reward(self, value: float) -> float:
        """Reward of one demand h_{f,t} = 1 whose fluent profile reads ``value``: k3 G^f - c_h."""
        return self.k3 * value - self.demand_cost

    def __post_init__(self) -> None:
        for name in (*WEIGHTS, 'placed_cost'):
            value = getattr(self, name)
            if (not isinstance(value, int | float) or isinstance(value, bool)
                    or not math.isfinite(value) or not 0 <= value <= MAX_WEIGHT):
                raise PlanningError(f'weight {name} = {value!r} must be a number in '
                                    f'[0, {MAX_WEIGHT:g}]')
        if self.epsilon > 1:
            raise PlanningError(f'epsilon = {self.epsilon} must be in [0, 1]')
        if self.usage_limit > 1:
            raise PlanningError(f'usage_limit = {self.usage_limit} must be in [0, 1] (0: none)')

    @property
    def asking_pays(self) -> bool:
        """Negotiating and k4 < k2: an optimum asks (H = 0) wherever the robot holds λ."""
        return self.negotiate and self.k4 < self.k2


MAX_HORIZON = 200
"""The largest T any entry point accepts (CLI, node parameter, plan_request, scenario): a
larger one would build a model of millions of variables before any solver time limit applies."""
DEFAULT_HORIZON = 12
"""T of compromise (3.1), negotiation (3.3) and ``custom``."""
RELIANCE = 0.3
"""The presets' ε: the robot relies on a fluent the humans' plans make true (a medkit brought
within reach) only where it holds with probability >= 0.3 (11)."""
USAGE_LIMIT = 0.4
"""The presets' δ (compromise, opportunism; negotiation's fall-back): the robot never holds a
resource at a step where the humans use it with probability >= 0.4."""
PRESETS: dict[str, tuple[Weights, int]] = {
    # compromise (3.1): conflicts cost more than a detour; default lookahead 12.
    'compromise': (Weights(k1=1.0, k2=10.0, k3=0.1, epsilon=RELIANCE, usage_limit=USAGE_LIMIT),
                   DEFAULT_HORIZON),
    # opportunism (3.2): the same weights, a longer horizon lets the robot wait.
    'opportunism': (Weights(k1=1.0, k2=10.0, k3=0.1, epsilon=RELIANCE,
                            usage_limit=USAGE_LIMIT), 20),
    # negotiation (3.3): asking costs less than a conflict but more than nothing.
    'negotiation': (Weights(k1=1.0, k2=10.0, k3=0.1, k4=1.0, epsilon=RELIANCE, negotiate=True),
                    DEFAULT_HORIZON),
}
BEHAVIOURS = (*PRESETS, 'custom')
"""The presets of section 3, and ``custom``: the weights given, negotiating iff k4 > 0."""


def preset(name: str, horizon: int | None = None,
           **overrides: float | bool | None) -> tuple[Weights, int]:
    """Weights and horizon of a behaviour: the one resolver of the node and the ``plan`` CLI.

    ``name`` is one of ``BEHAVIOURS``; ``custom`` starts from the defaults of
    :class:`Weights` and negotiates iff k4 > 0. ``overrides`` replace weights by name;
    None, for a weight or the horizon, means the behaviour's value.
    """
    given = {k: v for k, v in overrides.items() if v is not None}
    if name == 'custom':
        weights = Weights(**given)
        weights, default = replace(weights, negotiate=weights.k4 > 0), DEFAULT_HORIZON
    elif name in PRESETS:
        weights, default = PRESETS[name]
        weights = replace(weights, **given)
    else:
        raise PlanningError(f'unknown behaviour {name!r} (known: {", ".join(BEHAVIOURS)})')
    return weights, default if horizon is None else horizon


@dataclass(frozen=True)
class PlanningProblem:
    """A validated planning problem with the derived tables the encodings read."""

    task: GroundTask
    horizon: int
    profiles: ProfileSet
    resources: ResourceSpec
    robot: str
    weights: Weights = field(default_factory=Weights)
    behaviour: str = 'custom'
    # Derived in __post_init__:
    xi: dict[int, str] = field(init=False)
    """ξ: robot fact index -> resource λ it is influenced by."""
    usage_atom: dict[str, int] = field(init=False)
    """λ -> index of the robot's in-use atom u_λ (resources the robot can never use: absent)."""
    lock: dict[str, frozenset[int]] = field(init=False)
    """λ -> Ω^+_λ (operator indices adding u_λ)."""
    free: dict[str, frozenset[int]] = field(init=False)
    """λ -> Ω^-_λ (operator indices deleting u_λ)."""
    usage: dict[str, tuple[float, ...]] = field(init=False)
    """λ -> G^λ(0..T), priority-weighted over sources."""
    fluent: dict[int, tuple[float, ...]] = field(init=False)
    """ξ fact index -> G^f(0..T); fluents with no profile read 0 (never available)."""
    forbidden: dict[str, frozenset[int]] = field(init=False)
    """λ -> steps t where g_{λ,t} must be 0 (a zero-conflict source uses λ)."""

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.horizon, int) or self.horizon < 1:
            raise PlanningError(f'horizon T = {self.horizon!r} must be an integer >= 1')
        if self.horizon > MAX_HORIZON:
            raise PlanningError(f'horizon T = {self.horizon} is above the limit {MAX_HORIZON}')
        declared = set(self.resources.objects)
        for p in self.profiles.profiles:
            if p.resource not in declared:
                raise PlanningError(f'profile for {p.resource!r}, which is not a declared '
                                    f'resource (Λ = {sorted(declared)})')
        if self.profiles.profiles and self.profiles.length < 1:
            raise PlanningError('profiles have no values')
        tables = task_tables(self.task, self.resources, self.robot)
        for name in ('xi', 'usage_atom', 'lock', 'free'):
            set_(self, name, getattr(tables, name))
        T = self.horizon
        usages: dict[str, list[ResourceProfile]] = {}
        fluents: dict[Fact, list[ResourceProfile]] = {}
        for p in self.profiles.profiles:
            if p.kind is ProfileKind.USAGE:
                usages.setdefault(p.resource, []).append(p)
            elif p.fluent is not None:
                fluents.setdefault(p.fluent, []).append(p)
        usage, forbidden = {}, {}
        for lam in self.resources.objects:
            sources = usages.get(lam, [])
            usage[lam] = priority_mean(sources, T + 1)
            limit = self.weights.usage_limit
            forbidden[lam] = frozenset(
                t for t in range(T + 1)
                if any(p.zero_conflict and p.at(t) >= self.weights.epsilon for p in sources)
                or (limit > 0 and usage[lam][t] >= limit))
        set_(self, 'usage', usage)
        set_(self, 'forbidden', forbidden)
        never = (0.0,) * (T + 1)
        set_(self, 'fluent', {i: priority_mean(fluents[self.task.facts[i]], T + 1)
                              if self.task.facts[i] in fluents else never for i in self.xi})

    # -- helpers shared by the encodings and the oracle -----------------------------------
    @property
    def xi_mask(self) -> int:
        """ξ as a bit set of robot facts."""
        return bits(self.xi)

    @property
    def operators(self) -> tuple[Operator, ...]:
        """The robot's ground operators A_R (NOOP is implicit: index None)."""
        return self.task.operators

    def demands(self, k: int) -> frozenset[int]:
        """ξ preconditions of operator k: the fluents it demands from the world (5)."""
        return frozenset(i for i in self.task.operators[k].pre if i in self.xi)

    def allowed(self, k: int, t: int) -> bool:
        """(11): operator k may run at step t only if each demand has G^f(t-1) >= ε."""
        eps = self.weights.epsilon
        return all(self.fluent[i][t - 1] >= eps for i in self.demands(k))

    def placed_steps(self, k: int, t: int) -> int:
        """Σ_{t'=t..T} y_{f,t'} that operator k at step t adds: its ξ add effects x (T-t+1)."""
        added = sum(1 for i in self.task.operators[k].add if i in self.xi)
        return added * (self.horizon - t + 1)

    def objective(self, plan: list[int | None]) -> dict[str, float]:
        """The real-valued objective terms of a plan (operator indices, None = NOOP).

        The plan is assumed valid; returns {'cost', 'conflict', 'demand', 'demand_steps'
        (Σ h_{f,t}), 'placed' (Σ y_{f,t}, f ∈ ξ), 'deviation', 'objective'} with negotiation
        choosing H optimally (H = 0 where the robot holds λ and k4 < k2, else H = G).
        """
        w, T = self.weights, self.horizon
        if len(plan) != T:
            raise PlanningError(f'plan has {len(plan)} steps, horizon is {T}')
        cost = sum(self.task.operators[k].cost for k in plan if k is not None)
        placed = sum(self.placed_steps(k, t) for t, k in enumerate(plan, start=1)
                     if k is not None)
        demanded = [self.fluent[i][t - 1] for t, k in enumerate(plan, start=1)
                    if k is not None for i in self.demands(k)]
        demand = sum(demanded)
        conflict = deviation = 0.0
        for t, held in enumerate(self.held(plan)[1:], start=1):
            for lam in held:
                if w.asking_pays:
                    deviation += self.usage[lam][t]
                else:
                    conflict += self.usage[lam][t]
        total = (w.k1 * cost + w.k2 * conflict - w.k3 * demand + w.k4 * deviation
                 + w.demand_cost * len(demanded) + w.placed_cost * placed)
        return {'cost': float(cost), 'conflict': conflict, 'demand': demand,
                'demand_steps': float(len(demanded)), 'placed': float(placed),
                'deviation': deviation, 'objective': total}

    def held(self, plan: Sequence[int | None]) -> list[tuple[str, ...]]:
        """Index t = 0..len(plan): the resources λ with g_{λ,t} = 1, by (10) from Ω^±_λ."""
        g = {lam: bool(self.task.init >> i & 1) for lam, i in self.usage_atom.items()}
        out = [tuple(lam for lam, on in g.items() if on)]
        for k in plan:
            if k is not None:
                for lam in g:
                    if k in self.lock[lam]:
                        g[lam] = True
                    elif k in self.free[lam]:
                        g[lam] = False
            out.append(tuple(lam for lam, on in g.items() if on))
        return out



@dataclass(frozen=True)
class _TaskTables:
    """The profile-independent tables of a problem: ξ, u_λ, Ω^+_λ, Ω^-_λ."""

    xi: dict[int, str]
    usage_atom: dict[str, int]
    lock: dict[str, frozenset[int]]
    free: dict[str, frozenset[int]]


TABLES_KEPT = 16
"""Tasks whose tables are kept (a re-plan on new profiles reuses its task's)."""
_TABLES: IdentityCache[_TaskTables] = IdentityCache(TABLES_KEPT)


def task_tables(task: GroundTask, resources: ResourceSpec, robot: str) -> _TaskTables:
    """ξ, u_λ and Ω^±_λ of a task (checked; memoised per task object, resources and robot)."""
    hit = _TABLES.get(task, (resources, robot))
    if hit is not None:
        return hit
    by_predicate: dict[str, list[int]] = {}
    for i, fact in enumerate(task.facts):
        by_predicate.setdefault(fact.predicate, []).append(i)
    influences = {lam: resources.fluent_patterns(lam) for lam in resources.objects}
    xi: dict[int, str] = {}
    for lam, patterns in influences.items():  # the first resource whose Γ matches owns it
        for pattern in patterns:
            for i in by_predicate.get(pattern.predicate, ()):
                if i not in xi and matches(pattern, task.facts[i]):
                    xi[i] = lam
    xi = {i: xi[i] for i in sorted(xi)}
    usage_atom: dict[str, int] = {}
    for lam in resources.objects:
        pats = resources.usage_patterns(lam, robot)
        hits = sorted({i for p in pats for i in by_predicate.get(p.predicate, ())
                       if matches(p, task.facts[i])})
        if len(hits) > 1:
            raise PlanningError(f'resource {lam!r}: several robot in-use atoms '
                                f'{[str(task.facts[i]) for i in hits]}')
        if hits:
            usage_atom[lam] = hits[0]
    ops = task.operators
    lock = {lam: frozenset(k for k, op in enumerate(ops) if i in op.add)
            for lam, i in usage_atom.items()}
    free = {lam: frozenset(k for k, op in enumerate(ops) if i in op.delete)
            for lam, i in usage_atom.items()}
    for op in ops:
        bad = [task.facts[i] for i in op.pre_neg if i in xi]
        if bad:
            raise PlanningError(f'{op.label}: negative precondition on resource fluent '
                                f'{bad[0]} is not supported')
    return _TABLES.put(task, _TaskTables(xi, usage_atom, lock, free), (resources, robot))


def scenario_horizon(scenario: Scenario) -> int | None:
    """The scenario's ``horizon`` parameter, checked (1..MAX_HORIZON; errors name the file)."""
    horizon = scenario.parameters.get('horizon')
    if horizon is None:
        return None
    if (not isinstance(horizon, int) or isinstance(horizon, bool)
            or not 1 <= horizon <= MAX_HORIZON):
        raise PlanningError(f'parameters.horizon: expected an integer in 1..{MAX_HORIZON}, got '
                            f'{horizon!r}', str(scenario.path))
    return horizon
