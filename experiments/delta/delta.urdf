<?xml version="1.0"?>
<!-- The Delta of docs/delta.md#geometry as a URDF: actuators on horizontal
     axes through A_i = 0.2 u_i (u_i at 0, 120, 240 deg), upper arms of
     0.35 m, forearms of 0.8 m modelled as one rod each (a universal joint
     at the elbow, two revolute joints with a massless link between; no
     inertia about the rod's own axis, as docs/delta.md#dynamics models the
     parallelogram), and a platform of radius 0.05 m that only translates:
     it moves on three prismatic joints from the base (the task x, y, z,
     massless links between). The tree is cut at the platform joints C_i:
     the robot file closes each loop between the rod's end "end_i" and the
     platform's "c_i" (a ball joint). -->
<robot name="delta">
  <link name="base"/>
  <link name="slide_x"/>
  <link name="slide_y"/>
  <link name="platform">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="px" type="prismatic">
    <parent link="base"/><child link="slide_x"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
  <joint name="py" type="prismatic">
    <parent link="slide_x"/><child link="slide_y"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
  <joint name="pz" type="prismatic">
    <parent link="slide_y"/><child link="platform"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="1" effort="100" velocity="10"/>
  </joint>
  <link name="c1"/>
  <joint name="platform_c1" type="fixed">
    <parent link="platform"/><child link="c1"/><origin xyz="0.05 0.0 0"/>
  </joint>
  <link name="upper_1">
    <inertial>
      <origin xyz="0.12 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
  </link>
  <link name="cross_1"/>
  <link name="forearm_1">
    <inertial>
      <origin xyz="0.4 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.004266666666666667" iyz="0" izz="0.004266666666666667"/>
    </inertial>
  </link>
  <link name="end_1"/>
  <joint name="a1" type="revolute">
    <parent link="base"/><child link="upper_1"/>
    <origin xyz="0.2 0.0 0" rpy="0 0 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="10"/>
  </joint>
  <joint name="u1_1" type="continuous">
    <parent link="upper_1"/><child link="cross_1"/>
    <origin xyz="0.35 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="u1_2" type="continuous">
    <parent link="cross_1"/><child link="forearm_1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="forearm_end_1" type="fixed">
    <parent link="forearm_1"/><child link="end_1"/><origin xyz="0.8 0 0"/>
  </joint>
  <link name="c2"/>
  <joint name="platform_c2" type="fixed">
    <parent link="platform"/><child link="c2"/><origin xyz="-0.02499999999999999 0.04330127018922194 0"/>
  </joint>
  <link name="upper_2">
    <inertial>
      <origin xyz="0.12 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
  </link>
  <link name="cross_2"/>
  <link name="forearm_2">
    <inertial>
      <origin xyz="0.4 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.004266666666666667" iyz="0" izz="0.004266666666666667"/>
    </inertial>
  </link>
  <link name="end_2"/>
  <joint name="a2" type="revolute">
    <parent link="base"/><child link="upper_2"/>
    <origin xyz="-0.09999999999999996 0.17320508075688776 0" rpy="0 0 2.0943951023931953"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="10"/>
  </joint>
  <joint name="u2_1" type="continuous">
    <parent link="upper_2"/><child link="cross_2"/>
    <origin xyz="0.35 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="u2_2" type="continuous">
    <parent link="cross_2"/><child link="forearm_2"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="forearm_end_2" type="fixed">
    <parent link="forearm_2"/><child link="end_2"/><origin xyz="0.8 0 0"/>
  </joint>
  <link name="c3"/>
  <joint name="platform_c3" type="fixed">
    <parent link="platform"/><child link="c3"/><origin xyz="-0.025000000000000022 -0.04330127018922192 0"/>
  </joint>
  <link name="upper_3">
    <inertial>
      <origin xyz="0.12 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
  </link>
  <link name="cross_3"/>
  <link name="forearm_3">
    <inertial>
      <origin xyz="0.4 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.004266666666666667" iyz="0" izz="0.004266666666666667"/>
    </inertial>
  </link>
  <link name="end_3"/>
  <joint name="a3" type="revolute">
    <parent link="base"/><child link="upper_3"/>
    <origin xyz="-0.10000000000000009 -0.17320508075688767 0" rpy="0 0 4.1887902047863905"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="10"/>
  </joint>
  <joint name="u3_1" type="continuous">
    <parent link="upper_3"/><child link="cross_3"/>
    <origin xyz="0.35 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="u3_2" type="continuous">
    <parent link="cross_3"/><child link="forearm_3"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="forearm_end_3" type="fixed">
    <parent link="forearm_3"/><child link="end_3"/><origin xyz="0.8 0 0"/>
  </joint>
</robot>
