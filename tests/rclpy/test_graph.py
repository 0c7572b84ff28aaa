"""Our nodes in the ROS graph as rclpy sees it: names, topics with their types, and
endpoints that leave with the node when it stops cleanly."""
import time

from conftest import spin_until


def test_a_stopped_node_leaves_the_graph_with_its_endpoints(graph, ros_node):
    graph.spawn("cop_estimator")
    assert spin_until(ros_node, lambda: ros_node.get_publishers_info_by_topic("/cop"), 20.0), \
        "rclpy never saw cop_estimator's /cop publisher\n" + graph.logs()
    assert spin_until(ros_node, lambda: ("cop_estimator", "/") in ros_node.get_node_names_and_namespaces(), 10.0), \
        ros_node.get_node_names_and_namespaces()
    types = dict(ros_node.get_topic_names_and_types())
    assert types.get("/cop") == ["balance_msgs/msg/CenterOfPressure"], types
    assert types.get("/load_cells") == ["balance_msgs/msg/LoadCellArray"], types
    assert graph.stop("cop_estimator") == 0, graph.logs()
    t0 = time.monotonic()
    gone = spin_until(ros_node, lambda: not ros_node.get_publishers_info_by_topic("/cop")
                      and not ros_node.get_subscriptions_info_by_topic("/load_cells"), 5.0)
    took = time.monotonic() - t0
    assert gone, "cop_estimator's endpoints still listed 5 s after it stopped: " + \
        str(ros_node.get_publishers_info_by_topic("/cop"))
    assert took < 1.0, f"its endpoints left {took:.2f} s after it stopped"
    assert ("cop_estimator", "/") not in ros_node.get_node_names_and_namespaces()
