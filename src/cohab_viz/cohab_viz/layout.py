"""The map of a scenario and the 2-D positions of its locations, for drawing it.

The map is read from the robot's problem (the first human's when the scenario has no robot),
generically, through the scenario's resources:

- a *location fluent* is a Γ pattern of the resources (``influences``) with ``{resource}``
  in one argument and a ``?`` variable in another, e.g. ``(at {resource} ?l)``: ``(at x l)``
  says that thing x is at l (a medkit, or an agent: the agents are drawn where the same
  fluent puts them);
- the *locations* are the problem's objects (and the domain's constants) of the type the
  domain declares for that argument (``location`` in USAR), sorted;
- the *connections* are the problem's static facts (atoms no action changes) with two
  locations as arguments, e.g. ``(connected room1 hall1)``, each unordered pair once.

Positions come from the scenario's ``layout:`` block (``Scenario.layout``); the locations it
leaves out, or all of them without one, are placed by ``compute_layout``: deterministic and
non-overlapping (every two computed positions at least ``spacing`` apart, and as far from
the given ones), each location next to an already placed neighbour on the map.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from cohab_core.errors import BeliefModelError
from cohab_core.names import load_agent
from cohab_core.pddl import Problem
from cohab_core.scenario import ResourceSpec, Scenario
from cohab_core.task import Fact, GroundTask, parse_pattern

Point2 = tuple[float, float]

SPACING = 2.0
"""Distance between neighbouring computed positions (m), unless the layout block's is less."""

RESOURCE = '{resource}'


@dataclass(frozen=True, slots=True)
class LocationFluent:
    """An at-like fluent: argument ``subject`` is at the location in argument ``place``."""

    predicate: str
    arity: int
    subject: int
    place: int

    def place_of(self, fact: Fact, thing: str | None = None) -> str | None:
        """The location ``fact`` puts ``thing`` (any thing if None) at, else None."""
        if fact.predicate != self.predicate or len(fact.args) != self.arity:
            return None
        if thing is not None and fact.args[self.subject] != thing:
            return None
        return fact.args[self.place]


@dataclass(frozen=True)
class LocationGraph:
    """The map: locations (sorted), connections (sorted pairs) and the location fluents."""

    locations: tuple[str, ...]
    connections: tuple[tuple[str, str], ...]
    fluents: tuple[LocationFluent, ...]

    def location(self, facts: Iterable[Fact], thing: str) -> str | None:
        """Where ``facts`` put ``thing``: the first location a location fluent names."""
        known = set(self.locations)
        for fact in facts:
            for fluent in self.fluents:
                place = fluent.place_of(fact, thing)
                if place in known:
                    return place
        return None

    def locations_in(self, args: Iterable[str]) -> list[str]:
        """The arguments that are locations, in order."""
        known = set(self.locations)
        return [a for a in args if a in known]


def location_fluents(resources: ResourceSpec) -> tuple[LocationFluent, ...]:
    """The Γ patterns with ``{resource}`` in one argument and a ``?`` variable in another."""
    found = []
    for text in resources.influences:
        pattern = parse_pattern(text)
        args = pattern.args
        if args.count(RESOURCE) != 1:
            continue
        variables = [i for i, a in enumerate(args) if a.startswith('?')]
        if variables:
            found.append(LocationFluent(pattern.predicate, len(args), args.index(RESOURCE),
                                        variables[0]))
    return tuple(dict.fromkeys(found))


def location_graph(problem: Problem, static: Iterable[Fact],
                   resources: ResourceSpec) -> LocationGraph:
    """The map of ``problem``: see the module docstring; ``static`` = its static facts.

    BeliefModelError (with the problem's file) if no Γ pattern is a location fluent or no
    object has a location type.
    """
    fluents = location_fluents(resources)
    domain = problem.domain
    types = {domain.predicates[f.predicate][f.place] for f in fluents
             if f.predicate in domain.predicates
             and len(domain.predicates[f.predicate]) == f.arity}
    if not types:
        raise BeliefModelError('no location fluent to draw the map with: no resources.'
                               'influences pattern like "(at {resource} ?l)" names a '
                               'predicate of the domain', problem.path)
    objects = {**domain.constants, **problem.objects}
    locations = tuple(sorted(name for name, otype in objects.items()
                             if any(domain.is_subtype(otype, t) for t in types)))
    if not locations:
        raise BeliefModelError(f'no object of type {" or ".join(sorted(types))} to draw as a '
                               'location', problem.path)
    known = set(locations)
    pairs: dict[frozenset[str], tuple[str, str]] = {}
    for fact in static:
        if len(fact.args) == 2 and set(fact.args) <= known and fact.args[0] != fact.args[1]:
            pairs.setdefault(frozenset(fact.args), tuple(sorted(fact.args)))
    return LocationGraph(locations, tuple(sorted(pairs.values())), fluents)


def map_problem(scenario: Scenario) -> tuple[Problem, GroundTask]:
    """The problem the map is read from (the robot's, else the first human's), grounded."""
    files = load_agent(scenario.robot or scenario.humans[0])
    return files.problem, files.task


def load_layout(scenario: Scenario) -> tuple[LocationGraph, dict[str, Point2]]:
    """The scenario's map and the positions of its locations (``scenario_layout``)."""
    problem, task = map_problem(scenario)
    graph = location_graph(problem, task.static, scenario.resources)
    return graph, scenario_layout(scenario, graph)


def scenario_layout(scenario: Scenario, graph: LocationGraph) -> dict[str, Point2]:
    """The ``layout:`` block's positions, the map's other locations placed by compute_layout.

    A name of the block that is no location of the map is a BeliefModelError naming the
    scenario file, the key and the map's locations. Computed positions keep the block's
    spacing (its smallest distance between two locations) when that is below SPACING.
    """
    given = scenario.layout
    unknown = sorted(set(given) - set(graph.locations))
    if unknown:
        raise BeliefModelError(f'layout: unknown location(s) {", ".join(unknown)} (the map '
                               f'has: {", ".join(graph.locations)})', str(scenario.path))
    gaps = [math.dist(a, b) for a, b in itertools.combinations(given.values(), 2)]
    spacing = min([SPACING, *(g for g in gaps if g > 0)])
    return compute_layout(graph.locations, graph.connections, given, spacing)


def compute_layout(locations: Iterable[str], connections: Iterable[tuple[str, str]],
                   fixed: Mapping[str, Point2] | None = None,
                   spacing: float = SPACING) -> dict[str, Point2]:
    """Positions of every location: ``fixed`` ones kept, the others placed on a grid.

    Breadth first over the connections from the fixed locations (in name order; without
    any, from the first location by name, at the origin), each new location goes to the
    free grid point nearest to the neighbour it was reached from (right first, then up,
    down, left, then the diagonals, then farther out); a point is free when no placed
    location is closer than ``spacing``. A part of the map no fixed location reaches starts
    to the right of everything placed so far. Deterministic: the result depends only on
    the arguments, not on their order. ValueError for a fixed name that is not a location.
    """
    names = sorted(set(locations))
    fixed = dict(fixed or {})
    stray = sorted(set(fixed) - set(names))
    if stray:
        raise ValueError(f'fixed positions of unknown locations: {", ".join(stray)}')
    if spacing <= 0:
        raise ValueError(f'spacing must be > 0, got {spacing!r}')
    neighbours: dict[str, set[str]] = {n: set() for n in names}
    for a, b in connections:
        if a in neighbours and b in neighbours and a != b:
            neighbours[a].add(b)
            neighbours[b].add(a)
    placed: dict[str, Point2] = {n: (float(fixed[n][0]), float(fixed[n][1]))
                                 for n in names if n in fixed}
    queue = deque(sorted(placed))
    while len(placed) < len(names):
        if not queue:
            seed = next(n for n in names if n not in placed)
            placed[seed] = _seed_point(list(placed.values()), spacing)
            queue.append(seed)
        while queue:
            here = queue.popleft()
            for other in sorted(neighbours[here]):
                if other not in placed:
                    placed[other] = _nearest_free(placed[here], list(placed.values()), spacing)
                    queue.append(other)
    return {n: placed[n] for n in names}


def _seed_point(taken: list[Point2], spacing: float) -> Point2:
    """The origin, or a point to the right of everything placed."""
    if not taken:
        return (0.0, 0.0)
    return (max(x for x, _ in taken) + spacing, min(y for _, y in taken))


def _offsets(ring: int) -> list[tuple[int, int]]:
    """Grid offsets at Chebyshev distance ``ring``: nearest first, right, up, down, left."""
    cells = [(dx, dy) for dx in range(-ring, ring + 1) for dy in range(-ring, ring + 1)
             if max(abs(dx), abs(dy)) == ring]
    return sorted(cells, key=lambda c: (c[0] ** 2 + c[1] ** 2, -c[0], abs(c[1]), -c[1]))


def _nearest_free(center: Point2, taken: list[Point2], spacing: float) -> Point2:
    """The free grid point nearest to ``center`` (spacing apart from every taken point)."""
    for ring in itertools.count(1):
        for dx, dy in _offsets(ring):
            point = (center[0] + dx * spacing, center[1] + dy * spacing)
            if all(math.dist(point, q) >= spacing * (1 - 1e-9) for q in taken):
                return point
    raise AssertionError('unreachable')  # pragma: no cover - some ring is always free
