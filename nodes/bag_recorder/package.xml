<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bag_recorder</name>
  <version>0.1.0</version>
  <description>rosbag2 (MCAP) tools of the balance suite: the recorder node, bag_play, and bag_reindex for bags whose recorder was killed</description>
  <maintainer email="engineer@balance.dev">Balance suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Built by colcon-ros-cargo (cargo ament-build): the binary goes to lib/bag_recorder. The
       message types are compiled into the binary (crate balance_msgs); balance_msgs is
       an exec dependency for the rclpy/rclcpp peers that talk to it. -->
  <exec_depend>balance_msgs</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
