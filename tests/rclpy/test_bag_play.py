"""bag_play into real ROS 2: a bag written by Python `rosbags` (a rosbag2 writer
independent of ours: the bag a user brings from elsewhere) played by our bag_play, heard
by an rclpy node on rmw_fastrtps_cpp: every message, in order, as written, at the bag's
timing times the rate."""
import subprocess
import time

from sensor_msgs.msg import JointState
from std_msgs.msg import String

from conftest import BIN, ROOT, assert_fast_dds_discovered, spin_until

N = 100  # messages per topic, 10 ms apart: 0.99 s of bag
RATE = 2.0


def test_a_rosbags_bag_played_reaches_rclpy_whole_and_in_order(graph, ros_node, tmp_path):
    bag = tmp_path / "from_rosbags"
    subprocess.run([str(ROOT / ".venv" / "bin" / "python"), str(ROOT / "tests" / "python" / "write_bag.py"),
                    str(bag), str(N)], check=True)
    heard, stamps, at = [], [], []
    ros_node.create_subscription(String, "/chatter", lambda m: (heard.append(m.data), at.append(time.monotonic())), 10)
    ros_node.create_subscription(JointState, "/joint_states", lambda m: stamps.append(
        (m.header.stamp.sec, m.header.stamp.nanosec, list(m.name), list(m.position))), 10)
    log = tmp_path / "bag_play.log"
    player = subprocess.Popen([str(BIN / "bag_play"), str(bag), "--rate", str(RATE), "--start-paused", "-w", "1"],
                              cwd=ROOT, env=graph.env(), stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                              stderr=open(log, "w"), text=True)
    try:
        # Until Fast DDS has matched both of the player's publishers, then play.
        assert spin_until(ros_node, lambda: ros_node.count_publishers("/chatter") >= 1
                          and ros_node.count_publishers("/joint_states") >= 1, 20.0), log.read_text()
        assert_fast_dds_discovered(ros_node, publishers=[("/chatter", 1), ("/joint_states", 1)])
        spin_until(ros_node, lambda: False, 1.0)
        player.stdin.write("resume\n")
        player.stdin.flush()
        assert spin_until(ros_node, lambda: len(heard) >= N and len(stamps) >= N, 30.0), (len(heard), log.read_text())
        assert player.wait(30) == 0, log.read_text()
    finally:
        if player.poll() is None:
            player.kill()
    assert heard == [f"hello {i}" for i in range(N)]
    t0 = 1000 * 10**9
    assert [(s, ns) for s, ns, _, _ in stamps] == [divmod(t0 + i * 10_000_000, 10**9) for i in range(N)]
    assert all(n == ["ankle"] and abs(p[0] - i * 1e-3) < 1e-15 for i, (_, _, n, p) in enumerate(stamps))
    # 0.99 s of bag at twice the speed: 0.495 s from the first message heard to the last
    # (a margin of 10 % + 50 ms for the scheduling of both processes).
    span = at[-1] - at[0]
    assert abs(span - 0.99 / RATE) <= 0.1 * 0.99 / RATE + 0.05, f"heard over {span:.3f} s"
