<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_ros</name>
  <version>0.1.0</version>
  <description>Node-side helpers shared by the cohab nodes (like nav2_util): lifecycle base and coalescing worker, QoS profiles, parameter helpers, message conversion.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>cohab_msgs</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>cohab_core</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>cohab_scenarios</test_depend>
  <test_depend>cohab_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
