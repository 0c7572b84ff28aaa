<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>state_estimator</name>
  <version>0.1.0</version>
  <description>Kinematic state estimator node: CoM, CoM velocity, joint state and contact-point Jacobians from a URDF and joint states</description>
  <maintainer email="engineer@balance.dev">Balance suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Built by colcon-ros-cargo (cargo ament-build): the binary goes to lib/state_estimator. The
       message types are compiled into the binary (crate balance_msgs); balance_msgs is
       an exec dependency for the rclpy/rclcpp peers that talk to it. -->
  <exec_depend>balance_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
