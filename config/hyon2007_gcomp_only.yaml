# Hyon et al. 2007 Sec. II-B, property 2, on the CB-like humanoid, layered on the push
# set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_gcomp_only.yaml
#
# Gravity compensation alone (f_u = 0): the robot is passive, so once a small push (20 N at
# the chest for 0.1 s from 0.2 s) has set its CoM moving, nothing pulls it back and it
# keeps (nearly) its velocity. Without -p balance_controller:full_body.gravity_compensation_only:=false
# the balancing law brings it back instead.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 1.2
    pushes:
      frames: [chest]
      forces: [20.0, 0.0, 0.0]
      start: [0.2]
      duration: [0.1]
balance_controller:
  ros__parameters:
    full_body:
      gravity_compensation_only: true
