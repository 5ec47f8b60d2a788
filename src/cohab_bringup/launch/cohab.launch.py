"""Launch the cohab node graph on ROS 2 Jazzy: ``ros2 launch cohab_bringup cohab.launch.py``.

Starts belief_node, recognition_node and planner_node as lifecycle nodes with the same
parameters file and scenario, and (autostart:=true, the default) configures each one and
activates it as soon as its configure transition has reached ``inactive`` (a later
deactivate is not undone). Arguments::

    scenario:=usar                 bundled name or path to scenario.yaml
    params_file:=<share>/config/params.yaml
    namespace:=                    namespace of all three nodes
    autostart:=true                configure + activate via lifecycle events

On machines without the ros2 CLI, ``./cohab graph SCENARIO --params FILE`` does the same.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.conditions import IfCondition
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition

# (node name = executable, package), in data-flow order.
NODES = (('belief_node', 'cohab_belief'), ('recognition_node', 'cohab_recognition'),
         ('planner_node', 'cohab_planner'))


def generate_launch_description() -> LaunchDescription:
    """Three lifecycle nodes plus the events that bring them to ``active``."""
    default_params = os.path.join(get_package_share_directory('cohab_bringup'), 'config',
                                  'params.yaml')
    scenario = LaunchConfiguration('scenario')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    autostart = IfCondition(LaunchConfiguration('autostart'))
    actions = [
        DeclareLaunchArgument('scenario', default_value='usar',
                              description='bundled scenario name or path to scenario.yaml'),
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameters file of the three nodes'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the three nodes'),
        DeclareLaunchArgument('autostart', default_value='true',
                              description='configure and activate the nodes on start'),
    ]
    for name, package in NODES:
        node = LifecycleNode(package=package, executable=name, name=name, namespace=namespace,
                             output='screen',
                             parameters=[params_file, {'scenario': scenario}])
        configure = EmitEvent(event=ChangeState(
            lifecycle_node_matcher=matches_action(node),
            transition_id=Transition.TRANSITION_CONFIGURE), condition=autostart)
        activate = RegisterEventHandler(OnStateTransition(
            target_lifecycle_node=node, start_state='configuring', goal_state='inactive',
            entities=[EmitEvent(event=ChangeState(
                lifecycle_node_matcher=matches_action(node),
                transition_id=Transition.TRANSITION_ACTIVATE))]), condition=autostart)
        actions += [node, activate, configure]
    return LaunchDescription(actions)
