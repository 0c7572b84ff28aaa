#!/usr/bin/env python3
"""The oracle of the floating-base state estimator: Pinocchio (free flyer) generates a
stepping motion of the Gifu biped whose support foot does not move, publishes what the
robot's sensors would (joint_states, imu, the CoP estimator's contact flags) over Cyclone
DDS, and compares every kinematic_state that comes back with Pinocchio's own numbers.

The motion: the joints swing sinusoidally; for the first half the left foot stands still
at its start pose and the right foot is in the air, the base placed where the chain from
the left foot puts it; for one step both feet are in contact, then the right foot stands
still where it was and the left swings. The base twist is the one that keeps the support
foot still (6-D LOCAL frame Jacobian of the foot: J_base v_base + J_joints q̇ = 0), the
gyro reads its angular part. Stamps are DT apart; each step waits for its answer.

  floating_state_peer.py DOMAIN URDF STEPS DT CELLS [TASKS]
                                                      prints a JSON summary: the largest
                                                      error of each quantity, and the counts
  floating_state_peer.py initial URDF                 prints the base position at step 0
                                                      (what the estimator is told) as JSON

CELLS: the estimator's contact_frames, comma-separated (`l_...` frames on the left foot).
TASKS: its task_frames, comma-separated: their positions, velocities (the frame origin's,
world-aligned) and Jacobians are compared too.
"""
import json
import pathlib
import sys
import time

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "sim_py"))
import ros_cyclone as rc  # noqa: E402
from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

FEET = {"left": "l_foot", "right": "r_foot"}


def main():
    if sys.argv[1] == "initial":
        domain, urdf, steps, dt, CELLS, TASKS = None, sys.argv[2], 0, 0.01, [], []
    else:
        domain, urdf, steps, dt = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
        CELLS = sys.argv[5].split(",")
    TASKS = sys.argv[6].split(",") if len(sys.argv) > 6 and sys.argv[6] else []
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer(), mimic=True)
    data = model.createData()
    joints = [n for n in model.names[2:] if model.joints[model.getJointId(n)].nq == 1
              and model.joints[model.getJointId(n)].shortname() != "JointModelMimic"]
    idx = {n: model.joints[model.getJointId(n)].idx_q for n in joints}
    vdx = {n: model.joints[model.getJointId(n)].idx_v for n in joints}
    assert model.nv == 6 + len(joints), (model.nv, joints)
    foot = {k: model.getFrameId(f) for k, f in FEET.items()}
    cells = [model.getFrameId(c) for c in CELLS]
    tasks = [model.getFrameId(c) for c in TASKS]

    rng = np.random.default_rng(7)
    amp, freq, phase = rng.uniform(0.05, 0.25, len(joints)), rng.uniform(0.5, 1.5, len(joints)), rng.uniform(0, 6.3, len(joints))

    def joint_state(t):
        return amp * np.sin(2 * np.pi * freq * t + phase), amp * 2 * np.pi * freq * np.cos(2 * np.pi * freq * t + phase)

    def configuration(base, qj):
        q = pin.neutral(model)
        q[:7] = pin.SE3ToXYZQUAT(base)
        for n, x in zip(joints, qj):
            q[idx[n]] = x
        return q

    def base_for(support, pose, qj):
        """The base placement that puts foot `support` at world pose `pose`."""
        q = configuration(pin.SE3.Identity(), qj)
        pin.framesForwardKinematics(model, data, q)
        return pose * data.oMf[foot[support]].inverse()

    start = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, 0.3), np.array([0.2, -0.1, 0.0]))
    switch = steps // 2
    support, pose = "left", start
    if domain is None:
        print(json.dumps(list(base_for(support, pose, joint_state(0.0)[0]).translation)))
        return
    T = {n: rc.ros_type(n) for n in ["builtin_interfaces/msg/Time", "std_msgs/msg/Header", "sensor_msgs/msg/JointState",
                                     "sensor_msgs/msg/Imu", "geometry_msgs/msg/Quaternion", "geometry_msgs/msg/Vector3",
                                     "geometry_msgs/msg/Point", "balance_msgs/msg/CenterOfPressure", "balance_msgs/msg/KinematicState"]}
    dp = DomainParticipant(domain)
    w = lambda name, ty: DataWriter(dp, rc.topic(dp, name, ty), qos=rc.qos(True, 10))
    js_w = w("/joint_states", "sensor_msgs/msg/JointState")
    imu_w = w("/imu", "sensor_msgs/msg/Imu")
    cop_w = w("/cop", "balance_msgs/msg/CenterOfPressure")
    reader = DataReader(dp, rc.topic(dp, "/kinematic_state", "balance_msgs/msg/KinematicState"), qos=rc.qos(True, 10))
    ws = WaitSet(dp)
    ws.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))

    def stamp(k):
        ns = k * round(dt * 1e9)
        return T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    errors = {k: 0.0 for k in ["base_position", "base_orientation", "base_linear_velocity", "base_angular_velocity",
                               "com", "com_velocity", "com_jacobian", "contact_positions", "contact_jacobians"]}
    if TASKS:
        errors.update({k: 0.0 for k in ["task_positions", "task_velocities", "task_jacobians"]})
    names_wrong, task_speed = 0, 0.0
    flags_wrong, answered, initial, rate = 0, 0, None, 0.0
    for k in range(steps + 1):
        t = k * dt
        if k == switch + 1:  # the right foot stays where it is now
            pin.framesForwardKinematics(model, data, configuration(base, qj))
            support, pose = "right", data.oMf[foot["right"]].copy()
        qj, vj = joint_state(t)
        base = base_for(support, pose, qj)
        q = configuration(base, qj)
        if initial is None:
            initial = base.translation.copy()
        # The base twist (LOCAL) that keeps the support foot still.
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, foot[support], pin.LOCAL)
        vq = np.zeros(model.nv)
        for n, x in zip(joints, vj):
            vq[vdx[n]] = x
        vq[:6] = -np.linalg.solve(J[:, :6], J[:, 6:] @ vq[6:])
        rate = max(rate, float(np.linalg.norm(vq[3:6])))
        contact = {"left": support == "left" or k == switch, "right": support == "right" or k == switch}

        hdr = lambda frame: T["std_msgs/msg/Header"](stamp=stamp(k), frame_id=frame)
        xyzw = pin.Quaternion(base.rotation).coeffs()  # x y z w
        V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
        P = T["geometry_msgs/msg/Point"]
        msgs = (
            (js_w, T["sensor_msgs/msg/JointState"](header=hdr("trunk"), name=joints, position=list(qj), velocity=list(vj), effort=[])),
            (imu_w, T["sensor_msgs/msg/Imu"](
                header=hdr("trunk"), orientation=Q(x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3]), orientation_covariance=[0.0] * 9,
                angular_velocity=V3(x=vq[3], y=vq[4], z=vq[5]), angular_velocity_covariance=[0.0] * 9,
                linear_acceleration=V3(x=0.0, y=0.0, z=9.81), linear_acceleration_covariance=[0.0] * 9)),
            (cop_w, T["balance_msgs/msg/CenterOfPressure"](
                header=hdr("world"), valid=True, reason="", cop=P(x=0.0, y=0.0, z=0.0), normal_force=40.0,
                foot_names=list(FEET), foot_cop=[P(x=0.0, y=0.0, z=0.0)] * 2, foot_normal_force=[20.0, 20.0],
                foot_contact=[contact["left"], contact["right"]])),
        )
        got = None
        resend = time.time() + 30
        while got is None and time.time() < resend:
            for writer, m in msgs:
                writer.write(m)
            end = time.time() + (0.2 if k == 0 else 5.0)
            while got is None and time.time() < end:
                for s in reader.take(N=100):
                    if type(s).__name__ != "InvalidSample" and (s.header.stamp.sec, s.header.stamp.nanosec) == (stamp(k).sec, stamp(k).nanosec):
                        got = s
                ws.wait(duration(milliseconds=1))
            if k > 0:
                break
        if got is None:
            sys.exit(f"no kinematic_state for step {k} (t = {t:.3f} s)")
        answered += 1

        # Pinocchio's numbers at the same state.
        pin.centerOfMass(model, data, q, vq)
        Jcom = pin.jacobianCenterOfMass(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        R = base.rotation
        order = list(range(6)) + [vdx[n] for n in got.joint_names]

        def err(key, ours, want):
            errors[key] = max(errors[key], float(np.max(np.abs(np.asarray(ours, float) - np.asarray(want, float)))))

        err("base_position", [got.base_position.x, got.base_position.y, got.base_position.z], base.translation)
        o = got.base_orientation
        sign = 1.0 if np.dot([o.x, o.y, o.z, o.w], xyzw) >= 0 else -1.0
        err("base_orientation", sign * np.array([o.x, o.y, o.z, o.w]), xyzw)
        err("base_linear_velocity", [got.base_linear_velocity.x, got.base_linear_velocity.y, got.base_linear_velocity.z], R @ vq[:3])
        err("base_angular_velocity", [got.base_angular_velocity.x, got.base_angular_velocity.y, got.base_angular_velocity.z], R @ vq[3:6])
        err("com", [got.com.x, got.com.y, got.com.z], data.com[0])
        err("com_velocity", [got.com_velocity.x, got.com_velocity.y, got.com_velocity.z], data.vcom[0])
        n = got.jacobian_columns
        err("com_jacobian", np.array(got.com_jacobian).reshape(3, n), Jcom[:, order])
        for c, frame in enumerate(cells):
            err("contact_positions", [got.contact_positions[c].x, got.contact_positions[c].y, got.contact_positions[c].z], data.oMf[frame].translation)
            Jc = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
            err("contact_jacobians", np.array(got.contact_jacobians[3 * n * c: 3 * n * (c + 1)]).reshape(3, n), Jc[:, order])
            want = contact["left"] if CELLS[c].startswith("l_") else contact["right"]
            flags_wrong += int(got.contact_active[c] != want)
        names_wrong += int(list(got.task_names) != TASKS)
        if TASKS:
            pin.forwardKinematics(model, data, q, vq)
            pin.updateFramePlacements(model, data)
        for c, frame in enumerate(tasks):
            err("task_positions", [got.task_positions[c].x, got.task_positions[c].y, got.task_positions[c].z], data.oMf[frame].translation)
            v = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED).linear
            task_speed = max(task_speed, float(np.linalg.norm(v)))
            err("task_velocities", [got.task_velocities[c].x, got.task_velocities[c].y, got.task_velocities[c].z], v)
            Jt = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
            err("task_jacobians", np.array(got.task_jacobians[3 * n * c: 3 * n * (c + 1)]).reshape(3, n), Jt[:, order])
    print(json.dumps({"errors": errors, "answered": answered, "flags_wrong": flags_wrong, "largest_angular_rate": rate,
                      "task_names_wrong": names_wrong, "largest_task_speed": task_speed,
                      "initial_base_position": list(initial), "floating_base": bool(got.floating_base)}))


if __name__ == "__main__":
    main()
