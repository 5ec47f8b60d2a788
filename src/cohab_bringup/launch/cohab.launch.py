"""Launch the cohab node graph on ROS 2 Jazzy: ``ros2 launch cohab_bringup cohab.launch.py``.

Starts one belief_node per human, recognition_node, planner_node and (viz:=true, the
default) viz_node, the scene as markers on ``cohab/markers``, as lifecycle nodes with the
same parameters file and scenario, and (autostart:=true, the default)
configures each one and activates it as soon as its configure transition has reached
``inactive`` (a later deactivate is not undone). Arguments::

    scenario:=usar                 bundled name or path to scenario.yaml
    params_file:=<share>/config/params.yaml
    namespace:=                    namespace of the graph (recognition and planner nodes)
    agents:=                       humans with a belief node, comma-separated
                                   (default: every human of the scenario)
    autostart:=true                configure + activate via lifecycle events
    viz:=true                      also viz_node (MarkerArray on cohab/markers, frame map)
    respawn:=false                 restart a node whose process died (launch's respawn)
    respawn_delay:=25.0            seconds before the restart

With ``respawn:=true`` every node is a ``respawn=True`` process and (autostart) is
configured on every start of its process, not only the first, so a restarted node comes
back to active and the graph converges to its plan from the latched topics. The delay
outlasts the DDS lease (20 s) of the dead process: until it expires, the dead node's
lifecycle services stay in the graph, and launch_ros' configure request, sent as soon as a
``change_state`` service is there, could reach only the dead one and never be answered.
``./cohab graph --respawn`` re-sends its requests instead and needs no delay.

Several humans (section 2.3): each human's belief_node runs in ``<namespace>/<agent>``
with ``agent:=<agent>`` and its ``belief/state`` and ``human/observations`` remapped to
``<namespace>/belief/state`` and ``<namespace>/human/observations``, feeding the one
recognition_node, e.g. ``scenario:=usar2 agents:=commander,medic`` gives
``/commander/belief_node`` and ``/medic/belief_node``. A scenario with a single human and
``agents:=`` empty keeps one ``<namespace>/belief_node`` (agent: the parameters file's).

On machines without the ros2 CLI, ``./cohab graph SCENARIO --params FILE [--agents A,B]``
does the same.
"""

import os

from ament_index_python.packages import get_package_share_directory
from cohab_bringup.humans import (
    BeliefNodeSpec,
    belief_nodes,
    normalise_namespace,
    parse_agents,
    scenario_humans,
)
from launch import LaunchContext, LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.conditions import IfCondition
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition

# (node name = executable, package), in data-flow order; viz_node draws what they publish.
NODES = (('belief_node', 'cohab_belief'), ('recognition_node', 'cohab_recognition'),
         ('planner_node', 'cohab_planner'), ('viz_node', 'cohab_viz'))
TRUE = ('true', '1', 'yes', 'on')


def belief_specs(scenario: str, agents: str, namespace: str) -> list[BeliefNodeSpec]:
    """The belief nodes for ``agents`` (``''``: every human the scenario file lists)."""
    chosen = parse_agents(agents) or None
    try:
        humans = scenario_humans(scenario)
    except ValueError:
        if chosen is not None:
            raise
        # An unreadable scenario: one belief node, whose configure fails and logs why.
        return [BeliefNodeSpec('', normalise_namespace(namespace))]
    return belief_nodes(humans, chosen, namespace)


def lifecycle_actions(node: LifecycleNode, autostart: IfCondition,
                      respawn: bool = False) -> list:
    """The node, then configure on start and activate once it is ``inactive``.

    With ``respawn`` the configure is emitted on every start of the node's process.
    """
    def change(transition_id: int, **kwargs: object) -> EmitEvent:
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(node),
                                           transition_id=transition_id), **kwargs)

    activate = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=node, start_state='configuring', goal_state='inactive',
        entities=[change(Transition.TRANSITION_ACTIVATE)]), condition=autostart)
    if respawn:
        # imported here: only a launch with respawn:=true has a process start to wait for
        from launch.event_handlers import OnProcessStart
        configure = RegisterEventHandler(OnProcessStart(
            target_action=node, on_start=[change(Transition.TRANSITION_CONFIGURE)]),
            condition=autostart)
    else:
        configure = change(Transition.TRANSITION_CONFIGURE, condition=autostart)
    return [node, activate, configure]


def graph_nodes(context: LaunchContext) -> list:
    """One LifecycleNode per human's belief, the recognition, planner and viz nodes, events."""
    scenario = LaunchConfiguration('scenario').perform(context)
    namespace = LaunchConfiguration('namespace').perform(context)
    agents = LaunchConfiguration('agents').perform(context)
    params_file = LaunchConfiguration('params_file')
    autostart = IfCondition(LaunchConfiguration('autostart'))
    viz = LaunchConfiguration('viz').perform(context).strip().lower() in TRUE
    respawn = LaunchConfiguration('respawn').perform(context).strip().lower() in TRUE
    supervision = {}
    if respawn:
        delay = LaunchConfiguration('respawn_delay').perform(context)
        try:
            supervision = {'respawn': True, 'respawn_delay': float(delay)}
        except ValueError:
            raise ValueError(f'respawn_delay:={delay!r}: expected seconds') from None
        if not 0.0 <= supervision['respawn_delay'] <= 3600.0:
            raise ValueError(f'respawn_delay:={delay}: expected 0..3600 seconds')
    actions = []
    for name, package in NODES:
        if name == 'viz_node' and not viz:
            continue
        if name == 'belief_node':
            nodes = [LifecycleNode(package=package, executable=name, name=name,
                                   namespace=spec.namespace, output='screen',
                                   remappings=list(spec.remappings),
                                   parameters=[params_file,
                                               {'scenario': scenario, **spec.parameters}],
                                   **supervision)
                     for spec in belief_specs(scenario, agents, namespace)]
        else:
            nodes = [LifecycleNode(package=package, executable=name, name=name,
                                   namespace=normalise_namespace(namespace), output='screen',
                                   parameters=[params_file, {'scenario': scenario}],
                                   **supervision)]
        for node in nodes:
            actions += lifecycle_actions(node, autostart, respawn)
    return actions


def generate_launch_description() -> LaunchDescription:
    """The arguments, then the lifecycle nodes (made once the arguments are known)."""
    default_params = os.path.join(get_package_share_directory('cohab_bringup'), 'config',
                                  'params.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='usar',
                              description='bundled scenario name or path to scenario.yaml'),
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameters file of all nodes'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the graph; belief nodes of several '
                              'humans run in <namespace>/<agent>'),
        DeclareLaunchArgument('agents', default_value='',
                              description='humans with a belief node, comma-separated '
                              '(default: every human of the scenario)'),
        DeclareLaunchArgument('autostart', default_value='true',
                              description='configure and activate the nodes on start'),
        DeclareLaunchArgument('viz', default_value='true',
                              description='also run viz_node: the scene as a MarkerArray on '
                              'cohab/markers (frame map) for RViz2 or Foxglove'),
        DeclareLaunchArgument('respawn', default_value='false',
                              description='restart a node whose process died and bring it '
                              'back to active'),
        DeclareLaunchArgument('respawn_delay', default_value='25.0',
                              description='seconds before a restart (longer than the DDS '
                              'lease of the dead process, 20 s)'),
        OpaqueFunction(function=graph_nodes),
    ])
