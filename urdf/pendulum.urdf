<?xml version="1.0"?>
<!--
The servo test bench of BAM (Duclusaud, Passault, Padois, Ly, "Extended Friction Models for the
Physics Simulation of Servo Actuators", ICRA 2025, arXiv 2410.08650; bam/testbench.py): one servo
turns an arm about a horizontal axis, with a point-like mass at the arm's end.
Frames: `base_link` with the servo's output axis along x through its origin, z up; metres,
radians. The joint `shaft` at 0: the arm hangs straight down (-z); a positive angle swings it
towards +y (counter-clockwise seen from +x), so gravity pulls it back with -m g L sin(q).
`load` carries the mass: 0.567 kg at 0.105 m below the axis (the figures of BAM's example; the
sim option `load=KG@M` changes both), with the inertia of a 1 cm solid sphere about its centre
(2/5 m r^2 = 2.27e-5 kg m^2, 0.3 % of m L^2); the arm itself is massless, as in BAM's Pendulum
with arm_mass 0. No collision shapes: nothing can touch.
-->
<robot name="pendulum">
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="white"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <!-- the bench: the MX-64's housing on a fixed frame -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <mass value="0.126"/>
      <inertia ixx="6.5e-05" ixy="0" ixz="0" iyy="6.4e-05" iyz="0" izz="4.3e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.04 0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="shaft" type="revolute">
    <parent link="base_link"/>
    <child link="load"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0543" upper="3.0543" effort="6.0" velocity="6.6"/>
  </joint>
  <!-- the arm and its mass -->
  <link name="load">
    <inertial>
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <mass value="0.567"/>
      <inertia ixx="2.268e-05" ixy="0" ixz="0" iyy="2.268e-05" iyz="0" izz="2.268e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 -0.0525" rpy="0 0 0"/>
      <geometry><box size="0.004 0.02 0.105"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 -0.105" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
</robot>
