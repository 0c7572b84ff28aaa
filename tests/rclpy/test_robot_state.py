"""What a viewer needs (docs/visualization.md), read by real rclpy on rmw_fastrtps_cpp:
the state estimator's /robot_description (std_msgs/String, transient local: a subscriber
that joins after it was published still gets it) equal to the URDF file, and, in the
Hyon push run in lockstep, the multibody simulator's /markers (visualization_msgs/MarkerArray in Jazzy's layout, with
its nested sequences, texture and mesh_file) decoded by rclpy's own type support."""
import time

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from conftest import ROOT, spin_until

HYON = ROOT / "config" / "hyon2007_push.yaml"


def test_robot_description_is_latched_and_markers_decode_in_rclpy(graph, ros_node):
    for n in ["cop_estimator", "state_estimator", "balance_controller"]:
        graph.spawn(n, config=HYON)
    time.sleep(2.0)  # the description was published at start-up, before we subscribe
    descriptions, arrays = [], []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_node.create_subscription(String, "/robot_description", descriptions.append, latched)
    ros_node.create_subscription(MarkerArray, "/markers", arrays.append, QoSProfile(depth=100))
    assert spin_until(ros_node, lambda: descriptions, 20.0), graph.logs()
    assert descriptions[0].data == (ROOT / "urdf" / "cb_humanoid.urdf").read_text()
    # Our simulator learns of rclpy's reader a moment after it starts (the first array
    # rclpy got was stamped 1.65 s of lockstep time once): the push comes at 6 s here, and
    # 10 s of the run give 201 marker arrays at 20 Hz.
    sim = graph.spawn("sim_robot", "-p", "sim_robot:duration:=10.0", "-p", "sim_robot:pushes.start:=[6.0]",
                      config=HYON)
    spin_until(ros_node, lambda: sim.poll() is not None, 120.0)
    assert sim.returncode == 0, graph.logs()
    spin_until(ros_node, lambda: len(arrays) >= 201, 5.0)
    assert len(arrays) >= 100, (len(arrays), graph.logs())
    pushed = 0
    for a in arrays:
        assert a.markers[0].action == Marker.DELETEALL
        ns = {m.ns for m in a.markers[1:]}
        assert {"com", "com_projection", "cop", "support_polygon", "contact_forces", "slope_board"} <= ns, ns
        com = next(m for m in a.markers if m.ns == "com")
        assert com.header.frame_id == "world" and com.type == Marker.SPHERE
        # The humanoid's CoM stands 0.8 m up; the chest push (6.0-6.2 s) moves it 8.5 cm.
        assert 0.7 < com.pose.position.z < 0.9, com.pose.position
        polygon = next(m for m in a.markers if m.ns == "support_polygon")
        assert polygon.points[0] == polygon.points[-1] and len(polygon.points) >= 4, polygon.points
        push = [m for m in a.markers if m.ns == "push"]
        if push:
            pushed += 1
            assert any(m.type == Marker.TEXT_VIEW_FACING and m.text == "60 N" for m in push), push
    first = arrays[0].markers[-1].header.stamp
    assert first.sec < 5, f"the first marker array rclpy got is stamped {first.sec} s"
    # 0.2 s of push at 20 Hz: 4 arrays (5 when a stamp falls on its end).
    assert 4 <= pushed <= 5, pushed
