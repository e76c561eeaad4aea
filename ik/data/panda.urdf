<?xml version="1.0"?>
<!--
  Franka Emika Panda, 7-DoF, written for nctraj from published parameters.

  Kinematics: Franka's published (Craig, modified) DH parameters,
  T_{i-1,i} = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i):
    i        1      2       3      4        5       6      7      flange
    a_{i-1}  0      0       0      0.0825  -0.0825  0      0.088  0
    d_i      0.333  0       0.316  0        0.384   0      0      0.107
    alpha    0     -pi/2    pi/2   pi/2    -pi/2    pi/2   pi/2   0
  so joint i's <origin> is Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i) (the same joint origins as
  franka_description); panda_link8 is the flange. The hand's TCP (0.1034 m further, turned
  -pi/4 about z) is the machine's [tool] in panda.toml. tests/ik check this file against the
  DH product.

  Dynamics: masses 4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522 kg and
  centres of mass as identified by Gaz et al., "Dynamic identification of the Franka Emika
  Panda robot with retrieval of feasible parameters using penalty-based optimization", RA-L
  2019. The inertia tensors are NOT theirs: diagonal approximations, a solid sphere of radius
  0.06 m about each centre of mass (2/5 m r^2).
  Limits: Franka's published joint position limits, speeds 2.175 / 2.61 rad/s and torques
  87 / 12 N m (acceleration and jerk limits are in panda.toml).
-->
<robot name="panda">
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041 0 0.05" rpy="0 0 0"/>
      <mass value="0.63"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.00715778496" ixy="0" ixz="0" iyy="0.00715778496" iyz="0" izz="0.00715778496"/>
    </inertial>
  </link>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.00093157344" ixy="0" ixz="0" iyy="0.00093157344" iyz="0" izz="0.00093157344"/>
    </inertial>
  </link>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.00464918976" ixy="0" ixz="0" iyy="0.00464918976" iyz="0" izz="0.00464918976"/>
    </inertial>
  </link>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.0051665688" ixy="0" ixz="0" iyy="0.0051665688" iyz="0" izz="0.0051665688"/>
    </inertial>
  </link>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.00176536224" ixy="0" ixz="0" iyy="0.00176536224" iyz="0" izz="0.00176536224"/>
    </inertial>
  </link>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.0023998392" ixy="0" ixz="0" iyy="0.0023998392" iyz="0" izz="0.0023998392"/>
    </inertial>
  </link>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.00105915168" ixy="0" ixz="0" iyy="0.00105915168" iyz="0" izz="0.00105915168"/>
    </inertial>
  </link>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>
</robot>
