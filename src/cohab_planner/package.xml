<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_planner</name>
  <version>0.1.0</version>
  <description>Integer-programming robot planner over resource profiles: compromise, opportunism, negotiation (sections 2.3-3).</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>cohab_msgs</exec_depend>
  <exec_depend>cohab_core</exec_depend>
  <exec_depend>cohab_ros</exec_depend>
  <exec_depend>cohab_belief</exec_depend>
  <exec_depend>cohab_recognition</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip: ortools (no rosdep key); cohab_belief and cohab_recognition for the `plan` CLI, which predicts the human's profiles from a scenario -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>cohab_scenarios</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
