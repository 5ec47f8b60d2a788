"""sim: run one closed-loop episode on the real node graph (``./cohab sim SCENARIO``).

The graph of an episode, every node a process of its own, lifecycle-managed by graph's
machinery (``graph.run_graph``: same parameters file, ``--params``, ``-p``, shutdown and
signal handling), configured and activated in this order:

- one ``belief_node`` per human, as ``graph`` runs them (``humans.belief_nodes``);
- ``recognition_node``;
- ``planner_node`` with ``behaviour`` = ``--behaviour`` (default: a ``-p behaviour:=``,
  else the scenario's ``parameters.behaviour``, else compromise);
- ``plan_executive`` (cohab_executive), whose goals the world serves (its default server
  ``/robot/execute_step``);
- one ``human_sim`` per human (``/human_sim`` for a scenario with one human, else
  ``/<agent>/human_sim``), with ``agent``, ``accept`` = ``--accept``, ``seed`` = ``--seed``,
  and for the first human ``real_goal`` = ``--real-goal``;
- ``world_node`` last (its activation publishes step 0, which starts the agents), with
  ``step_period`` = ``--step-period`` (0.5 s), ``seed``, ``max_steps`` = ``--steps`` (30) and
  ``faults`` = the ``--faults`` texts (e.g. ``take mk1 by intruder at 4``).

``--clock lockstep`` (default ``wall``) gives world_node, recognition_node, planner_node and
plan_executive ``clock`` = lockstep: the world applies a step as soon as the planner has
answered everything of the step before and every agent has acted (docs/closed_loop.md), so
the episode does not depend on the machine's speed and ``--step-period`` is not used; the
planner then solves with one CP-SAT worker (``workers`` = 1, deterministic). The episode is
the one ``cohab_eval.episode`` runs in-process.

Before any node starts: ``--faults`` texts are parsed (a bad one is a usage error), a
``--real-goal`` the first human cannot pursue (unknown words, or no plan of his own actions
reaches it from his initial state, found within REAL_GOAL_SECONDS) is refused with one line,
status 2, and every node's parameters are checked as ``graph`` does (``preflight``).

The runner records ``/world/steps`` (WorldStep), ``/robot/plan`` (RobotPlan),
``/robot/negotiation`` (NegotiationRequest) and ``/human/negotiation_response``
(NegotiationResponse). It stops when a WorldStep lists the robot and every simulated human
in ``goals_reached`` (the world judges each agent by the goal of its problem file, so a
human sent after another ``--real-goal`` may keep the episode going to ``--steps``), when step
``--steps`` has been applied, or after ``--timeout`` (default: 60 s + 3 periods per step);
then it deactivates and shuts the nodes down and prints the episode.

Bookkeeping:

- a step's *re-plans* are the RobotPlans received after WorldStep t-1 and before WorldStep t
  (those before step 1, the initial plan among them, count for step 1); the summary's
  ``re-plans`` counts every plan after the first one;
- *executed plan cost* sums, over the robot's successful non-NOOP actions, the cost of the
  action in the plan that was current when it was submitted: the plan executive sends its
  goal for step t from the latest plan it has once step t-1 is done (and cancels it for the
  new action when a plan changes it before step t), so that is the latest plan received
  before WorldStep t; the
  plan step with the same action and arguments gives the cost (the one at index
  t - origin_step first); if that plan has no such step an earlier plan's is used, else 0;
- *actual conflicts* are the WorldSteps' conflicts (section 4.2's F);
- *negotiation*: every request with the answer of its agent (the first response for the
  same agent and resource after it), or ``no answer``;
- *regret* against the clairvoyant robot (``cohab_planner.clairvoyant``): the robot's best
  plan given what the humans actually did (their actions of the timeline replayed without
  the robot, ``cohab_sim.actual``), the cheapest conflict-free one within the planner's T and
  the earliest goal among those; ``regret_steps`` = the robot's goal step minus its goal
  step, ``regret_cost`` = the executed plan cost minus its cost (both None on a miss).

Output: one line per step, as it happens, then a summary block; with ``--json`` nothing but one
JSON object at the end (``scenario``, ``behaviour``, ``summary``, ``timeline``). The nodes'
output and the runner's messages go to stderr (nodes at ``--log-level warn`` unless told
otherwise). ``--plot FILE.png`` also draws the episode (``cohab_viz.plots.episode_figure``:
actions, holders, conflicts, re-plans, and each human's predicted usage of each resource from
the latest ``/recognition/profiles`` received before the step ran); its folder must exist and
be writable, else the run stops before it starts (status 2). Exit status: 0 when the episode
ran (whatever its result, a timeout included), 1 when a node failed or died or the figure could
not be written, 2 on bad usage (a scenario that cannot be read, a ``--plot`` folder, included).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from typing import Any

from cohab_core.errors import CohabError, SimulationError
from cohab_core.execution import PlanView
from cohab_core.plan import NegotiationAnswer, NegotiationRequest
from cohab_core.profile import ProfileKind, ProfileSet
from cohab_core.scenario import Scenario, load_scenario
from cohab_core.search import SearchLimits, astar
from cohab_core.world_step import ActionOutcome, Conflict, StepRecord
from cohab_sim.human_model import HumanModel
from cohab_sim.world import MAX_STEPS, World, parse_fault
from cohab_viz.plots import (
    EpisodeRecord,
    Replan,
    episode_figure,
    plot_path_problem,
)

from .graph import (
    NODES,
    Child,
    NodeSpec,
    Runner,
    add_graph_arguments,
    check_graph_arguments,
    run_command,
)
from .humans import belief_nodes

BEHAVIOURS = ('compromise', 'opportunism', 'negotiation', 'custom')
CLOCKS = ('wall', 'lockstep')
DEFAULT_STEPS = 30
DEFAULT_PERIOD = 0.5
LOCKSTEP_SECONDS = 10.0
"""The default ``--timeout`` of a lockstep episode allows this much per step (plus 60 s)."""
INT64 = 2**63
"""Integer node parameters are 64-bit: --seed is in [-INT64, INT64)."""


# -- the episode record (no rclpy) ------------------------------------------------------------
@dataclass
class Plan:
    """A received RobotPlan, reduced to what the episode needs."""

    solve_time: float
    status: str
    origin_step: int
    steps: list[tuple[int, str, tuple[str, ...], float]]  # index, action, arguments, cost
    awaiting: int = 0  # negotiation requests still unanswered when it was published

    def cost_of(self, action: str, arguments: tuple[str, ...], step: int) -> float | None:
        """The cost of the action in this plan (index step - origin first); None if absent."""
        index = step - self.origin_step
        same = [s for s in self.steps if s[1] == action and s[2] == arguments]
        same.sort(key=lambda s: s[0] != index)
        return same[0][3] if same else None

    def by_step(self) -> dict[int, tuple[str, tuple[str, ...]]]:
        """Absolute step -> (action, arguments) of every plan step."""
        return {self.origin_step + index: (action, arguments)
                for index, action, arguments, _ in self.steps}

    def changed_from(self, previous: Plan) -> bool:
        """Whether this plan differs from ``previous`` on the absolute steps both cover."""
        old, new = previous.by_step(), self.by_step()
        shared = [t for t in new if t in old]
        return (self.status != previous.status or not shared
                or any(old[t] != new[t] for t in shared))

    def as_dict(self) -> dict[str, Any]:
        """The timeline's view of a re-plan."""
        return {'solve_time': self.solve_time, 'status': self.status,
                'origin_step': self.origin_step,
                'actions': [[action, *arguments] for _, action, arguments, _ in self.steps]}


@dataclass
class EpisodeStep:
    """One world step as the timeline shows it."""

    step: int
    actions: dict[str, dict[str, Any]]
    holders: dict[str, str]
    conflicts: list[dict[str, Any]]
    goals_reached: list[str]
    replans: list[Plan] = field(default_factory=list)
    robot_cost: float | None = None  # the cost counted for the robot's action, if any
    usage: dict[tuple[str, str], float] = field(default_factory=dict)
    """(human, resource) -> predicted usage for this step by the latest profiles before it."""

    def as_dict(self) -> dict[str, Any]:
        """The timeline entry of ``--json``."""
        return {'step': self.step, 'actions': self.actions, 'holders': self.holders,
                'conflicts': self.conflicts, 'goals_reached': self.goals_reached,
                'replans': [p.as_dict() for p in self.replans]}


@dataclass
class Negotiation:
    """A negotiation request and its answer (None: none arrived)."""

    request: NegotiationRequest
    step: int  # the last world step before the request arrived
    accepted: bool | None = None
    reason: str = ''

    @property
    def intervals(self) -> list[tuple[int, int]]:
        """The request's intervals as (first, last) steps."""
        return [(i.first, i.last) for i in self.request.intervals]

    def as_dict(self) -> dict[str, Any]:
        """The summary's view."""
        answer = {None: 'no answer', True: 'accepted', False: 'refused'}[self.accepted]
        return {'agent': self.request.agent, 'resource': self.request.resource,
                'intervals': [list(i) for i in self.intervals], 'sentence': self.request.sentence,
                'step': self.step, 'answer': answer, 'reason': self.reason}


class Episode:
    """What happened in an episode, fed message by message (converted: ``cohab_ros.convert``)."""

    def __init__(self, robot: str, humans: list[str]) -> None:
        self.robot = robot
        self.humans = humans
        self.timeline: list[EpisodeStep] = []
        self.plans: list[Plan] = []
        self.pending: list[Plan] = []  # plans since the last step
        self.current: Plan | None = None  # the latest plan received
        self.negotiations: list[Negotiation] = []
        self.reached: dict[str, int] = {}  # agent -> first step its goal held
        self.last_step = 0
        self.profiles: ProfileSet | None = None  # the latest profiles received

    def on_profiles(self, profiles: ProfileSet) -> None:
        """The latest /recognition/profiles (converted): read for the steps that follow."""
        self.profiles = profiles

    def _usage(self, step: int) -> dict[tuple[str, str], float]:
        """Each human's usage probability of each resource for ``step``, latest profiles."""
        if self.profiles is None:
            return {}
        origin = self.profiles.origin_step
        default = self.humans[0] if self.humans else ''
        return {(p.source_agent or default, p.resource): p.at(max(0, step - origin))
                for p in self.profiles.profiles if p.kind is ProfileKind.USAGE}

    def on_plan(self, view: PlanView) -> None:
        """A RobotPlan: a re-plan of the coming step."""
        plan = Plan(view.seconds, view.status, view.origin_step,
                    [(s.index, s.action, s.args, s.cost) for s in view.steps], view.awaiting)
        self.plans.append(plan)
        self.pending.append(plan)

    def on_step(self, record: StepRecord, goals_reached: tuple[str, ...] = ()
                ) -> EpisodeStep | None:
        """A WorldStep; the new timeline entry (None for step 0 or a repeated step)."""
        for agent in goals_reached:
            self.reached.setdefault(agent, record.step)
        if record.step == 0 or record.step <= self.last_step:
            return None
        self.last_step = record.step
        actions = {o.agent: {'action': o.action, 'arguments': list(o.args),
                             'succeeded': o.succeeded, 'reason': o.reason}
                   for o in record.outcomes}
        # The plan the executor used for this step: the latest one before this WorldStep.
        plans_before = [*self.plans]
        step = EpisodeStep(record.step, actions, dict(record.holders),
                           [{'step': c.step, 'resource': c.resource, 'agents': list(c.agents)}
                            for c in record.conflicts], sorted(goals_reached), self.pending,
                           usage=self._usage(record.step))
        self.pending = []
        robot = actions.get(self.robot)
        if robot and robot['succeeded'] and robot['action'] != 'noop':
            args = tuple(robot['arguments'])
            for plan in reversed(plans_before):
                cost = plan.cost_of(robot['action'], args, step.step)
                if cost is not None:
                    step.robot_cost = cost
                    break
            else:
                step.robot_cost = 0.0
        self.timeline.append(step)
        return step

    def done(self) -> bool:
        """Whether the robot and every human have reached their goals (in the last step)."""
        if not self.timeline:
            return False
        reached = set(self.timeline[-1].goals_reached)
        return self.robot in reached and all(h in reached for h in self.humans)

    def _unanswered(self, request: NegotiationRequest) -> Negotiation | None:
        """The unanswered negotiation of ``request`` (same agent, resource, intervals), if any."""
        return next((n for n in self.negotiations
                     if n.accepted is None and n.request == request), None)

    def on_request(self, request: NegotiationRequest) -> None:
        """A NegotiationRequest; a repeat of one still unanswered is the same negotiation."""
        if self._unanswered(request) is None:
            self.negotiations.append(Negotiation(request, self.last_step))

    def on_response(self, request: NegotiationRequest, answer: NegotiationAnswer) -> None:
        """A NegotiationResponse: answers the unanswered request it names; a repeat, none."""
        negotiation = self._unanswered(request)
        if negotiation is not None:
            negotiation.accepted, negotiation.reason = answer.accepted, answer.reason

    def record(self, title: str = '') -> EpisodeRecord:
        """The timeline as ``cohab_viz.plots`` draws it (every plan after the first a re-plan)."""
        order = [*self.humans, self.robot]
        order += sorted({a for s in self.timeline for a in s.actions} - set(order))
        resources = sorted({r for s in self.timeline for r in s.holders})
        keys = sorted({k for s in self.timeline for k in s.usage},
                      key=lambda k: (order.index(k[0]) if k[0] in order else len(order), k[1]))
        actions: dict[str, list[ActionOutcome | None]] = {a: [] for a in order}
        for s in self.timeline:
            for agent in order:
                done = s.actions.get(agent)
                actions[agent].append(None if done is None else ActionOutcome(
                    agent, done['action'], tuple(done['arguments']), done['succeeded'], (),
                    done['reason']))
        replans: list[Replan] = []
        previous: Plan | None = None
        for s in self.timeline:
            for plan in s.replans:
                if previous is not None:
                    replans.append(Replan(s.step, plan.solve_time, plan.changed_from(previous),
                                          plan.status))
                previous = plan
        return EpisodeRecord(
            steps=tuple(s.step for s in self.timeline), actions=actions,
            holders={r: [s.holders.get(r, '') for s in self.timeline] for r in resources},
            conflicts=tuple(Conflict(c['step'], c['resource'], tuple(c['agents']))
                            for s in self.timeline for c in s.conflicts),
            replans=tuple(replans),
            usage={k: [s.usage.get(k) for s in self.timeline] for k in keys},
            goals_reached=dict(self.reached), title=title)

    def settle_costs(self) -> None:
        """Lockstep: each robot action's cost from the settled plan it was taken from.

        On the lockstep clock the action of step t comes from the settled plan of origin
        t - 1, whichever order the runner received the plan and the WorldStep in.
        """
        for step in self.timeline:
            if step.robot_cost is None:
                continue
            robot = step.actions[self.robot]
            settled = [p for p in self.plans if p.origin_step == step.step - 1 and not p.awaiting]
            if settled:
                cost = settled[-1].cost_of(robot['action'], tuple(robot['arguments']), step.step)
                step.robot_cost = step.robot_cost if cost is None else cost

    def summary(self, stop_reason: str) -> dict[str, Any]:
        """The summary of ``--json`` (and of the text block)."""
        conflicts = [c for s in self.timeline for c in s.conflicts]
        return {
            'steps': len(self.timeline),
            'robot_goal_reached': self.robot in self.reached,
            'robot_goal_step': self.reached.get(self.robot),
            'goals_reached': dict(sorted(self.reached.items())),
            'executed_plan_cost': sum(s.robot_cost or 0.0 for s in self.timeline),
            'actual_conflicts': len(conflicts),
            'conflicts': conflicts,
            'plans': len(self.plans),
            'replans': max(0, len(self.plans) - 1),
            'solve_time_total': sum(p.solve_time for p in self.plans),
            'negotiation': [n.as_dict() for n in self.negotiations],
            'stop_reason': stop_reason,
            'regret_steps': None, 'regret_cost': None, 'clairvoyant': None,
        }

    def human_actions(self) -> list[dict[str, tuple[str, tuple[str, ...]] | None]]:
        """Per step, each human's action that succeeded (None: NOOP or failed)."""
        return [{a: (d['action'], tuple(d['arguments'])) if d['succeeded']
                 and d['action'] != 'noop' else None
                 for a, d in s.actions.items() if a in self.humans} for s in self.timeline]


# -- text output ----------------------------------------------------------------------------
def _action_text(action: dict[str, Any]) -> str:
    text = ' '.join([action['action'], *action['arguments']])
    if not action['succeeded']:
        text += f' FAILED ({action["reason"] or "no reason given"})'
    return text


def format_step(step: EpisodeStep, order: list[str], newly_reached: list[str]) -> str:
    """One timeline line: every agent's action, holders, conflicts, re-plans."""
    agents = [a for a in order if a in step.actions]
    agents += sorted(a for a in step.actions if a not in order)
    parts = [f'{a}: {_action_text(step.actions[a])}' for a in agents]
    holders = ' '.join(f'{r}={h or "-"}' for r, h in sorted(step.holders.items())) or '-'
    conflicts = ', '.join(f'{c["resource"]}: {",".join(c["agents"])}'
                          for c in step.conflicts) or '-'
    replans = f'{len(step.replans)}'
    if step.replans:
        replans += ' (' + ', '.join(f'{p.solve_time * 1000:.0f} ms' for p in step.replans) + ')'
    line = (f'step {step.step:2d}  ' + ' | '.join(parts) + f' | holders {holders} | '
            f'conflicts {conflicts} | replans {replans}')
    if newly_reached:
        line += f' | goal reached: {", ".join(newly_reached)}'
    return line


def format_summary(scenario: str, behaviour: str, summary: dict[str, Any]) -> str:
    """The summary block."""
    step = summary['robot_goal_step']
    lines = [f'summary: {scenario}, {behaviour}, {summary["steps"]} steps '
             f'({summary["stop_reason"]})',
             '  robot goal reached: ' + (f'step {step}' if step is not None else 'not reached')]
    others = {a: s for a, s in summary['goals_reached'].items()}
    if others:
        lines.append('  goals reached: ' + ', '.join(f'{a} step {s}' for a, s in others.items()))
    lines.append(f'  executed plan cost: {summary["executed_plan_cost"]:g}')
    conflicts = '; '.join(f'step {c["step"]} {c["resource"]} ({", ".join(c["agents"])})'
                          for c in summary['conflicts'])
    lines.append(f'  actual conflicts: {summary["actual_conflicts"]}'
                 + (f' - {conflicts}' if conflicts else ''))
    lines.append(f'  re-plans: {summary["replans"]} ({summary["plans"]} plans, solve time '
                 f'{summary["solve_time_total"]:.3f} s in all)')
    best = summary.get('clairvoyant')
    if best is not None:
        regret = ('none (goal missed)' if summary['regret_steps'] is None else
                  f'{summary["regret_steps"]} steps, cost {summary["regret_cost"]:g}')
        lines.append(f'  regret: {regret} (clairvoyant robot: goal at step {best["goal_step"]}, '
                     f'cost {best["cost"]:g})')
    if not summary['negotiation']:
        lines.append('  negotiation: none')
    for n in summary['negotiation']:
        lines.append(f'  negotiation: requested "{n["sentence"]}" (to {n["agent"]}, after step '
                     f'{n["step"]}) -> {n["answer"]}'
                     + (f' ({n["reason"]})' if n['reason'] else ''))
    return '\n'.join(lines)


# -- the runner -----------------------------------------------------------------------------
class SimRunner(Runner):
    """graph's Runner recording an episode and stopping when it is over."""

    prog = 'sim'

    def __init__(self, args: argparse.Namespace, children: list[Child],
                 stopping: list[str]) -> None:
        super().__init__(args, children, stopping)
        self.episode = Episode(args.robot, args.humans)

    def subscribe(self) -> None:
        """The four topics of the episode (volatile ones from before activation)."""
        from cohab_ros.qos import NEGOTIATION_QOS, STEP_HISTORY, state_qos

        from cohab_msgs.msg import (
            NegotiationRequest,
            NegotiationResponse,
            RobotPlan,
            WorldStep,
        )

        latched = state_qos(1)
        self.node.create_subscription(WorldStep, '/world/steps', self._on_step,
                                      state_qos(STEP_HISTORY))  # every step, none lost
        self.node.create_subscription(RobotPlan, '/robot/plan', self._on_plan, latched)
        self.node.create_subscription(NegotiationRequest, '/robot/negotiation',
                                      self._on_request, NEGOTIATION_QOS)
        self.node.create_subscription(NegotiationResponse, '/human/negotiation_response',
                                      self._on_response, NEGOTIATION_QOS)
        if self.args.plot:
            from cohab_msgs.msg import ResourceProfiles
            self.node.create_subscription(ResourceProfiles, '/recognition/profiles',
                                          self._on_profiles, latched)

    def announce(self) -> None:
        """Log the start (stdout is the episode's)."""
        clock = ('on the lockstep clock' if self.args.clock == 'lockstep'
                 else f'of {self.args.step_period:g} s')
        self.log(f'graph active: episode of {self.args.scenario} ({self.args.behaviour}), '
                 f'at most {self.args.steps} steps {clock}')

    def timed_out(self) -> int:
        """A timeout ends the episode; it still ran (status 0)."""
        self.stop_reason = f'timeout after {self.args.timeout:g} s'
        self.log(f'{self.stop_reason} at step {self.episode.last_step}: shutting down')
        return 0

    def _read(self, convert: Any, msg: Any, topic: str) -> Any:
        """``convert(msg)``; None, logged, for a malformed message."""
        from cohab_core.errors import MessageError

        try:
            return convert(msg)
        except MessageError as err:
            self.log(f'{topic}: {err} (dropped)')
            return None

    def _on_step(self, msg: Any) -> None:
        from cohab_ros.convert.world import step_from_msg

        if self.stop_reason:
            return  # the episode is over; the world may step on until it is shut down
        decoded = self._read(step_from_msg, msg, '/world/steps')
        if decoded is None:
            return
        before = set(self.episode.reached)
        step = self.episode.on_step(*decoded)
        if step is None:
            return
        if not self.args.json:
            order = [*self.args.humans, self.args.robot]
            new = [a for a in order if a in self.episode.reached and a not in before]
            self.out(format_step(step, order, new))
        if self.episode.done():
            self.stop_reason = 'all goals reached'
        elif step.step >= self.args.steps:
            self.stop_reason = f'{self.args.steps} steps run'

    def _on_plan(self, msg: Any) -> None:
        from cohab_ros.convert.robot import plan_view_from_msg

        plan = self._read(plan_view_from_msg, msg, '/robot/plan')
        if plan is not None:
            self.episode.on_plan(plan)

    def _on_profiles(self, msg: Any) -> None:
        from cohab_ros.convert.profiles import profiles_from_msg

        profiles = self._read(profiles_from_msg, msg, '/recognition/profiles')
        if profiles is not None:
            self.episode.on_profiles(profiles)

    def _on_request(self, msg: Any) -> None:
        from cohab_ros.convert.negotiation import request_from_msg

        request = self._read(request_from_msg, msg, '/robot/negotiation')
        if request is None:
            return
        self.episode.on_request(request)
        if not self.args.json:
            self.out(f'negotiation after step {self.episode.last_step}: {request.sentence}')

    def _on_response(self, msg: Any) -> None:
        from cohab_ros.convert.negotiation import answer_from_msg

        answer = self._read(answer_from_msg, msg, '/human/negotiation_response')
        if answer is not None:
            self.episode.on_response(*answer)


# -- command line ---------------------------------------------------------------------------
def _accept(text: str) -> str:
    value = text.strip().lower()
    if value in ('yes', 'no'):
        return value
    try:
        p = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected yes, no or a probability of yes '
                                         'in [0, 1]') from None
    if not 0.0 <= p <= 1.0:
        raise argparse.ArgumentTypeError(f'{text!r}: a probability must be in [0, 1]')
    return value


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command line of ``sim``."""
    parser = argparse.ArgumentParser(
        prog='sim', description='Run one closed-loop episode of a scenario on the node graph '
        '(belief, recognition, planner, plan executive, world, simulated humans) and print '
        "its timeline and summary.")
    parser.add_argument('scenario', help='scenario name (e.g. usar) or path to scenario.yaml')
    parser.add_argument('--behaviour', choices=BEHAVIOURS, default=None,
                        help="the planner's behaviour (default: the scenario's)")
    parser.add_argument('--real-goal', default='', metavar='G',
                        help="the first human's real goal, e.g. '(conducted_triage commander "
                        "room1) & (not (has_medkit commander))' (default: his problem's)")
    parser.add_argument('--accept', type=_accept, default='yes', metavar='yes|no|P',
                        help="the humans' answer to negotiation requests (default yes)")
    parser.add_argument('--seed', type=int, default=0, help='seed of the world and humans')
    parser.add_argument('--steps', type=int, default=DEFAULT_STEPS, metavar='N',
                        help=f'world steps at most (default {DEFAULT_STEPS})')
    parser.add_argument('--step-period', type=float, default=DEFAULT_PERIOD, metavar='S',
                        help=f'seconds per world step on the wall clock (default '
                        f'{DEFAULT_PERIOD:g})')
    parser.add_argument('--clock', choices=CLOCKS, default='wall',
                        help='wall: a step every --step-period; lockstep: a step as soon as '
                        'the planner has answered and every agent acted (default wall)')
    parser.add_argument('--faults', action='append', default=[], metavar='FAULT',
                        help="a world fault, e.g. 'take mk1 by intruder at 4' (repeatable)")
    parser.add_argument('--json', action='store_true',
                        help='print the summary and the timeline as one JSON object')
    parser.add_argument('--plot', default=None, metavar='FILE.png',
                        help='also draw the episode (timeline, holders, predicted usage, '
                        'conflicts, re-plans) into the PNG FILE.png')
    add_graph_arguments(parser, 'give up after S seconds (default: 60 + 3 periods per step)',
                        log_level='warn')
    args = parser.parse_args(argv)
    check_graph_arguments(parser, args)
    if not 1 <= args.steps <= MAX_STEPS:
        parser.error(f'--steps {args.steps}: must be in 1..{MAX_STEPS}')
    if not 0.01 <= args.step_period <= 3600:
        parser.error(f'--step-period {args.step_period:g}: must be in [0.01, 3600] s')
    if not -INT64 <= args.seed < INT64:
        parser.error(f'--seed {args.seed}: must be a 64-bit integer (the nodes\' parameter)')
    for text in args.faults:
        try:
            parse_fault(text)
        except SimulationError as err:
            parser.error(f'--faults: {err}')
    if not args.timeout:
        args.timeout = 60.0 + (LOCKSTEP_SECONDS * args.steps if args.clock == 'lockstep'
                               else 3 * args.steps * args.step_period)
    args.agents = None  # graph's belief-node choice: every human
    return args


REAL_GOAL_SECONDS = 10.0
"""How long the up-front search for a plan to ``--real-goal`` may take (past it: no verdict)."""


def real_goal_problem(scenario: Scenario, agent: str, text: str) -> str:
    """Why ``agent`` cannot pursue the goal ``text`` ('' if he can, or if that is not known).

    A goal not over the world's vocabulary, or one that no plan of his own actions reaches
    from his initial state: the simulated human would do nothing the whole episode.
    """
    try:
        world = World(scenario)
        model = HumanModel.for_world(world, agent, goal=text)
    except CohabError as err:
        return str(err)
    found = astar(model.task, model.goal, init=world.state,
                  limits=SearchLimits(max_seconds=REAL_GOAL_SECONDS))
    if found.complete and not found.solved:
        return (f'no plan of {agent} reaches it from his initial state (his own actions): '
                'he would do nothing the whole episode')
    return ''


def _param(args: argparse.Namespace, name: str) -> str | None:
    """The last ``-p name:=value`` value, if any."""
    value = None
    for assignment in args.param:
        key, _, text = assignment.partition(':=')
        if key.strip() == name:
            value = text.strip()
    return value


def episode_specs(args: argparse.Namespace) -> list[NodeSpec]:
    """The episode's nodes in bring-up order; sets args.humans, robot, behaviour.

    ValueError if the scenario cannot be read or has no robot or no human.
    """
    name = _param(args, 'scenario') or args.scenario
    try:
        scenario = load_scenario(name)
    except CohabError as err:
        raise ValueError(f'scenario {name!r}: {err}') from err
    if scenario.robot is None:
        raise ValueError(f'scenario {name!r} has no robot')
    humans = [h.agent for h in scenario.humans]
    if not humans:
        raise ValueError(f'scenario {name!r} has no humans')
    if args.real_goal and (problem := real_goal_problem(scenario, humans[0], args.real_goal)):
        raise ValueError(f'--real-goal {args.real_goal!r}: ' + problem.replace('\n', '\\n'))
    args.humans, args.robot = humans, scenario.robot.agent
    args.loaded = scenario
    args.behaviour = (args.behaviour or _param(args, 'behaviour')
                      or scenario.parameters.get('behaviour') or 'compromise')
    if args.behaviour not in BEHAVIOURS:
        raise ValueError(f'behaviour {args.behaviour!r}: not one of {", ".join(BEHAVIOURS)}')
    specs = [NodeSpec(b.name, 'cohab_belief', 'belief_node', tuple(b.ros_args()),
                      tuple(b.parameters.items()))
             for b in belief_nodes(humans, None)]
    clock = (('clock', args.clock),)
    planner: tuple[tuple[str, object], ...] = (('behaviour', args.behaviour), *clock)
    if args.clock == 'lockstep' and _param(args, 'workers') is None:
        planner += (('workers', 1),)
    specs += [NodeSpec('recognition_node', NODES[1][1], 'recognition_node', parameters=clock),
              NodeSpec('planner_node', NODES[2][1], 'planner_node', parameters=planner),
              NodeSpec('plan_executive', 'cohab_executive', 'plan_executive',
                       parameters=clock)]
    for i, human in enumerate(humans):
        params: list[tuple[str, object]] = [('agent', human), ('accept', args.accept),
                                            ('seed', args.seed)]
        if i == 0 and args.real_goal:
            params.append(('real_goal', args.real_goal))
        if len(humans) == 1:
            specs.append(NodeSpec('human_sim', 'cohab_sim', 'human_sim',
                                  parameters=tuple(params)))
        else:
            specs.append(NodeSpec(f'{human}/human_sim', 'cohab_sim', 'human_sim',
                                  ('-r', f'__ns:=/{human}'), tuple(params)))
    world: list[tuple[str, object]] = [('step_period', float(args.step_period)),
                                       ('seed', args.seed), ('max_steps', args.steps),
                                       *clock]
    if args.faults:
        world.append(('faults', list(args.faults)))
    specs.append(NodeSpec('world_node', 'cohab_sim', 'world_node', parameters=tuple(world)))
    return specs


def regret_of(args: argparse.Namespace, episode: Episode,
              summary: dict[str, Any]) -> dict[str, Any]:
    """The episode's regret against the clairvoyant robot (module docstring)."""
    from cohab_core.errors import CohabError
    from cohab_core.names import load_agent_task
    from cohab_planner.clairvoyant import clairvoyant, regret
    from cohab_planner.replanning import resolve_settings
    from cohab_sim.actual import actual_profiles, human_timeline
    from cohab_sim.world import World, parse_fault

    scenario = args.loaded
    horizon = _param(args, 'horizon')
    try:
        settings = resolve_settings(scenario.parameters, behaviour=args.behaviour,
                                    horizon=int(horizon) if horizon else None)
        world = World(scenario, faults=[parse_fault(f) for f in args.faults], seed=args.seed)
        longest = max(settings.horizon, args.steps)
        profiles = actual_profiles(world, human_timeline(world, episode.human_actions()), 0,
                                   longest + 1)
        best = clairvoyant(load_agent_task(scenario, scenario.robot), scenario.resources,
                           args.robot, profiles, settings.horizon, max_horizon=longest)
    except (CohabError, ValueError) as err:
        print(f'sim: regret not computed: {err}', file=sys.stderr)
        return {}
    found = regret(summary['robot_goal_step'], summary['executed_plan_cost'], best)
    return {'regret_steps': found.steps, 'regret_cost': found.cost,
            'clairvoyant': None if best is None else {
                'cost': best.cost, 'goal_step': best.goal_step, 'horizon': best.horizon,
                'actions': [[op.schema, *op.args] if op else ['noop']
                            for op in best.result.steps[:best.goal_step]]}}


def plot_title(scenario: str, behaviour: str, summary: dict[str, Any]) -> str:
    """The episode figure's title: the summary in one line."""
    step = summary['robot_goal_step']
    return (f'{scenario}, {behaviour}: {summary["steps"]} steps ({summary["stop_reason"]}); '
            'robot goal ' + (f'at step {step}' if step is not None else 'not reached')
            + f'; executed plan cost {summary["executed_plan_cost"]:g}; actual conflicts '
            f'{summary["actual_conflicts"]}; re-plans {summary["replans"]}')


def main(argv: list[str] | None = None) -> int:
    """Run an episode; see the module docstring."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.plot is not None:
        problem = plot_path_problem(args.plot)
        if problem:
            print(f'sim: --plot {args.plot}: {problem}', file=sys.stderr)
            return 2
    status, runner = run_command('sim', args, episode_specs, SimRunner, log=sys.stderr)
    if status != 0 or not isinstance(runner, SimRunner):
        return status
    episode = runner.episode
    if args.clock == 'lockstep':
        episode.settle_costs()
    summary = episode.summary(runner.stop_reason or
                              (runner.stopping[0] if runner.stopping else 'stopped'))
    summary.update(regret_of(args, episode, summary))
    if args.json:
        print(json.dumps({'scenario': args.scenario, 'behaviour': args.behaviour,
                          'summary': summary,
                          'timeline': [s.as_dict() for s in episode.timeline]}), flush=True)
    else:
        print(format_summary(args.scenario, args.behaviour, summary), flush=True)
    if args.plot is not None:
        try:
            episode_figure(episode.record(plot_title(args.scenario, args.behaviour, summary)),
                           args.plot)
        except (OSError, ValueError) as err:
            print(f'sim: --plot {args.plot}: {err}', file=sys.stderr)
            return 1
        print(f'sim: episode figure written to {args.plot}', file=sys.stderr, flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
