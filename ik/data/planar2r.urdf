<?xml version="1.0"?>
<!--
  planar2r: the two-link arm of the course notes, turning in the horizontal x-y plane, with a
  pen/spindle lift (prismatic z) at the tip. Written for nctraj. Links are uniform rods:
  l1 = 0.3 m, 1.0 kg; l2 = 0.25 m, 0.6 kg (inertia m l^2/12 about the centre, transverse);
  the lift carriage is 0.2 kg. Geometry must agree with planar2r.toml's [geometry].
-->
<robot name="planar2r">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="20" velocity="3.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="10" velocity="3.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.125 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.003125"/>
    </inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="link2"/>
    <child link="pen"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.05" effort="30" velocity="0.1"/>
  </joint>
  <link name="pen">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="pen_tip" type="fixed">
    <parent link="pen"/>
    <child link="tool0"/>
  </joint>
  <link name="tool0"/>
</robot>
