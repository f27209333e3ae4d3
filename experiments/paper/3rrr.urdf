<?xml version="1.0"?>
<!-- The paper's 3-RRR (docs/model.md#geometry-of-the-3-rrr) as a URDF: base
     joints A_i = 0.8 (cos alpha_i, sin alpha_i) with alpha_i = 90, 210, 330
     deg, links of 0.4 m and 0.6 m, and a platform of radius 0.2 m whose
     centre P is its centre of mass. The tree is cut at the platform joints
     C_i: the platform moves on a planar joint from the base (x, y and its
     angle, the task coordinates), each chain ends in a massless link "end_i",
     and the robot file closes each loop between "end_i" and the platform's
     "c_i". -->
<robot name="3rrr">
  <link name="base"/>
  <link name="platform">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="plane" type="planar">
    <parent link="base"/><child link="platform"/><axis xyz="0 0 1"/>
  </joint>
  <link name="c1"/>
  <joint name="platform_c1" type="fixed">
    <parent link="platform"/><child link="c1"/><origin xyz="1.2246467991473533e-17 0.2 0"/>
  </joint>
  <link name="proximal_1">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <link name="distal_1">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_1"/>
  <joint name="a1" type="continuous">
    <parent link="base"/><child link="proximal_1"/>
    <origin xyz="4.898587196589413e-17 0.8 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="b1" type="continuous">
    <parent link="proximal_1"/><child link="distal_1"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="distal_end_1" type="fixed">
    <parent link="distal_1"/><child link="end_1"/><origin xyz="0.6 0 0"/>
  </joint>
  <link name="c2"/>
  <joint name="platform_c2" type="fixed">
    <parent link="platform"/><child link="c2"/><origin xyz="-0.17320508075688773 -0.10000000000000003 0"/>
  </joint>
  <link name="proximal_2">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <link name="distal_2">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_2"/>
  <joint name="a2" type="continuous">
    <parent link="base"/><child link="proximal_2"/>
    <origin xyz="-0.6928203230275509 -0.40000000000000013 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="b2" type="continuous">
    <parent link="proximal_2"/><child link="distal_2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="distal_end_2" type="fixed">
    <parent link="distal_2"/><child link="end_2"/><origin xyz="0.6 0 0"/>
  </joint>
  <link name="c3"/>
  <joint name="platform_c3" type="fixed">
    <parent link="platform"/><child link="c3"/><origin xyz="0.17320508075688767 -0.10000000000000009 0"/>
  </joint>
  <link name="proximal_3">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <link name="distal_3">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_3"/>
  <joint name="a3" type="continuous">
    <parent link="base"/><child link="proximal_3"/>
    <origin xyz="0.6928203230275507 -0.40000000000000036 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="b3" type="continuous">
    <parent link="proximal_3"/><child link="distal_3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="distal_end_3" type="fixed">
    <parent link="distal_3"/><child link="end_3"/><origin xyz="0.6 0 0"/>
  </joint>
</robot>
