# Hyon et al. 2007 Sec. III-B (eqs. 33-34) on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_reach.yaml
#
# No push; the left hand reaches 0.15 m forward and 0.1 m up and back, relative to the
# CoM, once at 0.2 Hz from 0.5 s (a raised cosine), with K_PF 2000 N/m and K_DF 100 N s/m,
# while the full-body law balances. The state estimator publishes the hand as a task point;
# in free space the task force is internal, so the GAF is not relieved of it (eq. 35 is for
# forces the hand exerts on something: config/hyon2007_hand_force.yaml).
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 6.0
    pushes: {frames: [], forces: [], start: [], duration: []}
state_estimator:
  ros__parameters:
    task_frames: [l_hand]
balance_controller:
  ros__parameters:
    full_body:
      reach:
        frame: l_hand
        offset: [0.15, 0.0, 0.1]
        frequency: 0.2
        start: 0.5
        cycles: 1.0
        kp: 2000.0
        kd: 100.0
