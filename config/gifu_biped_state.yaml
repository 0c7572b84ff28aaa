# The state estimator on the Gifu biped (urdf/gifu_biped.urdf, Ito 2017 Sec. 4) standing
# on a floating base: the trunk's orientation and rate from the IMU on the trunk, its
# position and velocity by leg odometry from the feet the CoP estimator reports in
# contact, and the 8 load-cell frames (4 per sole) as contact points with Jacobians.
state_estimator:
  ros__parameters:
    urdf_file: urdf/gifu_biped.urdf
    base: floating
    imu_frame: trunk
    feet:
      names: [left, right]           # the CoP estimator's foot names
      frames: [l_foot, r_foot]       # anchored while the foot is in contact
    contact_frames: [l_cell_heel_right, l_cell_heel_left, l_cell_toe_right, l_cell_toe_left,
                     r_cell_heel_right, r_cell_heel_left, r_cell_toe_right, r_cell_toe_left]
    contact_feet: [left, left, left, left, right, right, right, right]
    initial_base_position: [0.0, 0.0, 0.1478]
    sync: stamp                      # stamp (lockstep) | newest (realtime)
