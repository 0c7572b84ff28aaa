#!/usr/bin/env python3
"""Hyon Figs. 7-8 through the DDS graph, measured from a recorded run of
config/hyon2007_leg_reach.yaml with rosbags (no code of ours): over the swing, from
SWING_START to the end,

- foot_error: the largest distance of the task point (`/kinematic_state`'s first task
  point) from the reach target the controller reports (`/controller/status`
  integrator_state[5:8]), both in the state estimator's world [m];
- reach: how far the point went forward (x) and out (y) of where it was at SWING_START [m];
- com_error: the largest horizontal distance of the estimated CoM from the centre of the
  law's contact points (the support sole's corners, by name) [m];
- touchdown: /sim/robot_state samples with a corner of the swinging foot (SWING prefix)
  in contact; sliding: those with a support corner sliding;
- heading: the largest change of the base's true yaw from SWING_START [rad];
- fell: whether the simulator reported a fall.

Usage: leg_reach.py BAG_DIR SWING_START SWING_PREFIX SUPPORT_CORNER...   prints JSON
"""
import json
import math
import pathlib
import sys

from rosbags.highlevel import AnyReader


def key(header):
    return round((header.stamp.sec + header.stamp.nanosec * 1e-9) * 1000)


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def main():
    bag, swing = pathlib.Path(sys.argv[1]), float(sys.argv[2])
    prefix, support = sys.argv[3], sys.argv[4:]
    start = round(swing * 1000)
    point, target, com, centre = {}, {}, {}, {}
    touchdown = sliding = 0
    fell = False
    heading0, heading = None, 0.0
    with AnyReader([bag]) as reader:
        topics = {"/kinematic_state", "/controller/status", "/sim/robot_state"}
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            k = key(m.header)
            if k < start:
                continue
            if conn.topic == "/kinematic_state":
                p = m.task_positions[0]
                point[k] = (p.x, p.y, p.z)
                com[k] = (m.com.x, m.com.y)
                ids = [m.contact_names.index(n) for n in support]
                centre[k] = (sum(m.contact_positions[i].x for i in ids) / len(ids),
                             sum(m.contact_positions[i].y for i in ids) / len(ids))
            elif conn.topic == "/controller/status":
                if len(m.integrator_state) >= 8:
                    target[k] = tuple(m.integrator_state[5:8])
            else:
                fell |= bool(m.fell)
                for name, active in zip(m.contact_names, m.contact_active):
                    if name.startswith(prefix) and active:
                        touchdown += 1
                        break
                sliding += any(s for n, s in zip(m.contact_names, m.contact_sliding) if n in support)
                y = yaw(m.base_orientation)
                if heading0 is None:
                    heading0 = y
                heading = max(heading, abs(y - heading0))
    both = sorted(set(point) & set(target))
    p0 = point[min(point)]
    out = {
        "samples": len(both),
        "foot_error": max(math.dist(point[k], target[k]) for k in both),
        "reach": [max(point[k][0] - p0[0] for k in point), max(point[k][1] - p0[1] for k in point)],
        "com_error": max(math.dist(com[k], centre[k]) for k in com),
        "touchdown": touchdown,
        "sliding": sliding,
        "heading": heading,
        "fell": fell,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
