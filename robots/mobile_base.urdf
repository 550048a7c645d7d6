<?xml version="1.0"?>
<!-- A mobile service robot like the Kuka iDo of the hallway study: a round base (radius
     0.3 m) on two drive wheels (radius 0.1 m, 0.44 m apart) and two casters, a column,
     a head with an RGB-D camera at 1.25 m, a 2-D LiDAR at 0.35 m, a speaker and a tray
     on which picked objects ride. The base frame is on the floor between the wheels. -->
<robot name="mobile_base">
  <material name="white"><color rgba="0.92 0.92 0.95 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.18 1"/></material>
  <material name="teal"><color rgba="0.1 0.65 0.7 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>

  <link name="base">
    <inertial><origin xyz="0 0 0.3"/><mass value="40"/><inertia ixx="2" iyy="2" izz="1.8" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.3" length="0.3"/></geometry><material name="white"/></visual>
    <visual><origin xyz="0 0 0.75"/><geometry><cylinder radius="0.12" length="0.8"/></geometry><material name="teal"/></visual>
    <visual><origin xyz="0.05 0 0.95"/><geometry><box size="0.3 0.4 0.03"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.55"/><geometry><cylinder radius="0.3" length="1.0"/></geometry></collision>
  </link>
  <link name="head">
    <inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.16"/></geometry><material name="white"/></visual>
    <visual><origin xyz="0.13 0 0"/><geometry><box size="0.06 0.2 0.05"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="neck" type="fixed"><parent link="base"/><child link="head"/><origin xyz="0 0 1.25"/></joint>
  <link name="lidar">
    <inertial><mass value="0.3"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.06"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="lidar_mount" type="fixed"><parent link="base"/><child link="lidar"/><origin xyz="0.2 0 0.38"/></joint>
  <link name="wheel_left">
    <inertial><mass value="1"/><inertia ixx="0.003" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.05"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="wheel_left" type="continuous">
    <parent link="base"/><child link="wheel_left"/><origin xyz="0 0.22 0.1"/><axis xyz="0 1 0"/>
  </joint>
  <link name="wheel_right">
    <inertial><mass value="1"/><inertia ixx="0.003" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.05"/></geometry><material name="dark"/></visual>
  </link>
  <joint name="wheel_right" type="continuous">
    <parent link="base"/><child link="wheel_right"/><origin xyz="0 -0.22 0.1"/><axis xyz="0 1 0"/>
  </joint>
</robot>
