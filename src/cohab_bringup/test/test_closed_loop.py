"""Whole closed-loop episodes (``sim ... --clock lockstep --json``), every node a process.

Each episode is one ``./cohab sim SCENARIO ... --clock lockstep --json`` run (the default 30
steps) in a ROS domain of its own (``free_domain``). On the lockstep clock the world applies a
step once the planner has answered everything of the step before (docs/closed_loop.md), so an
episode does not depend on the machine's speed: ``PARALLEL`` of them run at once, in threads,
when the module's first test starts (``episodes``), each once however many tests read it.

What is checked:

* quality: the robot reaches its goal within the 30 steps, without an actual conflict, at most
  2 steps after the clairvoyant robot (``regret_steps``, computed by ``sim`` from what the
  humans did);
* the same episode in-process (``cohab_eval.episode``, the cores called in the lockstep
  order) gives the same timeline: every agent's action and outcome, the holders and the
  conflicts of every step, the steps the goals were reached;
* the timeline replays in the true world, and the robot's successful actions chain in its own
  task from its initial state to its goal;
* negotiation, faults and two humans, as robust properties of the episode.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from cohab_bringup.harness import free_domain, run

pytestmark = [pytest.mark.ros, pytest.mark.slow]

STEPS = 30
FAULT = 'take mk2 by intruder at 8'  # as the robot enters room3 for it (step 8)
ZERO_CONFLICT_HUMAN = 'medic'  # of the usar2 variant written by ``zero_conflict_scenario``
BUILDING = dict(rooms=6, resources=3, humans=1, seed=2)
"""The generated building of the in-process comparison (``scenario generate building``)."""
PARALLEL = 2
"""Episodes run at once (each is 7-8 processes; the lockstep clock makes them independent of
the load)."""

EPISODES: dict[str, tuple[str, ...]] = {
    'compromise': ('usar', '--behaviour', 'compromise'),
    'opportunism': ('usar', '--behaviour', 'opportunism'),
    'negotiation_yes': ('usar', '--behaviour', 'negotiation', '--accept', 'yes'),
    'negotiation_no': ('usar', '--behaviour', 'negotiation', '--accept', 'no'),
    'fault': ('usar', '--behaviour', 'compromise', '--faults', FAULT),
    'usar2': ('usar2',),
    # usar2 with the medic a zero-conflict human ({zero_conflict} is the file written below).
    'usar2_zero_conflict': ('{zero_conflict}',),
    'building': ('{building}', '--behaviour', 'compromise'),
    'building_opportunism': ('{building}', '--behaviour', 'opportunism'),
    'building_negotiation_yes': ('{building}', '--behaviour', 'negotiation', '--accept', 'yes'),
    'building_negotiation_no': ('{building}', '--behaviour', 'negotiation', '--accept', 'no'),
}
"""Episode name -> sim arguments (before --clock/--json)."""
QUALITY = ('compromise', 'opportunism', 'negotiation_yes', 'negotiation_no')


# -- running the episodes ----------------------------------------------------------------------
def zero_conflict_scenario(folder: Path) -> Path:
    """usar2's scenario file with the medic ``zero_conflict: true`` (absolute file paths)."""
    from cohab_core.scenario import resolve

    source = resolve('usar2')
    data = yaml.safe_load(source.read_text())
    base = source.parent
    data['name'] = 'usar2_zero_conflict'
    data['domain'] = str((base / data['domain']).resolve())
    for human in data['humans']:
        human['problem'] = str((base / human['problem']).resolve())
        human['zero_conflict'] = human['agent'] == ZERO_CONFLICT_HUMAN
    data['robot']['problem'] = str((base / data['robot']['problem']).resolve())
    path = folder / 'scenario.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def building_scenario(folder: Path) -> Path:
    """The generated building of BUILDING, written under ``folder``."""
    from cohab_core.building import BuildingSpec, generate, write

    return write(generate(BuildingSpec(**BUILDING)), folder / 'building')


def run_episode(args: tuple[str, ...]) -> dict[str, Any]:
    """One ``sim ... --json`` episode in a free domain; its JSON report (or an error entry)."""
    with free_domain() as domain:
        result = run('sim', *args, '--clock', 'lockstep', '--json', domain=domain,
                     timeout=400)
    lines = [line for line in result.stdout.splitlines() if line.startswith('{"scenario"')]
    if result.returncode != 0 or len(lines) != 1:
        return {'error': f'sim {" ".join(args)} exited {result.returncode}:\n'
                         f'{result.stdout[-4000:]}'}
    report = json.loads(lines[0])
    report['args'] = list(args)
    return report


class Episodes:
    """Episodes run in parallel threads, each one once; ``get`` waits for one's report."""

    def __init__(self, scenario_file: Path, building: Path) -> None:
        self.scenario_file = scenario_file
        self.building = building
        self.reports: dict[str, dict[str, Any]] = {}
        self.threads: dict[str, threading.Thread] = {}
        self.slots = threading.Semaphore(PARALLEL)

    def start(self, names: set[str]) -> None:
        for name in sorted(names - set(self.threads)):
            args = tuple(a.format(zero_conflict=self.scenario_file, building=self.building)
                         for a in EPISODES[name])
            thread = threading.Thread(target=self._run, args=(name, args), daemon=True,
                                      name=f'episode-{name}')
            self.threads[name] = thread
            thread.start()

    def _run(self, name: str, args: tuple[str, ...]) -> None:
        try:
            with self.slots:
                self.reports[name] = run_episode(args)
        except Exception as err:  # reported by get(), in the test that needs it
            self.reports[name] = {'error': f'{type(err).__name__}: {err}'}

    def get(self, name: str) -> dict[str, Any]:
        self.start({name})
        self.threads[name].join()
        report = self.reports[name]
        if 'error' in report:
            pytest.fail(report['error'])
        return report


def _needed(request: pytest.FixtureRequest) -> set[str]:
    """Episodes named by this module's selected tests (fixture names, parameters)."""
    names: set[str] = set()
    for item in request.session.items:
        if getattr(item, 'module', None) is not request.module:
            continue
        names.update(n for n in getattr(item, 'fixturenames', ()) if n in EPISODES)
        callspec = getattr(item, 'callspec', None)
        if callspec is not None:
            names.update(v for v in callspec.params.values()
                         if isinstance(v, str) and v in EPISODES)
    return names


@pytest.fixture(scope='module')
def episodes(request: pytest.FixtureRequest,
             tmp_path_factory: pytest.TempPathFactory) -> Iterator[Episodes]:
    eps = Episodes(zero_conflict_scenario(tmp_path_factory.mktemp('usar2_zero_conflict')),
                   building_scenario(tmp_path_factory.mktemp('building')))
    eps.start(_needed(request))
    yield eps
    for thread in eps.threads.values():
        thread.join()


def _episode(name: str) -> Callable[[Episodes], dict[str, Any]]:
    """A module fixture reading one episode's report."""
    def fixture(episodes: Episodes) -> dict[str, Any]:
        return episodes.get(name)
    fixture.__name__ = name
    return pytest.fixture(scope='module', name=name)(fixture)


(compromise, opportunism, negotiation_yes, negotiation_no, fault, usar2, usar2_zero_conflict,
 building) = (_episode(name) for name in list(EPISODES)[:8])


# -- reading a report --------------------------------------------------------------------------
def show(report: dict[str, Any]) -> str:
    """The episode as text, for assertion messages."""
    lines = [f'sim {" ".join(report["args"])}',
             json.dumps({k: v for k, v in report['summary'].items() if k != 'conflicts'})]
    for step in report['timeline']:
        acts = ' | '.join(
            f'{a}: {" ".join([x["action"], *x["arguments"]])}'
            + ('' if x['succeeded'] else f' FAILED ({x["reason"]})')
            for a, x in step['actions'].items())
        holders = ' '.join(f'{r}={h or "-"}' for r, h in step['holders'].items())
        replans = ', '.join(f'{p["origin_step"]}:{p["status"]}' for p in step['replans'])
        lines.append(f'{step["step"]:2d} {acts} | {holders} | conflicts {step["conflicts"]} | '
                     f'replans [{replans}] | reached {step["goals_reached"]}')
    return '\n'.join(lines)


def action_of(step: dict[str, Any], agent: str) -> tuple[str, tuple[str, ...], bool]:
    """(action, arguments, succeeded) of an agent at a timeline step."""
    a = step['actions'][agent]
    return a['action'], tuple(a['arguments']), a['succeeded']


def granted_steps(request: dict[str, Any]) -> set[int]:
    """The clock steps a negotiation request's intervals cover."""
    return {t for first, last in request['intervals'] for t in range(first, last + 1)}


def steps_where(report: dict[str, Any], agent: str, action: str, *args: str,
                succeeded: bool | None = True) -> list[int]:
    """The steps at which ``agent`` did ``action`` with arguments starting with ``args``."""
    found = []
    for step in report['timeline']:
        name, arguments, ok = action_of(step, agent)
        if name == action and arguments[:len(args)] == args and \
                (succeeded is None or ok == succeeded):
            found.append(step['step'])
    return found


def scenario_of(report: dict[str, Any]):
    from cohab_core.scenario import load_scenario

    return load_scenario(report['args'][0])


def faults_of(report: dict[str, Any]) -> list[str]:
    args = report['args']
    return [args[i + 1] for i, a in enumerate(args) if a == '--faults']


def check_replay_and_robot_sequence(report: dict[str, Any]) -> None:
    """The timeline replays in the true world, and the robot's actions chain in its own task.

    Replaying every agent's recorded action in ``World`` (same seed 0, same faults) must give
    the recorded outcomes and holders. The robot's successful actions are applied in turn to
    the robot's own task (its problem file) from its initial state, each one applicable, its
    resource fluents (Γ) taken from the world before each step; where the summary says the
    robot reached its goal, the final state satisfies the task's goal. The summary's
    executed plan cost is the sum of those actions' costs (no executed action missing from the
    plans received).
    """
    from cohab_core.pddl import load_task
    from cohab_sim.world import World, parse_fault

    scenario = scenario_of(report)
    robot = scenario.robot.agent
    world = World(scenario, faults=[parse_fault(f) for f in faults_of(report)], seed=0)
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    gamma = {f for f in task.facts if scenario.resources.influenced(f) is not None}
    state, cost = task.init, 0
    for step in report['timeline']:
        t = step['step']
        before = world.state
        actions = {agent: None if a['action'] == 'noop' else (a['action'], a['arguments'])
                   for agent, a in step['actions'].items()}
        record = world.step(actions)
        # What the robot acts on: s_{t-1}, this step's faults, then the actions of the agents
        # before it in the world's order (sorted by name), as World.step applies them.
        for resource, holder in record.holders.items():
            if holder and holder not in world.agents:
                before &= ~sum(1 << i for i, f in enumerate(world.task.facts)
                               if scenario.resources.influenced(f) == resource)
        for out in record.outcomes:
            if out.agent == robot:
                break
            if out.succeeded and not out.noop:
                before = world.task.operator(out.action, out.args).apply(before)
        own = [f for f in task.facts_of(state) if f not in gamma]
        seen = [f for f in world.task.facts_of(before) if f in gamma]
        state = task.state_of([*own, *seen])
        replayed = {o.agent: o.succeeded for o in record.outcomes}
        recorded = {agent: a['succeeded'] for agent, a in step['actions'].items()}
        assert replayed == recorded, f'step {t}: world replay differs\n{show(report)}'
        assert dict(record.holders) == step['holders'], f'step {t}\n{show(report)}'
        assert [(c.resource, list(c.agents)) for c in record.conflicts] == \
            [(c['resource'], c['agents']) for c in step['conflicts']], f'step {t}'
        name, args, ok = action_of(step, robot)
        if name == 'noop' or not ok:
            continue
        op = task.operator(name, args)
        assert op is not None, f'step {t}: {name} {args} is no action of the robot\'s task'
        assert op.applicable(state), (f'step {t}: {op.label} not applicable in the robot\'s '
                                      f'state {task.facts_of(state)}\n{show(report)}')
        state = op.apply(state)
        cost += op.cost
    own = {f for f in task.facts_of(state) if f not in gamma}
    assert own == {f for f in world.view(robot) if f not in gamma}, show(report)
    summary = report['summary']
    if summary['robot_goal_reached']:
        state = task.state_of([*own, *(f for f in world.view(robot) if f in gamma)])
        assert task.satisfies(task.goal, state), show(report)
        assert summary['executed_plan_cost'] > 0, show(report)
    assert summary['executed_plan_cost'] == pytest.approx(cost), show(report)


def in_process(report: dict[str, Any]):
    """The same episode in-process (``cohab_eval.episode``): its options, its cores."""
    from cohab_core.scenario import load_scenario
    from cohab_eval.episode import run_episode as run_in_process
    from cohab_eval.episode import scenario_episode

    args = report['args']
    option = {a: args[i + 1] for i, a in enumerate(args) if a.startswith('--')}
    setup = scenario_episode(load_scenario(args[0]), behaviour=report['behaviour'],
                             accept=option.get('--accept', 'yes'), steps=STEPS,
                             faults=tuple(faults_of(report)))
    return run_in_process(setup)


def timeline_of(report: dict[str, Any]) -> list[tuple]:
    """Per step: every agent's (action, arguments, succeeded), holders, conflicts."""
    return [(tuple(sorted((a, x['action'], tuple(x['arguments']), x['succeeded'])
                          for a, x in step['actions'].items())),
             tuple(sorted(step['holders'].items())),
             tuple((c['resource'], tuple(c['agents'])) for c in step['conflicts']))
            for step in report['timeline']]


def timeline_in_process(result) -> list[tuple]:
    return [(tuple(sorted((o.agent, o.action, o.args, o.succeeded) for o in r.outcomes)),
             tuple(sorted(r.holders.items())),
             tuple((c.resource, c.agents) for c in r.conflicts))
            for r in result.records]


def check_common(report: dict[str, Any]) -> None:
    summary, timeline = report['summary'], report['timeline']
    assert [s['step'] for s in timeline] == list(range(1, len(timeline) + 1)), show(report)
    assert summary['actual_conflicts'] == sum(len(s['conflicts']) for s in timeline)
    assert summary['stop_reason'] in ('all goals reached', f'{STEPS} steps run'), show(report)


# -- 1. quality, and the graph is the in-process episode ---------------------------------------
@pytest.mark.parametrize('name', QUALITY)
def test_robot_reaches_its_goal_near_the_clairvoyant_robot(episodes: Episodes, name: str):
    report = episodes.get(name)
    check_common(report)
    summary = report['summary']
    assert summary['robot_goal_reached'] and summary['robot_goal_step'] <= STEPS, show(report)
    assert summary['actual_conflicts'] == 0, show(report)
    assert summary['regret_steps'] is not None and summary['regret_steps'] <= 2, show(report)
    assert summary['clairvoyant']['goal_step'] + summary['regret_steps'] == \
        summary['robot_goal_step']


BUILDING_EPISODES = ('building', 'building_opportunism', 'building_negotiation_yes',
                     'building_negotiation_no')


@pytest.mark.parametrize('name', [*QUALITY, 'fault', *BUILDING_EPISODES])
def test_the_graph_runs_the_in_process_episode(episodes: Episodes, name: str):
    report = episodes.get(name)
    result = in_process(report)
    assert timeline_of(report) == timeline_in_process(result), show(report)
    assert report['summary']['goals_reached'] == result.goals_reached, show(report)
    assert report['summary']['regret_steps'] == result.regret.steps


def test_compromise_executes_a_valid_robot_plan(compromise) -> None:
    check_replay_and_robot_sequence(compromise)


def test_building_episode_reaches_the_goal(building) -> None:
    check_common(building)
    check_replay_and_robot_sequence(building)
    assert building['summary']['robot_goal_reached'], show(building)
    assert building['summary']['actual_conflicts'] == 0, show(building)


def test_negotiation_accepted_binds_the_human_in_the_granted_steps(negotiation_yes) -> None:
    report = negotiation_yes
    check_common(report)
    summary, timeline = report['summary'], report['timeline']
    accepted = [n for n in summary['negotiation'] if n['answer'] == 'accepted']
    assert accepted, show(report)
    assert (accepted[0]['agent'], accepted[0]['resource']) == ('commander', 'mk1'), accepted[0]
    holders = {s['step']: s['holders']['mk1'] for s in timeline}
    kept = 0
    for request in accepted:
        granted = granted_steps(request)
        for step in timeline:
            t = step['step']
            if t in granted and t > request['step'] and holders.get(t - 1, '') != 'commander':
                assert 'mk1' not in action_of(step, 'commander')[1], f'step {t}\n{show(report)}'
                kept += 1
    assert kept, show(report)  # some granted step was one he might have taken mk1 in
    first_grant = granted_steps(accepted[0])
    picks = steps_where(report, 'robot', 'pick_up_medkit', 'robot', 'mk1')
    if picks and min(picks) <= max(first_grant):  # the robot took the first grant: it holds
        assert any(holders.get(t) == 'robot' for t in first_grant), show(report)  # mk1 in it
    assert {'commander', 'robot'} <= set(summary['goals_reached']), show(report)
    assert summary['actual_conflicts'] == 0, show(report)


def test_negotiation_accepted_executes_a_valid_robot_plan(negotiation_yes) -> None:
    check_replay_and_robot_sequence(negotiation_yes)
    sent = negotiation_yes['summary']['negotiation']
    assert [n['sentence'] for n in sent] == ['Can you please not use mk1 from step 7 to 9?']


# The robot acts only on an agreement it has: while the request is unanswered, or after it was
# refused, the planner publishes the compromise plan, so a refusal never finds the robot
# holding mk1.
def test_negotiation_refused_falls_back_to_compromise(negotiation_no) -> None:
    report = negotiation_no
    check_common(report)
    summary = report['summary']
    answers = [n['answer'] for n in summary['negotiation']]
    assert answers and 'refused' in answers and 'accepted' not in answers, show(report)
    assert summary['robot_goal_reached'], show(report)
    assert summary['actual_conflicts'] == 0, show(report)
    check_replay_and_robot_sequence(report)


# -- 4. a fault --------------------------------------------------------------------------------
def test_fault_taken_medkit_fails_and_the_robot_copes(fault) -> None:
    check_common(fault)
    summary, timeline = fault['summary'], fault['timeline']
    at = int(FAULT.rsplit(' ', 1)[1])
    assert all(s['holders']['mk2'] == 'intruder' for s in timeline if s['step'] >= at), \
        show(fault)
    tried = [t for t in steps_where(fault, 'robot', 'pick_up_medkit', 'robot', 'mk2',
                                    succeeded=None) if t >= at]
    assert tried, f'the robot never went for the taken mk2\n{show(fault)}'
    for t in tried:
        assert not action_of(timeline[t - 1], 'robot')[2], f'step {t}\n{show(fault)}'
    assert len(tried) == 1, show(fault)  # the failure made mk2 lost: not tried again
    assert summary['robot_goal_reached'] and summary['actual_conflicts'] == 0, show(fault)
    assert steps_where(fault, 'robot', 'pick_up_medkit', 'robot', 'mk1'), show(fault)
    check_replay_and_robot_sequence(fault)


# -- 5. two humans -----------------------------------------------------------------------------
def check_zero_conflict_humans(report: dict[str, Any]) -> list[str]:
    """The scenario's zero_conflict humans, checked to be in no conflict with the robot.

    No conflict involves one; the robot never holds a resource in a step where he holds or
    demands it (his action names it).
    """
    scenario = scenario_of(report)
    robot = scenario.robot.agent
    strict = [h.agent for h in scenario.humans if h.zero_conflict]
    previous = {r: '' for r in scenario.resources.objects}
    for step in report['timeline']:
        for human in strict:
            assert not [c for c in step['conflicts'] if human in c['agents']], show(report)
            _, args, _ = action_of(step, human)
            for resource, holder in step['holders'].items():
                wanted = resource in args or holder == human or previous[resource] == human
                assert not (wanted and robot in (holder, previous[resource])), \
                    f'step {step["step"]}: robot and {human} on {resource}\n{show(report)}'
        previous = step['holders']
    return strict


def test_usar2_runs_both_humans_without_conflict(usar2) -> None:
    check_common(usar2)
    for step in usar2['timeline']:
        assert {'commander', 'medic', 'robot'} <= set(step['actions']), show(usar2)
    # usar2's scenario.yaml has no zero_conflict human (both false): the property is checked
    # on the variant below; here no conflict at all happens.
    assert check_zero_conflict_humans(usar2) == []
    assert usar2['summary']['actual_conflicts'] == 0, show(usar2)
    assert usar2['summary']['robot_goal_reached'], show(usar2)
    check_replay_and_robot_sequence(usar2)


def test_usar2_zero_conflict_human_is_never_in_conflict(usar2_zero_conflict) -> None:
    report = usar2_zero_conflict
    check_common(report)
    for step in report['timeline']:
        assert {'commander', 'medic', 'robot'} <= set(step['actions']), show(report)
    assert check_zero_conflict_humans(report) == [ZERO_CONFLICT_HUMAN]
    check_replay_and_robot_sequence(report)


def test_usar2_zero_conflict_robot_still_reaches_its_goal(usar2_zero_conflict) -> None:
    assert usar2_zero_conflict['summary']['robot_goal_reached'], show(usar2_zero_conflict)
