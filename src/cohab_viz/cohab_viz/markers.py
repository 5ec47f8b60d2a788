"""The markers of a scene as plain values: what RViz2 or Foxglove draw, without ROS.

``load_model(scenario)`` reads what does not change (the map and its layout, the agents,
Λ and Γ, each agent's ground task and initial state); ``build_markers(model, scene)`` turns
what the graph knows now (a ``Scene``: the robot's state, the believed states of the humans,
the world's resource holders, the robot's plan, the humans' predicted plans and goal
posteriors) into ``MarkerSpec`` values, which ``viz_node`` converts to a MarkerArray. Everything
is read through the scenario, nothing is USAR-specific: where a thing is comes from the
location fluents of Γ (``layout.LocationGraph``), who holds a resource from its ``in_use``
patterns, where a step takes an agent from the location fluent its ground operator adds.

Namespaces (ids count from 0 in each; positions in metres, z up, frame ``map``):

- ``locations``: a sphere per location (in name order); ``location_labels``: its name;
- ``connections``: one line list, a segment per connection;
- ``agents``: the robot (a cube) and each human (a sphere) at its location (the robot's
  state for the robot, the believed state for a human; before any arrives, the problem's
  initial state), each agent at its own offset around the location; ``agent_labels``;
- ``resources``: a small cube per resource of Λ where it lies or above the agent holding it;
  ``resource_labels``;
- ``robot_plan``: a line strip through the locations the plan's moves visit, from where its
  first move starts; ``robot_plan_steps``: a text per step that is not a NOOP
  (``'3 pick_up_medkit'``) at the location the robot is in after it, stacked upwards; steps
  the robot has executed already are drawn faint;
- ``predicted_plans``: a line strip per predicted plan of a human, alpha = its weight;
- ``goals``: a flat tile per goal hypothesis at the location its goal names, alpha = its
  posterior; ``goal_labels``: the human and the posterior.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

from cohab_core.execution import PlanView
from cohab_core.names import load_agent
from cohab_core.plan import Step
from cohab_core.prediction import PredictedPlan
from cohab_core.scenario import ResourceSpec, Scenario
from cohab_core.task import Fact, Goal, GroundTask

from .layout import LocationGraph, Point2, load_layout

Point = tuple[float, float, float]
RGBA = tuple[float, float, float, float]

# Colours.
ROBOT: RGBA = (0.12, 0.47, 0.95, 1.0)
HUMANS: tuple[RGBA, ...] = ((1.0, 0.55, 0.0, 1.0), (0.65, 0.25, 0.85, 1.0),
                            (0.0, 0.65, 0.6, 1.0), (0.6, 0.4, 0.2, 1.0))
RESOURCE: RGBA = (0.9, 0.1, 0.15, 1.0)
LOCATION: RGBA = (0.75, 0.75, 0.75, 0.6)
CONNECTION: RGBA = (0.55, 0.55, 0.55, 1.0)
TEXT: RGBA = (1.0, 1.0, 1.0, 1.0)

# Sizes and heights (m).
LOCATION_SIZE = 0.5
AGENT_SIZE = 0.35
RESOURCE_SIZE = 0.2
LINE_WIDTH = 0.05
PATH_WIDTH = 0.08
TEXT_HEIGHT = 0.25
AGENT_RING = 0.4  # agents sit on a ring around their location's centre
RESOURCE_RING = 0.55
PATH_SHIFT = 0.12  # the robot's path is drawn beside the humans', not on top of them


class Kind(Enum):
    """The marker types used (visualization_msgs/Marker's names)."""

    SPHERE = 'sphere'
    CUBE = 'cube'
    LINE_LIST = 'line_list'
    LINE_STRIP = 'line_strip'
    TEXT = 'text'


@dataclass(frozen=True, slots=True)
class MarkerSpec:
    """One marker: ``position`` for spheres, cubes and texts, ``points`` for lines."""

    namespace: str
    id: int
    kind: Kind
    position: Point = (0.0, 0.0, 0.0)
    points: tuple[Point, ...] = ()
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rgba: RGBA = (1.0, 1.0, 1.0, 1.0)
    text: str = ''


# -- the scene ------------------------------------------------------------------------------
@dataclass(frozen=True)
class GoalView:
    """A goal hypothesis of a human and its posterior (a GoalDistribution entry)."""

    agent: str
    goal: Goal
    probability: float


@dataclass(frozen=True)
class Scene:
    """What is known now; what has not arrived is None or empty.

    ``holders``: resource -> the agent holding it ('' = nobody), the world's (WorldStep);
    ``robot_step``: the clock step of ``robot_state``.
    """

    robot_state: tuple[Fact, ...] | None = None
    robot_step: int | None = None
    beliefs: Mapping[str, tuple[Fact, ...]] = field(default_factory=dict)
    holders: Mapping[str, str] = field(default_factory=dict)
    plan: PlanView | None = None
    predicted: tuple[PredictedPlan, ...] = ()
    goals: tuple[GoalView, ...] = ()


# -- the model ------------------------------------------------------------------------------
@dataclass(frozen=True)
class VizModel:
    """What ``build_markers`` needs of a scenario, read once."""

    name: str
    graph: LocationGraph
    positions: dict[str, Point2]
    robot: str | None
    humans: tuple[str, ...]
    resources: ResourceSpec
    tasks: dict[str, GroundTask]
    """Each agent's own ground task (the robot's problem, a human's believed problem)."""
    initial: dict[str, tuple[Fact, ...]]
    """Each agent's problem's initial state, drawn until a state of it arrives."""

    @property
    def agents(self) -> tuple[str, ...]:
        """The robot (if any), then the humans, in the scenario's order."""
        return ((self.robot,) if self.robot else ()) + self.humans

    def colour(self, agent: str) -> RGBA:
        """The robot's blue, or the human's colour by his place in the scenario."""
        if agent == self.robot:
            return ROBOT
        return HUMANS[self.humans.index(agent) % len(HUMANS)]


def load_model(scenario: Scenario) -> VizModel:
    """Read the map, its layout and every agent's task; BeliefModelError on bad input."""
    specs = ([scenario.robot] if scenario.robot else []) + list(scenario.humans)
    files = {spec.agent: load_agent(spec) for spec in specs}
    tasks = {agent: f.task for agent, f in files.items()}
    initial = {agent: f.problem.init for agent, f in files.items()}
    graph, positions = load_layout(scenario)
    return VizModel(scenario.name, graph, positions,
                    scenario.robot.agent if scenario.robot else None,
                    tuple(h.agent for h in scenario.humans), scenario.resources, tasks, initial)


# -- the markers ------------------------------------------------------------------------------
def build_markers(model: VizModel, scene: Scene) -> tuple[MarkerSpec, ...]:
    """Every marker of the scene (see the module docstring), in namespace order."""
    out: list[MarkerSpec] = []
    out += _map_markers(model)
    where = _agent_locations(model, scene)
    out += _agent_markers(model, where)
    out += _resource_markers(model, scene, where)
    if scene.plan is not None and model.robot is not None:
        out += _plan_markers(model, scene, where)
    out += _predicted_markers(model, scene, where)
    out += _goal_markers(model, scene)
    return tuple(out)


def _at(model: VizModel, location: str, z: float, offset: tuple[float, float] = (0, 0)) -> Point:
    x, y = model.positions[location]
    return (x + offset[0], y + offset[1], z)


def _ring(index: int, count: int, radius: float, start: float) -> tuple[float, float]:
    angle = start + 2 * math.pi * index / max(count, 1)
    return (round(radius * math.cos(angle), 6), round(radius * math.sin(angle), 6))


def _map_markers(model: VizModel) -> list[MarkerSpec]:
    out = []
    for i, loc in enumerate(model.graph.locations):
        out.append(MarkerSpec('locations', i, Kind.SPHERE, _at(model, loc, 0.0),
                              scale=(LOCATION_SIZE,) * 3, rgba=LOCATION))
    for i, loc in enumerate(model.graph.locations):
        out.append(MarkerSpec('location_labels', i, Kind.TEXT, _at(model, loc, 0.6),
                              scale=(TEXT_HEIGHT,) * 3, rgba=TEXT, text=loc))
    points = tuple(p for a, b in model.graph.connections
                   for p in (_at(model, a, 0.0), _at(model, b, 0.0)))
    if points:
        out.append(MarkerSpec('connections', 0, Kind.LINE_LIST, points=points,
                              scale=(LINE_WIDTH, 0.0, 0.0), rgba=CONNECTION))
    return out


def _agent_locations(model: VizModel, scene: Scene) -> dict[str, str]:
    """Where each agent is: the robot's state, a human's belief, else the initial state."""
    where = {}
    for agent in model.agents:
        facts = scene.robot_state if agent == model.robot else scene.beliefs.get(agent)
        location = model.graph.location(facts if facts is not None else model.initial[agent],
                                        agent)
        if location is not None:
            where[agent] = location
    return where


def _agent_offset(model: VizModel, agent: str) -> tuple[float, float]:
    agents = model.agents
    return _ring(agents.index(agent), len(agents), AGENT_RING, math.pi / 2)


def _agent_markers(model: VizModel, where: Mapping[str, str]) -> list[MarkerSpec]:
    out = []
    labels = []
    for i, agent in enumerate(model.agents):
        if agent not in where:
            continue
        offset = _agent_offset(model, agent)
        kind = Kind.CUBE if agent == model.robot else Kind.SPHERE
        out.append(MarkerSpec('agents', i, kind, _at(model, where[agent], 0.45, offset),
                              scale=(AGENT_SIZE,) * 3, rgba=model.colour(agent)))
        labels.append(MarkerSpec('agent_labels', i, Kind.TEXT,
                                 _at(model, where[agent], 0.85, offset),
                                 scale=(TEXT_HEIGHT,) * 3, rgba=model.colour(agent),
                                 text=agent))
    return out + labels


def _resource_place(model: VizModel, resource: str, facts: Iterable[Fact],
                    where: Mapping[str, str]) -> tuple[str, str] | None:
    """('held', agent) or ('at', location) as ``facts`` say, else None."""
    facts = tuple(facts)
    for agent in model.agents:
        if agent in where and any(model.resources.in_use_by(f, agent) == resource
                                  for f in facts):
            return ('held', agent)
    location = model.graph.location(facts, resource)
    return ('at', location) if location is not None else None


def _resource_markers(model: VizModel, scene: Scene,
                      where: Mapping[str, str]) -> list[MarkerSpec]:
    """Each resource: the world's holder, else the robot's state, the beliefs, the problems."""
    sources: list[tuple[Fact, ...]] = []
    if scene.robot_state is not None:
        sources.append(tuple(scene.robot_state))
    sources += [tuple(scene.beliefs[h]) for h in model.humans if h in scene.beliefs]
    sources += [model.initial[a] for a in model.agents]
    resources = model.resources.objects
    out, labels = [], []
    held_count: dict[str, int] = {}
    for j, resource in enumerate(resources):
        holder = scene.holders.get(resource, '')
        place = None
        if holder:
            place = ('held', holder) if holder in where else ('away', holder)
        else:
            place = next((p for p in (_resource_place(model, resource, facts, where)
                                      for facts in sources) if p is not None), None)
        if place is None:
            continue
        what, name = place
        text = resource
        if what == 'at':
            offset = _ring(j, len(resources), RESOURCE_RING, -math.pi / 4)
            position = _at(model, name, 0.15, offset)
        elif what == 'held':
            k = held_count[name] = held_count.get(name, -1) + 1
            ax, ay = _agent_offset(model, name)
            position = _at(model, where[name], 0.8 + 0.25 * k, (ax, ay))
            text = f'{resource} ({name})'
        else:  # held by something that is not drawn (e.g. a fault's intruder)
            xs = [x for x, _ in model.positions.values()]
            ys = [y for _, y in model.positions.values()]
            position = (min(xs) - 1.0 - 0.5 * j, min(ys) - 1.0, 0.15)
            text = f'{resource} ({name})'
        out.append(MarkerSpec('resources', j, Kind.CUBE, position,
                              scale=(RESOURCE_SIZE,) * 3, rgba=RESOURCE))
        labels.append(MarkerSpec('resource_labels', j, Kind.TEXT,
                                 (position[0], position[1], position[2] + 0.25),
                                 scale=(TEXT_HEIGHT * 0.8,) * 3, rgba=RESOURCE, text=text))
    return out + labels


def step_locations(model: VizModel, agent: str, steps: Sequence[Step],
                   start: str | None) -> tuple[str | None, list[str | None]]:
    """Where ``agent`` starts and is after each step of ``steps``.

    A step moves the agent to the location its ground operator (in the agent's task) adds a
    location fluent of the agent for; other steps, NOOPs and actions unknown to the task
    leave it where it is. The start is where the first moving step's operator needs the
    agent to be, else ``start``.
    """
    task = model.tasks.get(agent)
    graph = model.graph

    def operator_places(step: Step) -> tuple[str | None, str | None]:
        op = None if task is None or step.noop else task.operator(step.action, step.args)
        if op is None:
            return None, None
        before = graph.location((task.facts[i] for i in sorted(op.pre)), agent)
        after = graph.location((task.facts[i] for i in sorted(op.add)), agent)
        return before, after

    places = [operator_places(s) for s in steps]
    first = next((before for before, after in places if after is not None), None)
    here = first or start
    after_each = []
    for _, after in places:
        if after is not None:
            here = after
        after_each.append(here)
    return first or start, after_each


def _path(model: VizModel, start: str | None, after_each: Sequence[str | None],
          shift: float, z: float) -> tuple[Point, ...]:
    """The locations visited (consecutive repeats dropped) as points."""
    visited: list[str] = []
    for loc in ([start] if start else []) + list(after_each):
        if loc is not None and (not visited or visited[-1] != loc):
            visited.append(loc)
    return tuple(_at(model, loc, z, (shift, shift)) for loc in visited)


def _plan_markers(model: VizModel, scene: Scene, where: Mapping[str, str]) -> list[MarkerSpec]:
    plan = scene.plan
    assert plan is not None and model.robot is not None
    start, after_each = step_locations(model, model.robot, plan.steps, where.get(model.robot))
    out = []
    points = _path(model, start, after_each, PATH_SHIFT, 0.05)
    if len(points) >= 2:
        out.append(MarkerSpec('robot_plan', 0, Kind.LINE_STRIP, points=points,
                              scale=(PATH_WIDTH, 0.0, 0.0), rgba=ROBOT))
    stacked: dict[str, int] = {}
    done = scene.robot_step - plan.origin_step if scene.robot_step is not None else 0
    for step, loc in zip(plan.steps, after_each, strict=True):
        if step.noop or loc is None:
            continue
        k = stacked[loc] = stacked.get(loc, -1) + 1
        alpha = 0.35 if step.index <= done else 1.0
        out.append(MarkerSpec('robot_plan_steps', step.index, Kind.TEXT,
                              _at(model, loc, 1.15 + TEXT_HEIGHT * k, (PATH_SHIFT, PATH_SHIFT)),
                              scale=(TEXT_HEIGHT,) * 3, rgba=(*ROBOT[:3], alpha),
                              text=f'{step.index} {step.action}'))
    return out


def _predicted_markers(model: VizModel, scene: Scene,
                       where: Mapping[str, str]) -> list[MarkerSpec]:
    out = []
    for i, plan in enumerate(scene.predicted):
        if plan.agent not in model.humans:
            continue
        start, after_each = step_locations(model, plan.agent, plan.steps, where.get(plan.agent))
        shift = -PATH_SHIFT * (model.humans.index(plan.agent) + 1)
        points = _path(model, start, after_each, shift, 0.03)
        if len(points) >= 2:
            weight = min(max(float(plan.weight), 0.0), 1.0)
            out.append(MarkerSpec('predicted_plans', i, Kind.LINE_STRIP, points=points,
                                  scale=(PATH_WIDTH, 0.0, 0.0),
                                  rgba=(*model.colour(plan.agent)[:3], weight)))
    return out


def goal_location(model: VizModel, goal: Goal) -> str | None:
    """The first location a positive literal of the goal names, else None."""
    for literal in goal:
        if literal.positive:
            found = model.graph.locations_in(literal.fact.args)
            if found:
                return found[0]
    return None


def _goal_markers(model: VizModel, scene: Scene) -> list[MarkerSpec]:
    out, labels = [], []
    for i, view in enumerate(scene.goals):
        loc = goal_location(model, view.goal)
        if loc is None or view.agent not in model.humans:
            continue
        p = min(max(float(view.probability), 0.0), 1.0)
        colour = model.colour(view.agent)
        out.append(MarkerSpec('goals', i, Kind.CUBE, _at(model, loc, -0.05),
                              scale=(1.2, 1.2, 0.02), rgba=(*colour[:3], p)))
        stack = sum(1 for v in scene.goals[:i] if goal_location(model, v.goal) == loc)
        labels.append(MarkerSpec('goal_labels', i, Kind.TEXT,
                                 _at(model, loc, 0.3 + 0.2 * stack, (0.0, -0.55)),
                                 scale=(TEXT_HEIGHT * 0.8,) * 3, rgba=(*colour[:3], 1.0),
                                 text=f'{view.agent} {p:.2f}'))
    return out + labels
