<?xml version="1.0"?>
<!--
  mill3: a 3-axis moving-gantry mill written for nctraj, so that axis forces can be checked.
  Three prismatic joints along the machine X, Y, Z axes (identity kinematics); the tool tip
  (tool0) is the spindle nose at the origin of the Z carriage. Moving masses are plausible
  values for a small steel gantry mill: X gantry 45 kg (it carries Y and Z as well), Y carriage
  14 kg, Z carriage with spindle 9 kg; inertias are those of solid boxes of the stated sizes
  about their centres, m (b^2 + c^2)/12 and so on. Axis forces ("effort", N) are what
  ball-screw drives of about 1.5 kW give; speeds in m/s.
-->
<robot name="mill3">
  <link name="base"/>
  <joint name="x" type="prismatic">
    <parent link="base"/>
    <child link="gantry"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.6" effort="2000" velocity="0.25"/>
  </joint>
  <link name="gantry">
    <!-- box 0.2 x 0.7 x 0.3 m -->
    <inertial>
      <origin xyz="0 0.3 0.15" rpy="0 0 0"/>
      <mass value="45"/>
      <inertia ixx="2.175" ixy="0" ixz="0" iyy="0.4875" iyz="0" izz="1.9875"/>
    </inertial>
  </link>
  <joint name="y" type="prismatic">
    <parent link="gantry"/>
    <child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.4" effort="1500" velocity="0.25"/>
  </joint>
  <link name="carriage">
    <!-- box 0.2 x 0.15 x 0.25 m -->
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="14"/>
      <inertia ixx="0.0991667" ixy="0" ixz="0" iyy="0.1195833" iyz="0" izz="0.0729167"/>
    </inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="carriage"/>
    <child link="spindle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.15" upper="0" effort="1500" velocity="0.15"/>
  </joint>
  <link name="spindle">
    <!-- box 0.12 x 0.12 x 0.35 m -->
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="9"/>
      <inertia ixx="0.102675" ixy="0" ixz="0" iyy="0.102675" iyz="0" izz="0.0216"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="spindle"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
