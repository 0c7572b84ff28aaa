<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>balance_controller</name>
  <version>0.1.0</version>
  <description>Balance controller node: the ankle laws of Ito 2017 with stability analysis, watchdog and safe mode</description>
  <maintainer email="engineer@balance.dev">Balance suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Built by colcon-ros-cargo (cargo ament-build): the binary goes to lib/balance_controller. The
       message types are compiled into the binary (crate balance_msgs); balance_msgs is
       an exec dependency for the rclpy/rclcpp peers that talk to it. -->
  <exec_depend>balance_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
