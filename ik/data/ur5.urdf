<?xml version="1.0"?>
<!--
  UR5, written for nctraj from Universal Robots' published parameters.

  Kinematics: the standard Denavit-Hartenberg chain T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
    i   d_i (m)    a_i (m)    alpha_i
    1   0.089159   0          pi/2
    2   0         -0.425      0
    3   0         -0.39225    0
    4   0.10915    0          pi/2
    5   0.09465    0         -pi/2
    6   0.0823     0          0
  Every joint turns about its frame's z axis. The child link of joint i has the frame
  DH_{i-1} Rz(q_i), so joint i+1's <origin> is the constant part Tz(d_i) Tx(a_i) Rx(alpha_i),
  and tool0 (the flange) is DH frame 6. Pinocchio's forward kinematics of this file therefore
  equals the DH product exactly (tests/ik check it). Unlike ur_description there is no Rz(pi)
  between base_link and the DH base: base_link is the DH base frame.

  Dynamics: masses 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg; centres of mass as published
  in DH frame i, c_1 (0, -0.02561, 0.00193), c_2 (0.2125, 0, 0.11336), c_3 (0.15, 0, 0.0265),
  c_4 (0, -0.0018, 0.01634), c_5 (0, 0.0018, 0.01634), c_6 (0, 0, -0.001159) m, written in
  the child link frame as Tz(d_i) Tx(a_i) Rx(alpha_i) c_i (the inertial rpy is alpha_i so the
  inertia tensor is given in DH-frame-i axes). Inertias are solid-cylinder approximations about
  the centre of mass (as ur_description does), axis m r^2/2, transverse m (3 r^2 + l^2)/12:
    link 1: r 0.06, l 0.15 along z_1;    link 2: r 0.06, l 0.425 along x_2;
    link 3: r 0.06, l 0.39225 along x_3; links 4, 5: r 0.045, l 0.12 along z_i;
    link 6: r 0.0375, l 0.0345 along z_6.
  Limits: torque 150, 150, 150, 28, 28, 28 N m and speed pi rad/s (UR5 data sheet);
  positions +-2 pi, the elbow +-pi (it would hit the upper arm beyond).
-->
<robot name="ur5">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333" ixy="0" ixz="0" iyy="0.00443333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159265"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.063549" rpy="1.570796326794897 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159265"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.133885835416667" iyz="0" izz="0.133885835416667"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.14159265"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.031216803515625" iyz="0" izz="0.031216803515625"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159265"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="1.570796326794897 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159265"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="-1.570796326794897 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159265"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="8.4695925e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
