"""Writes a rosbag2 bag (MCAP storage, metadata version 9) with Python `rosbags`, a
writer independent of ours: `write_bag.py DIR N` puts N std_msgs/msg/String messages
("hello 0", ...) on /chatter, 10 ms apart from 1000 s, and N sensor_msgs/msg/JointState
on /joint_states beside them. The bag a user brings from elsewhere, for bag_play."""
import sys

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


def main(path, n):
    ts = get_typestore(Stores.ROS2_JAZZY)
    String = ts.types["std_msgs/msg/String"]
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    import numpy as np
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        chatter = w.add_connection("/chatter", "std_msgs/msg/String", typestore=ts)
        joints = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=ts)
        for i in range(n):
            t = 1000 * 10**9 + i * 10_000_000
            w.write(chatter, t, ts.serialize_cdr(String(data=f"hello {i}"), "std_msgs/msg/String"))
            js = JointState(
                header=Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9), frame_id=""),
                name=["ankle"], position=np.array([i * 1e-3]), velocity=np.array([0.0]),
                effort=np.array([0.0]))
            w.write(joints, t, ts.serialize_cdr(js, "sensor_msgs/msg/JointState"))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
