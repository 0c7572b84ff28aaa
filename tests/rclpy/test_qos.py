"""Which of rclpy's stock QoS profiles match our endpoints, with real rclpy on Fast DDS: the
matrix of docs/interop.md ("QoS compatibility with rclpy's profiles"), measured."""
import pytest
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

from balance_msgs.msg import CenterOfPressure, LoadCell, LoadCellArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from conftest import spin_until, assert_fast_dds_discovered

PROFILES = {
    "default": QoSProfile(depth=10),
    "sensor_data": qos_profile_sensor_data,
    "transient_local": QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST),
}
REALTIME = ["-p", "sim_robot:mode:=realtime", "-p", "balance_controller:mode:=realtime", "-p", "sim_robot:duration:=60.0"]
# What docs/interop.md says, per loop_qos of our nodes: (our publishers, /clock, our subscriptions).
EXPECTED = {
    "reliable": ({"default", "sensor_data"}, {"sensor_data"}, {"default", "transient_local"}),
    "sensor_data": ({"sensor_data"}, {"sensor_data"}, {"default", "sensor_data", "transient_local"}),
}


@pytest.mark.parametrize("loop_qos", ["reliable", "sensor_data"])
def test_rclpy_profiles_match_our_endpoints_as_documented(graph, ros_node, loop_qos):
    qos = ["-p", f"loop_qos:={loop_qos}"]
    got = {}
    for topic, kind in [("/joint_states", JointState), ("/cop", CenterOfPressure), ("/clock", Clock)]:
        for name, profile in PROFILES.items():
            got[(topic, name)] = 0

            def count(_msg, key=(topic, name)):
                got[key] += 1
            ros_node.create_subscription(kind, topic, count, profile)
    # Our subscriptions: a second cop_estimator reading what rclpy publishes, in each profile.
    pubs = {}
    for name, profile in PROFILES.items():
        pubs[name] = ros_node.create_publisher(LoadCellArray, f"/qos_cells_{name}", profile)
        got[("ours", name)] = 0

        def heard(_msg, key=("ours", name)):
            got[key] += 1
        ros_node.create_subscription(CenterOfPressure, f"/qos_cop_{name}", heard, qos_profile_sensor_data)
    k = [0]

    def publish_cells():
        k[0] += 1
        h = Header(frame_id="foot")
        h.stamp.sec, h.stamp.nanosec = k[0] // 1000, (k[0] % 1000) * 1_000_000
        for p in pubs.values():
            p.publish(LoadCellArray(header=h, cells=[LoadCell(name="heel", force=20.0), LoadCell(name="toe", force=21.0)]))
    ros_node.create_timer(0.01, publish_cells)
    # Our graph starts after rclpy's endpoints exist, so that every writer of ours is
    # discovered by a reader already there. (Before rustdds patch 0006 the other order
    # met Fast DDS's missed announcements in about 1 run in 4, this one in 1 in 10; with
    # it, neither in 60 and 30 runs: docs/interop.md.)
    for name in PROFILES:
        graph.spawn("cop_estimator", *qos, "-r", f"__node:=qos_{name}", "-r", f"load_cells:=/qos_cells_{name}",
                    "-r", f"cop:=/qos_cop_{name}")
    for n in ["cop_estimator", "state_estimator", "balance_controller", "sim_robot"]:
        graph.spawn(n, *REALTIME, *qos)
    # The measurement window starts once the graph is known to run (a sensor_data reader,
    # which matches every writer, has 100 joint_states, and a cop_estimator answered), and
    # lasts 2 s more: a publisher that is not yet up is not a QoS mismatch.
    running = spin_until(ros_node, lambda: got[("/joint_states", "sensor_data")] >= 100
                         and got[("ours", "transient_local")] > 0, 30.0)
    for n in graph.procs:
        print(f"--- {n}\n{graph.log(n)}")
    # Our writers of the measured topics, and our readers of what rclpy publishes, as
    # Fast DDS's graph lists them (one cop_estimator per /qos_cells_* topic).
    ours_in_fast_dds = {
        "publishers": [("/joint_states", 1), ("/cop", 1), ("/clock", 1)]
        + [(f"/qos_cop_{name}", 1) for name in PROFILES],
        "subscribers": [(f"/qos_cells_{name}", 1) for name in PROFILES],
    }
    if not running:
        assert_fast_dds_discovered(ros_node, **ours_in_fast_dds)
    assert running, ("the graph did not run within 30 s", got)
    spin_until(ros_node, lambda: False, 2.0)
    assert_fast_dds_discovered(ros_node, **ours_in_fast_dds)
    ours, clock, subs = EXPECTED[loop_qos]
    seen = {key for key, n in got.items() if n > 0}
    print(got)
    for topic in ["/joint_states", "/cop"]:
        assert {p for p in PROFILES if (topic, p) in seen} == ours, (topic, got)
    assert {p for p in PROFILES if ("/clock", p) in seen} == clock, got
    assert {p for p in PROFILES if ("ours", p) in seen} == subs, got
