"""sim: the episode record (no ROS), a whole usar episode on the graph, and usage errors."""

from __future__ import annotations

import json
import struct
import time
from pathlib import Path

import pytest
from cohab_bringup.harness import free_domain, run
from cohab_bringup.sim import Episode, format_step
from cohab_core.execution import PlanView
from cohab_core.plan import NegotiationAnswer, NegotiationRequest, Step, StepInterval
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.world_step import ActionOutcome, Conflict, StepRecord

from cohab_bringup import sim


# -- the episode record, fed converted messages ----------------------------------------------
def _outcome(agent: str, action: str = 'noop', *args: str, ok: bool = True,
             reason: str = '') -> ActionOutcome:
    return ActionOutcome(agent, action, args, ok, (), reason)


def _step(step: int, outcomes: list[ActionOutcome], holders: dict[str, str] | None = None,
          conflicts: tuple[Conflict, ...] = (), reached: tuple[str, ...] = ()
          ) -> tuple[StepRecord, tuple[str, ...]]:
    return StepRecord(step, tuple(outcomes), holders or {}, conflicts), tuple(reached)


def _plan(origin: int, *steps: tuple[str, tuple[str, ...], float],
          solve: float = 0.01) -> PlanView:
    return PlanView('OPTIMAL', origin, tuple(Step(i + 1, a, args, c)
                                             for i, (a, args, c) in enumerate(steps)),
                    seconds=solve)


def test_replans_cost_conflicts_and_negotiation_are_recorded() -> None:
    ep = Episode('robot', ['commander'])
    ep.on_plan(_plan(0, ('move', ('robot', 'a', 'b'), 2.0), ('pick', ('robot', 'mk1'), 1.0)))
    assert ep.on_step(*_step(0, [])) is None  # step 0: the initial state, not a step
    s1 = ep.on_step(*_step(1, [_outcome('commander'), _outcome('robot', 'move', 'robot', 'a',
                                                              'b')]))
    assert [p.solve_time for p in s1.replans] == [0.01] and s1.robot_cost == 2.0
    ep.on_plan(_plan(1, ('pick', ('robot', 'mk1'), 3.0), solve=0.02))
    request = NegotiationRequest('mk1', (StepInterval(7, 9),), 'commander')
    ep.on_request(request)
    ep.on_request(request)  # re-asked while unanswered: the same negotiation
    other = NegotiationRequest('mk1', (StepInterval(3, 4),), 'commander')
    ep.on_request(other)
    ep.on_response(request, NegotiationAnswer(False, 'busy'))
    ep.on_response(request, NegotiationAnswer(True, ''))  # a repeat answers nothing
    assert [(n.intervals, n.accepted) for n in ep.negotiations] == [([(7, 9)], False),
                                                                   ([(3, 4)], None)]
    conflict = Conflict(2, 'mk1', ('commander', 'robot'))
    s2 = ep.on_step(*_step(2, [_outcome('commander', 'pick', 'commander', 'mk1', ok=False,
                                       reason='unmet (at mk1 r)'),
                              _outcome('robot', 'pick', 'robot', 'mk1')],
                          {'mk1': 'robot'}, (conflict,), ('robot',)))
    assert s2.robot_cost == 3.0  # the latest plan's cost for the action
    assert not ep.done()  # the commander has not reached his goal
    line = format_step(s2, ['commander', 'robot'], ['robot'])
    assert 'commander: pick commander mk1 FAILED (unmet (at mk1 r))' in line
    assert 'holders mk1=robot' in line and 'conflicts mk1: commander,robot' in line
    assert 'replans 1 (20 ms)' in line and line.endswith('goal reached: robot')
    summary = ep.summary('test')
    assert summary['robot_goal_step'] == 2 and summary['executed_plan_cost'] == 5.0
    assert summary['actual_conflicts'] == 1 and summary['replans'] == 1
    assert summary['negotiation'][0]['answer'] == 'refused'
    ep.on_step(*_step(3, [_outcome('commander'), _outcome('robot')],
                      reached=('commander', 'robot')))
    assert ep.done()


def test_the_plot_record_reads_the_latest_profiles_and_marks_changed_plans() -> None:
    ep = Episode('robot', ['commander'])
    move = ('move', ('robot', 'a', 'b'), 1.0)
    noop = ('noop', (), 0.0)
    ep.on_plan(_plan(0, move, noop, noop))
    ep.on_step(*_step(1, [_outcome('commander'), _outcome('robot', *move[:1], *move[1])]))
    usage = ResourceProfile('mk1', ProfileKind.USAGE, (0.0, 0.25, 1.0), source_agent='commander')
    ep.on_profiles(ProfileSet(1, (usage,)))  # origin 1: steps 1, 2, 3 (and after)
    ep.on_plan(_plan(1, noop, noop))  # the same plan from step 1 on
    ep.on_step(*_step(2, [_outcome('commander', 'pick', 'commander', 'mk1')],
                     {'mk1': 'commander'}))
    ep.on_plan(_plan(2, move))  # changed: a move at step 3 instead of a noop
    ep.on_step(*_step(4, [_outcome('robot', 'move', 'robot', 'a', 'b', ok=False)]))
    record = ep.record('title')
    assert record.steps == (1, 2, 4) and record.title == 'title'
    assert list(record.actions) == ['commander', 'robot']
    assert record.actions['commander'][0].noop and record.actions['robot'][1] is None
    assert not record.actions['robot'][2].succeeded
    assert record.usage == {('commander', 'mk1'): [None, 0.25, 1.0]}
    assert record.holders == {'mk1': ['', 'commander', '']}
    assert [(r.step, r.changed) for r in record.replans] == [(2, False), (4, True)]


# -- a whole episode on the real graph ------------------------------------------------------
WALL_STEPS, WALL_PERIOD = 10, 0.3
"""The one wall-clock episode: its steps and step period (s)."""


@pytest.mark.ros
@pytest.mark.slow
def test_usar_episode_json_on_the_wall_clock_keeps_the_step_period() -> None:
    with free_domain() as domain:
        start = time.monotonic()
        result = run('sim', 'usar', '--steps', str(WALL_STEPS), '--step-period',
                     str(WALL_PERIOD), '--json', domain=domain, timeout=120)
        elapsed = time.monotonic() - start
    assert result.returncode == 0, result.stdout
    lines = [line for line in result.stdout.splitlines() if line.startswith('{"scenario"')]
    assert len(lines) == 1, result.stdout
    report = json.loads(lines[0])
    assert report['scenario'] == 'usar' and report['behaviour'] == 'compromise'
    summary, timeline = report['summary'], report['timeline']
    for key in ('robot_goal_reached', 'robot_goal_step', 'executed_plan_cost',
                'actual_conflicts', 'conflicts', 'replans', 'negotiation', 'stop_reason',
                'regret_steps', 'regret_cost', 'clairvoyant'):
        assert key in summary
    assert summary['stop_reason'] == f'{WALL_STEPS} steps run', summary
    assert [s['step'] for s in timeline] == list(range(1, WALL_STEPS + 1))
    # the world stepped once a period: the steps took at least WALL_STEPS periods
    assert elapsed >= WALL_STEPS * WALL_PERIOD, elapsed
    for step in timeline:
        assert {'commander', 'robot'} <= set(step['actions'])
        for action in step['actions'].values():
            assert set(action) == {'action', 'arguments', 'succeeded', 'reason'}
        assert set(step['holders']) == {'mk1', 'mk2'}
        assert isinstance(step['conflicts'], list) and isinstance(step['replans'], list)
    assert summary['plans'] >= 1 and timeline[0]['replans']  # the initial plan
    assert summary['actual_conflicts'] == sum(len(s['conflicts']) for s in timeline)


@pytest.mark.ros
@pytest.mark.slow
def test_usar_episode_plot(tmp_path: Path) -> None:
    png = tmp_path / 'episode.png'
    with free_domain() as domain:
        result = run('sim', 'usar', '--steps', '12', '--clock', 'lockstep', '--plot', str(png),
                     domain=domain, timeout=120)
    assert result.returncode == 0, result.stdout
    assert f'episode figure written to {png}' in result.stdout
    head = png.read_bytes()[:24]
    assert head[:8] == b'\x89PNG\r\n\x1a\n' and head[12:16] == b'IHDR'
    width, height = struct.unpack('>II', head[16:24])
    assert width == 1600 and height > 0


# -- usage, checked in-process (no node starts) ----------------------------------------------
def test_plot_into_a_missing_folder_is_one_line_before_the_episode(tmp_path, capsys) -> None:
    png = tmp_path / 'no_such_folder' / 'episode.png'
    assert sim.main(['usar', '--plot', str(png)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f'sim: --plot {png}: no such folder: {tmp_path / "no_such_folder"}']


@pytest.mark.parametrize(('args', 'message'), [
    (['usar', '--behaviour', 'greedy'], "invalid choice: 'greedy'"),
    (['usar', '--steps', '0'], '--steps 0: must be in 1..1000000'),
    (['usar', '--steps', '99999999999'], '--steps 99999999999: must be in 1..1000000'),
    (['usar', '--step-period', '0'], '--step-period 0: must be in'),
    (['usar', '--accept', 'maybe'], "'maybe': expected yes, no or a probability"),
    (['usar', '--clock', 'sundial'], "invalid choice: 'sundial'"),
    (['usar', '-p', 'horizon=3'], "expected NAME:=VALUE"),
    ([], 'the following arguments are required: scenario'),
])
def test_usage_errors_exit_2(args: list[str], message: str, capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        sim.main(args)
    assert stop.value.code == 2
    assert message in capsys.readouterr().err


def test_an_unknown_scenario_exits_2_before_any_node(capsys) -> None:
    assert sim.main(['no_such_scenario']) == 2
    assert "scenario 'no_such_scenario'" in capsys.readouterr().err
