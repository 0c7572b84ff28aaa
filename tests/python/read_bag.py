#!/usr/bin/env python3
"""Opens a rosbag2 directory with two readers that share no code with ours and prints
one JSON object: what each reader found.

- rosbags (AnyReader): types registered from the bag's own schemas; every message
  deserialised.
- mcap + mcap-ros2-support: every file read through its summary and every message
  decoded from the embedded ros2msg schema.

Usage: read_bag.py BAG_DIR
"""
import json
import pathlib
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


def stamp_ns(msg):
    header = getattr(msg, "header", None)
    if header is None:
        clock = getattr(msg, "clock", None)
        return None if clock is None else clock.sec * 1_000_000_000 + clock.nanosec
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def with_rosbags(bag):
    out = {}
    with AnyReader([bag]) as reader:
        for conn, log_t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            t = out.setdefault(conn.topic, {"type": conn.msgtype, "count": 0, "stamps": [], "lag": []})
            t["count"] += 1
            st = stamp_ns(msg)
            t["stamps"].append(st)
            if st is not None:
                t["lag"].append(log_t - st)
        duration = reader.duration
        qos = {c.topic: len(c.ext.offered_qos_profiles) for c in reader.connections}
    for t in out.values():
        # log time minus the message's own stamp [ns]: how the bag's clock relates to it.
        lag = t.pop("lag")
        t["log_minus_stamp"] = [min(lag), max(lag)] if lag else None
        t["log_minus_stamp_median"] = sorted(lag)[len(lag) // 2] if lag else None
        # How many were logged later than their stamp, and more than one 1 kHz step later.
        t["logged_after_stamp"] = [sum(1 for x in lag if x > 0), sum(1 for x in lag if x > 1_000_000)]
        s = [x for x in t.pop("stamps") if x is not None]
        t["first_stamp"] = min(s) if s else None
        t["last_stamp"] = max(s) if s else None
        t["distinct_stamps"] = len(set(s))
        seen, dup = set(), set()
        for x in s:
            (dup if x in seen else seen).add(x)
        t["repeated_stamps"] = sorted(dup)[:10]
    return {"topics": out, "duration": duration, "qos_profiles": qos}


def nan_to_none(x):
    return None if x != x else x


def with_mcap(bag):
    out = {}
    last = {}
    timing = []  # every /loop_timing report: [steps, deadline_misses, loop_latency]
    for path in sorted(bag.glob("*.mcap")):
        with path.open("rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            header = reader.get_header()
            assert header.profile == "ros2", header.profile
            summary = reader.get_summary()
            assert summary is not None, f"{path.name}: no summary"
            for schema, channel, message, decoded in reader.iter_decoded_messages():
                assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
                assert "offered_qos_profiles" in channel.metadata
                t = out.setdefault(channel.topic, {"type": schema.name, "count": 0})
                t["count"] += 1
                # The newest by stamp: a sample resent after a loss is written when it
                # arrives, after newer ones (the bag is in receive order, as rosbag2's).
                prev = last.get(channel.topic)
                if prev is None or (stamp_ns(decoded) or 0) >= (stamp_ns(prev) or 0):
                    last[channel.topic] = decoded
                if channel.topic == "/loop_timing":
                    timing.append([decoded.steps, decoded.deadline_misses, nan_to_none(decoded.loop_latency)])
    extra = {"loop_timing": sorted(timing, key=lambda r: r[0])}
    if "/sim/ground_truth" in last:
        g = last["/sim/ground_truth"]
        extra["last_theta"] = g.theta
        extra["last_ground_truth_misses"] = g.deadline_misses
    if "/sim/robot_state" in last:
        extra["last_ground_truth_misses"] = last["/sim/robot_state"].deadline_misses
    if "/controller/status" in last:
        c = last["/controller/status"]
        extra["last_status"] = {
            "end_to_end_latency": nan_to_none(c.end_to_end_latency),
            "end_to_end_deadline_misses": c.end_to_end_deadline_misses,
            "end_to_end_steps": c.end_to_end_steps,
            "loop_latency": nan_to_none(c.loop_latency),
            "compute_time": nan_to_none(c.compute_time),
        }
    return {"topics": out, **extra}


def main():
    bag = pathlib.Path(sys.argv[1])
    print(json.dumps({"rosbags": with_rosbags(bag), "mcap": with_mcap(bag)}))


if __name__ == "__main__":
    main()
