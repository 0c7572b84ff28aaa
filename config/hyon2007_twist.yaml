# Hyon et al. 2007 yaw moment control (eqs. 36-40) on the CB-like humanoid, layered on the
# push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_twist.yaml
#
# A couple at the shoulders instead of the chest push: +-15 N along x at y = -+0.22 m,
# 0.35 m above the chest frame, for 0.3 s from 0.5 s (6.6 N m about the vertical). The base
# heading control (full_body.yaw_kp, yaw_kd) turns the pelvis back; with both 0 it stays
# turned (add -p balance_controller:full_body.yaw_kp:=0.0 -p ...yaw_kd:=0.0).
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 7.0
    pushes:
      frames: [chest, chest]
      forces: [-15.0, 0.0, 0.0, 15.0, 0.0, 0.0]
      offsets: [0.0, 0.22, 0.35, 0.0, -0.22, 0.35]
      start: [0.5, 0.5]
      duration: [0.3, 0.3]
