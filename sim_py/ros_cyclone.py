#!/usr/bin/env python3
"""An independent ROS 2 peer on Cyclone DDS (Python `cyclonedds`, the C library rclpy uses
through rmw_cyclonedds): message types built from the .msg files (msgs/msg, msgs/defs),
ROS 2 topic and type names (`rt/<topic>`, `pkg::msg::dds_::Type_`), classic CDR (XCDR1,
as rmw writes it).

  ros_cyclone.py listen  DOMAIN SECONDS           subscribe to every suite topic, print what arrived
  ros_cyclone.py clock   DOMAIN SECONDS START_S   publish rosgraph_msgs/Clock from START_S, 100 Hz
  ros_cyclone.py cells   DOMAIN SECONDS HEEL TOE  publish load_cells, print the cop that comes back
  ros_cyclone.py graph  DOMAIN SECONDS          print the nodes ros_discovery_info announces
  ros_cyclone.py rosout DOMAIN SECONDS          print the rcl_interfaces/msg/Log records on /rosout
  ros_cyclone.py qos-readers DOMAIN SECONDS     per suite topic, one reader per rclpy profile: which receive
  ros_cyclone.py qos-writers DOMAIN SECONDS     load_cells from one writer per rclpy profile: which reach cop

The rclpy profiles: `default` (reliable, volatile, keep-last 10: QoSProfile(depth=10)),
`sensor_data` (best-effort, volatile, keep-last 5: qos_profile_sensor_data) and
`transient_local` (reliable, transient-local, keep-last 10: latched topics).
"""
import json
import pathlib
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import make_idl_struct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

ROOT = pathlib.Path(__file__).resolve().parents[1]
PRIMITIVES = {
    "float64": t.float64, "float32": t.float32, "int8": t.int8, "uint8": t.uint8,
    "int16": t.int16, "uint16": t.uint16, "int32": t.int32, "uint32": t.uint32,
    "int64": t.int64, "uint64": t.uint64, "bool": bool, "string": str, "byte": t.uint8, "char": t.uint8,
}
TYPES = {}


def msg_path(full):
    pkg, _, name = full.split("/")
    if pkg == "balance_msgs":
        return ROOT / "msgs" / "msg" / f"{name}.msg"
    return ROOT / "msgs" / "defs" / pkg / "msg" / f"{name}.msg"


def msg_text(full):
    """The field lines of `pkg/msg/Name`, or of one half of a service (`pkg/srv/Name_Request`,
    `pkg/srv/Name_Response`) split from its .srv file as rosidl splits it."""
    pkg, kind, name = full.split("/")
    if kind != "srv":
        return msg_path(full).read_text()
    srv, half = name.rsplit("_", 1)
    lines = (ROOT / "msgs" / "defs" / pkg / "srv" / f"{srv}.srv").read_text().splitlines()
    cut = lines.index("---")
    return "\n".join(lines[:cut] if half == "Request" else lines[cut + 1:])


def ros_type(full, header=None):
    """The cyclonedds class of ROS type `pkg/msg/Name` (or `pkg/srv/Name_Request`), built
    from its .msg/.srv file. `header`: fields put before the message's own, as
    rmw_cyclonedds prepends its request header to a service payload."""
    key = (full, tuple(header or ()))
    if key in TYPES:
        return TYPES[key]
    pkg, kind, name = full.split("/")
    annotations = dict(header or {})
    for line in msg_text(full).splitlines():
        line = line.split("#")[0].strip()
        if not line:
            continue
        typ, rest = line.split(None, 1)
        field = rest.split()[0]
        if "=" in rest.split()[0] or (len(rest.split()) > 1 and rest.split()[1].startswith("=")):
            continue  # a constant
        base, arr = typ, None
        if "[" in typ:
            base, arr = typ[: typ.index("[")], typ[typ.index("[") + 1 : -1]
        if base in PRIMITIVES:
            inner = PRIMITIVES[base]
        else:
            dep = base if "/" in base else ("std_msgs/Header" if base == "Header" else f"{pkg}/{base}")
            dpkg, dname = dep.split("/")
            inner = ros_type(f"{dpkg}/msg/{dname}")
        if arr is None:
            annotations[field] = inner
        elif arr == "" or arr.startswith("<="):
            annotations[field] = t.sequence[inner]
        else:
            annotations[field] = t.array[inner, int(arr)]
    cls = make_idl_struct(name + ("_WithHeader" if header else ""), f"{pkg}::{kind}::dds_::{name}_", annotations)
    TYPES[key] = cls
    return cls


SUITE = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/load_cells": "balance_msgs/msg/LoadCellArray",
    "/sim/ground_truth": "balance_msgs/msg/GroundTruth",
    "/cop": "balance_msgs/msg/CenterOfPressure",
    "/kinematic_state": "balance_msgs/msg/KinematicState",
    "/joint_commands": "sensor_msgs/msg/JointState",
    "/controller/status": "balance_msgs/msg/ControllerStatus",
    "/loop_timing": "balance_msgs/msg/LoopTiming",
}


def qos(reliable, depth, transient_local=False):
    rel = Policy.Reliability.Reliable(duration(milliseconds=100)) if reliable else Policy.Reliability.BestEffort
    dur = Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile
    return Qos(rel, dur, Policy.History.KeepLast(depth),
               Policy.DataRepresentation(use_cdrv0_representation=True))


PROFILES = {
    "default": lambda: qos(True, 10),
    "sensor_data": lambda: qos(False, 5),
    "transient_local": lambda: qos(True, 10, transient_local=True),
}


def valid(samples):
    return [s for s in samples if type(s).__name__ != "InvalidSample"]


def graph(domain, seconds):
    """What `ros2 node list` / `ros2 node info` read: ros_discovery_info
    (rmw_dds_common/msg/ParticipantEntitiesInfo; reliable, transient local)."""
    dp = DomainParticipant(domain)
    # A DDS-level topic: no "rt/" prefix.
    t = Topic(dp, "ros_discovery_info", ros_type("rmw_dds_common/msg/ParticipantEntitiesInfo"))
    r = DataReader(dp, t, qos=qos(True, 100, transient_local=True))
    latest = {}
    end = time.time() + seconds
    while time.time() < end:
        for s in valid(r.take(N=100)):
            latest[bytes(s.gid.data).hex()] = s
        time.sleep(0.02)
    hexgid = lambda g: bytes(g.data).hex()
    nodes = []
    for pgid, s in latest.items():
        for n in s.node_entities_info_seq:
            nodes.append({"namespace": n.node_namespace, "name": n.node_name, "participant_gid": pgid,
                          "readers": [hexgid(g) for g in n.reader_gid_seq],
                          "writers": [hexgid(g) for g in n.writer_gid_seq]})
    print(json.dumps(nodes))


def rosout(domain, seconds):
    """A reader as `ros2 topic echo /rosout` (rcl's rosout QoS: reliable, transient local)."""
    dp = DomainParticipant(domain)
    r = DataReader(dp, topic(dp, "/rosout", "rcl_interfaces/msg/Log"), qos=qos(True, 1000, transient_local=True))
    out = []
    end = time.time() + seconds
    while time.time() < end:
        for s in valid(r.take(N=100)):
            out.append({"name": s.name, "level": s.level, "msg": s.msg, "file": s.file, "line": s.line,
                        "stamp": s.stamp.sec + s.stamp.nanosec * 1e-9})
        time.sleep(0.01)
    print(json.dumps(out))


def qos_readers(domain, seconds):
    dp = DomainParticipant(domain)
    readers = {(n, p): DataReader(dp, topic(dp, n, ty), qos=mk()) for n, ty in SUITE.items() for p, mk in PROFILES.items()}
    got = {f"{n} {p}": 0 for n, p in readers}
    end = time.time() + seconds
    while time.time() < end:
        for (n, p), r in readers.items():
            got[f"{n} {p}"] += len(valid(r.take(N=1000)))
        time.sleep(0.005)
    print(json.dumps(got))


def qos_writers(domain, seconds):
    """Each profile's writer sends heel 10 N and toe 10*i N; the normal force of the cop
    that comes back tells whose samples the estimator took."""
    dp = DomainParticipant(domain)
    Arr, Cell = ros_type("balance_msgs/msg/LoadCellArray"), ros_type("balance_msgs/msg/LoadCell")
    Header, Time = ros_type("std_msgs/msg/Header"), ros_type("builtin_interfaces/msg/Time")
    writers = {p: (i + 1, DataWriter(dp, topic(dp, "/load_cells", "balance_msgs/msg/LoadCellArray"), qos=mk()))
               for i, (p, mk) in enumerate(PROFILES.items())}
    r = DataReader(dp, topic(dp, "/cop", "balance_msgs/msg/CenterOfPressure"), qos=qos(False, 1000))
    seen = {p: 0 for p in PROFILES}
    end, k = time.time() + seconds, 0
    while time.time() < end:
        for p, (i, w) in writers.items():
            w.write(Arr(header=Header(stamp=Time(sec=k, nanosec=i), frame_id="foot"),
                        cells=[Cell(name="heel", force=10.0), Cell(name="toe", force=10.0 * i)]))
        k += 1
        time.sleep(0.01)
        for s in valid(r.take(N=1000)):
            for p, (i, _) in writers.items():
                if s.valid and abs(s.normal_force - 10.0 * (i + 1)) < 1e-9:
                    seen[p] += 1
    print(json.dumps(seen))


def topic(dp, name, full):
    return Topic(dp, "rt" + name, ros_type(full))


def listen(domain, seconds):
    dp = DomainParticipant(domain)
    # Best-effort readers match reliable and best-effort writers alike.
    readers = {n: DataReader(dp, topic(dp, n, ty), qos=qos(False, 1000)) for n, ty in SUITE.items()}
    got = {n: {"count": 0} for n in SUITE}
    end = time.time() + seconds
    while time.time() < end:
        for n, r in readers.items():
            for s in r.take(N=100):
                if type(s).__name__ == "InvalidSample":
                    continue  # a writer went away
                g = got[n]
                g["count"] += 1
                if n == "/sim/ground_truth":
                    g["last_theta"] = s.theta
                    g["last_stamp"] = s.header.stamp.sec + s.header.stamp.nanosec * 1e-9
                elif n == "/joint_commands":
                    g["last_effort"] = list(s.effort)
                elif n == "/cop":
                    # After the run the estimator reports a stale (invalid, NaN) CoP.
                    if s.valid:
                        g["last_cop_x"] = s.cop.x
                        g["valid_count"] = g.get("valid_count", 0) + 1
                elif n == "/controller/status":
                    g["law"] = s.law
                    g["watchdog_state"] = s.watchdog_state
                    g["end_to_end_steps"] = s.end_to_end_steps
                elif n == "/loop_timing":
                    g["last_steps"] = s.steps
                elif n == "/kinematic_state":
                    g["joint_names"] = list(s.joint_names)
                elif n == "/load_cells":
                    g["cells"] = [c.name for c in s.cells]
        time.sleep(0.002)
    print(json.dumps(got, allow_nan=False))


def clock(domain, seconds, start):
    dp = DomainParticipant(domain)
    Clock = ros_type("rosgraph_msgs/msg/Clock")
    Time = ros_type("builtin_interfaces/msg/Time")
    w = DataWriter(dp, topic(dp, "/clock", "rosgraph_msgs/msg/Clock"), qos=qos(False, 1))
    t0 = time.time()
    n = 0
    while time.time() - t0 < seconds:
        sim = start + n * 0.01
        w.write(Clock(clock=Time(sec=int(sim), nanosec=int(round((sim % 1) * 1e9)) % 1_000_000_000)))
        n += 1
        time.sleep(0.01)
    print(json.dumps({"published": n, "last_s": start + (n - 1) * 0.01}))


def cells(domain, seconds, heel, toe):
    dp = DomainParticipant(domain)
    Arr = ros_type("balance_msgs/msg/LoadCellArray")
    Cell = ros_type("balance_msgs/msg/LoadCell")
    Header = ros_type("std_msgs/msg/Header")
    Time = ros_type("builtin_interfaces/msg/Time")
    w = DataWriter(dp, topic(dp, "/load_cells", "balance_msgs/msg/LoadCellArray"), qos=qos(True, 10))
    r = DataReader(dp, topic(dp, "/cop", "balance_msgs/msg/CenterOfPressure"), qos=qos(False, 100))
    out = {"sent": 0, "received": 0}
    t0 = time.time()
    k = 0
    while time.time() - t0 < seconds:
        w.write(Arr(header=Header(stamp=Time(sec=k, nanosec=0), frame_id="foot"),
                    cells=[Cell(name="heel", force=heel), Cell(name="toe", force=toe)]))
        out["sent"] += 1
        k += 1
        time.sleep(0.01)
        for s in r.take(N=100):
            if type(s).__name__ == "InvalidSample":
                continue
            out["received"] += 1
            out.update(valid=s.valid, cop_x=s.cop.x, normal_force=s.normal_force,
                       stamp_sec=s.header.stamp.sec, reason=s.reason)
    print(json.dumps(out))


def main():
    mode, domain, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    if mode == "listen":
        listen(domain, seconds)
    elif mode == "clock":
        clock(domain, seconds, float(sys.argv[4]))
    elif mode == "graph":
        graph(domain, seconds)
    elif mode == "rosout":
        rosout(domain, seconds)
    elif mode == "qos-readers":
        qos_readers(domain, seconds)
    elif mode == "qos-writers":
        qos_writers(domain, seconds)
    elif mode == "cells":
        cells(domain, seconds, float(sys.argv[4]), float(sys.argv[5]))
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main()
