# Hyon et al. 2007 Figs. 7-8 ("a reaching task by a leg with simultaneous balancing": the
# target foot positions 0.2 Hz sinusoids in the world frame, the horizontal CoM regulated
# to the centre of the supporting foot) on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_leg_reach.yaml
#
# The robot starts leaning over its right foot (both hip rolls 0.155 rad, both ankle rolls
# -0.155) and the law's contact points are the right sole's four corners from the start
# (single support; the left foot rests unloaded). The CoM target moves over that sole's
# centre in the first second; at 7 s the left foot (`l_foot`, the ankle's centre, a task
# point of the state estimator) is lifted 8 cm in 1 s and from 8 s its target moves 0.1 m
# forward and back and 0.03 m up and down by 0.2 Hz sines and 0.05 m out by a raised
# cosine, two periods (the paper gives no amplitudes: these are chosen, the same as the
# one-process check in multibody_sim/tests/hyon_balance.rs), eq. 33 with K_PF 2000 N/m and
# K_DF 100 N s/m, the heading control of eq. 40 on, the swing's yaw moment taken out by
# eq. 41.
sim_robot:
  ros__parameters:
    duration: 18.0
    urdf:
      initial_joints: [l_hip_pitch, r_hip_pitch, l_knee, r_knee, l_ankle_pitch, r_ankle_pitch,
                       l_hip_roll, r_hip_roll, l_ankle_roll, r_ankle_roll]
      initial_positions: [-0.25, -0.25, 0.5, 0.5, -0.25, -0.25, 0.155, 0.155, -0.155, -0.155]
    pushes: {frames: [], forces: [], start: [], duration: []}
state_estimator:
  ros__parameters:
    task_frames: [l_foot]
balance_controller:
  ros__parameters:
    full_body:
      contacts: [r_sole_heel_in, r_sole_heel_out, r_sole_toe_in, r_sole_toe_out]
      com_to_support: 1.0
      reach:
        frame: l_foot
        task_start: 7.0
        world: true
        kp: 2000.0
        kd: 100.0
        lift: [0.0, 0.0, 0.08]
        lift_start: 7.0
        lift_duration: 1.0
        offset: [0.0, 0.05, 0.0]
        sine: [0.1, 0.0, 0.03]
        frequency: 0.2
        start: 8.0
        cycles: 2.0
