<?xml version="1.0"?>
<robot name="rn_space_robot">
  <link name="base">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="2500.0"/>
      <inertia ixx="1700.0" ixy="0" ixz="0" iyy="1900.0" iyz="0" izz="2100.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="2.0 2.0 2.0"/></geometry>
      <material name="base_colour"><color rgba="0.80 0.68 0.20 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="2.0 2.0 2.0"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.065" rpy="0 0 0"/>
      <mass value="30.0"/>
      <inertia ixx="0.0671" ixy="0" ixz="0" iyy="0.0671" iyz="0" izz="0.0851"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.065" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.13"/></geometry>
      <material name="link1_colour"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.065" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.13"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.5 0.3 1.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0.0 0.0" rpy="0 0 0"/>
      <mass value="30.0"/>
      <inertia ixx="0.0843" ixy="0" ixz="0" iyy="0.267" iyz="0" izz="0.267"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.12 0.12"/></geometry>
      <material name="link2_colour"><color rgba="0.35 0.45 0.75 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.15 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.12 0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.13" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.0 0.5" rpy="0 0 0"/>
      <mass value="45.0"/>
      <inertia ixx="3.81" ixy="0" ixz="0" iyy="3.81" iyz="0" izz="0.127"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.5" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 1.0"/></geometry>
      <material name="link3_colour"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.5" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 1.0"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.7853981633974483 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.4 0.0 0.0" rpy="0 0 0"/>
      <mass value="40.0"/>
      <inertia ixx="0.113" ixy="0" ixz="0" iyy="2.19" iyz="0" izz="2.19"/>
    </inertial>
    <visual>
      <origin xyz="0.4 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.1 0.1"/></geometry>
      <material name="link4_colour"><color rgba="0.35 0.45 0.75 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.4 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0 0.15 1.0" rpy="0.0 0.7853981633974483 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0 0.175" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.213" ixy="0" ixz="0" iyy="0.213" iyz="0" izz="0.025"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.175" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.35"/></geometry>
      <material name="link5_colour"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.175" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.35"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.8 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.065 0.0 0.0" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0292" iyz="0" izz="0.0292"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.06 0.06"/></geometry>
      <material name="link6_colour"><color rgba="0.35 0.45 0.75 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.065 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.06 0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.35" rpy="0.0 0.0 1.5707963267948966"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0.0 0.0 0.1" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="0.099" ixy="0" ixz="0" iyy="0.099" iyz="0" izz="0.0313"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.2"/></geometry>
      <material name="link7_colour"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.2"/></geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.13 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="3000.0" velocity="1.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
