# Ito et al. 2017 Sec. 4.3 by the paper's method: the gains designed for this robot by
# the paper's optimal design (LQR, P = diag[1000, 1, 1], Q = 30) instead of the numbers
# it designed for its own. Layered on the Sec. 4.2 set-up and the 5 deg slope:
#
#   launch_scripts/experiment.sh config/ito2017_gifu_slope.yaml OUT \
#       --params-file config/ito2017_sec43_5deg.yaml \
#       --params-file config/ito2017_sec43_designed.yaml
#
# Without gravity compensation: add -p balance_controller:gravity_compensation:=false.
balance_controller:
  ros__parameters:
    gain_design:
      method: lqr
      # The two ankle pitch joints' viscous friction (sim_robot joint_damping 0.3 each):
      # the "identified" friction, which the simulator knows exactly.
      friction: 0.6
    # The pendulum above the ankles (hips straight) from the URDF at start-up, as
    #   target/release/robot_probe urdf/gifu_biped.urdf --pendulum l_ankle_pitch,r_ankle_pitch
    # prints it (M 3.602 kg, L 0.1687 m, I 0.1150 kg m^2).
    model:
      urdf: urdf/gifu_biped.urdf
      pivots: [l_ankle_pitch, r_ankle_pitch]
      foot_half_length: 0.08
