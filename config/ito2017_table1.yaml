# Ito et al. 2017, Table 1: the planar model on a 0.1 rad slope (eq. 21) from t = 0,
# law (2) with gravity compensation. Every node of the graph reads this one file.
sim_robot:
  ros__parameters:
    commander: balance_controller   # the one controller obeyed (docs/safety.md)
    model: planar
    mode: lockstep            # lockstep | realtime
    dt: 0.001
    duration: 15.0
    gravity: 9.81
    planar: {body_mass: 4.0, com_distance: 0.15, body_inertia: 0.09, foot_half_length: 0.06, foot_mass: 0.12}
    disturbance: {kind: slope, angle: 0.1, start_time: 0.0, ramp_time: 0.0}
cop_estimator:
  ros__parameters:
    cells:
      names: [heel, toe]
      feet: [foot, foot]
      x: [-0.06, 0.06]
      y: [0.0, 0.0]
    contact_threshold: 1.0
state_estimator:
  ros__parameters:
    urdf_file: urdf/planar_biped.urdf
    contact_frames: [heel_contact, toe_contact]
balance_controller:
  ros__parameters:
    law: ankle_grf
    mode: lockstep
    feedback: force_difference        # force_difference (eq. 2) | cop (eq. 20)
    kd: 1.25
    kp: 6.0
    kf: 0.075
    theta_d: 0.0
    desired_cop: 0.0
    gravity_compensation: true
    gravity_compensation_offset: 0.0  # Δα of eq. 22
    model: {body_mass: 4.0, com_distance: 0.15}   # the controller's belief; may differ from the sim
