#!/usr/bin/env python3
"""A controller on Cyclone DDS standing in for balance_controller beside `sim_robot` in
lockstep: it answers every `/joint_states` sample with a `/joint_commands` effort stamped
with that sample's stamp (the protocol sim_robot waits for). Its law is not Ito's but a
plain one (planar_model.standin_law), gravity compensation plus PD on the ankle,

    tau = -M g L sin(theta) - KP theta - KD theta',

so that sim_robot runs on torques that none of our Rust code computed. At the end it runs
the same law in-process on the Python planar model (planar_model.py, the paper's
equations) and prints that prediction beside what it answered.

  cyclone_controller.py DOMAIN STEPS SLOPE_RAD [DT]   prints a JSON summary at the end
"""
import json
import sys
import time

import planar_model as pm
import ros_cyclone as rc
from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.util import duration

JOINT = "ankle_pitch"
SILENCE_S = 3.0  # the simulator is done when no new step came for this long


def main():
    domain, steps, slope = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
    dt = float(sys.argv[4]) if len(sys.argv) > 4 else 0.001
    p = pm.Params()
    JointState = rc.ros_type("sensor_msgs/msg/JointState")
    dp = DomainParticipant(domain)
    states = DataReader(dp, rc.topic(dp, "/joint_states", "sensor_msgs/msg/JointState"), qos=rc.qos(True, 10))
    commands = DataWriter(dp, rc.topic(dp, "/joint_commands", "sensor_msgs/msg/JointState"), qos=rc.qos(True, 10))
    ws = WaitSet(dp)
    ws.attach(ReadCondition(states, SampleState.Any | ViewState.Any | InstanceState.Any))
    answered, stamps, last_new = 0, set(), None
    newest = None  # (stamp ns, theta, theta', tau) of the newest step answered
    started = time.time()
    while True:
        now = time.time()
        if last_new is not None and now - last_new > SILENCE_S:
            break
        if last_new is None and now - started > 60:
            sys.exit("no joint_states within 60 s")
        for s in states.take(N=100):
            if type(s).__name__ == "InvalidSample" or JOINT not in s.name:
                continue
            i = s.name.index(JOINT)
            theta, theta_dot = s.position[i], s.velocity[i]
            tau = pm.standin_law(theta, theta_dot, p)
            # A re-sent step (the handshake) is answered again, with the same effort.
            commands.write(JointState(header=s.header, name=[JOINT], position=[], velocity=[], effort=[tau]))
            answered += 1
            ns = s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec
            if ns not in stamps:
                stamps.add(ns)
                last_new = time.time()
                if newest is None or ns > newest[0]:
                    newest = (ns, theta, theta_dot, tau)
        ws.wait(duration(milliseconds=5))
    k = round(newest[0] * 1e-9 / dt)
    theta, theta_dot, tau = pm.standin_predict(k, slope, dt, p)
    print(json.dumps({"answered": answered, "steps_seen": len(stamps), "last_step": k,
                      "last_theta": newest[1], "last_theta_dot": newest[2],
                      "predicted_theta": theta, "predicted_theta_dot": theta_dot,
                      "steps_requested": steps}))


if __name__ == "__main__":
    main()
