<?xml version="1.0"?>
<!-- A small biped like the Gifu robot of Ito et al. 2017, Sec. 4: 0.29 m tall, 4.12 kg,
     160 mm x 80 mm feet, ankle 65 mm above the sole. Per leg an ankle roll and an ankle
     pitch joint (each actuated, as the paper's DoFs 1-4) and the hip lateral-sway (roll)
     and leg-swing (pitch) joints. The leg swing is held straight in the experiments, so
     the ankle pitches tilt trunk and legs as one body, the paper's pendulum (Fig. 2). The
     lateral sway keeps the legs parallel: the ankle roll is a <mimic> of the hip roll with
     multiplier -1, so that in the frontal plane the legs, trunk and ground form a
     parallelogram. In this tree (root: the trunk) the hip roll is the variable and the
     ankle roll the mimic, because a mimic joint must come after the joint it follows
     (Pinocchio requires it too). A frame at each of the 4
     load cells at the sole corners of each foot. Masses and inertias: the trunk as a
     3.0 kg box 0.12 x 0.14 x 0.075 m; each leg a 0.30 kg rod of 0.15 m; each foot a 0.258 kg
     plate 0.16 x 0.08 x 0.01 m with its mass 3 cm below the ankle (plausible, documented
     here; the paper gives only the total mass and height). Root: the trunk, which is the
     floating base in the simulator. -->
<robot name="gifu_biped">
  <link name="trunk">
    <inertial><origin xyz="0 0 0.0375" rpy="0 0 0"/><mass value="3.0"/>
      <inertia ixx="0.006306250000000002" ixy="0" ixz="0" iyy="0.00500625" iyz="0" izz="0.0085"/></inertial>
  </link>
  <link name="l_hip_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="l_leg">
    <inertial><origin xyz="0 0 -0.075" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.0005625" ixy="0" ixz="0" iyy="0.0005625" iyz="0" izz="1e-05"/></inertial>
  </link>
  <link name="l_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="l_foot">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.258"/>
      <inertia ixx="0.00014083333333333336" ixy="0" ixz="0" iyy="0.0005568333333333333" iyz="0" izz="0.0006933333333333335"/></inertial>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="trunk"/><child link="l_hip_link"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="5"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_link"/><child link="l_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="5"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_leg"/><child link="l_ankle_link"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="5"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/><child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="5"/>
    <mimic joint="l_hip_roll" multiplier="-1" offset="0"/>
  </joint>
  <link name="l_cell_heel_right"/>
  <joint name="l_cell_heel_right_joint" type="fixed">
    <parent link="l_foot"/><child link="l_cell_heel_right"/>
    <origin xyz="-0.08 -0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="l_cell_heel_left"/>
  <joint name="l_cell_heel_left_joint" type="fixed">
    <parent link="l_foot"/><child link="l_cell_heel_left"/>
    <origin xyz="-0.08 0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="l_cell_toe_right"/>
  <joint name="l_cell_toe_right_joint" type="fixed">
    <parent link="l_foot"/><child link="l_cell_toe_right"/>
    <origin xyz="0.08 -0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="l_cell_toe_left"/>
  <joint name="l_cell_toe_left_joint" type="fixed">
    <parent link="l_foot"/><child link="l_cell_toe_left"/>
    <origin xyz="0.08 0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="r_hip_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="r_leg">
    <inertial><origin xyz="0 0 -0.075" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.0005625" ixy="0" ixz="0" iyy="0.0005625" iyz="0" izz="1e-05"/></inertial>
  </link>
  <link name="r_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <link name="r_foot">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.258"/>
      <inertia ixx="0.00014083333333333336" ixy="0" ixz="0" iyy="0.0005568333333333333" iyz="0" izz="0.0006933333333333335"/></inertial>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="trunk"/><child link="r_hip_link"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="5"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_link"/><child link="r_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="5"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_leg"/><child link="r_ankle_link"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="5"/>
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/><child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="5"/>
    <mimic joint="r_hip_roll" multiplier="-1" offset="0"/>
  </joint>
  <link name="r_cell_heel_right"/>
  <joint name="r_cell_heel_right_joint" type="fixed">
    <parent link="r_foot"/><child link="r_cell_heel_right"/>
    <origin xyz="-0.08 -0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="r_cell_heel_left"/>
  <joint name="r_cell_heel_left_joint" type="fixed">
    <parent link="r_foot"/><child link="r_cell_heel_left"/>
    <origin xyz="-0.08 0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="r_cell_toe_right"/>
  <joint name="r_cell_toe_right_joint" type="fixed">
    <parent link="r_foot"/><child link="r_cell_toe_right"/>
    <origin xyz="0.08 -0.04 -0.065" rpy="0 0 0"/>
  </joint>
  <link name="r_cell_toe_left"/>
  <joint name="r_cell_toe_left_joint" type="fixed">
    <parent link="r_foot"/><child link="r_cell_toe_left"/>
    <origin xyz="0.08 0.04 -0.065" rpy="0 0 0"/>
  </joint>
</robot>
