# Hyon et al. 2007 Fig. 9 ("the contact forces are distributed over the whole body,
# including the arms (the arm joints are moving)") on the CB-like humanoid, layered on the
# push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_fig9.yaml
#
# No push; the balanced squat of Figs. 5-6 (the CoM target 8 cm down and back at 0.5 Hz,
# twice) with the arms held forward (shoulders pitched 0.5 rad, elbows bent 1 rad, as in
# config/hyon2007_arm_shake.yaml), so that gravity loads them. Nothing but the law holds
# them up: eq. 28 maps the desired contact forces through the Jacobians from the CoM, so an
# arm joint, off the chain from the feet, gets its share of the antigravitational force.
sim_robot:
  ros__parameters:
    duration: 5.0
    urdf:
      initial_joints: [l_hip_pitch, r_hip_pitch, l_knee, r_knee, l_ankle_pitch, r_ankle_pitch,
                       l_shoulder_pitch, r_shoulder_pitch, l_elbow, r_elbow]
      initial_positions: [-0.25, -0.25, 0.5, 0.5, -0.25, -0.25, -0.5, -0.5, -1.0, -1.0]
    pushes: {frames: [], forces: [], start: [], duration: []}
balance_controller:
  ros__parameters:
    full_body:
      squat: {depth: 0.08, frequency: 0.5, start: 0.0, cycles: 2.0}
