# Ito et al. 2017 Sec. 4.3 (Figs. 12-13) on the simulated Gifu biped, layered on the
# Sec. 4.2 set-up (robot, load cells, estimators, the law in both planes):
#
#   launch_scripts/experiment.sh config/ito2017_gifu_slope.yaml OUT \
#       --params-file config/ito2017_sec43_5deg.yaml
#
# A 5 deg upward slope that flattens at 10 s within 1 s; the gains of the optimal design
# (K_d 0.2, K_p 28.2, K_f 0.18) in the force-difference form (eq. 2), with gravity
# compensation (Fig. 12). Without it (Fig. 13): add -p balance_controller:gravity_compensation:=false.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    ground:
      pitch: [-0.0872664626, 0.0]   # -5 deg: the ground rises toward +x
balance_controller:
  ros__parameters:
    feedback: force_difference
    kd: 0.2
    kp: 28.2
    kf: 0.18
