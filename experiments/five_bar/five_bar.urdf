<?xml version="1.0"?>
<!-- The five-bar of docs/model.md as a URDF: two RR chains from the base
     joints A_1 = (0.15, 0) and A_2 = (-0.15, 0), links of 0.25 m and 0.35 m,
     meeting at P. The tree is cut at P: the left chain carries the payload
     link "platform" at its end, the right chain ends in the massless link
     "end_2", and the robot file closes the loop between the two. -->
<robot name="five_bar">
  <link name="base"/>

  <link name="proximal_1">
    <inertial>
      <origin xyz="0.125 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.003125" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.003125"/>
    </inertial>
  </link>
  <link name="distal_1">
    <inertial>
      <origin xyz="0.175 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.008166666666666666" ixy="0" ixz="0" iyy="0.008166666666666666" iyz="0" izz="0.008166666666666666"/>
    </inertial>
  </link>
  <link name="platform">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="a1" type="revolute">
    <parent link="base"/><child link="proximal_1"/>
    <origin xyz="0.15 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="10"/>
  </joint>
  <joint name="b1" type="continuous">
    <parent link="proximal_1"/><child link="distal_1"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="p" type="fixed">
    <parent link="distal_1"/><child link="platform"/>
    <origin xyz="0.35 0 0"/>
  </joint>

  <link name="proximal_2">
    <inertial>
      <origin xyz="0.125 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.003125" ixy="0" ixz="0" iyy="0.003125" iyz="0" izz="0.003125"/>
    </inertial>
  </link>
  <link name="distal_2">
    <inertial>
      <origin xyz="0.175 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.008166666666666666" ixy="0" ixz="0" iyy="0.008166666666666666" iyz="0" izz="0.008166666666666666"/>
    </inertial>
  </link>
  <link name="end_2"/>
  <joint name="a2" type="revolute">
    <parent link="base"/><child link="proximal_2"/>
    <origin xyz="-0.15 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="10"/>
  </joint>
  <joint name="b2" type="continuous">
    <parent link="proximal_2"/><child link="distal_2"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="c2" type="fixed">
    <parent link="distal_2"/><child link="end_2"/>
    <origin xyz="0.35 0 0"/>
  </joint>
</robot>
