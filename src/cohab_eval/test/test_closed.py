"""The ``closed`` protocol: re-planning every step from the robot's real state.

On nine generated instances (|Ψ| = 2, 5, 8 x 1, 3, 5 observations) at k1/k3 = 0.5, T = 16
(``configs.FIGURES``), each with a fresh ``Planner`` so that the first closed-loop solve and
the live protocol's solve start alike.
"""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass
from pathlib import Path

import cohab_eval.cli as cli
import cohab_eval.closed as closed
import cohab_eval.instances as instances
import cohab_eval.protocol as protocol
import pytest
from cohab_core.profile import ProfileSet
from cohab_core.task import Operator
from cohab_eval.configs import CLOSED_CONFIGS, CONFIGS, FIGURES, OPEN_LOOP, PROTOCOLS
from cohab_eval.episode import EpisodeResult
from cohab_eval.execute import Execution, Recorder, execute
from cohab_eval.report import read_csv
from cohab_planner.solve import Planner
from cohab_recognition.benchmark import Instance, load_instance
from cohab_sim.world import World

CONFIG = next(c for c in CONFIGS if c.name == FIGURES)


@dataclass(frozen=True)
class Run:
    """One instance: the live protocol's plan and execution, and a closed-loop episode."""

    name: str
    instance: Instance
    case: protocol.Case
    world: World
    live_plan: tuple[Operator | None, ...]
    live: Execution
    episode: EpisodeResult
    execution: Execution

    @property
    def start(self) -> int:
        return self.case.robot_start

    @property
    def clocks(self) -> list[int]:
        """The clock steps the robot planned at (|θ| .. the last one)."""
        return sorted(k for k in self.episode.plans if k >= self.start)

    def plan(self, clock: int):
        return self.episode.plans[clock][-1].result

    @property
    def first(self):
        return self.plan(self.start)

    @property
    def actions(self) -> list[tuple | None]:
        """The robot's action (schema, args) at each step after its start (None: NOOP)."""
        robot = self.world.robot
        return [r.outcome(robot).submitted for r in self.episode.records[self.start:]]


@pytest.fixture(scope='module')
def runs(tmp_path_factory: pytest.TempPathFactory) -> list[Run]:
    out = tmp_path_factory.mktemp('closed') / 'set'
    folders = instances.generate_set(out, per_cell=1, sizes=(2, 5, 8), observations=(1, 3, 5))
    robot = protocol.robot_side(instances.robot_dir(out))
    made = []
    for folder in folders:
        instance = load_instance(folder)
        world = protocol.world_of(instance, robot)
        live = protocol.prepare(instance, robot, 'live')
        plan = Planner().solve(protocol.planning_problem(live, robot, CONFIG), workers=1,
                               time_limit=60.0)
        assert plan.solved, folder.name
        run = execute(world, instance.agent, live.human_plan, plan.steps, live.robot_start)
        case = protocol.prepare(instance, robot, 'closed')
        episode, _, execution = closed.episode(instance, case, robot, CONFIG, world, Planner())
        made.append(Run(folder.name, instance, case, world, plan.steps, run, episode,
                        execution))
    return made


def label(op: Operator | None) -> tuple | None:
    return None if op is None else (op.schema, op.args)


def deviation(run: Run) -> int | None:
    """The first robot step (0-based) whose action is not the first plan's, if any."""
    first = [label(op) for op in run.first.steps]
    return next((i for i, op in enumerate(run.actions)
                 if op != (first[i] if i < len(first) else None)), None)


def values(profiles: ProfileSet, steps: int) -> dict:
    return {(p.key, p.source_agent): tuple(p.at(t) for t in range(steps))
            for p in profiles.profiles}


def test_an_episode_replans_every_step_starting_with_the_live_plan(runs: list[Run]) -> None:
    for run in runs:
        ep = run.episode
        assert run.clocks[0] == run.start == len(run.instance.observations), run.name
        assert run.first.steps == run.live_plan, run.name  # the first plan is live's
        assert ep.profiles[run.start] == run.case.profiles, run.name
        assert len(run.actions) == len(run.clocks) - 1, run.name  # no plan after the last
        for i, op in enumerate(run.actions):
            plan = run.plan(run.start + i)
            assert op == (label(plan.steps[0]) if plan.solved else None), (run.name, i)
            assert ep.profiles[run.start + i].origin_step == run.start + i, (run.name, i)
        costs = [run.plan(run.start + i).steps[0].cost for i, op in enumerate(run.actions) if op]
        assert ep.attempted_cost == sum(costs)
        assert ep.solve_s == pytest.approx(sum(p.result.seconds for plans in ep.plans.values()
                                               for p in plans))


def test_the_robot_follows_its_first_plan_until_the_profiles_change(runs: list[Run]) -> None:
    followed = 0
    for run in runs:
        ep = run.episode
        d = deviation(run)
        if d is None:
            followed += 1
            continue
        # over what is left of the first plan, the profiles at step d are not the first's
        left = CONFIG.T - d + 1
        assert values(ep.profiles[run.start + d], left) != values(
            ep.profiles[run.start].rebased(run.start + d), left), run.name
    assert followed >= 1  # some episode is its first plan, executed to the end


def test_the_closed_loop_reaches_the_goal_where_the_live_plan_does_not(
        runs: list[Run]) -> None:
    failed = [r for r in runs if not r.live.robot_goal]
    assert failed, 'no instance where the open-loop plan fails'
    for run in failed:
        assert run.execution.robot_goal, run.name
    # the episode stops once every goal holds, within its step limit
    for run in runs:
        assert len(run.episode.records) <= run.start + closed.MAX_STEPS_PER_T * CONFIG.T
        assert run.execution.steps == len(run.episode.records)


def test_the_closed_loop_is_near_the_clairvoyant_robot(runs: list[Run]) -> None:
    for run in runs:
        ep = run.episode
        assert ep.best is not None and ep.regret.steps is not None, run.name
        assert ep.regret.steps <= 3 and ep.regret.cost <= 2, (run.name, ep.regret, ep.best)


def test_an_episode_that_runs_its_first_plan_scores_as_execute(runs: list[Run]) -> None:
    same = [r for r in runs if deviation(r) is None]
    assert same
    for run in same:
        again = execute(run.world, run.instance.agent, run.case.human_plan, run.first.steps,
                        run.start)
        got = run.execution
        assert (got.conflicts, got.gone, got.failures, got.robot_goal) == (
            again.conflicts, again.gone, again.failures, again.robot_goal), run.name
        assert got.actual_conflict == again.actual_conflict


def test_the_recorder_is_execute_s(runs: list[Run]) -> None:
    # The human takes mk1 in room2 at step 5 and keeps it; the robot reaches for it at step
    # 7: a conflict (he holds it) and a pick-up that finds it gone.
    world = runs[0].world
    ops = world.task.operator
    human = [ops(*a) for a in (('move', ('human', 'room7', 'room6')),
                               ('move', ('human', 'room6', 'hall1')),
                               ('move', ('human', 'hall1', 'hall2')),
                               ('move_reverse', ('human', 'hall2', 'room2')),
                               ('pick_up_medkit', ('human', 'mk1', 'room2')))]
    robot = [None, None, None] + [ops(*a) for a in (
        ('move', ('robot', 'room1', 'hall1')), ('move', ('robot', 'hall1', 'hall2')),
        ('move_reverse', ('robot', 'hall2', 'room2')),
        ('pick_up_medkit', ('robot', 'mk1', 'room2')))]
    expected = execute(world, 'human', human, robot)
    assert expected.actual_conflict and expected.gone
    world.reset()
    recorder = Recorder(world, 'robot')
    for t in range(7):
        acts = {'human': human[t]} if t < len(human) else {}
        if robot[t] is not None:
            acts['robot'] = robot[t]
        recorder.add(world.step(acts))
    assert recorder.execution('human') == expected


def test_rows_of_the_closed_protocol(runs: list[Run]) -> None:
    run = runs[-1]
    robot = protocol.robot_side(run.instance.folder.parent / instances.ROBOT)
    rows = closed.closed_rows(run.instance, run.case, robot, run.world, Planner())
    assert [r['config'] for r in rows] == list(CLOSED_CONFIGS)
    row = next(r for r in rows if r['config'] == FIGURES)
    ep = run.episode
    assert row['protocol'] == 'closed' and row['status'] == run.first.status
    assert (row['C'], row['F'], row['robot_goal']) == (
        ep.attempted_cost, int(run.execution.actual_conflict), int(run.execution.robot_goal))
    assert row['robot_failed'] == int(bool(run.execution.failures))
    assert row['solve_s'] > 0 and row['recognition_s'] > 0
    assert (row['real_rank'], row['real_posterior']) == (run.case.real_rank,
                                                        run.case.real_posterior)
    assert row['U'] is None or 0 <= row['U'] <= 1
    assert row['S'] is None or 0 <= row['S'] <= 1
    assert (row['regret_steps'], row['regret_cost']) == (ep.regret.steps, ep.regret.cost)
    assert (row['best_C'], row['best_goal_step']) == (ep.best.cost, ep.best.goal_step)
    assert row['goal_step'] == ep.robot_goal_step - run.start


def test_cli_protocol_closed_quick(small_set: tuple[Path, list[Path]],
                                   tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'res'
    assert cli.main(['run', str(small_set[0]), '--out', str(out), '--protocol', 'closed',
                     '--quick', '--jobs', '1']) == 0
    printed = capsys.readouterr().out
    assert 'closed-loop episodes' in printed and 'closed r0.5_T16' in printed
    rows = read_csv(out / 'results.csv')
    assert rows and {r['protocol'] for r in rows} == {'closed'}
    assert {r['config'] for r in rows} == set(CLOSED_CONFIGS)
    assert all(r['robot_goal'] in (0, 1) and r['F'] in (0, 1) and r['C'] >= 0 for r in rows)
    assert read_csv(out / 'timing.csv') == []  # the curves are the open loop's
    md = (out / 'tables.md').read_text()
    assert '## Protocol `closed`' in md and 'robot goal %' in md


@pytest.mark.parametrize(('choice', 'protocols'), [
    ('both', OPEN_LOOP), ('all', PROTOCOLS), ('closed', ('closed',))])
def test_cli_protocol_choices(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, choice: str,
                              protocols: tuple[str, ...]) -> None:
    seen: dict = {}
    runner = types.ModuleType('cohab_eval.runner')
    runner.run_eval = lambda **kwargs: seen.update(kwargs) or 0
    monkeypatch.setitem(sys.modules, 'cohab_eval.runner', runner)
    assert cli.main(['run', str(tmp_path), '--out', str(tmp_path / 'r'),
                     '--protocol', choice]) == 0
    assert seen['protocols'] == tuple(protocols)
