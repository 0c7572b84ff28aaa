#!/usr/bin/env python3
"""A ROS 2 parameter client on Cyclone DDS, speaking to a node's parameter services the way
rclpy/rclcpp on rmw_cyclonedds do: topics `rq/<node>/<service>Request` and
`rr/<node>/<service>Reply`, types `rcl_interfaces::srv::dds_::<Srv>_Request_`/`_Response_`
from the .srv files, and rmw_cyclonedds' 16-byte header {client id, sequence number}
before the request, which the server must echo in its reply.

  ros_params.py session DOMAIN TIMEOUT NODE
      list, describe, get, get types; wait until /controller/status shows 3000 cycles;
      set kf (and three bad sets), get again, a refused atomic set; print JSON with the
      answers, the /parameter_events seen and the controller status around the set.
"""
import json
import random
import sys
import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from ros_cyclone import qos, ros_type, topic, valid

# rmw_cyclonedds' cdds_request_header_t, in front of every request and reply.
HEADER = {"client_id": t.uint64, "sequence": t.int64}
NOT_SET, BOOL, INTEGER, DOUBLE, STRING = 0, 1, 2, 3, 4


class ParamClient:
    """Calls the parameter services of one node (rclpy's services QoS: reliable, volatile)."""

    def __init__(self, dp, node):
        self.dp, self.node = dp, node
        self.client_id = random.getrandbits(63)
        self.seq = 0
        self.endpoints = {}

    def _endpoint(self, service, srv):
        if service not in self.endpoints:
            req = ros_type(f"rcl_interfaces/srv/{srv}_Request", HEADER)
            resp = ros_type(f"rcl_interfaces/srv/{srv}_Response", HEADER)
            w = DataWriter(self.dp, Topic(self.dp, f"rq{self.node}/{service}Request", req), qos=qos(True, 10))
            r = DataReader(self.dp, Topic(self.dp, f"rr{self.node}/{service}Reply", resp), qos=qos(True, 10))
            self.endpoints[service] = (req, w, r)
        return self.endpoints[service]

    def call(self, service, srv, timeout=10.0, **fields):
        """Sends the request and returns the reply that echoes our header. Until a reply
        comes the same request (same header: client id and sequence number) goes out
        again every 0.5 s, as wait_for_service would wait for the match (a request sent
        before it is lost); the server answers a retried header once, so a slow reply
        does not get a set applied twice."""
        req, w, r = self._endpoint(service, srv)
        end = time.time() + timeout
        self.seq += 1
        while time.time() < end:
            w.write(req(client_id=self.client_id, sequence=self.seq, **fields))
            resend = time.time() + 0.5
            while time.time() < resend:
                for s in valid(r.take(N=10)):
                    if s.client_id == self.client_id and s.sequence == self.seq:
                        return s
                time.sleep(0.005)
        raise SystemExit(f"{self.node}/{service}: no reply within {timeout} s")


def value(v):
    """A ParameterValue as plain JSON: [type, value]."""
    field = {BOOL: "bool_value", INTEGER: "integer_value", DOUBLE: "double_value", STRING: "string_value"}
    return [v.type, getattr(v, field[v.type]) if v.type in field else None]


def param(name, kind, x):
    Value = ros_type("rcl_interfaces/msg/ParameterValue")
    Param = ros_type("rcl_interfaces/msg/Parameter")
    fields = {"type": kind, "bool_value": False, "integer_value": 0, "double_value": 0.0, "string_value": "",
              "byte_array_value": [], "bool_array_value": [], "integer_array_value": [],
              "double_array_value": [], "string_array_value": []}
    fields[{BOOL: "bool_value", INTEGER: "integer_value", DOUBLE: "double_value", STRING: "string_value"}[kind]] = x
    return Param(name=name, value=Value(**fields))


def session(domain, timeout, node):
    dp = DomainParticipant(domain)
    events = DataReader(dp, topic(dp, "/parameter_events", "rcl_interfaces/msg/ParameterEvent"), qos=qos(True, 1000))
    status = DataReader(dp, topic(dp, "/controller/status", "balance_msgs/msg/ControllerStatus"), qos=qos(True, 1000))
    c = ParamClient(dp, node)
    out = {}
    lst = c.call("list_parameters", "ListParameters", timeout, prefixes=[], depth=0).result
    out["list"] = {"names": list(lst.names), "prefixes": list(lst.prefixes)}
    d = c.call("describe_parameters", "DescribeParameters", names=["kf", "mode"]).descriptors
    out["describe"] = [{"name": x.name, "type": x.type, "description": x.description, "read_only": x.read_only,
                        "additional_constraints": x.additional_constraints,
                        "float_range": [[r.from_value, r.to_value, r.step] for r in x.floating_point_range]}
                       for x in d]
    out["get"] = [value(v) for v in c.call("get_parameters", "GetParameters", names=["kf", "kd"]).values]
    out["get_unknown"] = [value(v) for v in c.call("get_parameters", "GetParameters", names=["kf", "nope"]).values]
    out["types"] = list(c.call("get_parameter_types", "GetParameterTypes", names=["kf", "mode", "nope"]).types)

    # Balanced on the slope (the integral term carries the slope torque) before the set.
    samples = []
    end = time.time() + timeout
    while not samples or samples[-1][0] < 3000:
        if time.time() > end:
            raise SystemExit(f"controller status reached only {samples[-1:] } cycles")
        samples += [(s.cycles, s.integrator_state[0], s.effort[0]) for s in valid(status.take(N=1000))]
        time.sleep(0.005)
    sets = [param("kf", DOUBLE, 0.15), param("kf", STRING, "high"), param("mode", STRING, "lockstep"),
            param("kp", DOUBLE, -1.0)]
    res = c.call("set_parameters", "SetParameters", parameters=sets).results
    out["set"] = [{"successful": r.successful, "reason": r.reason} for r in res]
    # A retry of that request (the same header) is answered again, not applied again.
    c.seq -= 1
    again = c.call("set_parameters", "SetParameters", parameters=sets).results
    out["retry_same_reply"] = [(r.successful, r.reason) for r in again] == [(r.successful, r.reason) for r in res]
    settle = time.time() + 0.5
    while time.time() < settle:
        samples += [(s.cycles, s.integrator_state[0], s.effort[0]) for s in valid(status.take(N=1000))]
        time.sleep(0.005)
    out["get_after"] = [value(v) for v in c.call("get_parameters", "GetParameters", names=["kf"]).values]
    atomic = [param("kd", DOUBLE, 2.0), param("kp", DOUBLE, -5.0)]
    r = c.call("set_parameters_atomically", "SetParametersAtomically", parameters=atomic).result
    out["atomic"] = {"successful": r.successful, "reason": r.reason}
    out["kd_after_atomic"] = [value(v) for v in c.call("get_parameters", "GetParameters", names=["kd"]).values]
    time.sleep(0.2)
    out["events"] = [{"node": e.node, "changed": [[p.name] + value(p.value) for p in e.changed_parameters],
                      "new": len(e.new_parameters)}
                     for e in valid(events.take(N=1000)) if e.node == node]
    out["status"] = samples
    print(json.dumps(out))


def main():
    mode, domain, timeout = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    if mode == "session":
        session(domain, timeout, sys.argv[4])
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main()
