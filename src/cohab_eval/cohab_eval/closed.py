"""The ``closed`` protocol: the robot re-plans from its real state at every step.

The live protocol's robot plans once and executes blindly (``cohab_eval.execute``); the
project's ROS graph closes the loop (docs/closed_loop.md): the recognition node re-runs on
every observation and on every step the human is seen idle, the planner re-plans from the
robot's reported state whenever the profiles change, the executor runs the latest plan's
action for the next step. ``episode`` does the same in-process, one step of
``cohab_sim.world.World`` at a time:

1. θ: the human does his observed actions, steps 1..|θ|, the robot NOOPs (as in live).
2. Every later step t, the world in s_{t-1}: the robot has observed the human's actions that
   succeeded, each stamped with its step k (one that failed in the world, or one his
   believed state cannot apply, is not observed: the belief node's rule); he has been idle
   for t - 1 - k_last steps. Recognition with the live settings (``protocol.settings_for``)
   runs on that, ``RecognitionPipeline.run(Ψ, observations, believed state, k_last, idle)``,
   so the profiles' origin is t - 1, now. (The recognition node allows one step of latency
   before it counts a human idle; in-process no observation is late, so none is allowed.)
   The robot's state is its view of the true world (``World.view``); the planning task
   starts there (``GroundTask.with_init``, one task per state, as ``planner_node`` builds
   it from a RobotState). The planner solves T actions from now with the configuration's
   weights (one ``Planner`` per process, the previous solved plan as hint), the robot does
   the plan's first action (NOOP if the solve found no plan, as ``robot_executor`` does).
   A robot action that failed for a resource fluent makes that fluent *lost*: its profile
   is 0 until the robot sees it true again (``cohab_planner.execution``, as the node does).
   A resource the robot has picked up is not picked up again in the episode: its Γ(λ)
   fluents' profiles are 0 in every later solve. This is (9), "every λ is locked at most
   once", kept over the episode rather than one plan, as problem.py means it (the robot
   never relies on the human's predictions for a resource it moved itself). Without it a
   re-plan that holds λ may drop and re-pick it, which (9) allows within one plan: at
   k1/k3 = 0.05 (k1 = 1, k3 = 20) each re-pick earns k3 G^f = 20 for 2 actions, and the
   robot dropped and re-picked until the step limit (goal reached in 0 of 6 sampled
   instances); ``planner_node`` has no such rule.
3. The episode ends when the robot's goal holds or after |θ| + MAX_STEPS_PER_T x T steps.

The human follows his real plan (``Case.human_plan``) exactly, as in ``execute``: he never
re-plans, so an action of his that the robot's moves made fail stays failed. The first solve
is the live protocol's problem itself (``protocol.planning_problem``), so the closed loop's
first plan is live's plan. Recognition outputs are cached per (observation list, idle):
the configurations of one instance share them while the human does the same things.

Row metrics (``configs.ROW_FIELDS``): C = the cost of the actions the robot did (every
attempted one, failed ones included); U and S = those of the first plan (as live: the plan
the robot started with); F = an actual conflict during the episode (``execute.Recorder``,
the open loop's rule); conflicts, robot_failed as there; robot_goal = the goal held at the
end; status = the first solve's status, solve_s = the planner time of every solve of the
episode, recognition_s = the time of every recognition the episode used (a cached one
counted at the time it took); real_rank and real_posterior = the first recognition's. If
the first solve finds no plan (INFEASIBLE), the episode goes on (the robot NOOPs until a
later step's solve finds one) and its C, F and robot_goal are written, but the report
leaves the row out of every mean as it does any unsolved row. Only the configurations
``configs.CLOSED_CONFIGS`` run: k1/k3 = 0.5 at T = 16, 13 and 10 (about 20 solves an
episode: the five CP-SAT configurations would take about 230 s for the 360 instances with 2
jobs (an estimate from a sample), these three 142 s); ``closed_rows`` takes any others.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from cohab_core.execution import Outcome as Status
from cohab_core.execution import RobotStatus
from cohab_core.human import Observation
from cohab_core.profile import ProfileSet
from cohab_core.task import Fact, GroundTask, Operator, State
from cohab_planner.execution import forget_fluents, lost_fluents, perceived
from cohab_planner.problem import PlanningProblem
from cohab_planner.result import PlanResult
from cohab_planner.solve import ENCODINGS, Planner
from cohab_recognition.benchmark import Instance
from cohab_recognition.pipeline import RecognitionPipeline
from cohab_sim.world import StepRecord, World

from .configs import CLOSED_CONFIGS, CONFIGS, K2, Config
from .execute import Execution, Recorder
from .metrics import expected
from .protocol import Case, RobotSide, planning_problem, settings_for

MAX_STEPS_PER_T = 3
"""An episode lasts at most |θ| + MAX_STEPS_PER_T x T steps."""
MAX_TASKS = 256
"""Robot tasks from a state kept per process (their state graphs serve later solves)."""

_TASKS: dict[tuple[int, State], GroundTask] = {}
_OWNERS: dict[int, dict[Fact, str]] = {}


def task_from(base: GroundTask, state: State) -> GroundTask:
    """The robot's task from ``state``: one object per state, so its state graph is reused."""
    if state == base.init:
        return base
    key = (id(base), state)
    task = _TASKS.get(key)
    if task is None:
        if len(_TASKS) >= MAX_TASKS:
            _TASKS.pop(next(iter(_TASKS)))
        task = _TASKS[key] = base.with_init(state)
    return task


def _owners(base: GroundTask, robot: RobotSide) -> dict[Fact, str]:
    """The fluents of Γ(λ) of the robot's task, with their λ (ξ)."""
    owners = _OWNERS.get(id(base))
    if owners is None:
        influenced = robot.resources.influenced
        owners = _OWNERS[id(base)] = {f: r for f in base.facts if (r := influenced(f))}
    return owners


class Recognition:
    """The live recognition of one instance's human, cached per (observation list, idle)."""

    def __init__(self, instance: Instance, robot: RobotSide) -> None:
        self.instance = instance
        self.pipeline = RecognitionPipeline(instance.task, robot.resources, instance.agent,
                                            settings_for('live', robot))
        self._cache: dict[tuple[tuple[Observation, ...], int], tuple[ProfileSet, float]] = {}

    @property
    def runs(self) -> int:
        """Recognitions run so far (cache misses)."""
        return len(self._cache)

    def profiles(self, observations: Sequence[Observation], believed: State,
                 idle: int) -> tuple[ProfileSet, float]:
        """The profiles after ``observations`` and ``idle`` idle steps, and their time in s.

        ``believed``: the human's state after the observations (his task's state). The
        profiles' origin is the last observation's step + ``idle``.
        """
        key = (tuple(observations), idle)
        found = self._cache.get(key)
        if found is None:
            step = observations[-1].step if observations else 0
            out = self.pipeline.run(self.instance.hypotheses, observations,
                                    self.instance.task.facts_of(believed), step, idle)
            found = self._cache[key] = (out.profiles, out.seconds)
        return found


@dataclass(frozen=True)
class Episode:
    """One closed-loop episode: each step's solve, the robot's actions, the record."""

    start: int
    """|θ|: the robot's first action is at step start + 1."""
    first_problem: PlanningProblem
    plans: tuple[PlanResult, ...]
    """The solve of each robot step, in step order (plans[i]: step start + i + 1)."""
    profiles: tuple[ProfileSet, ...]
    """The profiles each solve planned with (origin: its step - 1)."""
    actions: tuple[Operator | None, ...]
    """What the robot did at each of those steps (None: NOOP)."""
    execution: Execution
    recognition_s: float

    @property
    def first(self) -> PlanResult:
        """The first solve (the live protocol's plan)."""
        return self.plans[0]

    @property
    def cost(self) -> float:
        """C: the cost of the robot's attempted actions."""
        return math.fsum(op.cost for op in self.actions if op is not None)

    @property
    def solve_s(self) -> float:
        """The planner time of the episode."""
        return math.fsum(p.seconds for p in self.plans)


def _operator(plan: PlanResult) -> Operator | None:
    """A plan's first action (None: NOOP, or no plan)."""
    return plan.steps[0] if plan.solved and plan.steps else None


def episode(instance: Instance, case: Case, robot: RobotSide, config: Config, world: World,
            planner: Planner, recognition: Recognition, time_limit: float = 60.0) -> Episode:
    """Run one closed-loop episode of ``case`` under ``config`` (module docstring)."""
    human, me = instance.agent, robot.agent
    base = case.task  # the robot's task from its problem file (live's)
    first_problem = planning_problem(case, robot, config)
    T = first_problem.horizon
    xi = first_problem.xi_mask
    owners = _owners(base, robot)
    world.reset()
    recorder = Recorder(world, me)
    observations: list[Observation] = []
    believed = instance.task.init

    def step(robot_op: Operator | None) -> StepRecord:
        nonlocal believed
        t = world.current_step + 1
        human_op = case.human_plan[t - 1] if t <= len(case.human_plan) else None
        actions = {} if human_op is None else {human: human_op}
        if robot_op is not None:
            actions[me] = robot_op
        record = world.step(actions)
        recorder.add(record)
        if (human_op is not None and record.outcome(human).succeeded
                and human_op.applicable(believed)):
            observations.append(Observation(human, human_op.schema, human_op.args, t))
            believed = human_op.apply(believed)
        return record

    for _ in range(case.robot_start):
        step(None)
    plans: list[PlanResult] = []
    used_profiles: list[ProfileSet] = []
    actions: list[Operator | None] = []
    lost: set[Fact] = set()
    used: set[Fact] = set()  # Γ(λ) fluents of every λ the robot has locked (picked up)
    hint: PlanResult | None = None
    encoding = 'auto'  # then the first solve's choice
    seconds = 0.0
    limit = case.robot_start + MAX_STEPS_PER_T * T
    while world.current_step < limit and not world.reached(me):
        now = world.current_step
        seen = base.state_of(world.view(me))
        lost = perceived(lost, base, seen)
        if plans:
            k = observations[-1].step if observations else 0
            profiles, took = recognition.profiles(observations, believed, now - k)
            seconds += took
            # ξ bits of the initial state are not read (problem.py: y_{f,0} = 0 for f in ξ)
            state = (seen & ~xi) | (base.init & xi)
            if profiles.origin_step != now:  # the recognition's origin is now: no copy
                profiles = profiles.rebased(now, T + 1)
            profiles = forget_fluents(profiles, lost | used)
            problem = PlanningProblem(task_from(base, state), T, profiles,
                                      robot.resources, me, first_problem.weights, 'custom')
        else:
            seconds += case.recognition_s
            problem = first_problem
        result = planner.solve(problem, encoding=encoding, workers=1, time_limit=time_limit,
                               hint=hint)
        if result.encoding in ENCODINGS:
            encoding = result.encoding
        if result.solved:
            hint = result
        plans.append(result)
        used_profiles.append(problem.profiles)
        op = _operator(result)
        actions.append(op)
        out = step(op).outcome(me)
        mine = {r for r, who in world.holders().items() if who == me}
        used |= {f for f, r in owners.items() if r in mine}
        if not out.succeeded:
            status = RobotStatus(me, now + 1, (), out.action, out.args, Status.FAILED,
                                 out.reason)
            lost |= lost_fluents(base, robot.resources, status, base.state_of(world.view(me)))
    return Episode(case.robot_start, first_problem, tuple(plans), tuple(used_profiles),
                   tuple(actions), recorder.execution(human), seconds)


def closed_rows(instance: Instance, case: Case, robot: RobotSide, world: World,
                planner: Planner, configs: Sequence[Config] | None = None,
                time_limit: float = 60.0) -> list[dict[str, Any]]:
    """The result rows of one instance under ``closed``, one per configuration."""
    if configs is None:
        configs = [c for c in CONFIGS if c.name in CLOSED_CONFIGS]
    recognition = Recognition(instance, robot)
    rows = []
    for config in configs:
        if config.optimal:
            continue
        run = episode(instance, case, robot, config, world, planner, recognition, time_limit)
        problem, first = run.first_problem, run.first
        row: dict[str, Any] = {
            'instance': case.name, 'psi': case.psi, 'obs': case.obs, 'protocol': case.protocol,
            'config': config.name, 'T': problem.horizon, 'k1': problem.weights.k1, 'k2': K2,
            'k3': config.k3, 'status': first.status, 'C': run.cost, 'U': None, 'S': None,
            'F': int(run.execution.actual_conflict), 'conflicts': len(run.execution.conflicts),
            'robot_failed': int(bool(run.execution.failures)),
            'robot_goal': int(run.execution.robot_goal), 'solve_s': run.solve_s,
            'recognition_s': run.recognition_s, 'real_rank': case.real_rank,
            'real_posterior': case.real_posterior}
        if first.solved:
            index = {op: k for k, op in enumerate(problem.operators)}
            quality = expected(problem, [None if op is None else index[op]
                                         for op in first.steps])
            row.update(U=quality.U, S=quality.S)
        rows.append(row)
    return rows
