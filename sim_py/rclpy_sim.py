#!/usr/bin/env python3
"""The planar simulator of sim_py/cyclone_sim.py as an rclpy node, for users with ROS 2
(Jazzy) and this repository's balance_msgs built in their colcon workspace. Same topics,
types, QoS and lockstep protocol as `sim_robot`, so our estimators and controller run
beside it unchanged (docs/interop.md, "Our nodes beside an rclpy simulator"):

  python3 sim_py/rclpy_sim.py --duration 15 --slope 0.1 [--csv trajectory.csv] [--realtime] [--ros-args ...]

--realtime steps on the wall clock (period dt) after the step-0 handshake, as sim_robot's
realtime mode: each step applies the newest command and counts a miss when the command for
the previous step had not come; a tick that wakes more than a tenth of a period late
restarts the grid there (sim_robot's `rephase`). The summary gives the rate reached.

The test command runs it with real rclpy on rmw_fastrtps_cpp (tests/rclpy/).
--csv writes one row per step: t, theta, theta_dot, tau (repr of each float, so it can be
compared bit for bit). At the end it prints a JSON summary on stdout.
"""
import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import planar_model as pm  # noqa: E402

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy  # noqa: E402
from rclpy.utilities import remove_ros_args  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Header  # noqa: E402
from balance_msgs.msg import GroundTruth, LoadCell, LoadCellArray  # noqa: E402

JOINT = "ankle_pitch"
RELIABLE = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=10)
# rclcpp's ClockQoS (best effort, keep last 1), what sim_robot offers on /clock; rclpy has
# no preset of that name.
CLOCK = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE,
                   history=HistoryPolicy.KEEP_LAST, depth=1)


class PlanarSim(Node):
    def __init__(self, duration, slope, dt, csv=None, realtime=False):
        super().__init__("sim_robot")
        self.csv, self.realtime = csv, realtime
        self.answered = -1  # the newest step whose command came (realtime)
        self.misses = 0
        self.p, self.dt, self.slope = pm.Params(), dt, slope
        self.f = pm.slope_force(slope, self.p)
        self.steps = int(round(duration / dt))
        self.joints = self.create_publisher(JointState, "joint_states", RELIABLE)
        self.cells = self.create_publisher(LoadCellArray, "load_cells", RELIABLE)
        self.truth = self.create_publisher(GroundTruth, "sim/ground_truth", RELIABLE)
        self.clock = self.create_publisher(Clock, "/clock", CLOCK)
        self.create_subscription(JointState, "joint_commands", self.on_command, RELIABLE)
        self.k, self.theta, self.theta_dot, self.tau = 0, 0.0, 0.0, 0.0
        self.rows = 0  # steps written to the CSV (the handshake re-publishes step 0)
        self.done, self.tipped_at = False, None
        self.publish_step()
        self.handshake = self.create_timer(0.2, self.publish_step)  # until step 0 is answered

    def stamp(self, k):
        ns = k * round(self.dt * 1e9)
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def publish_step(self):
        fh, ft = pm.forces(self.theta, self.theta_dot, self.tau, self.f, self.p)
        if self.csv is not None and self.k == self.rows:
            self.csv.write(f"{self.k * self.dt!r},{self.theta!r},{self.theta_dot!r},{self.tau!r}\n")
            self.rows += 1
        h = Header(stamp=self.stamp(self.k), frame_id="foot")
        self.cells.publish(LoadCellArray(header=h, cells=[LoadCell(name="heel", force=fh), LoadCell(name="toe", force=ft)]))
        self.joints.publish(JointState(header=h, name=[JOINT], position=[self.theta], velocity=[self.theta_dot], effort=[self.tau]))
        self.truth.publish(GroundTruth(
            header=Header(stamp=h.stamp, frame_id="world"), disturbance_force_x=self.f[0],
            disturbance_force_y=self.f[1], slope=self.slope, theta=self.theta, theta_dot=self.theta_dot,
            heel_force=fh, toe_force=ft, cop=(ft - fh) * self.p.foot_half_length / (ft + fh),
            foot_angle=0.0, contact_state="flat", fell=False, loop_latency=math.nan, deadline_misses=0))
        self.clock.publish(Clock(clock=h.stamp))
        if min(fh, ft) < 0:
            self.get_logger().warn(f"the foot tips at t = {self.k * self.dt:.3f} s")
            self.done, self.tipped_at = True, self.k * self.dt

    def on_command(self, msg):
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        step_ns = round(self.dt * 1e9)
        if self.done or stamp_ns % step_ns != 0:
            return
        k = stamp_ns // step_ns
        # Lockstep: only the command for the current step; realtime: the newest one.
        wanted = (self.answered < k <= self.k) if self.realtime else (k == self.k)
        if not wanted:
            return
        i = msg.name.index(JOINT) if JOINT in msg.name else None
        if i is None or i >= len(msg.effort) or not math.isfinite(msg.effort[i]):
            self.get_logger().error("rejected command: no finite effort for " + JOINT)
            return
        if self.handshake is not None:
            self.destroy_timer(self.handshake)
            self.handshake = None
        self.tau = msg.effort[i]
        if self.realtime:
            self.answered = k
            return
        self.advance()

    def advance(self):
        """Integrates one step with the torque held and publishes the next."""
        self.theta, self.theta_dot = pm.step(self.theta, self.theta_dot, self.tau, self.f, self.p, self.dt)
        self.k += 1
        self.publish_step()
        if self.k >= self.steps:
            self.get_logger().info(f"run completed: theta = {self.theta:.6f} rad at t = {self.k * self.dt:.3f} s")
            self.done = True

    def tick(self):
        """A realtime step: the command for the step just published should be in."""
        if self.answered < self.k:
            self.misses += 1
        self.advance()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=15.0)
    ap.add_argument("--slope", type=float, default=0.1)
    ap.add_argument("--dt", type=float, default=0.001)
    ap.add_argument("--csv", help="write t, theta, theta_dot, tau of every step here")
    ap.add_argument("--realtime", action="store_true", help="step on the wall clock (see above)")
    a = ap.parse_args(remove_ros_args(sys.argv)[1:])
    rclpy.init(args=sys.argv)
    csv = open(a.csv, "w") if a.csv else None
    if csv:
        csv.write("t,theta,theta_dot,tau\n")
    node = PlanarSim(a.duration, a.slope, a.dt, csv, a.realtime)
    started = rephased = None
    try:
        while rclpy.ok() and not node.done:
            if not a.realtime or node.handshake is not None:
                rclpy.spin_once(node, timeout_sec=0.1)
                continue
            now = time.monotonic()
            if started is None:
                started, next_tick, rephased = now, now + a.dt, 0
            if now >= next_tick:
                node.tick()
                next_tick += a.dt
                if now - next_tick > 0.1 * a.dt:  # late: restart the grid here
                    next_tick, rephased = now + a.dt, rephased + 1
            rclpy.spin_once(node, timeout_sec=max(0.0, next_tick - time.monotonic()))
    except KeyboardInterrupt:
        pass
    summary = {"steps": node.k, "final_t": node.k * node.dt, "final_theta": node.theta,
               "final_tau": node.tau, "tipped_at": node.tipped_at}
    if a.realtime and started is not None:
        wall = time.monotonic() - started
        summary["realtime"] = {"wall_s": wall, "steps_per_s": node.k / wall, "misses": node.misses,
                               "rephased": rephased}
    if csv:
        csv.close()
    node.destroy_node()
    rclpy.try_shutdown()
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
