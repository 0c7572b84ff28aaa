<?xml version="1.0"?>
<!-- The planar model of Ito et al. 2017, Fig. 2 and Table 1: a body of M = 4 kg with its
     CoM L = 0.15 m above the ankle on a symmetric foot of m = 0.12 kg, half-length
     l = 0.06 m. The ankle is at ground height in the foot's centre; theta (ankle_pitch)
     is positive toward the toe (+x), a rotation about +y. The body's inertia about the
     ankle is I = M L^2 = 0.09 kg m^2 (a point mass: its own inertia is only a tiny
     positive value so the inertia tensor is valid). The contact frames mark the heel and
     toe edges where the load cells sit. -->
<robot name="ito2017_planar">
  <link name="foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1.44e-4" iyz="0" izz="1.44e-4"/>
    </inertial>
  </link>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="ankle_pitch" type="revolute">
    <parent link="foot"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="50" velocity="20"/>
  </joint>
  <link name="heel_contact"/>
  <link name="toe_contact"/>
  <joint name="heel_contact_joint" type="fixed">
    <parent link="foot"/>
    <child link="heel_contact"/>
    <origin xyz="-0.06 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="toe_contact_joint" type="fixed">
    <parent link="foot"/>
    <child link="toe_contact"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
  </joint>
</robot>
