"""An instance prepared under one of the open-loop protocols, and its planning problem per config.

Both protocols recognise the human's goal from θ (his observed actions, known a priori), take
the predicted plans of every goal of Ψ weighted by l(π), and turn them into resource profiles;
they differ in *when* the robot plans and in how the profiles read the predicted states
(docs/evaluation.md lists every difference from the paper's text):

- ``live`` (the graph's semantics): θ has happened; the recognition settings are the robot
  scenario's ``parameters`` (``RecognitionSettings.of_scenario``), the profiles start at the
  latest observation (origin = |θ|, the live step convention of ``cohab_core.profile``), the
  robot plans T actions from now, and in execution it starts after θ. Weights k1, k2, k3, ε
  of the configuration; no demand cost.
- ``paper`` (the authors' released evaluation code): θ is the first steps of each predicted
  plan, which starts at the human's initial state; the goal posterior and the one plan per
  goal of ``posterior``: the authors' (``pipss``, :mod:`cohab_eval.pipss`, the default; a
  plan embedding θ) or ``cohab_recognition``'s (``fast``, ``exact``; θ then an optimal
  continuation); profiles with the ``paper`` convention of ``cohab_recognition.profiles``
  (usage in s_{t+1}, fluents in s_t, a carried medkit is where its holder is); the robot's
  plan starts at that same step 0 and has T - 1 actions (their T counts time points
  0..T-1); 0.01 per step on each resource fluent the robot's own state holds
  (``Weights.placed_cost``). The robot's problem is read in the instance's domain
  (:mod:`cohab_eval.robot_model`).

The human's real plan, for execution, is θ followed by the first optimal plan A* finds
for the real goal from the state θ leads to.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from cohab_core.cache import IdentityCache
from cohab_core.errors import EvaluationError
from cohab_core.pddl import Problem, ground_problem
from cohab_core.profile import ProfileSet
from cohab_core.scenario import AgentSpec, ResourceSpec, Scenario, load_scenario, resolve
from cohab_core.search import astar
from cohab_core.task import Goal, GroundTask, Operator, goal_name
from cohab_core.transition import run_plan
from cohab_planner.problem import PlanningProblem, Weights
from cohab_recognition.benchmark import Instance
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_recognition.prediction import GoalPrediction, WeightedPlan
from cohab_recognition.profiles import resource_profiles
from cohab_sim.world import World

from .configs import EPSILON, K2, PLACED_COST, POSTERIORS, PROTOCOLS, Config, horizon
from .instances import WORLD
from .pipss import pipss_posterior, pipss_predictions, rank_of
from .robot_model import robot_problem as read_robot_problem

T = TypeVar('T')


@dataclass(frozen=True)
class RobotSide:
    """The robot's side of an instance set: its scenario, problem and domain files, Λ, Γ.

    ``paper_robot``: the scenario is the bundled paper world's (``robot_model``).
    """

    scenario: Scenario
    agent: str
    problem: Path
    resources: ResourceSpec
    domain: Path
    paper_robot: bool = False
    method: str | None = None
    """The recognition method of the live protocols (None: the scenario's)."""


def robot_side(path: str | Path, method: str | None = None) -> RobotSide:
    """The robot side from a scenario (file, folder or bundled name) that has a robot."""
    scenario = load_scenario(path)
    if scenario.robot is None:
        raise EvaluationError(f'{scenario.path}: the scenario has no robot')
    if not scenario.resources.objects:
        raise EvaluationError(f'{scenario.path}: the scenario declares no resources')
    bundled = Path(scenario.path).resolve() == resolve(WORLD).resolve()
    return RobotSide(scenario, scenario.robot.agent, Path(scenario.robot.problem),
                     scenario.resources, Path(scenario.robot.domain), bundled, method)


_PROBLEMS: dict[tuple[str, Path], Problem] = {}
_TASKS: dict[tuple[str, Path], GroundTask] = {}
KEPT = 8
"""Entries each cache of this module keeps (one instance set uses one)."""
_OPTIMAL: IdentityCache[tuple[Operator, ...]] = IdentityCache(KEPT)


def _cached(store: dict, key: object, make: Callable[[], T]) -> T:
    """``store[key]``, made once; the store is emptied past KEPT entries."""
    if key not in store:
        if len(store) > KEPT:
            store.clear()
        store[key] = make()
    return store[key]


def _robot_key(instance: Instance, robot: RobotSide) -> tuple[str, Path]:
    return (instance.folder / 'domain.pddl').read_text(), robot.problem


def robot_problem(instance: Instance, robot: RobotSide) -> Problem:
    """The robot's problem read in the instance's domain (``robot_model``), cached."""
    return _cached(_PROBLEMS, _robot_key(instance, robot), lambda: read_robot_problem(
        robot.problem, robot.domain, robot.paper_robot, instance.domain))


def robot_task(instance: Instance, robot: RobotSide) -> GroundTask:
    """The robot's task in the instance's domain (grounded once per domain text and problem)."""
    return _cached(_TASKS, _robot_key(instance, robot),
                   lambda: ground_problem(robot_problem(instance, robot)))


def optimal_plan(task: GroundTask) -> tuple[Operator, ...]:
    """The robot's cost-optimal plan ignoring the human (table 2's "Optimal"), cached."""
    def search() -> tuple[Operator, ...]:
        found = astar(task, task.goal)
        if not found.solved:
            raise EvaluationError(f'the robot goal {goal_name(task.goal)} is unreachable')
        return tuple(found.plans[0])
    return _OPTIMAL.get_or_make(task, search)


_WORLDS: dict[tuple, World] = {}


def world_of(instance: Instance, robot: RobotSide) -> World:
    """The true world of the instance's human and the robot, real goal set (cached per set).

    Instances of one generated set share their domain and template up to the goal, so
    one world (grounded once) serves them all; ``World.reset`` starts each episode.
    """
    key = ((instance.folder / 'domain.pddl').read_text(),
           (instance.folder / 'template.pddl').read_text(), robot.problem, instance.agent)
    world = _WORLDS.get(key)
    if world is None:
        if len(_WORLDS) > 8:
            _WORLDS.clear()
        domain = instance.folder / 'domain.pddl'
        template = instance.folder / 'template.pddl'
        scenario = Scenario(f'instance {instance.folder.name}', template,
                            (AgentSpec(instance.agent, domain, template),),
                            AgentSpec(robot.agent, domain, robot.problem), robot.resources, {})
        world = _WORLDS[key] = World(scenario, problems={
            instance.agent: instance.problem, robot.agent: robot_problem(instance, robot)})
    if instance.real_goal is not None:
        world.set_goal(instance.agent, instance.real_goal)
    return world


@dataclass(frozen=True)
class Case:
    """One instance under one protocol: profiles, the robot's task and start, the truth."""

    name: str
    protocol: str
    psi: int
    obs: int
    profiles: ProfileSet
    task: GroundTask
    robot_start: int
    human_plan: tuple[Operator, ...]
    recognition_s: float
    real_rank: int | None
    real_posterior: float | None


def human_plan(instance: Instance, real: Goal) -> tuple[Operator, ...]:
    """θ, then the first optimal plan for the real goal from the state θ leads to."""
    task = instance.task
    observed = [task.operator(o.action, o.args) for o in instance.observations]
    if any(op is None for op in observed):
        raise EvaluationError(f'{instance.folder}: an observed action is not an action of '
                              "the human's task")
    run = run_plan(observed, task.init)
    if not run.ok:
        raise EvaluationError(f'{instance.folder}: the observations do not apply in order from '
                              'the initial state')
    rest = astar(task, real, init=run.final)
    if not rest.solved:
        raise EvaluationError(f'{instance.folder}: the real goal {goal_name(real)} is '
                              'unreachable after the observations')
    return (*observed, *rest.plans[0])


def check_posterior(posterior: str) -> str:
    """The posterior must be one of POSTERIORS."""
    if posterior not in POSTERIORS:
        raise EvaluationError(f'unknown posterior {posterior!r} (known: '
                              f'{", ".join(POSTERIORS)})')
    return posterior


def settings_for(protocol: str, robot: RobotSide, method: str = 'fast') -> RecognitionSettings:
    """Recognition settings: the scenario's (live) or ``method`` with one plan per goal (paper).

    The paper protocol predicts every goal (plausibility 0), as the authors' code does.
    """
    if protocol == 'paper':
        return RecognitionSettings(method=method, beta=1.0, max_plans_per_goal=1,
                                   plausibility=0.0)
    return RecognitionSettings.of_scenario(robot.scenario, **(
        {'method': robot.method} if robot.method else {}))


def _paper_recognition(instance: Instance, robot: RobotSide, posterior: str,
                       ) -> tuple[list[GoalPrediction], int | None, float | None]:
    """The paper protocol's predictions from s_0 (θ first), the real goal's rank and posterior."""
    task = instance.task
    theta = [task.operator(o.action, o.args) for o in instance.observations]
    real = goal_name(instance.real_goal) if instance.real_goal is not None else ''
    if posterior == 'pipss':
        goals = pipss_posterior(task, instance.hypotheses, theta)
        found = next((g.posterior for g in goals if g.name == real), None)
        return pipss_predictions(task, goals), rank_of(goals, real), found
    pipeline = RecognitionPipeline(task, robot.resources, instance.agent,
                                   settings_for('paper', robot, posterior))
    out = pipeline.run(instance.hypotheses, instance.observations)
    predictions = [GoalPrediction(g.goal, g.posterior, tuple(
        WeightedPlan((*theta, *p.actions), task.init, p.weight) for p in g.plans),
        g.complete) for g in out.predictions]
    found = next((g.posterior for g in out.posterior if g.name == real), None)
    return predictions, out.rank_of(real), found


def prepare(instance: Instance, robot: RobotSide, protocol: str,
            posterior: str = 'pipss') -> Case:
    """Recognise, predict and build the profiles of ``instance`` under ``protocol``.

    ``posterior``: the paper protocol's (POSTERIORS); the others use the scenario's settings.
    """
    if protocol not in PROTOCOLS:
        raise EvaluationError(f'unknown protocol {protocol!r} (known: {", ".join(PROTOCOLS)})')
    check_posterior(posterior)
    if instance.real_goal is None:
        raise EvaluationError(f'{instance.folder}: no real_hyp.dat (execution needs the real '
                              'goal)')
    start = time.perf_counter()
    real = goal_name(instance.real_goal)
    if protocol == 'paper':
        predictions, rank, found = _paper_recognition(instance, robot, posterior)
        profiles = resource_profiles(instance.task, robot.resources, instance.agent,
                                     predictions, 0, convention='paper')
    else:
        pipeline = RecognitionPipeline(instance.task, robot.resources, instance.agent,
                                       settings_for(protocol, robot))
        out = pipeline.run(instance.hypotheses, instance.observations)
        profiles = out.profiles
        rank = out.rank_of(real)
        found = next((g.posterior for g in out.posterior if g.name == real), None)
    seconds = time.perf_counter() - start
    return Case(instance.folder.name, protocol, len(instance.hypotheses),
                len(instance.observations), profiles,
                robot_task(instance, robot),
                0 if protocol == 'paper' else len(instance.observations),
                human_plan(instance, instance.real_goal), seconds, rank, found)


def config_horizon(case: Case, config: Config) -> int:
    """T of ``config`` in the case's world (``configs.horizon``: the paper's slack)."""
    return horizon(config.T, len(optimal_plan(case.task)))


def planning_problem(case: Case, robot: RobotSide, config: Config) -> PlanningProblem:
    """The robot's problem of ``config`` for ``case`` (horizon and weights per protocol)."""
    paper = case.protocol == 'paper'
    weights = Weights(k1=config.k1, k2=K2, k3=config.k3, epsilon=EPSILON,
                      placed_cost=PLACED_COST if paper else 0.0)
    T = config_horizon(case, config)
    return PlanningProblem(case.task, T - 1 if paper else T, case.profiles, robot.resources,
                           robot.agent, weights, 'custom')
