<?xml version="1.0"?>
<!--
ROBOTIS OpenManipulator-X on a table top, built from the published chain (ROBOTIS'
open_manipulator_x description; see docs in the README): joint1 at (0.012, 0, 0) from the base
link, about z; joint2 +(0, 0, 0.0595), about y; joint3 +(0.024, 0, 0.128), about y (an effective
0.130 m link, 10.6 deg off vertical); joint4 +(0.124, 0, 0), about y; the end effector `hand`
+(0.126, 0, 0). Joint limits (rad): joint1 +-pi, joint2 -1.5..1.5, joint3 -1.5..1.4, joint4
-1.7..1.97; effort and velocity are the XM430-W350's stall torque (4.1 N m) and no-load speed
(46 rpm = 4.8 rad/s) at 12 V.
Frames: `base_link` is the URDF root and the robot's base frame: origin on the table top at the
arm's mounting point, x forward, y left, z up; metres, radians. All joints zero: the upper arm
stands (nearly) upright and forearm and hand point straight forward (+x), hand at
(0.286, 0, 0.1875) m. Positive joint2, joint3, joint4 turn the arm, forearm and hand downwards
(towards the table); positive joint1 turns the arm to the left (+y).
Shapes are boxes: the table top (0.4 x 0.4 m, 0.02 m thick, surface at z = 0), one XM430-W350
housing (28.5 x 34 x 46.5 mm, 0.082 kg) per servo and light frames between them. The gripper's
two prismatic fingers (ROBOTIS: from +(0.0817, +-0.021, 0), -0.011..0.020 m, driven by one servo
through a rack) are modelled as one fixed finger and one finger hinged at its base (`gripper`,
revolute about z): the gripper is not learned, only kept at home. URDF limits are the mechanical
range; the ranges used in operation are in firmware_config/robots/omx.yaml.
-->
<robot name="omx">
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="white"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="wood"><color rgba="0.72 0.55 0.38 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="6.6833e-02" ixy="0" ixz="0" iyy="6.6833e-02" iyz="0" izz="1.3333e-01"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 -0.01" rpy="0 0.0000 0"/>
      <geometry><box size="0.4 0.4 0.02"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 -0.01" rpy="0 0.0000 0"/>
      <geometry><box size="0.4 0.4 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.012 0 0.017" rpy="0 0.0000 0"/>
      <geometry><box size="0.034 0.0285 0.034"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.012 0 0.017" rpy="0 0.0000 0"/>
      <geometry><box size="0.034 0.0285 0.034"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.012 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="4.1" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <mass value="0.112"/>
      <inertia ixx="3.0970e-05" ixy="0" ixz="0" iyy="2.7762e-05" iyz="0" izz="1.8370e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0595" rpy="0 0.0000 0"/>
      <geometry><box size="0.0285 0.034 0.0465"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0595" rpy="0 0.0000 0"/>
      <geometry><box size="0.0285 0.034 0.0465"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.0595" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="4.1" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.019 0 0.103" rpy="0 0 0"/>
      <mass value="0.122"/>
      <inertia ixx="9.4103e-05" ixy="0" ixz="0" iyy="9.1500e-05" iyz="0" izz="2.0903e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.012 0 0.064" rpy="0 0.1853 0"/>
      <geometry><box size="0.02 0.03 0.07"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.012 0 0.064" rpy="0 0.1853 0"/>
      <geometry><box size="0.02 0.03 0.07"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.024 0 0.128" rpy="0 0.0000 0"/>
      <geometry><box size="0.0465 0.034 0.0285"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.024 0 0.128" rpy="0 0.0000 0"/>
      <geometry><box size="0.0465 0.034 0.0285"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.024 0 0.128" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.4" effort="4.1" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.122"/>
      <inertia ixx="2.0903e-05" ixy="0" ixz="0" iyy="9.1500e-05" iyz="0" izz="9.4103e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.062 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.06 0.03 0.02"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.062 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.06 0.03 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.124 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.0465 0.034 0.0285"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.124 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.0465 0.034 0.0285"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.124 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.97" effort="4.1" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="3.6833e-05" ixy="0" ixz="0" iyy="7.9083e-05" iyz="0" izz="9.6417e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.045 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.04 0.034 0.028"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.045 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.04 0.034 0.028"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.072 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.01 0.066 0.02"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.072 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.01 0.066 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0967 -0.021 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.03 0.006 0.016"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0967 -0.021 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.03 0.006 0.016"/></geometry>
    </collision>
  </link>
  <joint name="gripper" type="revolute">
    <parent link="link4"/>
    <child link="finger"/>
    <origin xyz="0.0817 0.021 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="4.1" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="finger">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="2.4333e-07" ixy="0" ixz="0" iyy="9.6333e-07" iyz="0" izz="7.8000e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.03 0.006 0.016"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0.0000 0"/>
      <geometry><box size="0.03 0.006 0.016"/></geometry>
    </collision>
  </link>
  <!-- the hand position the learner sees: the end effector between the fingers -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1.0000e-07" ixy="0" ixz="0" iyy="1.0000e-07" iyz="0" izz="1.0000e-07"/>
    </inertial>
  </link>
  <joint name="hand_fixed" type="fixed">
    <parent link="link4"/>
    <child link="hand"/>
    <origin xyz="0.126 0 0" rpy="0 0 0"/>
  </joint>
</robot>
