# Hyon et al. 2007 Figs. 5-6 on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_squat.yaml
#
# No push; a balanced squat (the CoM target 8 cm down and back at 0.5 Hz, twice) with the
# torso swinging 0.3 rad forward and back over 1-3 s by a joint PD on the waist pitch on top
# of the full-body law (no compensation (42), as in Fig. 5). Gains of Sec. III-D.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 5.0
    pushes: {frames: [], forces: [], start: [], duration: []}
balance_controller:
  ros__parameters:
    full_body:
      squat: {depth: 0.08, frequency: 0.5, start: 0.0, cycles: 2.0}
      swing:
        joints: [waist_pitch]
        amplitudes: [0.3]
        frequency: 0.5
        start: 1.0
        cycles: 1.0
        kp: 800.0
        kd: 80.0
