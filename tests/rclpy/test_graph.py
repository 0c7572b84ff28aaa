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


def test_namespace_remap_services_and_rosout_as_rclpy_sees_them(graph, ros_node):
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    records = []
    rosout_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_node.create_subscription(Log, "/rosout", records.append, rosout_qos)
    graph.spawn("cop_estimator", "-r", "__ns:=/robot1", "-r", "cop:=/cop_filtered")
    where = ("cop_estimator", "/robot1")
    assert spin_until(ros_node, lambda: where in ros_node.get_node_names_and_namespaces(), 20.0), \
        ros_node.get_node_names_and_namespaces()
    # Topics: the remap is absolute, the input relative to the namespace.
    assert spin_until(ros_node, lambda: ros_node.get_publishers_info_by_topic("/cop_filtered")
                      and ros_node.get_subscriptions_info_by_topic("/robot1/load_cells"), 10.0), \
        ros_node.get_topic_names_and_types()
    # By node: from the node's ros_discovery_info, which may come after its endpoints'
    # SEDP announcements (rclpy's graph is eventually consistent; seen here 1 in 4).
    cop = ("/cop_filtered", ["balance_msgs/msg/CenterOfPressure"])
    assert spin_until(ros_node, lambda: cop in ros_node.get_publisher_names_and_types_by_node(*where), 10.0), \
        ros_node.get_publisher_names_and_types_by_node(*where)
    # The six parameter services under the node's name.
    wanted = {f"/robot1/cop_estimator/{s}" for s in
              ["describe_parameters", "get_parameter_types", "get_parameters", "list_parameters",
               "set_parameters", "set_parameters_atomically"]}

    def services():
        return {n for n, _ in ros_node.get_service_names_and_types_by_node(*where)}
    assert spin_until(ros_node, lambda: wanted <= services(), 10.0), services()
    # Its log records on /rosout, named as rcl names them (namespace dots, no leading one).
    assert spin_until(ros_node, lambda: any("started as /robot1/cop_estimator" in r.msg for r in records), 10.0), \
        [(r.name, r.msg) for r in records]
    started = next(r for r in records if "started as" in r.msg)
    assert started.name == "robot1.cop_estimator" and started.level == Log.INFO, (started.name, started.level)
    # Stopped: the node, its topics and its services leave.
    assert graph.stop("cop_estimator") == 0, graph.logs()
    assert spin_until(ros_node, lambda: where not in ros_node.get_node_names_and_namespaces()
                      and not ros_node.get_publishers_info_by_topic("/cop_filtered")
                      and not any(n.startswith("/robot1/cop_estimator/") for n, _ in ros_node.get_service_names_and_types()),
                      2.0), (ros_node.get_node_names_and_namespaces(), ros_node.get_service_names_and_types())
