<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_recognition</name>
  <version>0.1.0</version>
  <description>Goal recognition by plan-cost differences and predicted plans of the humans (section 2.2).</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>cohab_msgs</exec_depend>
  <exec_depend>cohab_core</exec_depend>
  <exec_depend>cohab_ros</exec_depend>
  <exec_depend>cohab_belief</exec_depend>
  <exec_depend>cohab_viz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip: up-fast-downward (no rosdep key), the Fast Downward search binary of the fd planner -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>cohab_scenarios</test_depend>
  <test_depend>cohab_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
