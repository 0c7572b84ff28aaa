"""Our parameter services from real rclpy (what `ros2 param` does): a full list, describe
and get of every name at once (replies of several kB, sent as DATA_FRAG fragments, which
Fast DDS dropped before the rustdds patch 0003), and rclcpp's refusal of a value of another
type."""
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters

from conftest import call


def clients(node, target):
    names = {"list": (ListParameters, "list_parameters"), "describe": (DescribeParameters, "describe_parameters"),
             "get": (GetParameters, "get_parameters"), "set": (SetParameters, "set_parameters")}
    out = {k: node.create_client(t, f"/{target}/{srv}") for k, (t, srv) in names.items()}
    for k, c in out.items():
        assert c.wait_for_service(timeout_sec=20.0), f"/{target}/{names[k][1]} never appeared"
    return out


def test_every_parameter_at_once_answers_within_a_second(graph, ros_node):
    graph.spawn("balance_controller")
    c = clients(ros_node, "balance_controller")
    listed, took = call(ros_node, c["list"], ListParameters.Request(), 5.0)
    assert listed is not None, "list_parameters: no reply within 5 s\n" + graph.logs()
    assert took < 1.0, f"list_parameters took {took:.3f} s"
    names = list(listed.result.names)
    assert len(names) > 40 and "kf" in names and "watchdog.recover_time" in names, names
    described, took = call(ros_node, c["describe"], DescribeParameters.Request(names=names), 5.0)
    assert described is not None and took < 1.0, f"describe_parameters of {len(names)} names: {took:.3f} s"
    assert [d.name for d in described.descriptors] == names
    kf = described.descriptors[names.index("kf")]
    assert kf.type == ParameterType.PARAMETER_DOUBLE and kf.description
    got, took = call(ros_node, c["get"], GetParameters.Request(names=names), 5.0)
    assert got is not None and took < 1.0, f"get_parameters of {len(names)} names: {took:.3f} s"
    assert len(got.values) == len(names)
    assert got.values[names.index("kf")].type == ParameterType.PARAMETER_DOUBLE
    # The client's later calls still work (a dropped fragment used to wedge them too).
    again, took = call(ros_node, c["list"], ListParameters.Request(), 5.0)
    assert again is not None and list(again.result.names) == names


def test_a_value_of_another_type_is_refused_as_rclcpp_does(graph, ros_node):
    graph.spawn("balance_controller")
    c = clients(ros_node, "balance_controller")
    as_int = Parameter(name="kf", value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=1))
    as_double = Parameter(name="kf", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.2))
    r, _ = call(ros_node, c["set"], SetParameters.Request(parameters=[as_int, as_double]), 5.0)
    assert r is not None, graph.logs()
    refused, accepted = r.results
    assert not refused.successful and "wrong type: expected double" in refused.reason, refused.reason
    assert accepted.successful, accepted.reason
    got, _ = call(ros_node, c["get"], GetParameters.Request(names=["kf"]), 5.0)
    assert got.values[0].double_value == 0.2
