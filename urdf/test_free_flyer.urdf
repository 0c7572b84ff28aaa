<?xml version="1.0"?>
<!-- test_chain.urdf on a URDF floating joint (the free flyer declared in the file, as
     some robot descriptions do): a massless `world` root link, joined to `base` by a
     floating joint whose origin is offset and turned, so that the free flyer's pose is the
     joint's motion after that origin (Pinocchio's reading). A test robot for the floating
     base against Pinocchio, not a physical model. -->
<robot name="test_free_flyer">
  <link name="world"/>
  <joint name="root_free" type="floating">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.4"/>
  </joint>
  <link name="base">
    <inertial><origin xyz="0.01 -0.02 0.05" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="l1">
    <inertial><origin xyz="0.0 0.03 0.12" rpy="0.1 0.2 0.3"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.015" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.1 0.0 -0.02" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.007"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.05 0.05 0.0" rpy="0 0.4 0"/><mass value="0.7"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="l4">
    <inertial><origin xyz="0 0 0.08" rpy="0 0 0"/><mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="branch">
    <inertial><origin xyz="-0.04 0 0.02" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="tool"/>
  <link name="sensor"/>
  <joint name="j_z" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="j_y" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.02 0.05 0.25" rpy="0.2 -0.1 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
  <joint name="j_skew" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0" rpy="0 0.5 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
  <joint name="j_slide" type="prismatic">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0.02 0" rpy="-0.3 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <joint name="j_x" type="revolute">
    <parent link="l1"/><child link="branch"/>
    <origin xyz="-0.05 0 0.2" rpy="0 0 -0.4"/><axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="5"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l4"/><child link="tool"/>
    <origin xyz="0 0 0.15" rpy="0.1 0.2 0.3"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <parent link="branch"/><child link="sensor"/>
    <origin xyz="-0.08 0.01 0.03" rpy="0 0 0"/>
  </joint>
</robot>
