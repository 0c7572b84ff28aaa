#!/usr/bin/env python3
"""The stand-in controller of sim_py/cyclone_controller.py as a real rclpy node: it answers
every `joint_states` sample with a `joint_commands` effort stamped with that sample's
stamp (the lockstep protocol sim_robot waits for), by the same plain law (gravity
compensation plus PD on the ankle, planar_model.standin_law), so that sim_robot runs on
torques that none of our Rust code computed. At the end it prints a JSON summary with the
law run in-process on the Python planar model (planar_model.standin_predict).

  rclpy_controller.py STEPS SLOPE_RAD [DT] [--ros-args ...]   (ROS_DOMAIN_ID as usual)
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import planar_model as pm  # noqa: E402

import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy  # noqa: E402
from rclpy.utilities import remove_ros_args  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

JOINT = "ankle_pitch"
# The simulator is done when no new step came for this long. Longer than the handshake can
# take: sim_robot obeys this node only once its ros_discovery_info has come, which a Fast
# DDS participant sends a reader that joined later with its next heartbeat (every 3 s).
SILENCE_S = 10.0
RELIABLE = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=10)


def main():
    args = remove_ros_args(sys.argv)[1:]
    steps, slope = int(args[0]), float(args[1])
    dt = float(args[2]) if len(args) > 2 else 0.001
    p = pm.Params()
    rclpy.init(args=sys.argv)
    node = rclpy.create_node("rclpy_controller")
    commands = node.create_publisher(JointState, "joint_commands", RELIABLE)
    state = {"answered": 0, "stamps": set(), "last_new": None, "newest": None}

    def on_state(s):
        i = s.name.index(JOINT) if JOINT in s.name else None
        if i is None or i >= len(s.position) or i >= len(s.velocity):
            node.get_logger().error("joint_states without ankle_pitch position and velocity")
            return
        theta, theta_dot = s.position[i], s.velocity[i]
        tau = pm.standin_law(theta, theta_dot, p)
        # A re-sent step (the handshake) is answered again, with the same effort.
        commands.publish(JointState(header=s.header, name=[JOINT], effort=[tau]))
        state["answered"] += 1
        ns = s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec
        if ns not in state["stamps"]:
            state["stamps"].add(ns)
            state["last_new"] = time.monotonic()
            if state["newest"] is None or ns > state["newest"][0]:
                state["newest"] = (ns, theta, theta_dot, tau)

    node.create_subscription(JointState, "joint_states", on_state, RELIABLE)
    started = time.monotonic()
    while rclpy.ok():
        now = time.monotonic()
        if state["last_new"] is not None and now - state["last_new"] > SILENCE_S:
            break
        if state["last_new"] is None and now - started > 60:
            sys.exit("no joint_states within 60 s")
        rclpy.spin_once(node, timeout_sec=0.05)
    newest = state["newest"]
    k = round(newest[0] * 1e-9 / dt)
    theta, theta_dot, _ = pm.standin_predict(k, slope, dt, p)
    print(json.dumps({"answered": state["answered"], "steps_seen": len(state["stamps"]), "last_step": k,
                      "last_theta": newest[1], "last_theta_dot": newest[2],
                      "predicted_theta": theta, "predicted_theta_dot": theta_dot,
                      "steps_requested": steps}))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
