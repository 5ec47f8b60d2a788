"""Generated building worlds: corridors and rooms on a grid, medkits, tools and doors.

A building has ``rows`` corridors (rows >= 2) of ``cols`` hall cells ``hall{r}_{c}``; the
halls of a row are connected in a line and the rows are joined by cross corridors at
every third column and at both ends. Rooms ``room1..roomN`` open onto a hall, north or
south of it (never where a cross corridor runs), filled column by column. Resources Λ:

* medkits ``mk1..`` and tools ``tool1..``, each in a room: an agent carries one item at a
  time (``hands_full``); ``conduct_triage`` needs a medkit in hand, ``repair`` a tool;
* doors ``door1..``: locations placed on corridor links between two halls. An agent in a
  doorway uses the door, so one agent at a time passes: the door's in-use atom is
  ``(at ?agent door1)``, declared in the scenario's ``in_use`` beside ``(has ?agent mk1)``.

Every human has his own problem (his start room, the world's items) whose goal is his
believed goal, and his own hypothesis set Ψ (``humanI_hyps.dat``: that goal and
``HYPOTHESES - 1`` others, triage or repair somewhere, ending with empty hands). The
robot's goal is triage in one room and a repair in another, ending with empty hands.
The scenario's ``horizon`` parameter is the robot's optimal plan length (ignoring the
humans) plus slack. The same :class:`BuildingSpec` always gives the same files.
"""

from __future__ import annotations

import math
import random
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

from .errors import BeliefModelError

MAX_ROOMS = 1000
MAX_RESOURCES = 100
MAX_HUMANS = 10
MAX_SEED = 2**32 - 1
MIN_ROOMS = 4
MIN_RESOURCES = 3
"""One medkit, one tool and one door at least."""
HYPOTHESES = 4
"""|Ψ| of every human (fewer when the building has fewer candidate goals)."""
MAX_HORIZON = 200
"""The planner's largest T: the scenario's horizon parameter never exceeds it."""
SPACING = 2.0
"""Metres between neighbouring halls in the layout; rows are 3 x SPACING apart."""
ROBOT = 'robot'

DOMAIN = """\
; A generated building (cohab_core.building): agents move between rooms, halls and doorways,
; carry one item at a time, do triage with a medkit and repairs with a tool.
(define (domain building)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types
    locatable location - object
    agent item - locatable
    medkit tool - item)
  (:predicates
    (at ?x - locatable ?l - location)          ; ?x is at ?l (an agent in a doorway uses the door)
    (connected ?from ?to - location)
    (has ?a - agent ?i - item)
    (hands_full ?a - agent)
    (has_medkit ?a - agent)
    (has_tool ?a - agent)
    (conducted_triage ?a - agent ?l - location)
    (repaired ?a - agent ?l - location))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?a - agent ?from ?to - location)
    :precondition (and (at ?a ?from) (connected ?from ?to))
    :effect (and (at ?a ?to) (not (at ?a ?from)) (increase (total-cost) 1)))

  (:action move_reverse
    :parameters (?a - agent ?from ?to - location)
    :precondition (and (at ?a ?from) (connected ?to ?from))
    :effect (and (at ?a ?to) (not (at ?a ?from)) (increase (total-cost) 1)))

  (:action pick_up_medkit
    :parameters (?a - agent ?m - medkit ?l - location)
    :precondition (and (at ?a ?l) (at ?m ?l) (not (hands_full ?a)))
    :effect (and (has ?a ?m) (hands_full ?a) (has_medkit ?a) (not (at ?m ?l))
                 (increase (total-cost) 1)))

  (:action drop_medkit
    :parameters (?a - agent ?m - medkit ?l - location)
    :precondition (and (at ?a ?l) (has ?a ?m))
    :effect (and (at ?m ?l) (not (has ?a ?m)) (not (hands_full ?a)) (not (has_medkit ?a))
                 (increase (total-cost) 1)))

  (:action pick_up_tool
    :parameters (?a - agent ?t - tool ?l - location)
    :precondition (and (at ?a ?l) (at ?t ?l) (not (hands_full ?a)))
    :effect (and (has ?a ?t) (hands_full ?a) (has_tool ?a) (not (at ?t ?l))
                 (increase (total-cost) 1)))

  (:action drop_tool
    :parameters (?a - agent ?t - tool ?l - location)
    :precondition (and (at ?a ?l) (has ?a ?t))
    :effect (and (at ?t ?l) (not (has ?a ?t)) (not (hands_full ?a)) (not (has_tool ?a))
                 (increase (total-cost) 1)))

  (:action conduct_triage
    :parameters (?a - agent ?l - location)
    :precondition (and (at ?a ?l) (has_medkit ?a))
    :effect (and (conducted_triage ?a ?l) (increase (total-cost) 1)))

  (:action repair
    :parameters (?a - agent ?l - location)
    :precondition (and (at ?a ?l) (has_tool ?a))
    :effect (and (repaired ?a ?l) (increase (total-cost) 1))))
"""
TASKS = {'triage': ('conducted_triage', 'medkit'), 'repair': ('repaired', 'tool')}
"""Goal kind -> (its predicate, the item kind it needs)."""


def _bounded(name: str, value: object, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise BeliefModelError(f'{name}: expected an integer in {low}..{high}, got {value!r}')
    return value


@dataclass(frozen=True)
class BuildingSpec:
    """What to generate: rooms, resources |Λ|, humans and the seed (each bounded)."""

    rooms: int
    resources: int
    humans: int
    seed: int = 0

    def __post_init__(self) -> None:
        _bounded('rooms', self.rooms, MIN_ROOMS, MAX_ROOMS)
        _bounded('resources', self.resources, MIN_RESOURCES, MAX_RESOURCES)
        _bounded('humans', self.humans, 1, MAX_HUMANS)
        _bounded('seed', self.seed, 0, MAX_SEED)

    @property
    def kinds(self) -> tuple[int, int, int]:
        """(medkits, tools, doors): doors K // 5, tools a third of the rest, medkits the rest."""
        doors = max(1, self.resources // 5)
        tools = max(1, (self.resources - doors) // 3)
        return self.resources - doors - tools, tools, doors

    @property
    def name(self) -> str:
        """The scenario's name, e.g. ``building_r40_k10_h3_s1``."""
        return f'building_r{self.rooms}_k{self.resources}_h{self.humans}_s{self.seed}'


@dataclass(frozen=True)
class Agent:
    """An agent's start location and goal (kind, location) pairs."""

    name: str
    start: str
    goals: tuple[tuple[str, str], ...]
    hypotheses: tuple[tuple[tuple[str, str], ...], ...] = ()
    """Ψ of a human: goals, his believed goal among them."""
    priority: float = 1.0


@dataclass(frozen=True)
class Building:
    """A generated world: the map, where the items are, the agents."""

    spec: BuildingSpec
    halls: tuple[str, ...]
    rooms: tuple[str, ...]
    doors: tuple[str, ...]
    links: tuple[tuple[str, str], ...]
    """The map's ``connected`` pairs, one direction each (move_reverse goes back)."""
    items: dict[str, tuple[str, str]]
    """Item -> (kind, location)."""
    positions: dict[str, tuple[float, float]]
    robot: Agent
    humans: tuple[Agent, ...]
    horizon: int = 0
    """The robot's optimal plan length ignoring the humans, plus slack (<= MAX_HORIZON)."""
    neighbours: dict[str, tuple[str, ...]] = field(default_factory=dict, repr=False)

    @property
    def locations(self) -> tuple[str, ...]:
        """Every location: halls, rooms, doorways."""
        return (*self.halls, *self.rooms, *self.doors)

    @property
    def resources(self) -> tuple[str, ...]:
        """Λ: medkits, tools, doors."""
        return (*self.items, *self.doors)


def _grid(rooms: int) -> tuple[int, int, list[tuple[int, int, int]]]:
    """(rows, cols, room slots (row, col, side ±1)) of the smallest grid that fits ``rooms``."""
    rows = max(2, round(math.sqrt(rooms / 8)))
    cols = 2
    while True:
        slots = [(r, c, side) for c in range(cols) for r in range(rows) for side in (-1, 1)
                 if not _cross(c, cols) or (side == -1 and r == 0)
                 or (side == 1 and r == rows - 1)]
        if len(slots) >= rooms:
            return rows, cols, slots[:rooms]
        cols += 1


def _cross(col: int, cols: int) -> bool:
    """Whether a cross corridor joins the rows at this column."""
    return col % 3 == 0 or col == cols - 1


def generate(spec: BuildingSpec) -> Building:
    """The building of ``spec`` (see the module docstring); deterministic in the spec."""
    rng = random.Random(f'cohab_core.building/{spec.rooms}/{spec.resources}/{spec.humans}/'
                        f'{spec.seed}')
    medkits, tools, doors = spec.kinds
    rows, cols, slots = _grid(spec.rooms)
    hall = {(r, c): f'hall{r}_{c}' for r in range(rows) for c in range(cols)}
    positions = {name: (SPACING * c, 3 * SPACING * r) for (r, c), name in hall.items()}
    corridor = [(hall[r, c], hall[r, c + 1]) for r in range(rows) for c in range(cols - 1)]
    if doors > len(corridor):
        raise BeliefModelError(f'resources: {spec.resources} resources need {doors} doors, but '
                               f'{spec.rooms} rooms give only {len(corridor)} corridor links '
                               '(more rooms or fewer resources)')
    if medkits + tools > spec.rooms:
        raise BeliefModelError(f'resources: {medkits + tools} medkits and tools need as many '
                               f'rooms, got rooms = {spec.rooms}')
    if spec.humans + 1 > spec.rooms:
        raise BeliefModelError(f'humans: {spec.humans} humans and the robot need as many rooms '
                               f'as agents, got rooms = {spec.rooms}')
    links: list[tuple[str, str]] = []
    door_links = set(rng.sample(range(len(corridor)), doors))
    door_names = []
    for i, (a, b) in enumerate(corridor):
        if i in door_links:
            door = f'door{len(door_names) + 1}'
            door_names.append(door)
            (xa, ya), (xb, yb) = positions[a], positions[b]
            positions[door] = ((xa + xb) / 2, (ya + yb) / 2)
            links += [(a, door), (door, b)]
        else:
            links.append((a, b))
    links += [(hall[r, c], hall[r + 1, c]) for c in range(cols) if _cross(c, cols)
              for r in range(rows - 1)]
    room_names = []
    for i, (r, c, side) in enumerate(slots, start=1):
        room = f'room{i}'
        room_names.append(room)
        x, y = positions[hall[r, c]]
        positions[room] = (x, y + side * SPACING)
        links.append((room, hall[r, c]))
    placed = rng.sample(room_names, medkits + tools)
    items = {f'mk{i + 1}': ('medkit', placed[i]) for i in range(medkits)}
    items.update({f'tool{i + 1}': ('tool', placed[medkits + i]) for i in range(tools)})
    neighbours: dict[str, list[str]] = {}
    for a, b in links:
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    starts = rng.sample(room_names, spec.humans + 1)
    robot_goals = tuple(zip(('triage', 'repair'), rng.sample(room_names, 2), strict=True))
    robot = Agent(ROBOT, starts[0], robot_goals)
    humans = []
    for i in range(spec.humans):
        name = f'human{i + 1}'
        candidates = [(kind, room) for room in room_names for kind in TASKS
                      if room != starts[i + 1]]
        psi = rng.sample(candidates, min(HYPOTHESES, len(candidates)))
        believed = psi[0]
        rng.shuffle(psi)
        humans.append(Agent(name, starts[i + 1], (believed,), tuple((g,) for g in psi),
                            1.0 if i % 2 == 0 else 0.5))
    frozen = {k: tuple(v) for k, v in neighbours.items()}
    building = Building(spec, tuple(hall.values()), tuple(room_names), tuple(door_names),
                        tuple(links), items, positions, robot, tuple(humans), 0, frozen)
    length = plan_length(building, robot)
    return replace(building, horizon=min(MAX_HORIZON, length + max(4, length // 4)))


def distances(building: Building, source: str) -> dict[str, int]:
    """Moves from ``source`` to every location (breadth-first over the links)."""
    return _search(building, source)[0]


def _search(building: Building, source: str) -> tuple[dict[str, int], dict[str, str]]:
    """Breadth-first distances from ``source`` and each location's predecessor."""
    dist, parent = {source: 0}, {}
    queue = deque([source])
    while queue:
        here = queue.popleft()
        for there in building.neighbours.get(here, ()):
            if there not in dist:
                dist[there] = dist[here] + 1
                parent[there] = here
                queue.append(there)
    return dist, parent


@dataclass(frozen=True)
class RouteStep:
    """One action of a plan (PDDL text) and where the agent is and what he holds after it."""

    action: str
    location: str
    held: str | None


def plan(building: Building, agent: str, start: str,
         goals: tuple[tuple[str, str], ...]) -> list[RouteStep]:
    """An optimal plan for ``goals`` alone: per task, fetch the best item, act, drop it there.

    The tasks are tried in every order with every item of the needed kind (ties: the first
    order and item); moves follow breadth-first shortest paths.
    """
    searches: dict[str, tuple[dict[str, int], dict[str, str]]] = {}

    def search(a: str) -> tuple[dict[str, int], dict[str, str]]:
        if a not in searches:
            searches[a] = _search(building, a)
        return searches[a]

    def best(here: str, todo: tuple[tuple[str, str], ...]) -> tuple[float, list]:
        if not todo:
            return 0, []
        out: tuple[float, list] = (math.inf, [])
        for i, (kind, room) in enumerate(todo):
            for item, (k, where) in building.items.items():
                if k != TASKS[kind][1]:
                    continue
                d1, d2 = search(here)[0].get(where, math.inf), search(where)[0].get(room,
                                                                                  math.inf)
                rest, route = best(room, todo[:i] + todo[i + 1:])
                total = d1 + d2 + 3 + rest
                if total < out[0]:
                    out = (total, [(kind, item, where, room), *route])
        return out

    length, route = best(start, goals)
    if not math.isfinite(length):
        raise BeliefModelError(f'{agent}: no plan reaches the goal')
    steps: list[RouteStep] = []
    here = start
    linked = set(building.links)
    for kind, item, where, room in route:
        item_kind = TASKS[kind][1]
        for target, held in ((where, None), (room, item)):
            _, parent = search(here)
            path = [target]
            while path[-1] != here:
                path.append(parent[path[-1]])
            for a, b in zip(path[::-1], path[-2::-1], strict=False):
                move = 'move' if (a, b) in linked else 'move_reverse'
                steps.append(RouteStep(f'({move} {agent} {a} {b})', b, held))
            here = target
            if held is None:
                steps.append(RouteStep(f'(pick_up_{item_kind} {agent} {item} {where})', here,
                                       item))
        act = 'repair' if kind == 'repair' else 'conduct_triage'
        steps.append(RouteStep(f'({act} {agent} {room})', room, item))
        steps.append(RouteStep(f'(drop_{item_kind} {agent} {item} {room})', room, None))
    return steps


def plan_length(building: Building, agent: Agent) -> int:
    """Steps of an optimal plan for the agent's goals alone (see ``plan``)."""
    return len(plan(building, agent.name, agent.start, agent.goals))


# -- files ----------------------------------------------------------------------------------
def goal_literals(agent: str, goals: Iterable[tuple[str, str]]) -> list[str]:
    """The goal's literals: each task's atom, then empty hands."""
    return [f'({TASKS[kind][0]} {agent} {room})' for kind, room in goals] + \
        [f'(not (hands_full {agent}))']


def problem_text(building: Building, agent: Agent) -> str:
    """The agent's PDDL problem: every location and item, his start, his goal."""
    medkits = [i for i, (k, _) in building.items.items() if k == 'medkit']
    tools = [i for i, (k, _) in building.items.items() if k == 'tool']

    def wrap(names: list[str], kind: str) -> list[str]:
        return [f'    {" ".join(names[i:i + 12])} - {kind}' for i in range(0, len(names), 12)]

    lines = [f'; {agent.name} in {building.spec.name} (cohab_core.building)',
             f'(define (problem {agent.name})', '  (:domain building)', '  (:objects',
             f'    {agent.name} - agent', *wrap(medkits, 'medkit'), *wrap(tools, 'tool'),
             *wrap(list(building.locations), 'location'), '  )', '  (:init',
             f'    (at {agent.name} {agent.start})']
    lines += [f'    (at {item} {where})' for item, (_, where) in building.items.items()]
    lines += [f'    (connected {a} {b})' for a, b in building.links]
    lines += ['    (= (total-cost) 0))',
              f'  (:goal (and {" ".join(goal_literals(agent.name, agent.goals))}))',
              '  (:metric minimize (total-cost)))', '']
    return '\n'.join(lines)


def hypotheses_text(agent: Agent) -> str:
    """Ψ in the benchmark's hyps.dat format: one goal a line, comma-separated literals."""
    return ''.join(','.join(goal_literals(agent.name, goal)) + '\n'
                   for goal in agent.hypotheses)


def _flow(names: Iterable[str]) -> str:
    return '[' + ', '.join(names) + ']'


def scenario_text(building: Building) -> str:
    """scenario.yaml of the building (format of :mod:`cohab_core.scenario`)."""
    spec = building.spec
    medkits, tools, doors = spec.kinds
    lines = [
        f'# Generated: scenario generate building --rooms {spec.rooms} --resources '
        f'{spec.resources} --humans {spec.humans} --seed {spec.seed}',
        f'name: {spec.name}',
        'description: >',
        f'  A building of {len(building.halls)} halls, {len(building.rooms)} rooms and '
        f'{len(building.doors)} doorways ({len(building.locations)} locations);',
        f'  {medkits} medkits, {tools} tools and {doors} doors shared by the robot and '
        f'{spec.humans} humans. The robot',
        f'  must do triage in {building.robot.goals[0][1]} and a repair in '
        f'{building.robot.goals[1][1]}, ending with empty hands.',
        'domain: domain.pddl',
        'humans:',
    ]
    for human in building.humans:
        lines += [f'  - agent: {human.name}',
                  f'    problem: {human.name}.pddl',
                  f'    priority: {human.priority}',
                  '    zero_conflict: false',
                  f'    hypotheses: {{file: {human.name}_hyps.dat, priors: uniform}}']
    lines += [f'robot: {{agent: {ROBOT}, problem: {ROBOT}.pddl}}',
              'resources:',
              f'  objects: {_flow(building.resources)}',
              '  influences: ["(at {resource} ?l)"]',
              '  in_use: ["(has ?agent {resource})", "(at ?agent {resource})"]',
              'parameters:',
              '  beta: 1.0',
              '  method: landmarks  # exact takes seconds an update in large buildings '
              '(README)',
              f'  horizon: {building.horizon}',
              '  behaviour: compromise',
              'layout:']
    lines += [f'  {name}: [{x:g}, {y:g}]' for name, (x, y) in building.positions.items()]
    return '\n'.join(lines) + '\n'


def files(building: Building) -> dict[str, str]:
    """File name -> text of the scenario folder."""
    out = {'scenario.yaml': scenario_text(building), 'domain.pddl': DOMAIN,
           f'{ROBOT}.pddl': problem_text(building, building.robot)}
    for human in building.humans:
        out[f'{human.name}.pddl'] = problem_text(building, human)
        out[f'{human.name}_hyps.dat'] = hypotheses_text(human)
    return out


def _ours(name: str) -> bool:
    """Whether a file name is one this module writes (for some spec)."""
    if name in ('scenario.yaml', 'domain.pddl', f'{ROBOT}.pddl'):
        return True
    stem = name.removesuffix('.pddl').removesuffix('_hyps.dat')
    return stem != name and stem.startswith('human') and stem[5:].isdigit()


def write(building: Building, out: str | Path) -> Path:
    """Write the scenario folder ``out``: missing, empty, or a previous building's files only.

    A previous building's files are replaced; anything else in ``out`` is refused.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BeliefModelError('not a folder', str(out))
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if not (p.is_file() and _ours(p.name)))
        if foreign:
            raise BeliefModelError(f'the folder holds files a building scenario does not '
                                   f'write ({", ".join(foreign[:3])}); use an empty folder',
                                   str(out))
        for p in out.iterdir():
            p.unlink()
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files(building).items():
        (out / name).write_text(text)
    return out / 'scenario.yaml'
