# Hyon et al. 2007 Figs. 12-13 on the CB-like humanoid, layered on the push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_lateral.yaml
#
# A large lateral push at the hip: 150 N sideways at the pelvis for 0.2 s from 1 s. The
# horizontal CoM gains are stiffer than Sec. III-D's simulation gains (100, 50), with
# which the desired CoP hardly moves; the paper's experiments show it reaching the foot
# edge (Fig. 10, +-0.135 m) but do not give their gains. The desired CoP goes to the
# support foot's edge, the far foot is asked to pull and lifts off, and comes down again.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    pushes:
      frames: [pelvis]
      forces: [0.0, 150.0, 0.0]
      start: [1.0]
      duration: [0.2]
balance_controller:
  ros__parameters:
    full_body:
      kp_horizontal: 4000.0
      kd_horizontal: 500.0
      cop_region: hull
