"""viz_node: the scene as RViz2/Foxglove markers (``cohab/markers``, MarkerArray, latched).

Subscribes what the graph publishes about the world and the agents (all latched):

- ``belief/state`` (BeliefState): each human's believed state, where he is drawn;
- ``robot/state`` (RobotState): the robot's state and clock step;
- ``robot/plan`` (RobotPlan): the robot's plan, drawn as a path with step numbers;
- ``recognition/goals`` (GoalDistribution, one per human): the goal posteriors, drawn as
  tiles at the goals' locations;
- ``recognition/plans`` (PredictedPlans, one per human): each human's predicted plans,
  drawn as paths from where he is believed to be, alpha = the plan's weight;
- ``world/steps`` (WorldStep, in simulation): the resource holders.

On configure it reads the scenario (parameter ``scenario``; its map, layout and agents,
``markers.load_model``); once active it publishes the whole MarkerArray (frame: parameter
``frame_id``, default ``map``; a DELETEALL first, so that markers that went away go) at
activation and after every input or ``frame_id`` change that changes it. A malformed message
is logged and dropped; the previous scene stays.
"""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.execution import PlanView
from cohab_core.prediction import PredictedPlan
from cohab_ros.convert.goals import goal_distribution_from_msg
from cohab_ros.convert.observations import belief_from_msg
from cohab_ros.convert.predicted import predicted_plans_from_msg
from cohab_ros.convert.robot import plan_view_from_msg, robot_state_from_msg
from cohab_ros.convert.world import step_from_msg
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import RECONFIGURE, scenario_problem
from cohab_ros.qos import STATE_QOS, state_qos
from geometry_msgs.msg import Point
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from cohab_msgs.msg import (
    BeliefState,
    GoalDistribution,
    PredictedPlans,
    RobotPlan,
    RobotState,
    WorldStep,
)

from .markers import GoalView, Kind, MarkerSpec, Scene, VizModel, build_markers, load_model

FRAME = 'map'
"""The default ``frame_id``: RViz2's fixed frame, Foxglove's display frame."""
TOPIC = 'cohab/markers'
TYPES = {Kind.SPHERE: Marker.SPHERE, Kind.CUBE: Marker.CUBE, Kind.LINE_LIST: Marker.LINE_LIST,
         Kind.LINE_STRIP: Marker.LINE_STRIP, Kind.TEXT: Marker.TEXT_VIEW_FACING}


# -- markers (visualization_msgs; the cohab_msgs conversions are cohab_ros.convert's) ------
def _point(p: tuple[float, float, float]) -> Point:
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def marker_to_msg(spec: MarkerSpec, frame: str, stamp: object) -> Marker:
    """MarkerSpec -> Marker (ADD, no lifetime)."""
    msg = Marker(ns=spec.namespace, id=spec.id, type=TYPES[spec.kind], action=Marker.ADD,
                 text=spec.text)
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    msg.pose.position = _point(spec.position)
    msg.pose.orientation.w = 1.0
    msg.scale.x, msg.scale.y, msg.scale.z = (float(v) for v in spec.scale)
    r, g, b, a = (float(v) for v in spec.rgba)
    msg.color = ColorRGBA(r=r, g=g, b=b, a=a)
    msg.points = [_point(p) for p in spec.points]
    return msg


def markers_to_msg(specs: Sequence[MarkerSpec], frame: str, stamp: object) -> MarkerArray:
    """The scene's markers after a DELETEALL: a MarkerArray that replaces the previous one."""
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = frame
    clear.header.stamp = stamp
    return MarkerArray(markers=[clear, *(marker_to_msg(s, frame, stamp) for s in specs)])


# -- the node -------------------------------------------------------------------------------
class VizNode(ScenarioLifecycleNode):
    """Lifecycle node drawing the scenario's scene as a latched MarkerArray."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('viz_node', when=RECONFIGURE, **kwargs)
        self.declare_parameter('frame_id', FRAME, ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description='frame of the markers (a TF frame name); settable at any time'))
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._after_params)
        self._model: VizModel | None = None
        self._robot_state = None
        self._robot_step: int | None = None
        self._beliefs: dict[str, tuple] = {}
        self._holders: dict[str, str] = {}
        self._plan: PlanView | None = None
        self._goals: dict[str, tuple[GoalView, ...]] = {}
        self._predicted: dict[str, tuple[PredictedPlan, ...]] = {}
        self._published: tuple[MarkerSpec, ...] | None = None
        self._pub = None
        self._subs: list = []

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name == 'frame_id':
            return '' if p.value.strip() else 'a frame name is needed'
        if p.name != 'scenario':
            return ''
        if self._active:
            return 'cannot change while active; deactivate and clean up, then configure again'
        return scenario_problem(p.value)

    def _after_params(self, params: list[Parameter]) -> None:
        if any(p.name == 'frame_id' for p in params):
            self._published = None
            self._publish()

    # -- lifecycle ----------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario's map and agents; create the publisher and subscriptions."""
        model = load_model(scenario_logged(self, name))
        self._model = model
        humans = max(10, len(model.humans))
        self._pub = self.create_lifecycle_publisher(MarkerArray, TOPIC, STATE_QOS)
        self._subs = [
            self.create_subscription(BeliefState, 'belief/state', self._on_belief,
                                     state_qos(humans)),
            self.create_subscription(RobotState, 'robot/state', self._on_robot_state,
                                     STATE_QOS),
            self.create_subscription(RobotPlan, 'robot/plan', self._on_plan, STATE_QOS),
            self.create_subscription(GoalDistribution, 'recognition/goals', self._on_goals,
                                     state_qos(humans)),
            self.create_subscription(PredictedPlans, 'recognition/plans', self._on_plans,
                                     state_qos(humans)),
            self.create_subscription(WorldStep, 'world/steps', self._on_step, STATE_QOS),
        ]
        return (f'scenario {model.name!r}: {len(model.graph.locations)} locations, '
                f'{len(model.graph.connections)} connections, agents '
                f'{", ".join(model.agents)}; markers on {self._pub.topic_name}')

    def on_active(self) -> None:
        """Publish the current scene."""
        self._published = None
        self._publish()

    def teardown(self) -> None:
        """Forget the scene and destroy the entities made by configure."""
        super().teardown()
        self.destroy_entities(self._pub, *self._subs)
        self._pub, self._subs = None, []
        self._model = None
        self._robot_state = self._robot_step = self._plan = self._published = None
        self._beliefs, self._holders, self._goals, self._predicted = {}, {}, {}, {}

    # -- input ----------------------------------------------------------------------------
    def _on_belief(self, msg: BeliefState) -> None:
        belief = self.decode(belief_from_msg, msg, 'belief/state')
        if belief is None or self._model is None:
            return
        agent, facts = belief.agent, belief.state
        if agent not in self._model.humans:
            self.get_logger().warning(f'belief/state: agent {agent!r} is not a human of the '
                                      'scenario; ignored', throttle_duration_sec=5.0)
            return
        self._beliefs[agent] = facts
        self._publish()

    def _on_robot_state(self, msg: RobotState) -> None:
        status = self.decode(robot_state_from_msg, msg, 'robot/state')
        if status is None:
            return
        self._robot_state, self._robot_step = status.state, status.step
        self._publish()

    def _on_plan(self, msg: RobotPlan) -> None:
        plan = self.decode(plan_view_from_msg, msg, 'robot/plan')
        if plan is not None:
            self._plan = plan
            self._publish()

    def _on_goals(self, msg: GoalDistribution) -> None:
        decoded = self.decode(goal_distribution_from_msg, msg, 'recognition/goals')
        if decoded is None:
            return
        agent, goals = decoded
        self._goals[agent] = tuple(GoalView(agent, goal, p) for goal, p in goals)
        self._publish()

    def _on_plans(self, msg: PredictedPlans) -> None:
        decoded = self.decode(predicted_plans_from_msg, msg, 'recognition/plans')
        if decoded is None or self._model is None:
            return
        agent, _, plans = decoded
        if agent not in self._model.humans:
            self.get_logger().warning(f'recognition/plans: agent {agent!r} is not a human of '
                                      'the scenario; ignored', throttle_duration_sec=5.0)
            return
        self._predicted[agent] = plans
        self._publish()

    def _on_step(self, msg: WorldStep) -> None:
        decoded = self.decode(step_from_msg, msg, 'world/steps')
        if decoded is not None:
            self._holders = dict(decoded[0].holders)
            self._publish()

    # -- output ---------------------------------------------------------------------------
    def scene(self) -> Scene:
        """What the node knows now."""
        goals = tuple(v for agent in sorted(self._goals) for v in self._goals[agent])
        predicted = tuple(p for agent in sorted(self._predicted) for p in self._predicted[agent])
        return Scene(self._robot_state, self._robot_step, dict(self._beliefs),
                     dict(self._holders), self._plan, predicted, goals)

    def _publish(self) -> None:
        if self._model is None or self._pub is None or not self._active:
            return
        specs = build_markers(self._model, self.scene())
        if specs == self._published:
            return
        frame = self.get_parameter('frame_id').value.strip()
        self._pub.publish(markers_to_msg(specs, frame, self.get_clock().now().to_msg()))
        self._published = specs


def main(args: list[str] | None = None) -> None:
    """Run the viz node."""
    run_node(VizNode, args)
