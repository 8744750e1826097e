<?xml version="1.0"?>
<!-- One series-elastic joint about z: the link swings in a horizontal plane,
     so gravity does not act on it. For the analytic oscillation tests. -->
<robot name="one_joint">
  <link name="base"/>
  <joint name="swing" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="20.0" velocity="10.0"/>
  </joint>
  <!-- 1 kg at 0.2 m: inertia about the axis 0.01 + 1 * 0.2^2 = 0.05 kg m^2. -->
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>
