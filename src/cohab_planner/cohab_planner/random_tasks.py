"""Planning problems for tests and benchmarks: random small USAR maps, and scaled USAR.

``random_problem(rng)`` draws a small map of the USAR domain (2-5 locations, random
connections, 1-3 medkits, sometimes one already held), a goal (triage somewhere, usually
ending without a medkit, sometimes delivering a medkit), a horizon 1..8, usage and
fluent profiles from one or two humans (some zero-conflict, some shorter than the
horizon) and weights or a behaviour preset, negotiation included.

Profile values lie on the grid {0, 1/4, 1/2, 3/4, 1} and priorities are equal within a
resource, so every G is a multiple of 1/8; with the weights drawn here every objective
coefficient times ``SCALE`` is an integer and the CP-SAT optimum equals the real one
exactly. ``exact=False`` draws values on a 0.01 grid instead (rounding then bounds the
difference by ``rounding_bound``).

``usar_problem(horizon, medkits, behaviour)`` is the bundled section-3 scenario with the
commander's predicted plan (G^mk1 = 1 at t = 7..12; (at mk1 room2) for t <= 6, (at mk1
room1) from t = 13, (at mk2 room3) always) and, for scaling, medkits mk3.. placed in
room4, room5, room6, room7, room8 and hall5, each with an "always there" fluent profile.
"""

from __future__ import annotations

import functools
import random
from pathlib import Path

from cohab_core.errors import PlanningError
from cohab_core.pddl import Domain, ground, load_domain, load_problem
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.scenario import ResourceSpec, resolve
from cohab_core.task import Fact, Literal

from .problem import PRESETS, SCALE, PlanningProblem, Weights, preset

ROBOT = 'robot'
RESOURCES = ResourceSpec(influences=('(at {resource} ?l)',), in_use=('(has ?agent {resource})',))
EXTRA_MEDKIT_LOCATIONS = ('room4', 'room5', 'room6', 'room7', 'room8', 'hall5')
"""Where usar_problem puts mk3, mk4, ... (mk1 is in room2, mk2 in room3)."""

_GRID = (0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0)


def usar_dir() -> Path:
    """The bundled USAR scenario folder (ament index or $COHAB_SCENARIO_PATH)."""
    return resolve('usar').parent


@functools.lru_cache(maxsize=1)
def usar_domain() -> Domain:
    """The USAR domain, read once."""
    return load_domain(usar_dir() / 'domain.pddl')


# -- random small maps ------------------------------------------------------------------
def random_problem(rng: random.Random, exact: bool = True) -> PlanningProblem:
    """A random small USAR planning problem (see the module docstring)."""
    n_loc = rng.randint(2, 5)
    locs = [f'l{i}' for i in range(n_loc)]
    connections = set()
    for i in range(1, n_loc):  # a random tree, then a few extra doors; sometimes a cut
        connections.add((locs[rng.randrange(i)], locs[i]))
    for _ in range(rng.randint(0, 2)):
        a, b = rng.sample(locs, 2)
        connections.add((a, b))
    if n_loc > 2 and rng.random() < 0.1:
        connections.discard(rng.choice(sorted(connections)))
    medkits = [f'mk{i + 1}' for i in range(rng.randint(1, 3))]
    robot_at = rng.choice(locs)
    init = [Fact('at', (ROBOT, robot_at))]
    init += [Fact('connected', c) for c in sorted(connections)]
    where: dict[str, str | None] = {}
    held = rng.choice(medkits) if rng.random() < 0.15 else None
    for mk in medkits:
        if mk == held:
            where[mk] = None
            init += [Fact('has', (ROBOT, mk)), Fact('has_medkit', (ROBOT,))]
        else:
            where[mk] = rng.choice(locs)
            init.append(Fact('at', (mk, where[mk])))
    goal: list[Literal] = []
    if rng.random() < 0.85:
        goal.append(Literal(Fact('conducted_triage', (ROBOT, rng.choice(locs)))))
    if rng.random() < 0.7 or not goal:
        goal.append(Literal(Fact('has_medkit', (ROBOT,)), False))
    if rng.random() < 0.2:
        goal.append(Literal(Fact('at', (rng.choice(medkits), rng.choice(locs)))))
    objects = {ROBOT: 'agent', **{mk: 'medkit' for mk in medkits}, **{loc: 'location'
                                                                    for loc in locs}}
    task = ground(usar_domain(), objects, init, tuple(goal), 'random')
    horizon = rng.choice((1, 2, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 8))

    def values() -> tuple[float, ...]:
        length = rng.randint(1, horizon + 1)
        if exact:
            return tuple(rng.choice(_GRID) for _ in range(length))
        return tuple(rng.choice((0.0, 1.0, rng.randint(0, 100) / 100)) for _ in range(length))

    profiles = []
    agents = ['h1', 'h2'][:rng.randint(1, 2)]
    priorities = rng.choice(((1.0, 1.0), (0.5, 0.5), (1.0, 0.0), (0.25, 0.25)))
    for mk in medkits:
        for agent, priority in zip(agents, priorities, strict=False):
            zero = rng.random() < 0.1
            if rng.random() < 0.8:
                profiles.append(ResourceProfile(mk, ProfileKind.USAGE, values(), None, agent,
                                                priority, zero))
            spots = {loc for loc in locs if rng.random() < 0.3}
            if where[mk] is not None and rng.random() < 0.85:
                spots.add(where[mk])
            for loc in sorted(spots):
                profiles.append(ResourceProfile(mk, ProfileKind.FLUENT, values(),
                                                Fact('at', (mk, loc)), agent, priority, zero))
    behaviour = rng.choice((*PRESETS, 'custom', 'custom'))
    if behaviour == 'custom':
        weights = Weights(k1=rng.choice((0.0, 0.5, 1.0, 1.0, 2.0)),
                          k2=rng.choice((0.0, 1.0, 2.5, 10.0)),
                          k3=rng.choice((0.0, 0.1, 0.5, 1.0, 2.0)),
                          k4=rng.choice((0.0, 0.5, 1.0, 20.0)),
                          epsilon=rng.choice((0.0, 0.01, 0.25, 0.5)),
                          negotiate=rng.random() < 0.4)
    else:
        weights, _ = preset(behaviour)
    resources = ResourceSpec(tuple(medkits), RESOURCES.influences, RESOURCES.in_use)
    return PlanningProblem(task, horizon, make_set(0, profiles), resources, ROBOT, weights,
                           behaviour)


def rounding_bound(problem: PlanningProblem) -> float:
    """Largest gap between the real optimum and the optimum of the SCALE-rounded model."""
    n_steps = problem.horizon
    terms = n_steps * (1 + len(problem.usage_atom) + max((len(problem.demands(k))
                                                    for k in range(len(problem.operators))),
                                                   default=0))
    return terms / SCALE


# -- the section-3 scenario, scaled -----------------------------------------------------
def usar_problem(horizon: int | None = None, medkits: int = 2, behaviour: str = 'compromise',
                 **weights: float | bool) -> PlanningProblem:
    """The bundled USAR robot problem with ``medkits`` medkits and the commander's profiles."""
    if not 1 <= medkits <= 2 + len(EXTRA_MEDKIT_LOCATIONS):
        raise PlanningError(f'medkits = {medkits} must be in 1..{2 + len(EXTRA_MEDKIT_LOCATIONS)}')
    folder = usar_dir()
    domain = usar_domain()
    problem = load_problem(folder / 'robot.pddl', domain)
    names = [f'mk{i + 1}' for i in range(medkits)]
    objects = {o: t for o, t in problem.objects.items() if t != 'medkit' or o in names}
    init = [f for f in problem.init if all(a in objects for a in f.args)]
    spots = {'mk1': 'room2', 'mk2': 'room3'}
    for name, loc in zip(names[2:], EXTRA_MEDKIT_LOCATIONS, strict=False):
        objects[name] = 'medkit'
        init.append(Fact('at', (name, loc)))
        spots[name] = loc
    task = ground(domain, objects, init, problem.goal, f'usar_{medkits}mk')
    w, default_horizon = preset(behaviour, **weights)
    n_steps = default_horizon if horizon is None else horizon
    length = max(n_steps + 1, 14)
    usage_mk1 = tuple(1.0 if 7 <= t <= 12 else 0.0 for t in range(length))
    profiles = [
        ResourceProfile('mk1', ProfileKind.USAGE, usage_mk1, None, 'commander'),
        ResourceProfile('mk1', ProfileKind.FLUENT,
                        tuple(1.0 if t <= 6 else 0.0 for t in range(length)),
                        Fact('at', ('mk1', 'room2')), 'commander'),
        ResourceProfile('mk1', ProfileKind.FLUENT,
                        tuple(1.0 if t >= 13 else 0.0 for t in range(length)),
                        Fact('at', ('mk1', 'room1')), 'commander'),
    ]
    for name in names[1:]:
        profiles.append(ResourceProfile(name, ProfileKind.USAGE, (0.0,) * length, None,
                                        'commander'))
        profiles.append(ResourceProfile(name, ProfileKind.FLUENT, (1.0,) * length,
                                        Fact('at', (name, spots[name])), 'commander'))
    resources = ResourceSpec(tuple(names), RESOURCES.influences, RESOURCES.in_use)
    return PlanningProblem(task, n_steps, make_set(0, profiles), resources, ROBOT, w, behaviour)
