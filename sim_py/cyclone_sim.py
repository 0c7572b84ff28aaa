#!/usr/bin/env python3
"""The planar simulator of Ito et al. 2017 in Python over Cyclone DDS, a stand-in for
`sim_robot` in lockstep mode: the same topics, types and QoS (joint_states, load_cells,
sim/ground_truth reliable keep-last 10; /clock best-effort keep-last 1; joint_commands in),
the same protocol (step k stamped k*dt; integrate to k+1 only after the command stamped
k*dt; before step 0, re-publish it every 200 ms until its command arrives).

With `--estimates` it stands in for the simulator and both estimators: instead of the
sensors it publishes what cop_estimator and state_estimator would (`/cop` by eq. 16 from
the heel and toe forces, `/kinematic_state` with the ankle angle and rate; the CoM fields,
which the ankle law does not read, are zero), so balance_controller runs on Cyclone input.

  cyclone_sim.py DOMAIN DURATION_S SLOPE_RAD [DT] [--estimates]   prints a JSON summary
"""
import json
import math
import sys
import time

import planar_model as pm
import ros_cyclone as rc
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.core import WaitSet, ReadCondition, SampleState, ViewState, InstanceState
from cyclonedds.util import duration

JOINT = "ankle_pitch"


def main():
    estimates = "--estimates" in sys.argv
    args = [a for a in sys.argv[1:] if a != "--estimates"]
    domain, seconds, slope = int(args[0]), float(args[1]), float(args[2])
    dt = float(args[3]) if len(args) > 3 else 0.001
    p = pm.Params()
    f = pm.slope_force(slope, p)
    T = {n: rc.ros_type(n) for n in [
        "builtin_interfaces/msg/Time", "std_msgs/msg/Header", "sensor_msgs/msg/JointState",
        "balance_msgs/msg/LoadCell", "balance_msgs/msg/LoadCellArray",
        "balance_msgs/msg/GroundTruth", "rosgraph_msgs/msg/Clock", "geometry_msgs/msg/Point",
        "geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion",
        "balance_msgs/msg/CenterOfPressure", "balance_msgs/msg/KinematicState"]}
    dp = DomainParticipant(domain)
    w = lambda name, ty, rel, depth: DataWriter(dp, rc.topic(dp, name, ty), qos=rc.qos(rel, depth))
    if estimates:
        kin = w("/kinematic_state", "balance_msgs/msg/KinematicState", True, 10)
        cop = w("/cop", "balance_msgs/msg/CenterOfPressure", True, 10)
    else:
        joints = w("/joint_states", "sensor_msgs/msg/JointState", True, 10)
        cells = w("/load_cells", "balance_msgs/msg/LoadCellArray", True, 10)
    truth = w("/sim/ground_truth", "balance_msgs/msg/GroundTruth", True, 10)
    clock = w("/clock", "rosgraph_msgs/msg/Clock", False, 1)
    cmd = DataReader(dp, rc.topic(dp, "/joint_commands", "sensor_msgs/msg/JointState"), qos=rc.qos(True, 10))
    ws = WaitSet(dp)
    ws.attach(ReadCondition(cmd, SampleState.Any | ViewState.Any | InstanceState.Any))

    def stamp(k):
        ns = k * round(dt * 1e9)
        return T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def publish_estimates(hdr, theta, theta_dot, fh, ft):
        """What our estimators publish for these sensors: eq. 16 with the cells at -l and +l."""
        P, V = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Vector3"]
        n = fh + ft
        x = (ft - fh) * p.foot_half_length / n
        cop.write(T["balance_msgs/msg/CenterOfPressure"](
            header=hdr("foot"), valid=True, reason="", cop=P(x=x, y=0.0, z=0.0), normal_force=n,
            foot_names=["foot"], foot_cop=[P(x=x, y=0.0, z=0.0)], foot_normal_force=[n], foot_contact=[True]))
        kin.write(T["balance_msgs/msg/KinematicState"](
            header=hdr("world"), floating_base=False, base_position=P(x=0.0, y=0.0, z=0.0),
            base_orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            base_linear_velocity=V(x=0.0, y=0.0, z=0.0), base_angular_velocity=V(x=0.0, y=0.0, z=0.0),
            com=P(x=0.0, y=0.0, z=0.0), com_velocity=V(x=0.0, y=0.0, z=0.0),
            joint_names=[JOINT], joint_positions=[theta], joint_velocities=[theta_dot],
            jacobian_columns=0, com_jacobian=[], contact_names=[], contact_active=[],
            contact_positions=[], contact_jacobians=[],
            task_names=[], task_positions=[], task_velocities=[], task_jacobians=[]))

    def publish(k, theta, theta_dot, tau, fh, ft):
        hdr = lambda frame: T["std_msgs/msg/Header"](stamp=stamp(k), frame_id=frame)
        if estimates:
            publish_estimates(hdr, theta, theta_dot, fh, ft)
        else:
            Cell = T["balance_msgs/msg/LoadCell"]
            cells.write(T["balance_msgs/msg/LoadCellArray"](header=hdr("foot"), cells=[Cell(name="heel", force=fh), Cell(name="toe", force=ft)]))
            joints.write(T["sensor_msgs/msg/JointState"](header=hdr("foot"), name=[JOINT], position=[theta], velocity=[theta_dot], effort=[tau]))
        truth.write(T["balance_msgs/msg/GroundTruth"](
            header=hdr("world"), disturbance_force_x=f[0], disturbance_force_y=f[1], slope=slope,
            theta=theta, theta_dot=theta_dot, heel_force=fh, toe_force=ft,
            cop=(ft - fh) * p.foot_half_length / (ft + fh), foot_angle=0.0, contact_state="flat",
            fell=False, loop_latency=math.nan, deadline_misses=0))
        clock.write(T["rosgraph_msgs/msg/Clock"](clock=stamp(k)))

    def command_for(k, timeout):
        """The effort of the command stamped k*dt, or None after `timeout` seconds."""
        want = stamp(k)
        end = time.time() + timeout
        while time.time() < end:
            for s in cmd.take(N=100):
                if type(s).__name__ == "InvalidSample":
                    continue
                if (s.header.stamp.sec, s.header.stamp.nanosec) == (want.sec, want.nanosec) and JOINT in s.name:
                    e = s.effort[s.name.index(JOINT)]
                    if math.isfinite(e):
                        return e
            ws.wait(duration(milliseconds=1))
        return None

    steps = int(round(seconds / dt))
    theta, theta_dot, tau = 0.0, 0.0, 0.0
    fh, ft = pm.forces(theta, theta_dot, tau, f, p)
    started = time.time()
    e = None
    while e is None and time.time() - started < 30:  # the handshake
        publish(0, theta, theta_dot, tau, fh, ft)
        e = command_for(0, 0.2)
    if e is None:
        sys.exit("no joint_commands answered step 0 within 30 s")
    handshake = time.time() - started
    t0 = time.time()
    tipped = None
    for k in range(steps):
        tau = e
        theta, theta_dot = pm.step(theta, theta_dot, tau, f, p, dt)
        fh, ft = pm.forces(theta, theta_dot, tau, f, p)
        publish(k + 1, theta, theta_dot, tau, fh, ft)
        if min(fh, ft) < 0:
            tipped = (k + 1) * dt
            break
        if k + 1 < steps:
            e = command_for(k + 1, 5.0)
            if e is None:
                sys.exit(f"no command for step {k + 1} within 5 s")
    print(json.dumps({"steps": steps, "final_t": (k + 1) * dt, "final_theta": theta, "final_tau": tau,
                      "heel": fh, "toe": ft, "tipped_at": tipped, "handshake_s": handshake,
                      "steps_per_s": steps / max(time.time() - t0, 1e-9)}))


if __name__ == "__main__":
    main()
