"""The planar graph of launch_scripts/experiment.sh as a ROS 2 launch file: the recorder,
the two estimators, the controller and the simulator, all from one parameter file.

  ros2 launch balance_bringup planar.launch.py [config:=FILE] [mode:=lockstep|realtime] [record:=true|false] [bag:=DIR]
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("balance_bringup")
    config = LaunchConfiguration("config")
    mode = LaunchConfiguration("mode")
    record = LaunchConfiguration("record")
    bag = LaunchConfiguration("bag")
    realtime = PythonExpression(["'", mode, "' == 'realtime'"])
    loop_qos = PythonExpression(["'sensor_data' if '", mode, "' == 'realtime' else 'reliable'"])
    common = [config, {"loop_qos": loop_qos}]
    return LaunchDescription([
        DeclareLaunchArgument("config", default_value=os.path.join(share, "config", "ito2017_table1.yaml")),
        DeclareLaunchArgument("mode", default_value="lockstep"),
        DeclareLaunchArgument("record", default_value="true"),
        DeclareLaunchArgument("bag", default_value="bag"),
        Node(package="bag_recorder", executable="bag_recorder", name="bag_recorder",
             arguments=["-o", bag], condition=IfCondition(record)),
        Node(package="cop_estimator", executable="cop_estimator", name="cop_estimator",
             parameters=common),
        Node(package="state_estimator", executable="state_estimator", name="state_estimator",
             parameters=common),
        Node(package="balance_controller", executable="balance_controller", name="balance_controller",
             parameters=common + [{"mode": mode}]),
        Node(package="sim_robot", executable="sim_robot", name="sim_robot",
             parameters=common + [{"mode": mode, "handshake_min_subscribers": PythonExpression(["2 if '", record, "' == 'true' else 0"])}]),
    ])
