<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_eval</name>
  <version>0.1.0</version>
  <description>The evaluation harness of section 4, without ROS: instance sets in the goal-recognition benchmark format, recognition, the planner and the simulation core run in-process, tables and figures.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>cohab_core</exec_depend>
  <exec_depend>cohab_belief</exec_depend>
  <exec_depend>cohab_recognition</exec_depend>
  <exec_depend>cohab_planner</exec_depend>
  <exec_depend>cohab_sim</exec_depend>
  <exec_depend>cohab_scenarios</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
