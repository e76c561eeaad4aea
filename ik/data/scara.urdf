<?xml version="1.0"?>
<!--
  scara: a 4-axis SCARA arm written for nctraj, sized like a 600 mm-reach industrial SCARA:
  j1 at height 0.35 m, links 0.325 m and 0.275 m, quill j3 (prismatic z, 0.2 m stroke down),
  tool roll j4; tool0 points down (rpy pi 0 0 on the flange). Masses: link 1 6 kg, link 2 4 kg,
  quill 1 kg, flange 0.3 kg, rods/cylinders for the inertias. Geometry must agree with scara.toml.
-->
<robot name="scara">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.35"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="50" velocity="5.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.1625 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.0558" iyz="0" izz="0.0558"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.325 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="25" velocity="5.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1375 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.0267" iyz="0" izz="0.0267"/>
    </inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="link2"/>
    <child link="quill"/>
    <origin xyz="0.275 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.0" effort="150" velocity="1.0"/>
  </joint>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.0"/>
      <inertia ixx="0.0034" ixy="0" ixz="0" iyy="0.0034" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <parent link="quill"/>
    <child link="flange"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="5" velocity="10.0"/>
  </joint>
  <link name="flange">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
