<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>balance_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, parameter files and URDFs of the biped balance node suite (installed to share/balance_bringup).</description>
  <maintainer email="engineer@balance.dev">Balance suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <exec_depend>sim_robot</exec_depend>
  <exec_depend>cop_estimator</exec_depend>
  <exec_depend>state_estimator</exec_depend>
  <exec_depend>balance_controller</exec_depend>
  <exec_depend>bag_recorder</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
