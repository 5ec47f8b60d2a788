<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, configuration, scenarios and tools (graph, replay, record) of the cohab node graph.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>cohab_msgs</exec_depend>
  <exec_depend>cohab_core</exec_depend>
  <exec_depend>cohab_ros</exec_depend>
  <exec_depend>cohab_scenarios</exec_depend>
  <exec_depend>cohab_belief</exec_depend>
  <exec_depend>cohab_recognition</exec_depend>
  <exec_depend>cohab_planner</exec_depend>
  <exec_depend>cohab_sim</exec_depend>
  <exec_depend>cohab_executive</exec_depend>
  <exec_depend>cohab_viz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip: rosbags (no rosdep key) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>cohab_eval</test_depend>
  <test_depend>rcl_interfaces</test_depend>
  <test_depend>python3-ruamel.yaml</test_depend>
  <test_depend>visualization_msgs</test_depend>
  <test_depend>cohab_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
