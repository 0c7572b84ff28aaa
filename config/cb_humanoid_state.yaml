# The state estimator on the CB-like humanoid (urdf/cb_humanoid.urdf, Hyon 2007 Sec. IV-A)
# on a floating base: the pelvis's orientation and rate from an IMU on the pelvis, its
# position and velocity by leg odometry from the feet in contact, and the sole corners as
# contact points with Jacobians (Hyon eq. 28).
state_estimator:
  ros__parameters:
    urdf_file: urdf/cb_humanoid.urdf
    base: floating
    imu_frame: pelvis
    feet:
      names: [left, right]           # the CoP estimator's foot names
      frames: [l_foot, r_foot]       # anchored while the foot is in contact
    contact_frames: [l_sole_heel_in, l_sole_heel_out, l_sole_toe_in, l_sole_toe_out,
                     r_sole_heel_in, r_sole_heel_out, r_sole_toe_in, r_sole_toe_out]
    contact_feet: [left, left, left, left, right, right, right, right]
    initial_base_position: [0.0, 0.0, 0.82]
    sync: stamp                      # stamp (lockstep) | newest (realtime)
