"""The ``closed`` protocol: the robot re-plans from its real state at every step.

The live protocol's robot plans once and executes blindly (``cohab_eval.execute``); the
project's ROS graph closes the loop (docs/closed_loop.md). ``closed_rows`` runs that loop
in-process on the lockstep clock, with the graph's own cores (``cohab_eval.episode``: the
belief, the recognition pipeline, ``cohab_planner.replanning.Replanner``, the world):

1. θ: the human does his observed actions, steps 1..|θ|, the robot NOOPs and does not plan
   (as in live);
2. from step |θ| on the robot re-plans at every step from its view of the true world, with
   the profiles of a recognition at that step (θ and the human's later observed actions,
   idle steps counted) and the configuration's weights and T, and does its plan's first
   action;
3. the episode ends when every goal holds, or after |θ| + MAX_STEPS_PER_T x T steps.

The human follows his real plan (``Case.human_plan``) as a script, as in ``execute``: he never
re-plans, so an action of his that the robot's moves made fail stays failed. The first plan is
the live protocol's (same recognition, same problem).

Row metrics (``configs.ROW_FIELDS``): C = the cost of the actions the robot did (every
attempted one, failed ones included); U and S = those of the first plan (as live: the plan
the robot started with); F = an actual conflict during the episode; conflicts, robot_failed as
there; robot_goal = the goal held at the end; status = the first solve's status, solve_s = the
planner time of the episode, recognition_s = the recognition time; real_rank and
real_posterior = the first recognition's; and the regret against the clairvoyant robot
(``cohab_planner.clairvoyant``: the cheapest conflict-free plan given what the human did,
earliest goal among those): goal_step (the robot's goal step after its start, empty on a
miss), best_C and best_goal_step (the clairvoyant's), regret_steps and regret_cost (empty on
a miss). Only the configurations ``configs.CLOSED_CONFIGS`` run by default: k1/k3 = 0.5 at
T = 16, 13 and 10.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from cohab_belief.belief import HumanBelief
from cohab_planner.problem import PlanningProblem
from cohab_planner.replanning import PlanSettings, Replanner
from cohab_planner.solve import Planner
from cohab_recognition.benchmark import Instance
from cohab_recognition.pipeline import RecognitionPipeline
from cohab_sim.human_model import HumanModel
from cohab_sim.world import World

from .configs import CLOSED_CONFIGS, CONFIGS, K2, Config
from .episode import EpisodeResult, EpisodeSetup, run_episode
from .execute import Execution, Recorder
from .metrics import expected
from .protocol import Case, RobotSide, planning_problem, settings_for

MAX_STEPS_PER_T = 3
"""An episode lasts at most |θ| + MAX_STEPS_PER_T x T steps."""


def episode(instance: Instance, case: Case, robot: RobotSide, config: Config, world: World,
            planner: Planner, time_limit: float = 60.0
            ) -> tuple[EpisodeResult, PlanningProblem, Execution]:
    """Run one closed-loop episode of ``case`` under ``config``: result, first problem, record."""
    first = planning_problem(case, robot, config)
    human = instance.agent
    model = HumanModel(human, world.planning_task(human), world.resources,
                       script=case.human_plan)
    belief = HumanBelief(human, instance.problem, {}, instance.task, instance.hypotheses)
    pipeline = RecognitionPipeline(instance.task, robot.resources, human,
                                   settings_for('live', robot))
    replanner = Replanner(case.task, robot.resources, robot.agent,
                          PlanSettings('custom', first.horizon, first.weights),
                          planner=planner, time_limit=time_limit, workers=1)
    world.reset()
    recorder = Recorder(world, robot.agent)
    setup = EpisodeSetup(world, {human: model}, {human: belief}, {human: pipeline}, replanner,
                         case.robot_start + MAX_STEPS_PER_T * first.horizon, case.robot_start,
                         on_step=recorder.add)
    result = run_episode(setup)
    execution = dataclasses.replace(recorder.execution(human),
                                    robot_goal=result.final[robot.agent],
                                    human_goal=result.final[human])
    return result, first, execution


def closed_rows(instance: Instance, case: Case, robot: RobotSide, world: World,
                planner: Planner, configs: Sequence[Config] | None = None,
                time_limit: float = 60.0) -> list[dict[str, Any]]:
    """The result rows of one instance under ``closed``, one per configuration."""
    if configs is None:
        configs = [c for c in CONFIGS if c.name in CLOSED_CONFIGS]
    rows = []
    for config in configs:
        if config.optimal:
            continue
        run, problem, execution = episode(instance, case, robot, config, world, planner,
                                          time_limit)
        plans = run.plans.get(case.robot_start, [])
        first = plans[-1].result if plans else None
        best, regret = run.best, run.regret
        goal = (None if run.robot_goal_step is None
                else run.robot_goal_step - case.robot_start)
        row: dict[str, Any] = {
            'instance': case.name, 'psi': case.psi, 'obs': case.obs, 'protocol': case.protocol,
            'config': config.name, 'T': problem.horizon, 'k1': problem.weights.k1, 'k2': K2,
            'k3': config.k3, 'status': first.status if first else 'UNKNOWN',
            'C': run.attempted_cost,
            'U': None, 'S': None, 'F': int(execution.actual_conflict),
            'conflicts': len(execution.conflicts),
            'robot_failed': int(bool(execution.failures)),
            'robot_goal': int(execution.robot_goal), 'solve_s': run.solve_s,
            'recognition_s': run.recognition_s, 'real_rank': case.real_rank,
            'real_posterior': case.real_posterior, 'goal_step': goal,
            'best_C': None if best is None else best.cost,
            'best_goal_step': None if best is None else best.goal_step,
            'regret_steps': regret.steps, 'regret_cost': regret.cost}
        if first is not None and first.solved:
            index = {op: k for k, op in enumerate(problem.operators)}
            quality = expected(problem, [None if op is None else index[op]
                                         for op in first.steps])
            row.update(U=quality.U, S=quality.S)
        rows.append(row)
    return rows
