# Hyon et al. 2007 on the CB-like humanoid (urdf/cb_humanoid.urdf, 94.5 kg): the full-body
# law (eqs. 21-32, 28) balancing on the 8 sole corners, pushed at the chest (Figs. 10, 14):
# 60 N forward for 0.2 s at t = 1 s. Gains of Sec. III-D. Every node reads this file.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    model: urdf
    mode: lockstep
    dt: 0.001
    duration: 8.0
    gravity: 9.81
    urdf:
      file: urdf/cb_humanoid.urdf
      contact_frames: [l_sole_heel_in, l_sole_heel_out, l_sole_toe_in, l_sole_toe_out,
                       r_sole_heel_in, r_sole_heel_out, r_sole_toe_in, r_sole_toe_out]
      imu_frame: pelvis
      initial_joints: [l_hip_pitch, r_hip_pitch, l_knee, r_knee, l_ankle_pitch, r_ankle_pitch]
      initial_positions: [-0.25, -0.25, 0.5, 0.5, -0.25, -0.25]
      substeps: 10
    contact: {k_normal: 100000.0, c_normal: 1000.0, k_tangent: 100000.0, c_tangent: 1000.0, mu: 1.0}
    pushes:
      frames: [chest]
      forces: [60.0, 0.0, 0.0]
      start: [1.0]
      duration: [0.2]
cop_estimator:
  ros__parameters:
    # The sole corners at the standing posture, in the pelvis's ground projection [m].
    cells:
      names: [l_sole_heel_in, l_sole_heel_out, l_sole_toe_in, l_sole_toe_out,
              r_sole_heel_in, r_sole_heel_out, r_sole_toe_in, r_sole_toe_out]
      feet: [left, left, left, left, right, right, right, right]
      x: [-0.09, -0.09, 0.18, 0.18, -0.09, -0.09, 0.18, 0.18]
      y: [0.03, 0.15, 0.03, 0.15, -0.03, -0.15, -0.03, -0.15]
    contact_threshold: 5.0
    max_force: 5000.0
state_estimator:
  ros__parameters:
    urdf_file: urdf/cb_humanoid.urdf
    base: floating
    imu_frame: pelvis
    feet:
      names: [left, right]
      frames: [l_foot, r_foot]
    contact_frames: [l_sole_heel_in, l_sole_heel_out, l_sole_toe_in, l_sole_toe_out,
                     r_sole_heel_in, r_sole_heel_out, r_sole_toe_in, r_sole_toe_out]
    contact_feet: [left, left, left, left, right, right, right, right]
    sync: stamp
balance_controller:
  ros__parameters:
    law: full_body
    mode: lockstep
    torque_limit: 200.0
    # Realtime safe mode: the joint hold from joint_states (per joint), exercised by
    # tests/tests/humanoid_realtime.rs (the state estimator killed mid-run). Measured with
    # the kill 2.5 s into a run: K_p 400 is too soft for a 94.5 kg statue (it fell at
    # t = 5.4 s); K_d 40 bounced it (the lightest joints' damping at 1 kHz: the normal
    # force 0 to 3 kN); 1500/10 and 2000/5 stood still through 4.5 s of hold (joints within
    # 0.007 rad, normal force 919-938 N for its 927 N weight).
    # The shoulder yaws turn an arm about its own axis (inertia 0.0054 kg m^2, Pinocchio's
    # CRBA diagonal): at K_d 10 a held command removes 1.9 of its velocity per 1 ms sample
    # (unstable at 2), and a controller stalled 4 ms in every 12 ms shook that arm through
    # 2.7 rad. Theirs stay stable with a command up to 10 ms old: K_d T/I <= 0.5 and
    # K_p T^2/I <= 0.25 at T = 10 ms (no gravity load about a vertical axis to hold).
    safe:
      kp: 1500.0
      kd: 10.0
      joints: [l_shoulder_yaw, r_shoulder_yaw]
      kp_values: [12.0, 12.0]
      kd_values: [0.25, 0.25]
    full_body:
      mass: 94.5
      kp_horizontal: 100.0
      kd_horizontal: 50.0
      kp_vertical: 5000.0
      kd_vertical: 500.0
      min_normal_force: 50.0
      damping_default: 2.0
      damping_joints: [waist_pitch, waist_yaw]
      damping_values: [8.0, 8.0]
      # Base heading control (eq. 40, with the sign of balancer.rs's convention).
      yaw_kp: 200.0
      yaw_kd: 50.0
