"""Launch the cohab node graph on ROS 2 Jazzy: ``ros2 launch cohab_bringup cohab.launch.py``.

Starts one belief_node per human, recognition_node, planner_node and (viz:=true, the
default) viz_node, the scene as markers on ``cohab/markers``, as lifecycle nodes with the
same parameters file and scenario, and (autostart:=true, the default) cohab_bringup's
``lifecycle_manager``, which configures and activates them in data-flow order, as
``./cohab graph`` and the compose deployment do. Arguments::

    scenario:=usar                 bundled name or path to scenario.yaml
    params_file:=<share>/config/params.yaml
    namespace:=                    namespace of the graph (recognition and planner nodes)
    agents:=                       humans with a belief node, comma-separated
                                   (default: every human of the scenario)
    autostart:=true                configure + activate via the lifecycle manager
    viz:=true                      also viz_node (MarkerArray on cohab/markers, frame map)
    respawn:=false                 restart a node whose process died (launch's respawn)
    respawn_delay:=2.0             seconds before the restart

Without respawn the manager exits once every node is active (``bringup --once``: a later
deactivate is not undone; it gives up after 60 s). With ``respawn:=true`` every node is a
``respawn=True`` process and the manager stays, walking the nodes every 2 s: a restarted node
comes back unconfigured and is brought back to active (so is a deactivated one), and the
graph converges to its plan from the latched topics. The manager asks for a node's state
before each transition and re-sends a request that got no answer, so the dead process's
lifecycle services, which stay in the graph until its DDS lease (20 s) expires, need no
delay to be waited out.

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
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node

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


def manager(names: list[str], namespace: str, autostart: IfCondition, respawn: bool) -> Node:
    """The lifecycle manager of the nodes ``names`` (full names, data-flow order).

    Without ``respawn`` it exits once all are active; with it, it keeps them active.
    """
    once = [] if respawn else ['--once']
    return Node(package='cohab_bringup', executable='lifecycle_manager', namespace=namespace,
                output='screen', arguments=['bringup', *names, *once], condition=autostart)


def graph_nodes(context: LaunchContext) -> list:
    """One LifecycleNode per human's belief, the recognition, planner and viz nodes, manager."""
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
    graph_namespace = normalise_namespace(namespace)
    actions, names = [], []
    for name, package in NODES:
        if name == 'viz_node' and not viz:
            continue
        if name == 'belief_node':
            for spec in belief_specs(scenario, agents, namespace):
                actions.append(LifecycleNode(
                    package=package, executable=name, name=name, namespace=spec.namespace,
                    output='screen', remappings=list(spec.remappings),
                    parameters=[params_file, {'scenario': scenario, **spec.parameters}],
                    **supervision))
                names.append(f'{spec.namespace}/{name}')
        else:
            actions.append(LifecycleNode(
                package=package, executable=name, name=name, namespace=graph_namespace,
                output='screen', parameters=[params_file, {'scenario': scenario}],
                **supervision))
            names.append(f'{graph_namespace}/{name}')
    return [*actions, manager(names, graph_namespace, autostart, respawn)]


ARGUMENTS = (
    ('scenario', 'usar', 'bundled scenario name or path to scenario.yaml'),
    ('params_file', None, 'ROS 2 parameters file of all nodes'),
    ('namespace', '', 'namespace of the graph; belief nodes of several humans run in '
     '<namespace>/<agent>'),
    ('agents', '', 'humans with a belief node, comma-separated (default: every human of the '
     'scenario)'),
    ('autostart', 'true', 'configure and activate the nodes on start (lifecycle_manager)'),
    ('viz', 'true', 'also run viz_node: the scene as a MarkerArray on cohab/markers (frame '
     'map) for RViz2 or Foxglove'),
    ('respawn', 'false', 'restart a node whose process died and bring it back to active'),
    ('respawn_delay', '2.0', 'seconds before launch restarts a dead node'),
)
"""The launch arguments: name, default (None: the installed config/params.yaml), description."""


def generate_launch_description() -> LaunchDescription:
    """The arguments, then the lifecycle nodes (made once the arguments are known)."""
    default_params = os.path.join(get_package_share_directory('cohab_bringup'), 'config',
                                  'params.yaml')
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default_params if default is None
                                else default, description=text)
          for name, default, text in ARGUMENTS),
        OpaqueFunction(function=graph_nodes),
    ])
