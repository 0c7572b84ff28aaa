#!/usr/bin/env python3
"""The oracle of Hyon Fig. 9 through the DDS graph: the first joint command of a recorded
run of the full-body law beside Pinocchio's generalized gravity at the robot's first
joint state (free flyer, the base level, as the simulator starts it). At rest the law's
f_u is zero and each arm joint's torque is its share of the antigravitational force
(eq. 28: −J_Cᵀ f̄_P), which is the torque that holds the arm against gravity.

Usage: arm_gravity.py BAG_DIR URDF JOINT...   prints {joint: [command, gravity], ...}
"""
import json
import pathlib
import sys

import pinocchio as pin
from rosbags.highlevel import AnyReader


def first(reader, topic):
    conns = [c for c in reader.connections if c.topic == topic]
    for conn, _, raw in reader.messages(connections=conns):
        return reader.deserialize(raw, conn.msgtype)
    raise SystemExit(f"arm_gravity.py: no {topic} in the bag")


def main():
    bag, urdf, joints = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3:]
    with AnyReader([bag]) as reader:
        state = first(reader, "/joint_states")
        command = first(reader, "/joint_commands")
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    q = pin.neutral(model)
    for name, position in zip(state.name, state.position):
        q[model.joints[model.getJointId(name)].idx_q] = position
    g = pin.computeGeneralizedGravity(model, data, q)
    effort = dict(zip(command.name, command.effort))
    out = {}
    for name in joints:
        out[name] = [float(effort[name]), float(g[model.joints[model.getJointId(name)].idx_v])]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
