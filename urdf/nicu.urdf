<?xml version="1.0"?>
<!--
NICU: a NimbRo-OP-sized (0.95 m) humanoid torso with the 5-DOF arms of Mahboob (2015), ch. 3.
Frames: root link `base_link` at the torso centre, x forward, y left, z up; metres, radians.
Chain per arm: arm yaw (z, motor inside the chest) -> shoulder pitch (y) -> shoulder roll (x, on
the upper arm) -> upper arm 0.1735 -> elbow pitch (y) -> forearm 0.126 -> wrist roll (z, the
forearm axis) -> 1-DOF gripper finger; fixed `r_hand` at the centre of the grip 0.08 past the wrist.
All joint angles are zero with the arms hanging straight down.
Sign conventions (right arm): arm yaw + swings the arm inwards (towards +y) in front of the body;
shoulder pitch - lifts the arm forwards; shoulder roll - abducts it outwards (-y); elbow - flexes
the forearm forwards; gripper + closes the finger. The left arm (`l_`) is the mirror image: the
same joint angle gives the mirrored posture.
Design basis (no NICU dimensions are published): NimbRo-OP shoulder pitch at
(-0.0205, +-0.0745, 0.1075) m from the trunk origin, shoulder roll 0.038 m further out, elbow
0.1735 m below (NimbRo-OP URDF; its 0.027 m forward elbow offset is dropped, the printed arm is
straight); NICO upper arm ~0.173 m, forearm ~0.126 m, wrist-to-palm ~0.07 m. The arm yaw axis is
0.022 m inboard of the shoulder pitch joint, inside the chest (half-width 0.055 m).
Masses: MX-64 0.126 kg, MX-28 0.072 kg plus printed parts; limits: MX-64 6.0 N m, 6.6 rad/s;
MX-28 2.5 N m, 5.8 rad/s. Collision shapes are boxes. URDF limits are the mechanical range; the
ranges used in operation are in firmware_config/robots/nicu.yaml.
-->
<robot name="nicu">
  <material name="grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="white"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <material name="blue"><color rgba="0.2 0.35 0.75 1"/></material>
  <!-- torso (chest), the root: origin at the torso centre -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.02 0 0.03" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="1.3283e-02" ixy="0" ixz="0" iyy="1.3667e-02" iyz="0" izz="4.4167e-03"/>
    </inertial>
    <visual>
      <origin xyz="-0.02 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.12 0.11 0.26"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0.042 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.004 0.09 0.12"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.02 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.12 0.11 0.26"/></geometry>
    </collision>
  </link>
  <!-- neck and head, fixed -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="1.8850e-03" ixy="0" ixz="0" iyy="1.8850e-03" iyz="0" izz="1.2100e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.11 0.11 0.13"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0.055 0 0.105" rpy="0 0 0"/>
      <geometry><box size="0.01 0.08 0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><box size="0.11 0.11 0.13"/></geometry>
    </collision>
  </link>
  <joint name="head_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="head"/>
    <origin xyz="-0.01 0 0.16" rpy="0 0 0"/>
  </joint>
  <!-- head camera (the right eye): an optical frame, x right, y down, z along the line of
       sight (OpenCV's convention), aimed at the middle of the right arm's learning workspace -->
  <link name="head_camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1.0000e-07" ixy="0" ixz="0" iyy="1.0000e-07" iyz="0" izz="1.0000e-07"/>
    </inertial>
  </link>
  <joint name="head_camera_fixed" type="fixed">
    <parent link="head"/>
    <child link="head_camera"/>
    <origin xyz="0.062 -0.03 0.105" rpy="-2.1992 0 -2.6548"/>
  </joint>
  <!-- pelvis, fixed -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="1.0250e-03" ixy="0" ixz="0" iyy="7.8500e-04" iyz="0" izz="1.4500e-03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.11 0.13 0.06"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.11 0.13 0.06"/></geometry>
    </collision>
  </link>
  <joint name="pelvis_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="pelvis"/>
    <origin xyz="-0.02 0 -0.1" rpy="0 0 0"/>
  </joint>
  <!-- leg, fixed (stands the robot 0.95 m tall) -->
  <link name="r_leg">
    <inertial>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="1.9720e-02" ixy="0" ixz="0" iyy="1.9720e-02" iyz="0" izz="7.2000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.44"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.455" rpy="0 0 0"/>
      <geometry><box size="0.16 0.075 0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.44"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.02 0 -0.455" rpy="0 0 0"/>
      <geometry><box size="0.16 0.075 0.03"/></geometry>
    </collision>
  </link>
  <joint name="r_leg_fixed" type="fixed">
    <parent link="pelvis"/>
    <child link="r_leg"/>
    <origin xyz="0 -0.04 -0.06" rpy="0 0 0"/>
  </joint>
  <!-- leg, fixed (stands the robot 0.95 m tall) -->
  <link name="l_leg">
    <inertial>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="1.9720e-02" ixy="0" ixz="0" iyy="1.9720e-02" iyz="0" izz="7.2000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.44"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.455" rpy="0 0 0"/>
      <geometry><box size="0.16 0.075 0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.44"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.02 0 -0.455" rpy="0 0 0"/>
      <geometry><box size="0.16 0.075 0.03"/></geometry>
    </collision>
  </link>
  <joint name="l_leg_fixed" type="fixed">
    <parent link="pelvis"/>
    <child link="l_leg"/>
    <origin xyz="0 0.04 -0.06" rpy="0 0 0"/>
  </joint>
  <!-- arm yaw output: bracket and shoulder pitch MX-64 -->
  <link name="r_arm_yaw_link">
    <inertial>
      <origin xyz="0 -0.0015 -0.01" rpy="0 0 0"/>
      <mass value="0.176"/>
      <inertia ixx="7.9229e-05" ixy="0" ixz="0" iyy="7.8041e-05" iyz="0" izz="4.8121e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0015 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.041 0.061"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0015 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.041 0.061"/></geometry>
    </collision>
  </link>
  <!-- r arm: arm yaw, MX-64 inside the chest -->
  <joint name="r_arm_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="r_arm_yaw_link"/>
    <origin xyz="-0.0205 -0.0525 0.1075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- shoulder bracket and shoulder roll MX-64 -->
  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 -0.032 0" rpy="0 0 0"/>
      <mass value="0.176"/>
      <inertia ixx="7.6267e-05" ixy="0" ixz="0" iyy="7.6267e-05" iyz="0" izz="4.6933e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.032 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.032 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="r_arm_yaw_link"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.022 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.61799" upper="0.785398" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- upper arm shell and elbow MX-64 -->
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <mass value="0.206"/>
      <inertia ixx="5.6049e-04" ixy="0" ixz="0" iyy="5.6049e-04" iyz="0" izz="6.9525e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.12"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.1615" rpy="0 0 0"/>
      <geometry><box size="0.0402 0.041 0.0611"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.1615" rpy="0 0 0"/>
      <geometry><box size="0.0402 0.041 0.0611"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 -0.038 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.74533" upper="0.174533" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- forearm shell and wrist roll MX-28 -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.132"/>
      <inertia ixx="1.8889e-04" ixy="0" ixz="0" iyy="1.8889e-04" iyz="0" izz="2.8512e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.075"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.101" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.075"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.101" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.05"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.1735" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.26893" upper="0" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- palm: gripper MX-28 and the fixed jaw -->
  <link name="r_wrist">
    <inertial>
      <origin xyz="-0.01 0 -0.03" rpy="0 0 0"/>
      <mass value="0.122"/>
      <inertia ixx="9.0483e-05" ixy="0" ixz="0" iyy="8.1333e-05" iyz="0" izz="4.1683e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.005 0 -0.018" rpy="0 0 0"/>
      <geometry><box size="0.036 0.05 0.036"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.022 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.008 0.035 0.075"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.005 0 -0.018" rpy="0 0 0"/>
      <geometry><box size="0.036 0.05 0.036"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.022 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.008 0.035 0.075"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist"/>
    <origin xyz="0 0 -0.126" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.61799" upper="2.61799" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- gripper finger -->
  <link name="r_finger">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="9.6667e-06" ixy="0" ixz="0" iyy="8.2733e-06" iyz="0" izz="1.6067e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.07"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.07"/></geometry>
    </collision>
  </link>
  <joint name="r_gripper" type="revolute">
    <parent link="r_wrist"/>
    <child link="r_finger"/>
    <origin xyz="0.022 0 -0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.785398" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- centre of the grip (the hand position the learner sees) -->
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1.0000e-07" ixy="0" ixz="0" iyy="1.0000e-07" iyz="0" izz="1.0000e-07"/>
    </inertial>
  </link>
  <joint name="r_hand_fixed" type="fixed">
    <parent link="r_wrist"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <!-- arm yaw output: bracket and shoulder pitch MX-64 -->
  <link name="l_arm_yaw_link">
    <inertial>
      <origin xyz="0 0.0015 -0.01" rpy="0 0 0"/>
      <mass value="0.176"/>
      <inertia ixx="7.9229e-05" ixy="0" ixz="0" iyy="7.8041e-05" iyz="0" izz="4.8121e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0015 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.041 0.061"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.0015 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.041 0.061"/></geometry>
    </collision>
  </link>
  <!-- l arm: arm yaw, MX-64 inside the chest -->
  <joint name="l_arm_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="l_arm_yaw_link"/>
    <origin xyz="-0.0205 0.0525 0.1075" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.5708" upper="1.5708" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- shoulder bracket and shoulder roll MX-64 -->
  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0.032 0" rpy="0 0 0"/>
      <mass value="0.176"/>
      <inertia ixx="7.6267e-05" ixy="0" ixz="0" iyy="7.6267e-05" iyz="0" izz="4.6933e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.032 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.032 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="l_arm_yaw_link"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.022 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.61799" upper="0.785398" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- upper arm shell and elbow MX-64 -->
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <mass value="0.206"/>
      <inertia ixx="5.6049e-04" ixy="0" ixz="0" iyy="5.6049e-04" iyz="0" izz="6.9525e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.12"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.1615" rpy="0 0 0"/>
      <geometry><box size="0.0402 0.041 0.0611"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.1615" rpy="0 0 0"/>
      <geometry><box size="0.0402 0.041 0.0611"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0.038 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.74533" upper="0.174533" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- forearm shell and wrist roll MX-28 -->
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.132"/>
      <inertia ixx="1.8889e-04" ixy="0" ixz="0" iyy="1.8889e-04" iyz="0" izz="2.8512e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.075"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.101" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.075"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.101" rpy="0 0 0"/>
      <geometry><box size="0.036 0.036 0.05"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.1735" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.26893" upper="0" effort="6" velocity="6.6"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- palm: gripper MX-28 and the fixed jaw -->
  <link name="l_wrist">
    <inertial>
      <origin xyz="-0.01 0 -0.03" rpy="0 0 0"/>
      <mass value="0.122"/>
      <inertia ixx="9.0483e-05" ixy="0" ixz="0" iyy="8.1333e-05" iyz="0" izz="4.1683e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.005 0 -0.018" rpy="0 0 0"/>
      <geometry><box size="0.036 0.05 0.036"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.022 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.008 0.035 0.075"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="-0.005 0 -0.018" rpy="0 0 0"/>
      <geometry><box size="0.036 0.05 0.036"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.022 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.008 0.035 0.075"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_roll" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist"/>
    <origin xyz="0 0 -0.126" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.61799" upper="2.61799" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- gripper finger -->
  <link name="l_finger">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="9.6667e-06" ixy="0" ixz="0" iyy="8.2733e-06" iyz="0" izz="1.6067e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.07"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.07"/></geometry>
    </collision>
  </link>
  <joint name="l_gripper" type="revolute">
    <parent link="l_wrist"/>
    <child link="l_finger"/>
    <origin xyz="0.022 0 -0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.785398" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <!-- centre of the grip (the hand position the learner sees) -->
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1.0000e-07" ixy="0" ixz="0" iyy="1.0000e-07" iyz="0" izz="1.0000e-07"/>
    </inertial>
  </link>
  <joint name="l_hand_fixed" type="fixed">
    <parent link="l_wrist"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
</robot>
