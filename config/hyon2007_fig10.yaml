# Hyon et al. 2007 Fig. 10 through the DDS graph: "the disturbances are applied backwards
# twice". Layered on the chest-push set-up:
#
#   launch_scripts/experiment.sh config/hyon2007_push.yaml OUT \
#       --params-file config/hyon2007_fig10.yaml
#   target/release/report hyon-fig10 OUT -o FIG_DIR
#
# The paper gives neither its gains nor its pushes; its desired CoP reaches its ±0.135 m
# limits, so the gains are the stiffer horizontal ones of the lateral push (as the
# one-process check, multibody_sim/tests/hyon_balance.rs fig_10_...), and the pushes
# 80 N backwards at the chest for 0.2 s, at 1 s and at 4 s.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    duration: 7.0
    pushes:
      frames: [chest, chest]
      forces: [-80.0, 0.0, 0.0, -80.0, 0.0, 0.0]
      start: [1.0, 4.0]
      duration: [0.2, 0.2]
balance_controller:
  ros__parameters:
    full_body:
      kp_horizontal: 4000.0
      kd_horizontal: 500.0
