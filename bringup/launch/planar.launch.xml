<!-- The planar graph of launch_scripts/experiment.sh as a ROS 2 XML launch file:
     ros2 launch balance_bringup planar.launch.xml [config:=FILE] [mode:=lockstep|realtime] [loop_qos:=reliable|sensor_data] [record:=true|false] [bag:=DIR] -->
<launch>
  <arg name="config" default="$(find-pkg-share balance_bringup)/config/ito2017_table1.yaml"/>
  <arg name="mode" default="lockstep"/>
  <arg name="loop_qos" default="reliable"/>
  <arg name="record" default="true"/>
  <arg name="bag" default="bag"/>
  <node pkg="bag_recorder" exec="bag_recorder" name="bag_recorder" args="-o $(var bag)" if="$(var record)"/>
  <node pkg="cop_estimator" exec="cop_estimator" name="cop_estimator">
    <param from="$(var config)"/>
    <param name="loop_qos" value="$(var loop_qos)"/>
  </node>
  <node pkg="state_estimator" exec="state_estimator" name="state_estimator">
    <param from="$(var config)"/>
    <param name="loop_qos" value="$(var loop_qos)"/>
  </node>
  <node pkg="balance_controller" exec="balance_controller" name="balance_controller">
    <param from="$(var config)"/>
    <param name="loop_qos" value="$(var loop_qos)"/>
    <param name="mode" value="$(var mode)"/>
  </node>
  <node pkg="sim_robot" exec="sim_robot" name="sim_robot">
    <param from="$(var config)"/>
    <param name="loop_qos" value="$(var loop_qos)"/>
    <param name="mode" value="$(var mode)"/>
    <param name="handshake_min_subscribers" value="2" if="$(var record)"/>
  </node>
</launch>
