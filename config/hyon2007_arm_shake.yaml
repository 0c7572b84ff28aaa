# Hyon et al. 2007 Fig. 11 ("the human shakes the arm") on the CB-like humanoid, layered on
# the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_arm_shake.yaml
#
# The arms are held forward (shoulders pitched 0.5 rad, elbows bent 1 rad: gravity loads
# them, and the law holds them through eq. 28's Jacobians from the CoM, Fig. 9), and the
# left hand is shaken along x by a 10 N, 1 Hz sine for 3 s from 0.5 s, in 50 ms pieces
# (the simulator's pushes are constant each; the value at each piece's middle). The law
# does not know the force. The paper gives none (a person shook the arm): 10 N is chosen;
# at 40 N the arm, with damping only, swings up 1.9 rad and the robot topples backwards
# (multibody_sim/tests/hyon_balance.rs). Generated values: 10 sin(2 pi (k + 0.5) 0.05).
sim_robot:
  ros__parameters:
    duration: 12.0
    urdf:
      initial_joints: [l_hip_pitch, r_hip_pitch, l_knee, r_knee, l_ankle_pitch, r_ankle_pitch,
                       l_shoulder_pitch, r_shoulder_pitch, l_elbow, r_elbow]
      initial_positions: [-0.25, -0.25, 0.5, 0.5, -0.25, -0.25, -0.5, -0.5, -1.0, -1.0]
    pushes:
      frames: [l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand,
               l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand,
               l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand,
               l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand,
               l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand,
               l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand, l_hand]
      forces: [1.5643, 0.0, 0.0, 4.5399, 0.0, 0.0, 7.0711, 0.0, 0.0,
               8.9101, 0.0, 0.0, 9.8769, 0.0, 0.0, 9.8769, 0.0, 0.0,
               8.9101, 0.0, 0.0, 7.0711, 0.0, 0.0, 4.5399, 0.0, 0.0,
               1.5643, 0.0, 0.0, -1.5643, 0.0, 0.0, -4.5399, 0.0, 0.0,
               -7.0711, 0.0, 0.0, -8.9101, 0.0, 0.0, -9.8769, 0.0, 0.0,
               -9.8769, 0.0, 0.0, -8.9101, 0.0, 0.0, -7.0711, 0.0, 0.0,
               -4.5399, 0.0, 0.0, -1.5643, 0.0, 0.0, 1.5643, 0.0, 0.0,
               4.5399, 0.0, 0.0, 7.0711, 0.0, 0.0, 8.9101, 0.0, 0.0,
               9.8769, 0.0, 0.0, 9.8769, 0.0, 0.0, 8.9101, 0.0, 0.0,
               7.0711, 0.0, 0.0, 4.5399, 0.0, 0.0, 1.5643, 0.0, 0.0,
               -1.5643, 0.0, 0.0, -4.5399, 0.0, 0.0, -7.0711, 0.0, 0.0,
               -8.9101, 0.0, 0.0, -9.8769, 0.0, 0.0, -9.8769, 0.0, 0.0,
               -8.9101, 0.0, 0.0, -7.0711, 0.0, 0.0, -4.5399, 0.0, 0.0,
               -1.5643, 0.0, 0.0, 1.5643, 0.0, 0.0, 4.5399, 0.0, 0.0,
               7.0711, 0.0, 0.0, 8.9101, 0.0, 0.0, 9.8769, 0.0, 0.0,
               9.8769, 0.0, 0.0, 8.9101, 0.0, 0.0, 7.0711, 0.0, 0.0,
               4.5399, 0.0, 0.0, 1.5643, 0.0, 0.0, -1.5643, 0.0, 0.0,
               -4.5399, 0.0, 0.0, -7.0711, 0.0, 0.0, -8.9101, 0.0, 0.0,
               -9.8769, 0.0, 0.0, -9.8769, 0.0, 0.0, -8.9101, 0.0, 0.0,
               -7.0711, 0.0, 0.0, -4.5399, 0.0, 0.0, -1.5643, 0.0, 0.0]
      start: [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05,
               1.1, 1.15, 1.2, 1.25, 1.3, 1.35, 1.4, 1.45, 1.5, 1.55, 1.6, 1.65,
               1.7, 1.75, 1.8, 1.85, 1.9, 1.95, 2.0, 2.05, 2.1, 2.15, 2.2, 2.25,
               2.3, 2.35, 2.4, 2.45, 2.5, 2.55, 2.6, 2.65, 2.7, 2.75, 2.8, 2.85,
               2.9, 2.95, 3.0, 3.05, 3.1, 3.15, 3.2, 3.25, 3.3, 3.35, 3.4, 3.45]
      duration: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05,
                 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05,
                 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05,
                 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05]
