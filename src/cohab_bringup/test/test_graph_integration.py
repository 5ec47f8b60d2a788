"""Headless integration: belief, recognition and planner nodes as processes, the USAR bag replayed.

One graph per module (in a ROS domain of its own, torn down even if a test fails); every
test starts from a known belief with the belief node's ``~/reset`` service. Test order
matters only for speed: ``usar_run`` (the 1x replay) is shared by the first tests.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from cohab_bringup.harness import Inbox, NodeGraph, Probe, free_domain, spawn

from cohab_bringup import bagio
from cohab_msgs.msg import (
    BeliefState,
    GoalDistribution,
    HumanAction,
    ResourceProfiles,
    RobotPlan,
)
from cohab_msgs.srv import ResetBelief

pytestmark = [pytest.mark.ros, pytest.mark.slow]

USAR_BAG = bagio.bundled_bag()
N_OBS = 12
# Section 3.1's setting (compromise, T = 12) after the commander's whole plan was observed: he
# did triage in room1 and dropped mk1 there, where the robot starts. The cheapest plan is then
# to take mk1 in room1 and walk to hall3 (6 actions instead of the 8 of the step-0 plan via
# room2), but the goals other than room1 keep some posterior mass and their predicted plans
# pick mk1 up again in the first steps (usage profile ~0.26 at steps 1-4, a thin tail after):
# a NOOP costs nothing and a conflict costs k2 * G, so the robot waits as long as T = 12 lets
# it (six actions: the pick-up at step 7 at the latest), then acts.
EXPECTED_FINAL = ['PICK_UP_MEDKIT_ROBOT_MK1_ROOM1', 'MOVE_ROBOT_ROOM1_HALL1',
                  'MOVE_ROBOT_HALL1_HALL2', 'MOVE_ROBOT_HALL2_HALL3',
                  'CONDUCT_TRIAGE_ROBOT_HALL3', 'DROP_OFF_ROBOT_MK1_HALL3']


@dataclass
class Graph:
    """The running graph and the probe's inboxes on its topics."""

    domain: int
    probe: Probe
    nodes: NodeGraph
    beliefs: Inbox
    goals: Inbox
    profiles: Inbox
    plans: Inbox

    def since(self, box: Inbox, t0: float) -> list:
        """Messages of an inbox received after monotonic time t0."""
        return [m for t, m in box.items if t >= t0]

    def wait_plan(self, origin_step: int, t0: float, timeout: float = 30.0) -> RobotPlan:
        """The first plan for ``origin_step`` received after t0."""
        def found() -> RobotPlan | None:
            return next((m for m in self.since(self.plans, t0) if m.origin_step == origin_step),
                        None)
        return self.probe.spin_until(found, timeout, f'plan at step {origin_step}')

    def reset(self) -> float:
        """Reset the belief, wait until the graph re-planned from step 0; the reset time."""
        t0 = time.monotonic()
        answer = self.probe.call(ResetBelief, '/belief_node/reset', ResetBelief.Request())
        assert answer.success, answer.message
        self.wait_plan(0, t0)
        return time.monotonic()

    def replay(self, *args: str, timeout: float = 60.0) -> str:
        """Replay the USAR bag; wait for its exit and the plan after the last observation."""
        t0 = time.monotonic()
        proc = spawn('replay', 'replay', str(USAR_BAG), *args, domain=self.domain)
        try:
            self.probe.spin_until(lambda: not proc.alive, timeout, 'replay exit')
            assert proc.wait(5.0) == 0, proc.output
            self.wait_plan(N_OBS, t0, timeout)
        finally:
            proc.stop()
        return proc.output


@pytest.fixture(scope='module')
def graph() -> Iterator[Graph]:
    with free_domain() as domain, Probe(domain, 'integration_probe') as probe:
        beliefs = probe.inbox('/belief/state', BeliefState)
        goals = probe.inbox('/recognition/goals', GoalDistribution)
        profiles = probe.inbox('/recognition/profiles', ResourceProfiles)
        plans = probe.inbox('/robot/plan', RobotPlan)
        with NodeGraph(domain, probe) as nodes:
            nodes.start_all()
            g = Graph(domain, probe, nodes, beliefs, goals, profiles, plans)
            g.wait_plan(0, 0.0, 60.0)
            yield g


@dataclass
class Run:
    """What one 1x replay of the USAR bag produced."""

    profiles: list[ResourceProfiles]
    plans: list[RobotPlan]
    goals: list[GoalDistribution]
    output: str


@pytest.fixture(scope='module')
def usar_run(graph: Graph) -> Run:
    t0 = graph.reset()
    out = graph.replay('--rate', '1')
    graph.probe.spin_for(1.0)  # anything late (a second plan for one update) would show
    return Run(graph.since(graph.profiles, t0), graph.since(graph.plans, t0),
               graph.since(graph.goals, t0), out)


def core_result(profiles: ResourceProfiles, horizon: int, behaviour: str):
    """The plan the core planner computes for these profiles (what ``plan`` would print)."""
    from dataclasses import replace

    from cohab_core.pddl import load_task
    from cohab_core.scenario import load_scenario
    from cohab_planner.problem import PlanningProblem, preset
    from cohab_planner.solve import solve
    from cohab_ros.convert.profiles import profiles_from_msg

    scenario = load_scenario('usar')
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    weights, _ = preset(behaviour)
    problem = PlanningProblem(task, horizon, profiles_from_msg(profiles), scenario.resources,
                              scenario.robot.agent, replace(weights), behaviour)
    result = solve(problem)
    assert result.status == 'OPTIMAL', result.reason
    return result


def names(plan: RobotPlan) -> list[str]:
    """Listing names of a plan's steps, NOOP included."""
    return [s.name for s in plan.steps]


def observed(msg: HumanAction) -> tuple[int, str, tuple[str, ...]]:
    """An observation's step, action and arguments."""
    return msg.step, msg.action, tuple(msg.arguments)


def test_usar_bag_yields_the_expected_final_plan(usar_run: Run) -> None:
    assert 'replayed 12 messages' in usar_run.output
    final_profiles = usar_run.profiles[-1]
    assert final_profiles.origin_step == N_OBS
    final = usar_run.plans[-1]
    assert final.origin_step == N_OBS
    assert final.status == 'OPTIMAL', final.reason
    assert final.behaviour == 'compromise' and final.horizon == 12
    core = core_result(final_profiles, final.horizon, final.behaviour)
    assert final.objective == pytest.approx(core.objective, abs=1e-9)  # as good as a fresh solve
    actions = [n for n in names(final) if n != 'NOOP']
    assert actions == EXPECTED_FINAL
    # The commander's goal holds: the goals his actions all but rule out are not predicted
    # (plausibility), no use of mk1 is left, and the robot acts at once instead of waiting.
    usage = next(list(p.probability) for p in final_profiles.profiles
                 if p.resource == 'mk1' and p.kind == p.USAGE)
    assert max(usage) == 0.0, usage
    assert names(final)[:len(EXPECTED_FINAL)] == EXPECTED_FINAL
    assert [s.index for s in final.steps] == list(range(1, final.horizon + 1))
    assert final.total_cost == len(EXPECTED_FINAL)


def test_posterior_follows_the_observations(usar_run: Run) -> None:
    counts = [g.observation_count for g in usar_run.goals]
    assert counts == sorted(counts) and counts[-1] == N_OBS
    final = max(usar_run.goals[-1].goals, key=lambda g: g.probability)
    assert 'room1' in final.name
    assert abs(sum(g.probability for g in usar_run.goals[-1].goals) - 1.0) < 1e-6


def test_planner_replans_on_every_profile_update(usar_run: Run) -> None:
    profile_steps = [p.origin_step for p in usar_run.profiles]
    plan_steps = [p.origin_step for p in usar_run.plans]
    # every update (one per accepted observation at 1x) got exactly one plan, in order
    assert profile_steps == list(range(1, N_OBS + 1))
    assert plan_steps == profile_steps


def test_late_started_planner_receives_the_latched_profiles(graph: Graph, usar_run: Run) -> None:
    late = graph.probe.inbox('/late/robot/plan', RobotPlan)
    t0 = time.monotonic()
    graph.nodes.start('planner', 'late_planner', '-r', '/robot/plan:=/late/robot/plan',
                      '-r', '/robot/negotiation:=/late/robot/negotiation',
                      '-r', '/robot/plan_request:=/late/robot/plan_request')
    try:
        plan = graph.probe.spin_until(lambda: late.last, 30.0, 'plan of the late planner')
    finally:
        graph.nodes.stop('late_planner')
    assert late.items[-1][0] >= t0
    assert plan.origin_step == N_OBS  # it planned from the latched step-12 profiles
    assert names(plan) == names(usar_run.plans[-1])
    assert len(graph.since(graph.plans, t0)) == 0  # the main planner was not disturbed


def test_restarted_recognition_resumes_and_converges(graph: Graph, usar_run: Run) -> None:
    before = graph.plans.last
    assert before.origin_step == N_OBS
    graph.nodes.kill('recognition_node')
    t0 = time.monotonic()
    graph.nodes.start('recognition')
    profiles = graph.probe.spin_until(lambda: graph.since(graph.profiles, t0), 30.0,
                                      'profiles of the restarted recognition')
    assert profiles[0].origin_step == N_OBS  # from the latched belief state
    plan = graph.wait_plan(N_OBS, t0)
    assert names(plan) == names(before) and plan.status == before.status


def test_replay_at_10x_loses_no_observation(graph: Graph) -> None:
    t0 = graph.reset()
    graph.replay('--rate', '10')
    final = graph.probe.spin_until(
        lambda: (graph.beliefs.last if graph.beliefs.last.step == N_OBS else None), 10.0,
        'belief at step 12')
    assert len(final.observations) == N_OBS
    assert [o.step for o in final.observations] == list(range(1, N_OBS + 1))  # none lost
    # The belief node publishes one state per batch (a batch is one observation unless the
    # worker fell behind): the states come in step order, each one a prefix of the final one.
    states = graph.since(graph.beliefs, t0)
    steps = [b.step for b in states]
    assert steps == sorted(set(steps)) and steps[-1] == N_OBS, steps
    labels = [observed(o) for o in final.observations]
    for state in states:
        assert [observed(o) for o in state.observations] == labels[:len(state.observations)]
