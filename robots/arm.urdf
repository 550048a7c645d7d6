<?xml version="1.0"?>
<!-- The Reacher study's arm (van Sinttruije 2023, Method/Setup): shoulder and
     elbow with two effective degrees of freedom each (axial rotation ignored),
     two segments and a hand sphere that touches the targets. The base frame is
     the shoulder; the pedestal puts it 1 m above the floor. Lengths in m:
     0.32 + 0.32 reach 0.64 m, just beyond the targets' 0.62 m (15.59 study
     units of 0.04 m). Joints are torque controlled by the twin's motor drivers. -->
<robot name="reaching_arm">
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="white"><color rgba="0.95 0.95 0.95 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <material name="blue"><color rgba="0.1 0.3 0.95 1"/></material>
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>

  <link name="base">
    <inertial><origin xyz="0 0 -0.5"/><mass value="5"/><inertia ixx="0.42" iyy="0.42" izz="0.006" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.5"/><geometry><cylinder radius="0.05" length="1.0"/></geometry><material name="grey"/></visual>
    <visual><geometry><sphere radius="0.045"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 -0.5"/><geometry><cylinder radius="0.05" length="1.0"/></geometry></collision>
  </link>

  <joint name="shoulder_1" type="revolute">
    <parent link="base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="2.6" effort="12" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="shoulder">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>

  <joint name="shoulder_2" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="12" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="upper_arm">
    <inertial><origin xyz="0 0 0.16"/><mass value="0.5"/><inertia ixx="0.00434479" iyy="0.00434479" izz="0.00015625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.025" length="0.32"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.025" length="0.32"/></geometry></collision>
  </link>

  <joint name="elbow_1" type="revolute">
    <parent link="upper_arm"/>
    <child link="elbow"/>
    <origin xyz="0 0 0.32" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="2.6" effort="12" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="elbow">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.035"/></geometry><material name="white"/></visual>
  </link>

  <joint name="elbow_2" type="revolute">
    <parent link="elbow"/>
    <child link="forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="12" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="forearm">
    <inertial><origin xyz="0 0 0.16"/><mass value="0.4"/><inertia ixx="0.00347583" iyy="0.00347583" izz="0.000125" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.025" length="0.32"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.025" length="0.32"/></geometry></collision>
  </link>
  <joint name="wrist" type="fixed">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0 0 0.32"/>
  </joint>
  <link name="hand">
    <inertial><mass value="0.1"/><inertia ixx="6.4e-05" iyy="6.4e-05" izz="6.4e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.04"/></geometry><material name="blue"/></visual>
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
</robot>
