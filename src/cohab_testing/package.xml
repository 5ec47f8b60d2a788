<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cohab_testing</name>
  <version>0.1.0</version>
  <description>Helpers for the packages' tests: shared pytest fixtures, byte- and word-level mutations of loader input, the robot's plans of the paper's section 3. No cohab code dependency, so every package's tests can use it.</description>
  <maintainer email="cohab-maintainers@example.com">cohab maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-pytest</exec_depend>
  <exec_depend>cohab_scenarios</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
