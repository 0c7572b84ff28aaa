"""One commander per robot (docs/safety.md) with real rclpy: an rclpy node publishing
/joint_commands beside our controller is refused by sim_robot, which names it from rclpy's
own ros_discovery_info (rmw_fastrtps, 16-byte gids), and our controller reports it as another
writer on its topic. The rogue answers every step with a torque that would tip the robot
over within a second; the Table 1 run completes upright all the same."""
import re
import subprocess

from balance_msgs.msg import LoadCellArray
from sensor_msgs.msg import JointState
from rclpy.qos import QoSProfile

from conftest import BIN, ROOT, TABLE1, fast_dds_count, spin_until, assert_fast_dds_discovered

# Long enough for Fast DDS's discovery to reach our nodes: a Fast DDS writer sends its
# history (its subscriptions, its ros_discovery_info) to a reader that joins later with
# its next heartbeat, every 3 s by default; until then the rogue gets no joint_states
# (CI: a 6 s lockstep run, about 2 s of wall time, was over before it got one) and its
# samples are refused as a writer of an unknown node, after it by name. 20 s of
# lockstep take about 6 s here.
DURATION = "20.0"


def test_an_rclpy_publisher_of_joint_commands_is_refused_and_named(graph, ros_node, tmp_path):
    for n in ["cop_estimator", "state_estimator", "balance_controller"]:
        graph.spawn(n)
    rogue = ros_node.create_publisher(JointState, "/joint_commands", QoSProfile(depth=10))
    answered = [0]

    def answer(msg):
        # The same stamp as the step: without arbitration the first command for a step wins.
        rogue.publish(JointState(header=msg.header, name=["ankle_pitch"], effort=[3.0]))
        answered[0] += 1
    ros_node.create_subscription(JointState, "/joint_states", answer, QoSProfile(depth=10))
    # The rogue reads load_cells too (and ignores them), so that the simulator can wait for
    # two readers of each of its sensor topics (handshake_min_subscribers counts both):
    # Fast DDS announces the rogue's subscriptions with its next heartbeat, up to 3 s, and
    # a lockstep run that started before would be over (once in CI: it answered 0 steps).
    ros_node.create_subscription(LoadCellArray, "/load_cells", lambda _msg: None, QoSProfile(depth=10))
    stats = tmp_path / "sim_robot.stats.json"
    sim = subprocess.Popen(
        [str(BIN / "sim_robot"), "--stats", str(stats), "--ros-args", "--params-file", str(TABLE1),
         "-p", f"sim_robot:duration:={DURATION}", "-p", "sim_robot:handshake_min_subscribers:=2"],
        cwd=ROOT, env=graph.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    # The most of sim_robot's endpoints the rogue needs that Fast DDS's graph listed
    # during the run: its /joint_states writer and its /joint_commands reader.
    seen = {("publisher", "/joint_states"): 0, ("subscriber", "/joint_commands"): 0}

    def done():
        for kind, topic in seen:
            seen[(kind, topic)] = max(seen[(kind, topic)], fast_dds_count(ros_node, kind, topic))
        return sim.poll() is not None
    spin_until(ros_node, done, 120.0)
    sim_log = sim.stderr.read()
    assert sim.returncode == 0, sim_log[-3000:] + graph.logs()
    if answered[0] <= 1000:
        assert_fast_dds_discovered(ros_node, publishers=[("/joint_states", 1)], counted=seen)
    assert answered[0] > 1000, f"the rogue answered only {answered[0]} steps"
    if "refused joint_commands from" not in sim_log:
        assert_fast_dds_discovered(ros_node, subscribers=[("/joint_commands", 1)], counted=seen)
    assert "refused joint_commands from /pytest_peer (writer " in sim_log, sim_log[-3000:]
    refused = re.search(r'"commands_from_other_writers": (\d+)', stats.read_text())
    assert refused and int(refused.group(1)) > 1000, stats.read_text()
    # The controller reports the rogue as another writer on its topic. By name only if
    # the rogue's ros_discovery_info reached it while it still ran cycles (Fast DDS sends
    # it with its next heartbeat, up to 3 s after matching; the controller's gate looks
    # again only when it has a command to send): before, by its GUID.
    graph.stop("balance_controller")
    ctl = graph.log("balance_controller")
    assert re.search(r"another writer on joint_commands: (/pytest_peer|a node not in ros_discovery_info yet) \(writer ", ctl), ctl[-3000:]
