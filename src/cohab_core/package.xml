<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_core</name>
  <version>0.1.0</version>
  <description>ROS-free model core: PDDL parsing and grounding (Fast Downward's translator), ground tasks, plan validation, scenarios, resource profiles, the human-side core types and every cohab error.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip: fast-downward-translate (no rosdep key) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>cohab_scenarios</test_depend>
  <test_depend>cohab_testing</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
