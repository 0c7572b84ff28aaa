# Hyon et al. 2007 Sec. II-C ("the contact points do not necessarily lie in the same
# plane") on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_step.yaml
#
# The left foot stands on a 4 cm block, its leg bent further to reach it (hip, knee and
# ankle pitch -a, 2a, -a with a = 0.4193 rad: the sole 4 cm above the right one, found by
# bisection in multibody_sim/tests/hyon_balance.rs); the right foot on the floor. The law
# is unchanged (its 8 corners now 4 cm apart in height), and the chest push of the set-up
# (60 N for 0.2 s at 1 s) acts as on flat ground.
sim_robot:
  ros__parameters:
    urdf:
      initial_joints: [l_hip_pitch, r_hip_pitch, l_knee, r_knee, l_ankle_pitch, r_ankle_pitch]
      initial_positions: [-0.4193, -0.25, 0.8386, 0.5, -0.4193, -0.25]
    # x_min x_max y_min y_max height [m]: under the left sole (x -0.135..0.135,
    # y 0.03..0.15 about the corners' centre) with margins, clear of the right one.
    ground:
      blocks: [-0.2, 0.2, 0.0, 0.22, 0.04]
