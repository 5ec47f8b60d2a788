"""Whole closed-loop episodes (``sim ... --json``), every node a process, checked end to end.

Each episode is one ``./cohab sim SCENARIO ... --steps 45 --step-period 1.0 --json`` run in a
ROS domain of its own (``free_domain``). The episodes this module's selected tests need are
started together, in threads (``PARALLEL`` at a time), when the module's first test starts
(``episodes``), and each
runs once per module however many tests read it. The assertions are robust properties of the
episode (goals reached, conflicts, who holds what when, the order of pick-ups and drop-offs,
the negotiation's answer), never exact timings.

The ``--json`` timeline carries each step's re-plans as ``solve_time``, ``status`` and
``origin_step`` only, not the plans' steps. So "every executed robot action is the action of
the plan in effect" is checked as far as the JSON allows:

* ``executed_plan_cost`` is the sum of the ground operators' costs of the robot's successful
  actions: sim counts an executed action at the cost of the step with the same action in the
  plan in effect (or an earlier plan), and at 0 when no plan received had it;
* the robot's successful actions form a valid sequence of the robot's own task (the
  scenario's robot problem, ``cohab_core.pddl.load_task``) from its initial state to its goal.
  The humans (and faults) move the medkits, so before each step the robot's resource fluents
  (Γ, e.g. ``(at mk1 room1)``) are taken from the true world, replayed from the timeline with
  ``cohab_sim.world.World`` (which must reproduce the recorded outcomes and holders); the
  robot's other fluents only ever change by its own actions;
* the plan of step 0 (origin 0) is re-solved in-process by the core (recognition on the
  belief's step-0 snapshot, ``merge``, ``PlanningProblem`` / ``preset`` / ``solve``), and the
  robot's actions of steps 1..k, the steps before the next re-plan arrived, must be that plan's
  first k actions (for compromise on usar a re-plan arrives before step 2, so k is 1; later
  plans cannot be compared: their steps are not in the JSON).
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from cohab_bringup.testing import free_domain, run

STEPS = 45
PERIOD = 1.0
"""The world's step period (s): recognition takes up to 0.6 s a step on usar2 here, more on
a loaded machine, and a re-plan later than the step it was for changes the episode (see
``PARALLEL``)."""
HORIZON = 12  # the planner's horizon in config/params.yaml (for every behaviour)
FAULT = 'take mk1 by intruder at 14'  # after the commander left it in room1 (step 12)
ZERO_CONFLICT_HUMAN = 'medic'  # of the usar2 variant written by ``zero_conflict_scenario``
PARALLEL = 1
"""Episodes run at once. More overloads a small machine (each episode is 7-8 processes):
the planner's re-plans then reach the robot executor after the world applied the step they
were for, the robot executes a stale plan's action, and the episode is another one."""

EPISODES: dict[str, tuple[str, ...]] = {
    'compromise': ('usar', '--behaviour', 'compromise'),
    'opportunism': ('usar', '--behaviour', 'opportunism', '-p', 'horizon:=20'),  # section 3.2
    'negotiation_yes': ('usar', '--behaviour', 'negotiation', '--accept', 'yes'),
    'negotiation_no': ('usar', '--behaviour', 'negotiation', '--accept', 'no'),
    'fault': ('usar', '--behaviour', 'compromise', '--faults', FAULT),
    'usar2': ('usar2',),
    # usar2 with the medic a zero-conflict human ({zero_conflict} is the file written below).
    'usar2_zero_conflict': ('{zero_conflict}',),
}
"""Episode name -> sim arguments (before --steps/--step-period/--json)."""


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


def run_episode(args: tuple[str, ...]) -> dict[str, Any]:
    """One ``sim ... --json`` episode in a free domain; its JSON report (or an error entry)."""
    with free_domain() as domain:
        result = run('sim', *args, '--steps', str(STEPS), '--step-period', str(PERIOD),
                     '--json', domain=domain, timeout=240)
    lines = [line for line in result.stdout.splitlines() if line.startswith('{"scenario"')]
    if result.returncode != 0 or len(lines) != 1:
        return {'error': f'sim {" ".join(args)} exited {result.returncode}:\n'
                         f'{result.stdout[-4000:]}'}
    report = json.loads(lines[0])
    report['args'] = list(args)
    return report


class Episodes:
    """Episodes run in parallel threads, each one once; ``get`` waits for one's report."""

    def __init__(self, scenario_file: Path) -> None:
        self.scenario_file = scenario_file
        self.reports: dict[str, dict[str, Any]] = {}
        self.threads: dict[str, threading.Thread] = {}
        self.slots = threading.Semaphore(PARALLEL)

    def start(self, names: set[str]) -> None:
        for name in sorted(names - set(self.threads)):
            args = tuple(a.format(zero_conflict=self.scenario_file) for a in EPISODES[name])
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
    eps = Episodes(zero_conflict_scenario(tmp_path_factory.mktemp('usar2_zero_conflict')))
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


compromise, opportunism, negotiation_yes, negotiation_no, fault, usar2, usar2_zero_conflict = (
    _episode(name) for name in EPISODES)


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


def first_plan_span(report: dict[str, Any]) -> int:
    """k: steps 1..k were executed under the plan(s) of origin 0 (no re-plan before step k+1)."""
    timeline = report['timeline']
    first = timeline[0]['replans']
    assert first and all(p['origin_step'] == 0 for p in first), show(report)
    k = 1
    while k < len(timeline) and not timeline[k]['replans']:
        k += 1
    return k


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


def core_first_plan(scenario_name: str, behaviour: str):
    """The core's plan at step 0: the belief's snapshots, recognition, merge, solve."""
    from cohab_belief.belief import load_beliefs
    from cohab_core.pddl import load_task
    from cohab_core.scenario import load_scenario
    from cohab_planner.problem import PlanningProblem, preset
    from cohab_planner.solve import solve
    from cohab_recognition.pipeline import RecognitionSettings, scenario_pipelines
    from cohab_recognition.profiles import merge

    scenario = load_scenario(scenario_name)
    beliefs = load_beliefs(scenario)
    pipelines = scenario_pipelines(scenario, RecognitionSettings.of_scenario(scenario), beliefs)
    outputs = []
    for agent, pipeline in pipelines.items():
        snap = beliefs[agent].snapshot()
        outputs.append(pipeline.run(snap.hypotheses, snap.observations, snap.state,
                                    snap.step).profiles)
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    weights, horizon = preset(behaviour, HORIZON)
    problem = PlanningProblem(task, horizon, merge(outputs), scenario.resources,
                              scenario.robot.agent, weights, behaviour)
    result = solve(problem)
    assert result.status == 'OPTIMAL', result.reason
    return result


def check_first_plan_is_the_cores(report: dict[str, Any], behaviour: str):
    """Robot actions of steps 1..k (the origin-0 plan's span) = the core's plan's first k."""
    result = core_first_plan(report['args'][0], behaviour)
    k = first_plan_span(report)
    core = [('noop', ()) if op is None else (op.schema, op.args) for op in result.steps]
    core += [('noop', ())] * k
    robot = scenario_of(report).robot.agent
    executed = [action_of(s, robot)[:2] for s in report['timeline'][:k]]
    assert executed == core[:k], f'steps 1..{k}: {executed} vs core {core[:k]}\n{show(report)}'
    return result


def check_common(report: dict[str, Any]) -> None:
    summary, timeline = report['summary'], report['timeline']
    assert [s['step'] for s in timeline] == list(range(1, len(timeline) + 1)), show(report)
    assert summary['actual_conflicts'] == sum(len(s['conflicts']) for s in timeline)
    assert summary['stop_reason'] in ('all goals reached', f'{STEPS} steps run'), show(report)


# -- 1. compromise -----------------------------------------------------------------------------
def test_compromise_reaches_the_goal_without_conflict(compromise) -> None:
    check_common(compromise)
    summary = compromise['summary']
    assert summary['robot_goal_reached'], show(compromise)
    assert summary['actual_conflicts'] == 0, show(compromise)


def test_compromise_executes_a_valid_robot_plan(compromise) -> None:
    check_replay_and_robot_sequence(compromise)


def test_compromise_robot_follows_the_plan_in_effect(compromise) -> None:
    """Each step's robot action is the plan's action for that step (index step - origin).

    The plan in effect is the last one received before the world applied the step; one that
    arrived within the last moments before the tick may not have reached the executor in
    time, so the plan before it is accepted too.
    """
    plans: list[dict[str, Any]] = []
    mismatches = []
    for step in compromise['timeline']:
        plans += step['replans']
        t = step['step']
        action, args, _ = action_of(step, 'robot')
        expected = []
        for plan in plans[-2:]:
            k = t - plan['origin_step']
            runnable = plan['status'] in ('OPTIMAL', 'FEASIBLE')
            act = plan['actions'][k - 1] if runnable and 1 <= k <= len(plan['actions']) \
                else ['noop']
            expected.append(act)
        if plans and [action, *args] not in expected:
            mismatches.append((t, [action, *args], expected))
    assert not mismatches, f'{mismatches}\n{show(compromise)}'


def test_compromise_first_plan_is_the_cores_step_0_plan(compromise) -> None:
    # Only steps 1..k can be compared (k = 1 here: a re-plan arrives before step 2), since
    # the JSON does not carry the plans' steps.
    check_first_plan_is_the_cores(compromise, 'compromise')


# -- 2. opportunism ----------------------------------------------------------------------------
def test_opportunism_picks_up_mk1_after_the_commander_drops_it(opportunism) -> None:
    check_common(opportunism)
    summary = opportunism['summary']
    assert summary['robot_goal_reached'], show(opportunism)
    assert summary['actual_conflicts'] == 0, show(opportunism)
    drops = steps_where(opportunism, 'commander', 'drop_off', 'commander', 'mk1')
    picks = steps_where(opportunism, 'robot', 'pick_up_medkit', 'robot', 'mk1')
    assert drops and picks, show(opportunism)
    assert min(picks) > min(drops), show(opportunism)
    check_replay_and_robot_sequence(opportunism)


# -- 3. negotiation ----------------------------------------------------------------------------
# An accepted request binds the human: in the granted steps he starts no action on mk1 (one on
# a medkit he already holds goes on, ``cohab_sim.human_model``). It does not bind the robot:
# every re-plan weighs the newest profiles, and once the commander's first moves make it likely
# that he brings mk1 towards hall3 (where the robot triages), waiting for it there is cheaper
# than the negotiated pick-up in room2 (section 3.2's opportunism, k3), so whether the robot
# uses the first grant depends on whether that update reaches it before step 4.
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


def test_negotiation_accepted_executes_the_cores_negotiated_plan(negotiation_yes) -> None:
    check_replay_and_robot_sequence(negotiation_yes)
    result = check_first_plan_is_the_cores(negotiation_yes, 'negotiation')
    # The request sent is the core's request at step 0 (origin 0: plan steps = clock steps).
    sent = negotiation_yes['summary']['negotiation'][0]
    core = [(r.agent, r.resource, [[i.first, i.last] for i in r.intervals])
            for r in result.requests]
    assert (sent['agent'], sent['resource'], sent['intervals']) in core, (sent, core)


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
    assert all(s['holders']['mk1'] == 'intruder' for s in timeline if s['step'] >= at), \
        show(fault)
    tried = [t for t in steps_where(fault, 'robot', 'pick_up_medkit', 'robot', 'mk1',
                                    succeeded=None) if t >= at]
    assert tried, f'the robot never went for the taken mk1\n{show(fault)}'
    for t in tried:
        assert not action_of(timeline[t - 1], 'robot')[2], f'step {t}\n{show(fault)}'
    last_status = [p['status'] for s in timeline for p in s['replans']][-1]
    assert summary['robot_goal_reached'] or last_status == 'INFEASIBLE', show(fault)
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
