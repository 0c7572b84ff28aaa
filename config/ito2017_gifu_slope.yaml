# Ito et al. 2017 Sec. 4.2 on the simulated Gifu biped (urdf/gifu_biped.urdf): standing on
# a 0.11 rad (6.3°) upward slope that flattens at 10 s within 1 s; the posture held for
# 2 s, then law (20) at the ankles in the sagittal and frontal planes, K_d = 0.001,
# K_p = 20, K_f = 90, with gravity compensation. Every node reads this file.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    model: urdf
    mode: lockstep
    dt: 0.001
    duration: 20.0
    gravity: 9.81
    urdf:
      file: urdf/gifu_biped.urdf
      contact_frames: [l_cell_heel_right, l_cell_heel_left, l_cell_toe_right, l_cell_toe_left,
                       r_cell_heel_right, r_cell_heel_left, r_cell_toe_right, r_cell_toe_left]
      imu_frame: trunk
      substeps: 10
      # K_d = 0.001 leaves the damping to the joints' friction (the paper identified its
      # robot's, Sec. 4.3); without it the loop oscillates and the robot falls.
      joint_damping: 0.3
      # The joint stops' damper for this robot's light feet (4.4e-4 kg m² about the ankle
      # pitch): the shipped 10 N m s/rad is beyond what 10 substeps integrate stably there
      # (sim_robot refuses it: docs/realism.md). The stops never engage in the paper's runs.
      stop_damping: 1.0
    contact: {k_normal: 20000.0, c_normal: 200.0, k_tangent: 20000.0, c_tangent: 200.0, mu: 1.0}
    ground:
      times: [10.0, 11.0]
      pitch: [-0.11, 0.0]       # negative: the ground rises toward +x (an upward slope)
      pivot: [0.3, 0.0, 0.0]

cop_estimator:
  ros__parameters:
    # The load cells at the sole corners, in the feet's frame (x toward the toes) [m].
    cells:
      names: [l_cell_heel_right, l_cell_heel_left, l_cell_toe_right, l_cell_toe_left,
              r_cell_heel_right, r_cell_heel_left, r_cell_toe_right, r_cell_toe_left]
      feet: [left, left, left, left, right, right, right, right]
      x: [-0.08, -0.08, 0.08, 0.08, -0.08, -0.08, 0.08, 0.08]
      y: [0.01, 0.09, 0.01, 0.09, -0.09, -0.01, -0.09, -0.01]
    contact_threshold: 1.0
state_estimator:
  ros__parameters:
    urdf_file: urdf/gifu_biped.urdf
    base: floating
    imu_frame: trunk
    feet:
      names: [left, right]
      frames: [l_foot, r_foot]
    contact_frames: [l_cell_heel_right, l_cell_heel_left, l_cell_toe_right, l_cell_toe_left,
                     r_cell_heel_right, r_cell_heel_left, r_cell_toe_right, r_cell_toe_left]
    contact_feet: [left, left, left, left, right, right, right, right]
    sync: stamp
balance_controller:
  ros__parameters:
    law: ankle_biped
    mode: lockstep
    feedback: cop
    kd: 0.001
    kp: 20.0
    kf: 90.0
    gravity_compensation: true
    # The body above the ankles as a pendulum (hips held straight): M L = 0.6075 kg m
    # (trunk 3.0 kg with its CoM 0.1875 m above the ankles, legs 0.6 kg at 0.075 m).
    model: {body_mass: 3.6, com_distance: 0.16875, foot_half_length: 0.08}
    torque_limit: 10.0
    # Realtime safe mode: the joint hold from joint_states, as stiff as the start-up hold.
    safe: {kp: 20.0, kd: 0.5}
    ankle_biped:
      # The ankle pitch leans the body toward the toes when negative; the hips (no
      # plane's joints) are PD-held straight, as the paper's robot holds its leg swing.
      pitch_joints: [l_ankle_pitch, r_ankle_pitch]
      pitch_sign: -1.0
      roll_joints: [l_hip_roll, r_hip_roll]
      roll_sign: -1.0
      hold_time: 2.0
