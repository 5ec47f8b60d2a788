"""human_sim: one simulated human (``cohab_sim.human_model``) acting on the world's step clock.

The human sees the true state: the node keeps a replica of the world (``World.replay`` of
every ``/world/steps`` WorldStep, latched; a take by a fault shows in the step's holders and
is replayed too) and, after WorldStep t, submits on ``/world/actions`` the human's action for
step t + 1 (``noop`` while he waits, has reached his goal or has no plan). The replica needs
every step from step 0: a node started after the world has stepped, or one that missed a
step, is out of sync, says so and submits nothing (restart it with the world). While
inactive it keeps the replica in sync but submits nothing (the world does NOOP for him).

Negotiation (section 3.3): a ``/robot/negotiation`` NegotiationRequest addressed to this
node's agent is answered on ``/human/negotiation_response`` (NegotiationResponse) by the
acceptance policy; on yes the human leaves the resource free in the asked (absolute, world)
steps as ``HumanModel`` describes, and chooses his action for the pending step again (it may
be one of them) before he answers.

Parameters: ``scenario``; ``agent`` ('' = the scenario's first human); ``real_goal`` (a goal
text such as ``(conducted_triage commander room1) & (not (has_medkit commander))``; '' = the
goal of his problem file, the believed one); ``accept`` (yes | no | a probability of yes);
``seed`` (of the acceptance draws); ``script`` (actions such as ``(move commander room8
room5)`` or ``noop``, one per step; [] = follow an optimal plan for the real goal). All are
fixed while configured.
"""

from __future__ import annotations

import dataclasses
import threading

from cohab_core.errors import CohabError, SimulationError
from cohab_core.search import DEFAULT_LIMITS, SearchInterruptedError
from cohab_core.transition import NOOP
from cohab_ros.convert.negotiation import answer_to_msg, request_from_msg
from cohab_ros.convert.world import action_to_msg, step_from_msg
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import scenario_logged
from cohab_ros.params import UNCONFIGURED, scenario_problem, string_array
from cohab_ros.qos import NEGOTIATION_QOS
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

from cohab_msgs.msg import NegotiationRequest, NegotiationResponse, WorldStep

from .agent_node import AgentNode
from .human_model import AcceptPolicy, HumanModel
from .world import World, parse_action
from .world_node import STEP_QOS

FIXED = ('scenario', 'agent', 'real_goal', 'accept', 'seed', 'script')


class HumanSim(AgentNode):
    """Lifecycle node acting out one HumanModel against a replica of the world."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('human_sim', agent="the simulated human; '' = the scenario's first "
                                            'human', **kwargs)
        self.declare_parameter('real_goal', '', ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description="his real goal, e.g. '(conducted_triage commander room1) & (not "
                        "(has_medkit commander))'; '' = his problem's goal; " + UNCONFIGURED))
        self.declare_parameter('accept', 'yes', ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description='answer to negotiation requests: yes, no, or a probability of yes; '
                        + UNCONFIGURED))
        self.declare_parameter('seed', 0, ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER,
            description='seed of the acceptance draws; ' + UNCONFIGURED))
        self.declare_parameter('script', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description="actions to do, one per step, e.g. '(move commander room8 room5)' or "
                        "'noop'; [] = follow an optimal plan for the real goal; "
                        + UNCONFIGURED))
        self.add_on_set_parameters_callback(self._check_params)
        self._world: World | None = None
        self._model: HumanModel | None = None
        self._stop = threading.Event()
        self._agent = ''
        self._in_sync = True
        self._decided: int | None = None  # the step the last submitted action was for
        self._seen = False  # a WorldStep arrived since configure
        self._answer_pub = self._step_sub = self._request_sub = None

    def _bad_param(self, p: Parameter) -> str:
        if p.name in FIXED and self._world is not None:
            return 'cannot change while configured; clean up, then configure again'
        if p.name == 'scenario':
            return scenario_problem(p.value)
        if p.name == 'accept':
            try:
                AcceptPolicy.parse(p.value)
            except SimulationError as err:
                return str(err)
        return ''

    # -- lifecycle --------------------------------------------------------------------------
    def _build(self) -> tuple[World, HumanModel]:
        """The replica of the world at step 0 and the human (CohabError on bad parameters)."""
        scenario = scenario_logged(self, self.get_parameter('scenario').value)
        agent = self.get_parameter('agent').value.strip().lower() or scenario.humans[0].agent
        world = World(scenario)
        goal = self.get_parameter('real_goal').value.strip() or None
        texts = string_array(self, 'script')
        script = None
        if texts:
            script = []
            for i, text in enumerate(texts):
                try:
                    script.append(parse_action(text))
                except SimulationError as err:
                    raise SimulationError(f'script[{i}]: {err}') from None
        model = HumanModel.for_world(world, agent, goal=goal, script=script,
                                     accept=self.get_parameter('accept').value,
                                     seed=self.get_parameter('seed').value,
                                     limits=dataclasses.replace(DEFAULT_LIMITS, stop=self._stop))
        return world, model

    def configure(self, name: str) -> str:
        """Build the replica and the human; create publishers and subscriptions."""
        self._stop = threading.Event()  # set by interrupt: the search at hand ends
        self._world, self._model = self._build()
        self._agent = self._model.agent
        self._in_sync, self._decided = True, None
        self.open_outbox()
        self._answer_pub = self.create_lifecycle_publisher(
            NegotiationResponse, '/human/negotiation_response', NEGOTIATION_QOS)
        self._step_sub = self.create_subscription(WorldStep, '/world/steps', self._on_step,
                                                  STEP_QOS)
        self._request_sub = self.create_subscription(
            NegotiationRequest, '/robot/negotiation', self._on_request, NEGOTIATION_QOS)
        model = self._model
        what = (f'script of {len(model.plan)} actions' if model.script is not None
                else f'real goal {" & ".join(str(lit) for lit in model.goal)}')
        self._seen = False
        return f'{self._agent!r}, {what}, accept {model.policy}'

    def on_active(self) -> None:
        """Start acting: submit for the pending step if the world's step is known."""
        if self._seen and self._decided != self._world.current_step + 1:
            self._decide()

    def interrupt(self) -> None:
        """End the human's search at hand (the node is going)."""
        self._stop.set()

    def teardown(self) -> None:
        """Forget the world and the human; destroy the entities made by configure."""
        super().teardown()
        self.destroy_entities(self._answer_pub, self._step_sub, self._request_sub)
        self._answer_pub = self._step_sub = self._request_sub = None
        self._world = self._model = None

    # -- callbacks --------------------------------------------------------------------------
    def _on_step(self, msg: WorldStep) -> None:
        world, model = self._world, self._model
        if world is None or model is None:
            return
        topic = '/world/steps'
        if msg.step == 0:
            if world.current_step > 0 or not self._in_sync:
                self.get_logger().warning(f'{topic}: step 0 after step {world.current_step}: '
                                          'a new world; starting over')
                try:
                    self._world, self._model = self._build()
                except CohabError as err:  # the parameters were fine at configure
                    self.get_logger().error(f'{topic}: cannot start over: {err}')
                    return
                self._in_sync, self._decided, self._seen = True, None, False
            if not self._seen:
                self._seen = True
                self._decide()
            return
        if not self._in_sync or msg.step == world.current_step:
            return  # out of sync, or a repeat of the latest step
        if msg.step != world.current_step + 1:
            self._in_sync = False
            self.get_logger().error(
                f'{topic}: step {msg.step} after step {world.current_step}: steps were missed, '
                'the replica of the world is out of sync; this human stops acting (restart '
                'it together with the world)')
            return
        try:
            record = world.replay(step_from_msg(msg)[0])
        except CohabError as err:
            self._in_sync = False
            self.get_logger().error(f'{topic}: {err}; this human stops acting')
            return
        self._seen = True
        if self._decided == record.step:
            model.outcome(record.outcome(self._agent).succeeded)
        self._decide()

    def _decide(self) -> None:
        """Choose and submit the human's action for the pending step."""
        world, model = self._world, self._model
        if not self._active or world is None or model is None or self._outbox is None:
            return
        step = world.current_step + 1
        try:
            op = model.next_action(world.state, step)
        except SearchInterruptedError:
            return  # interrupted: the node is going
        action, args = (NOOP, ()) if op is None else (op.schema, op.args)
        self._outbox.send(action_to_msg(self._agent, action, args, step))
        self._decided = step
        text = f'step {step}: {op.label if op else NOOP} ({model.reason})'
        if model.reason == 'following the plan':
            self.get_logger().debug(text)
        else:
            self.get_logger().info(text)

    def _on_request(self, msg: NegotiationRequest) -> None:
        topic = '/robot/negotiation'
        model = self._model
        if model is None:
            return
        request = self.decode(request_from_msg, msg, f'{topic}: request')
        if request is None:
            return
        if request.agent != self._agent:
            self.get_logger().debug(f'{topic}: request for {request.agent!r} ignored')
            return
        if not self._active:
            self.get_logger().warning(f'{topic}: inactive, request {msg.sentence!r} dropped')
            return
        answer = model.answer(request)
        if answer.accepted and self._decided == self._world.current_step + 1:
            self._decide()  # the pending step may be one he agreed to leave free: choose again
        response = answer_to_msg(request, answer)
        response.header.stamp = self.get_clock().now().to_msg()
        self._answer_pub.publish(response)
        self.get_logger().info(f'{topic}: {msg.sentence or request.sentence} -> '
                               f'{"yes" if answer.accepted else "no"}: {answer.reason}')


def main(args: list[str] | None = None) -> None:
    """Run the simulated human."""
    run_node(HumanSim, args)
