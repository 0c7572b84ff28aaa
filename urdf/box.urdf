<?xml version="1.0"?>
<!-- A solid box (0.2 x 0.1 x 0.05 m, 2 kg, uniform density) with a contact frame at each
     of its 8 corners: the test body of the contact simulator (a box at rest on a plane,
     sliding on a slope beyond the friction limit). Inertia of a uniform box:
     m/12 (b² + c²), m/12 (a² + c²), m/12 (a² + b²). -->
<robot name="box">
  <link name="box">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.0020833333333333333" ixy="0" ixz="0" iyy="0.0070833333333333333" iyz="0" izz="0.0083333333333333333"/></inertial>
  </link>
  <link name="c_mmm"/><link name="c_pmm"/><link name="c_mpm"/><link name="c_ppm"/>
  <link name="c_mmp"/><link name="c_pmp"/><link name="c_mpp"/><link name="c_ppp"/>
  <joint name="c_mmm_joint" type="fixed"><parent link="box"/><child link="c_mmm"/><origin xyz="-0.1 -0.05 -0.025"/></joint>
  <joint name="c_pmm_joint" type="fixed"><parent link="box"/><child link="c_pmm"/><origin xyz="0.1 -0.05 -0.025"/></joint>
  <joint name="c_mpm_joint" type="fixed"><parent link="box"/><child link="c_mpm"/><origin xyz="-0.1 0.05 -0.025"/></joint>
  <joint name="c_ppm_joint" type="fixed"><parent link="box"/><child link="c_ppm"/><origin xyz="0.1 0.05 -0.025"/></joint>
  <joint name="c_mmp_joint" type="fixed"><parent link="box"/><child link="c_mmp"/><origin xyz="-0.1 -0.05 0.025"/></joint>
  <joint name="c_pmp_joint" type="fixed"><parent link="box"/><child link="c_pmp"/><origin xyz="0.1 -0.05 0.025"/></joint>
  <joint name="c_mpp_joint" type="fixed"><parent link="box"/><child link="c_mpp"/><origin xyz="-0.1 0.05 0.025"/></joint>
  <joint name="c_ppp_joint" type="fixed"><parent link="box"/><child link="c_ppp"/><origin xyz="0.1 0.05 0.025"/></joint>
</robot>
