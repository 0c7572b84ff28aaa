"""/clock from rclpy: our recorder with --use-sim-time (as `ros2 bag record --use-sim-time`)
dates what it records by the newest /clock that an rclpy node publishes, not by the wall
clock."""
import signal
import subprocess

import yaml
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from conftest import BIN, ROOT, spin_until

SIM_START_S = 1000  # far from any wall time (1.7e9 s)


def test_our_recorder_follows_an_rclpy_clock(graph, ros_node, tmp_path):
    bag = tmp_path / "bag"
    rec = subprocess.Popen([str(BIN / "bag_recorder"), "-o", str(bag), "--use-sim-time", "--topics", "/joint_states", "/clock"],
                           cwd=ROOT, env=graph.env(), stdout=subprocess.DEVNULL, stderr=open(tmp_path / "rec.log", "w"))
    clock = ros_node.create_publisher(Clock, "/clock", 10)
    states = ros_node.create_publisher(JointState, "/joint_states", 10)
    k = [0]

    def tick():
        k[0] += 1
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = SIM_START_S + k[0] // 100, (k[0] % 100) * 10_000_000
        clock.publish(msg)
        js = JointState(name=["ankle_pitch"], position=[0.0], velocity=[0.0], effort=[0.0])
        js.header.stamp = msg.clock
        states.publish(js)
    ros_node.create_timer(0.01, tick)
    # Until the recorder has subscribed (its log says so), then 2 s of ticks.
    log = tmp_path / "rec.log"
    assert spin_until(ros_node, lambda: "publisher found on /joint_states" in log.read_text(), 20.0), log.read_text()
    spin_until(ros_node, lambda: False, 2.0)
    rec.send_signal(signal.SIGINT)
    assert rec.wait(10) == 0, log.read_text()
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    start = meta["starting_time"]["nanoseconds_since_epoch"] * 1e-9
    count = meta["message_count"]
    assert count > 100, meta
    assert SIM_START_S <= start < SIM_START_S + k[0] / 100 + 1, f"starting time {start} s is not the rclpy clock's"
    assert meta["duration"]["nanoseconds"] * 1e-9 < k[0] / 100 + 1, meta["duration"]
