<?xml version="1.0"?>
<!--
  A two-link planar arm for hand-derived dynamics (tests/control/robot_model_test.cc).
  Both joint axes are y, both links point along +z at q = 0; the links are
  near-point masses on the link axis with small inertias:
    l1 = 0.5 m, m1 = 1.5 kg, COM at lc1 = 0.2 m, I1 = Iyy = 2e-3 kg m^2;
    l2 = 0.45 m, m2 = 0.8 kg, COM at lc2 = 0.25 m, I2 = Iyy = 1e-3 kg m^2;
  the tool point sits at the end of link 2.
  Drives (needed by the loader only): two_link.drives.json.
-->
<robot name="two_link">

  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="20.0" velocity="5.0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="10.0" velocity="5.0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.25"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="link2"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>

</robot>
