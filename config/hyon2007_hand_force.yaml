# Hyon et al. 2007 eq. 35 on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_hand_force.yaml
#
# The left hand is pushed back with 30 N for 3 s from 0.5 s (the simulator's push at l_hand:
# something the hand leans on). The task holds the hand where it is relative to the CoM
# and exerts the known 30 N against it (full_body.reach.force, a feed-forward on eq. 33);
# eq. 35 relieves the desired GAF of that force before the CoP is placed. Without it
# (-p balance_controller:full_body.reach.compensate:=false) the CoM law has to carry the
# push (K_PC 100 N/m: 30 N is 0.3 m of CoM error) and the robot topples.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 3.5
    pushes:
      frames: [l_hand]
      forces: [-30.0, 0.0, 0.0]
      start: [0.5]
      duration: [3.0]
state_estimator:
  ros__parameters:
    task_frames: [l_hand]
balance_controller:
  ros__parameters:
    full_body:
      reach:
        frame: l_hand
        kp: 2000.0
        kd: 100.0
        force: [30.0, 0.0, 0.0]
        force_start: 0.5
        force_duration: 3.0
        compensate: true
