<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_sim</name>
  <version>0.1.0</version>
  <description>Closed-loop simulation of a cohab scenario: the true world (which serves the plan executive's ExecutePlanStep goals) and simulated humans.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>cohab_msgs</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>cohab_core</exec_depend>
  <exec_depend>cohab_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>cohab_scenarios</test_depend>
  <test_depend>cohab_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
