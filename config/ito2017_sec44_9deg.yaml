# Ito et al. 2017 Sec. 4.4 (Fig. 14) on the simulated Gifu biped, layered on the Sec. 4.2
# set-up:
#
#   launch_scripts/experiment.sh config/ito2017_gifu_slope.yaml OUT \
#       --params-file config/ito2017_sec44_9deg.yaml [-p sim_robot:ground.times:=[9.5,9.85]]
#
# A 9 deg upward slope flattened from 9.5 s; the paper pulled the support away by hand at
# five different speeds: here ground.times' second entry sets when the board is flat
# (9.5 + 1, 0.7, 0.5, 0.35, 0.25 s in tests/tests/ito_slope.rs). The gains of Sec. 4.3
# with gravity compensation.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    ground:
      times: [9.5, 10.5]
      pitch: [-0.1570796327, 0.0]   # -9 deg
balance_controller:
  ros__parameters:
    feedback: force_difference
    kd: 0.2
    kp: 28.2
    kf: 0.18
