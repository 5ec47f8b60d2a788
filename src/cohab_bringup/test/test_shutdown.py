"""Every node process ends cleanly on SIGINT and on SIGTERM: exit 0 and a ``shutting down`` line.

Each node runs alone in a free ROS domain and is brought to active over its lifecycle
services (a Probe) before it gets the signal; waiting for its exit is a hang guard, not a
speed measurement. The planner also gets it after a solve (an OR-tools search that catches
SIGINT leaves it at its default action afterwards: exit -2) and in the middle of one: T = 200
negotiation with a 600 s time limit, from profiles (the worker thread) or from a PlanRequest
(the plan-request thread), once the process has used more CPU time than building that model
takes, so CP-SAT is searching. ``Planner.stop``, which the node's shutdown calls, is checked
in-process too. The recognition node gets it in the middle of a long exact update (searches
of up to 600 s, ``testing.long_update``) on each backend: Fast Downward processes, the
in-process A*, worker processes; it must exit within INTERRUPT_GUARD and leave no process of
its group behind.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from cohab_bringup.harness import Probe, Proc, free_domain, long_update, params_yaml, spawn
from cohab_core.names import load_agent_task
from cohab_core.scenario import load_scenario
from cohab_planner.cli import recognised
from cohab_planner.problem import PlanningProblem, preset
from cohab_planner.solve import Planner
from cohab_ros.convert.profiles import profiles_to_msg
from cohab_ros.held_goals import HeldGoals
from cohab_ros.params import STEP_ACTION
from cohab_ros.qos import STATE_QOS

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import BeliefState, PlanStep, ResourceProfiles, RobotPlan
from cohab_msgs.srv import PlanRequest

pytestmark = [pytest.mark.ros, pytest.mark.slow]

EXIT_GUARD = 30.0
"""Seconds a node may take to exit after the signal before the test calls it hung."""
SEARCHING_CPU = 8.0
"""CPU seconds past which the long solve is searching (building the model takes less)."""
LONG_SOLVE = {'behaviour': 'negotiation', 'horizon': 200, 'encoding': 'factored',
              'time_limit': 600.0}
SIGNALS = [signal.SIGINT, signal.SIGTERM]
INTERRUPT_GUARD = 10.0
"""Seconds the recognition node may take to exit mid-search: a hang guard well above the 2 s
target (bench/interrupt.py measures it), well below the 30 s an uninterrupted update kept it."""
IDLE_NODES = ['belief_node', 'recognition_node', 'viz_node', 'world_node', 'plan_executive',
              'pose_server', 'human_sim']


@pytest.fixture
def ros(tmp_path: Path) -> Iterator[tuple[int, Probe, Path]]:
    """A free ROS domain, a probe in it and a folder for the parameters file."""
    with free_domain() as domain, Probe(domain) as probe:
        yield domain, probe, tmp_path


def start_active(ros: tuple[int, Probe, Path], exe: str, **params: object) -> Proc:
    """Start node ``exe`` alone (scenario usar and ``params``) and bring it to active."""
    domain, probe, tmp = ros
    params_file = tmp / 'params.yaml'
    params_file.write_text(params_yaml({f'/{exe}': {'scenario': 'usar', **params}}))
    client = probe.lifecycle(exe)
    proc = spawn(exe, exe, '--ros-args', '--params-file', str(params_file), domain=domain)
    try:
        client.wait(30.0, alive=lambda: proc.alive)
        client.configure(30.0)
        client.activate(30.0)
    except Exception:
        proc.stop()
        raise
    return proc


def assert_exits_cleanly(proc: Proc, signum: signal.Signals) -> None:
    """Send ``signum`` to the node process alone: exit 0, the line saying why, no traceback."""
    with proc:
        assert_exits(proc, signum, EXIT_GUARD)


def assert_exits(proc: Proc, signum: signal.Signals, guard: float) -> None:
    """``assert_exits_cleanly`` within ``guard`` seconds, the process left to the caller."""
    start = len(proc.lines)
    proc.popen.send_signal(signum)
    code = proc.wait(guard)
    assert code == 0, f'{proc.name} exited {code}; output:\n{proc.tail()}'
    proc.wait_for_line(rf'\[{proc.name}\]: {signum.name}: shutting down$', 5.0, start)
    assert 'Traceback' not in proc.output


def publish_profiles(probe: Probe) -> None:
    """The usar humans' profiles (recognition with the believed goals), latched."""
    pub = probe.node.create_publisher(ResourceProfiles, '/recognition/profiles', STATE_QOS)
    pub.publish(profiles_to_msg(recognised(load_scenario('usar'))))


def wait_searching(probe: Probe, proc: Proc) -> None:
    """Spin until the node has used SEARCHING_CPU more CPU seconds (it is solving)."""
    base = proc.cpu_seconds()
    probe.spin_until(lambda: not proc.alive or proc.cpu_seconds() - base >= SEARCHING_CPU,
                     180.0, 'the planner solving')
    assert proc.alive, proc.tail()


@pytest.mark.parametrize('signum', SIGNALS, ids=lambda s: s.name)
@pytest.mark.parametrize('exe', IDLE_NODES)
def test_node_exits_cleanly_on_a_signal(ros, exe: str, signum: signal.Signals) -> None:
    assert_exits_cleanly(start_active(ros, exe), signum)


@pytest.mark.parametrize('signum', SIGNALS, ids=lambda s: s.name)
def test_planner_exits_cleanly_after_a_solve(ros, signum: signal.Signals) -> None:
    _, probe, _ = ros
    proc = start_active(ros, 'planner_node', horizon=12)
    publish_profiles(probe)
    proc.wait_for_line(r'\[planner_node\]: plan at step 0: OPTIMAL', 60.0)
    assert_exits_cleanly(proc, signum)


@pytest.mark.parametrize(('source', 'signum'), [('profiles', signal.SIGINT),
                                                ('profiles', signal.SIGTERM),
                                                ('plan_request', signal.SIGINT)],
                         ids=['profiles-SIGINT', 'profiles-SIGTERM', 'plan_request-SIGINT'])
def test_planner_exits_cleanly_mid_solve(ros, source: str, signum: signal.Signals) -> None:
    _, probe, _ = ros
    if source == 'profiles':
        proc = start_active(ros, 'planner_node', **LONG_SOLVE)
        publish_profiles(probe)
    else:
        proc = start_active(ros, 'planner_node', **{**LONG_SOLVE, 'horizon': 12,
                                                    'behaviour': 'compromise'})
        publish_profiles(probe)
        proc.wait_for_line(r'\[planner_node\]: plan at step 0: OPTIMAL', 60.0)
        client = probe.node.create_client(PlanRequest, '/robot/plan_request')
        probe.spin_until(client.service_is_ready, 30.0, 'robot/plan_request')
        answer = client.call_async(PlanRequest.Request(horizon=200, behaviour='negotiation'))
    wait_searching(probe, proc)
    plans = len([line for line in proc.lines if 'plan at step' in line])
    if source == 'plan_request':
        assert not answer.done()
    assert_exits_cleanly(proc, signum)
    # the solve was stopped, not finished: nothing planned after the signal
    assert len([line for line in proc.lines if 'plan at step' in line]) == plans


@pytest.mark.parametrize('signum', SIGNALS, ids=lambda s: s.name)
def test_executive_cancels_its_goal_in_flight_on_a_signal(ros, signum: signal.Signals) -> None:
    """No action goal is left running: the executive cancels it before it exits."""
    _, probe, _ = ros
    goals, canceled = [], []
    server = HeldGoals(probe.node, ExecutePlanStep, STEP_ACTION, on_goal=goals.append,
                       on_cancel=lambda handle: canceled.append(handle) or
                       ExecutePlanStep.Result(reason='canceled'))
    plan = probe.node.create_publisher(RobotPlan, '/robot/plan', STATE_QOS)
    plan.publish(RobotPlan(status='OPTIMAL', origin_step=0, steps=[
        PlanStep(index=1, action='move', arguments=['robot', 'room1', 'hall1'])]))
    proc = start_active(ros, 'plan_executive')
    probe.spin_until(lambda: goals, 30.0, 'the goal of step 1')
    assert not canceled
    start = len(proc.lines)
    with proc:
        proc.popen.send_signal(signum)
        # the server answers the cancel while the executive waits for it (it spins meanwhile)
        try:
            probe.spin_until(lambda: canceled, EXIT_GUARD, 'the cancel of the goal in flight')
        except TimeoutError as err:
            raise AssertionError(f'{err}; the executive said:\n{proc.tail()}') from None
        probe.spin_until(lambda: not proc.alive, EXIT_GUARD, 'the executive exiting')
        assert proc.wait(EXIT_GUARD) == 0, proc.tail()
        proc.wait_for_line(rf'\[plan_executive\]: {signum.name}: shutting down$', 5.0, start)
    assert canceled[0] is goals[0]
    assert 'Traceback' not in proc.output and 'canceled' in proc.output
    server.destroy()


def test_planner_stop_ends_the_running_solve_and_every_later_one() -> None:
    scenario = load_scenario('usar')
    weights, horizon = preset('negotiation', 200)
    problem = PlanningProblem(load_agent_task(scenario, scenario.robot), horizon,
                              recognised(scenario), scenario.resources, scenario.robot.agent,
                              weights, 'negotiation')
    planner = Planner()
    results = []
    solving = threading.Thread(target=lambda: results.append(
        planner.solve(problem, encoding='factored', time_limit=600.0)))
    solving.start()
    try:
        for _ in range(1200):  # a hang guard of 120 s
            if planner.solvers.searching or not solving.is_alive():
                break
            solving.join(0.1)
        assert planner.solvers.searching == 1
    finally:
        planner.stop()
        solving.join(EXIT_GUARD)
    assert not solving.is_alive()
    assert results[0].status in ('FEASIBLE', 'UNKNOWN')
    later = planner.solve(problem, encoding='factored', time_limit=600.0)
    assert later.status == 'UNKNOWN' and 'time limit reached' in later.reason


@pytest.mark.parametrize(('search', 'signum'), [
    ('fd', signal.SIGINT), ('fd', signal.SIGTERM), ('internal', signal.SIGTERM),
    ('internal-jobs2', signal.SIGINT)], ids=lambda v: getattr(v, 'name', v))
def test_recognition_exits_mid_search(ros, search: str, signum: signal.Signals) -> None:
    _, probe, tmp = ros
    params, belief, done = long_update(search, tmp)
    proc = start_active(ros, 'recognition_node', **params)
    pub = probe.node.create_publisher(BeliefState, '/belief/state', STATE_QOS)
    base = proc.group_cpu()
    pub.publish(belief)
    probe.spin_until(lambda: not proc.alive or proc.group_cpu() - base >= SEARCHING_CPU / 2,
                     180.0, 'recognition searching')
    assert proc.alive, proc.tail()
    assert done not in proc.output  # the update is under way
    with proc:
        assert_exits(proc, signum, INTERRUPT_GUARD)
        assert done not in proc.output  # nothing of it published
        try:  # Fast Downward and worker processes killed (they end at once, a zombie reaped)
            probe.spin_until(lambda: not proc.group(), 5.0, 'its processes gone')
        except TimeoutError:
            pytest.fail(f'processes of the node left behind: {proc.group()}')
