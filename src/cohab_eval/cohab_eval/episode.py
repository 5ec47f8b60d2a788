"""One closed-loop episode in-process, on the lockstep clock: what ``sim --clock lockstep`` runs.

The graph's nodes, called in the order the lockstep clock makes them run (docs/closed_loop.md):
at every clock step k (the world in s_k, k = 0 first)

1. the world has published step k: each human's successful non-NOOP action of step k is an
   observation (``cohab_belief``'s ``HumanBelief.observe``), the robot's state s_k and last
   outcome a RobotStatus (``Replanner.observe``); each simulated human has been told how his
   action went and chose his action for step k + 1 (``HumanModel``);
2. recognition, once per clock step, of every human: θ = his observations, ``idle`` = k minus
   the step of his last one (on the lockstep clock nothing arrives late), the profiles of all
   humans merged, origin k;
3. the planner re-plans from s_k with them (``Replanner.replan``); while it asks a human
   something, the human answers at once (``HumanModel.answer``; on yes he chooses his
   action for step k + 1 again) and, every request answered, it re-plans;
4. the robot's action for step k + 1 is the final plan's first step (NOOP while there is no
   runnable plan, or before ``robot_start``), and the world applies step k + 1.

It stops once every goal holds (the robot's and the humans') or after ``max_steps`` steps.
The result keeps each step's record, the plans, the robot's goal step and the cost of its
attempted actions, and the regret against the clairvoyant robot (``cohab_planner.clairvoyant``
on ``cohab_sim.actual``'s profiles of what the humans did).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.execution import Outcome as Status
from cohab_core.execution import RobotStatus
from cohab_core.human import Observation
from cohab_core.names import load_agent_task
from cohab_core.profile import ProfileSet
from cohab_core.scenario import Scenario
from cohab_core.task import Operator
from cohab_core.world_step import StepRecord
from cohab_planner.clairvoyant import Clairvoyant, Regret, clairvoyant, regret
from cohab_planner.replanning import Replan, Replanner, resolve_settings
from cohab_recognition.pipeline import (
    RecognitionPipeline,
    RecognitionSettings,
    scenario_pipelines,
)
from cohab_recognition.profiles import merge
from cohab_sim.actual import actual_profiles, human_timeline
from cohab_sim.human_model import HumanModel
from cohab_sim.world import World, parse_fault

MAX_ROUNDS = 8
"""Negotiation rounds (ask, answer, re-plan) at most per clock step."""


@dataclass
class EpisodeSetup:
    """What an episode runs: the world, simulated humans, beliefs, recognition, planner."""

    world: World
    humans: Mapping[str, HumanModel]
    beliefs: Mapping[str, HumanBelief]
    pipelines: Mapping[str, RecognitionPipeline]
    replanner: Replanner
    max_steps: int
    robot_start: int = 0
    """The robot does NOOP (and does not plan) until this step (the evaluation's θ)."""
    on_step: Callable[[StepRecord], None] | None = None
    """Called with each step's record right after the world applied it."""


@dataclass
class EpisodeResult:
    """What happened in one episode."""

    records: list[StepRecord] = field(default_factory=list)
    plans: dict[int, list[Replan]] = field(default_factory=dict)
    """Clock step k -> the re-plans made at k (the last one is acted on at k + 1)."""
    profiles: dict[int, ProfileSet] = field(default_factory=dict)
    robot_goal_step: int | None = None
    goals_reached: dict[str, int] = field(default_factory=dict)
    """Agent -> the first step its goal held."""
    final: dict[str, bool] = field(default_factory=dict)
    """Agent -> whether its goal held when the episode ended."""
    cost: float = 0.0
    """Σ C_a of the robot's executed actions (those that succeeded)."""
    attempted_cost: float = 0.0
    """Σ C_a of the robot's attempted (non-NOOP) actions, failed ones included."""
    recognition_s: float = 0.0
    solve_s: float = 0.0
    best: Clairvoyant | None = None
    regret: Regret = field(default_factory=lambda: Regret(None, None))

    @property
    def conflicts(self) -> list:
        """Every actual conflict of the episode."""
        return [c for r in self.records for c in r.conflicts]

    def robot_actions(self, robot: str) -> list[Operator | str | None]:
        """Per step, the robot's outcome label."""
        return [r.outcome(robot).label for r in self.records]


class Episode:
    """Runs an :class:`EpisodeSetup` step by step (module docstring)."""

    def __init__(self, setup: EpisodeSetup) -> None:
        self.setup = setup
        self.world = setup.world
        self.robot = self.world.robot
        self.result = EpisodeResult()
        self._decided: dict[str, Operator | None] = {}
        self._plan: Replan | None = None

    def _decide(self, agent: str) -> None:
        step = self.world.current_step + 1
        self._decided[agent] = self.setup.humans[agent].next_action(self.world.state, step)

    def _recognise(self, clock: int) -> ProfileSet:
        outputs = []
        for agent, pipeline in self.setup.pipelines.items():
            belief = self.setup.beliefs[agent]
            out = pipeline.run(belief.hypotheses, belief.observations, belief.believed_facts(),
                               belief.step, clock - belief.step)
            self.result.recognition_s += out.seconds
            outputs.append(out.profiles)
        return merge(outputs)

    def _settle(self, clock: int, profiles: ProfileSet) -> Replan:
        replanner = self.setup.replanner
        plans = self.result.plans.setdefault(clock, [])
        plan = replanner.replan(profiles)
        plans.append(plan)
        for _ in range(MAX_ROUNDS):
            if not plan.asked:
                break
            for request in plan.asked:
                human = self.setup.humans.get(request.agent)
                if human is None:
                    continue
                answer = human.answer(request)
                replanner.answer(request, answer.accepted)
                if answer.accepted:
                    self._decide(request.agent)
            plan = replanner.replan(profiles)
            plans.append(plan)
        self.result.solve_s += math.fsum(p.result.seconds for p in plans)
        return plan

    def _robot_status(self, record: StepRecord | None) -> RobotStatus:
        facts = self.world.view(self.robot)
        if record is None:
            return RobotStatus(self.robot, 0, facts)
        out = record.outcome(self.robot)
        return RobotStatus(self.robot, record.step, facts, out.action, out.args,
                           Status.SUCCEEDED if out.succeeded else Status.FAILED, out.reason)

    def _at_clock(self, record: StepRecord | None) -> None:
        """Steps 1-3 of the module docstring at the clock the world is at."""
        clock = self.world.current_step
        self.setup.replanner.observe(self._robot_status(record))
        for agent in self.setup.humans:
            self._decide(agent)
        if clock < self.setup.robot_start:  # recognition is needed once the robot plans
            self._plan = None
            return
        profiles = self._recognise(clock)
        self.result.profiles[clock] = profiles
        self._plan = self._settle(clock, profiles)

    def _robot_action(self) -> Operator | None:
        plan = self._plan
        if plan is None or not plan.result.solved or not plan.result.steps:
            return None
        return plan.result.steps[0]

    def _done(self) -> bool:
        world = self.world
        return all(world.reached(a) for a in world.agents)

    def run(self) -> EpisodeResult:
        """The whole episode, then the clairvoyant comparison."""
        world, result = self.world, self.result
        world.reset()
        self._at_clock(None)
        while world.current_step < self.setup.max_steps and not self._done():
            actions: dict[str, Operator | None] = dict(self._decided)
            robot_op = self._robot_action()
            actions[self.robot] = robot_op
            record = world.step(actions)
            result.records.append(record)
            if self.setup.on_step is not None:
                self.setup.on_step(record)
            if robot_op is not None:
                result.attempted_cost += robot_op.cost
                if record.outcome(self.robot).succeeded:
                    result.cost += robot_op.cost
            for agent, human in self.setup.humans.items():
                out = record.outcome(agent)
                human.outcome(out.succeeded)
                if out.succeeded and not out.noop:
                    self.setup.beliefs[agent].observe(
                        Observation(agent, out.action, out.args, record.step))
            for agent in world.agents:
                if agent not in result.goals_reached and world.reached(agent):
                    result.goals_reached[agent] = record.step
            self._at_clock(record)
        result.final = {a: world.reached(a) for a in world.agents}
        result.robot_goal_step = result.goals_reached.get(self.robot)
        if result.robot_goal_step is None and world.reached(self.robot):
            result.robot_goal_step = 0
        self._compare()
        return result

    def _compare(self) -> None:
        """The clairvoyant robot on what the humans did, and the regret."""
        world, result = self.world, self.result
        replanner = self.setup.replanner
        start = self.setup.robot_start
        done = [{o.agent: o.submitted if o.succeeded else None for o in r.outcomes
                 if o.agent in world.humans} for r in result.records]
        timeline = human_timeline(world, done)
        T = replanner.settings.horizon
        longest = max(T, self.setup.max_steps - start)
        profiles = actual_profiles(world, timeline, start, longest + 1)
        result.best = clairvoyant(replanner.task, replanner.resources, self.robot, profiles, T,
                                  max_horizon=longest)
        goal = None if result.robot_goal_step is None else result.robot_goal_step - start
        result.regret = regret(goal, result.cost, result.best)


def run_episode(setup: EpisodeSetup) -> EpisodeResult:
    """Run one episode (module docstring)."""
    return Episode(setup).run()


def scenario_episode(scenario: Scenario, *, behaviour: str | None = None,
                     horizon: int | None = None, real_goal: str | None = None,
                     accept: str = 'yes', seed: int = 0, steps: int = 30,
                     faults: tuple[str, ...] = (), workers: int = 1,
                     settings: RecognitionSettings | None = None) -> EpisodeSetup:
    """The episode ``sim SCENARIO`` runs, in-process (its options, the same defaults).

    The first human gets ``real_goal``; every human answers negotiation by ``accept`` with
    ``seed``; each simulated human plans on a replica of the world, as ``human_sim`` does.
    """
    world = World(scenario, faults=[parse_fault(f) for f in faults], seed=seed)
    replica = World(scenario)
    humans = {}
    for i, spec in enumerate(scenario.humans):
        goal = real_goal if i == 0 and real_goal else None
        humans[spec.agent] = HumanModel.for_world(replica, spec.agent, goal=goal,
                                                  accept=accept, seed=seed)
    beliefs = load_beliefs(scenario)
    pipelines = scenario_pipelines(scenario, settings or RecognitionSettings.of_scenario(scenario),
                                   beliefs)
    robot = scenario.robot
    plan = resolve_settings(scenario.parameters, behaviour=behaviour, horizon=horizon,
                            where=str(scenario.path))
    replanner = Replanner(load_agent_task(scenario, robot), scenario.resources, robot.agent, plan,
                          workers=workers)
    return EpisodeSetup(world, humans, beliefs, pipelines, replanner, steps)
