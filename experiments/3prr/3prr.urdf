<?xml version="1.0"?>
<!-- A planar 3-PRR no hand-written mechanism covers (docs/urdf.md#tutorial-a-3-prr):
     three sliders, the actuated prismatic joints s_i, each on a straight rail
     through A_i = 0.7 (cos beta_i, sin beta_i), beta_i = alpha_i + 30 deg
     (alpha_i = 90, 210, 330 deg); on each slider a passive revolute joint r_i
     carries a link of |A_i - C_i| = 0.536202 m (1.2 kg) to the platform joint
     C_i. The platform is the 3-RRR's (radius 0.2 m, 0.5 kg) on a planar joint
     from the base; each loop closes between the link's end "end_i" and the
     platform's "c_i". At home (the platform at the origin, the sliders at 0)
     each rail makes 135 deg with its link (at 90 deg a slider could not move
     the link: an inverse singularity), and the links' lines are tangent to a
     circle of 0.13 m about the centre (were they to meet in a point, a direct
     singularity). -->
<robot name="3prr">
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
  <link name="slider_1">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.2681011408686828 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_1"/>
  <joint name="s1" type="prismatic">
    <parent link="base"/><child link="slider_1"/>
    <origin xyz="-0.3499999999999998 0.6062177826491071 0" rpy="0 0 3.0673884195179038"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="200" velocity="1"/>
  </joint>
  <joint name="r1" type="continuous">
    <parent link="slider_1"/><child link="link_1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="link_end_1" type="fixed">
    <parent link="link_1"/><child link="end_1"/><origin xyz="0.5362022817373656 0 0"/>
  </joint>
  <link name="c2"/>
  <joint name="platform_c2" type="fixed">
    <parent link="platform"/><child link="c2"/><origin xyz="-0.17320508075688773 -0.10000000000000003 0"/>
  </joint>
  <link name="slider_2">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.2681011408686828 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_2"/>
  <joint name="s2" type="prismatic">
    <parent link="base"/><child link="slider_2"/>
    <origin xyz="-0.3500000000000003 -0.6062177826491069 0" rpy="0 0 -1.1214017852684877"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="200" velocity="1"/>
  </joint>
  <joint name="r2" type="continuous">
    <parent link="slider_2"/><child link="link_2"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="link_end_2" type="fixed">
    <parent link="link_2"/><child link="end_2"/><origin xyz="0.5362022817373656 0 0"/>
  </joint>
  <link name="c3"/>
  <joint name="platform_c3" type="fixed">
    <parent link="platform"/><child link="c3"/><origin xyz="0.17320508075688767 -0.10000000000000009 0"/>
  </joint>
  <link name="slider_3">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.2681011408686828 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0072" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="end_3"/>
  <joint name="s3" type="prismatic">
    <parent link="base"/><child link="slider_3"/>
    <origin xyz="0.7 -1.7145055188062944e-16 0" rpy="0 0 0.9729933171247079"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="200" velocity="1"/>
  </joint>
  <joint name="r3" type="continuous">
    <parent link="slider_3"/><child link="link_3"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="link_end_3" type="fixed">
    <parent link="link_3"/><child link="end_3"/><origin xyz="0.5362022817373656 0 0"/>
  </joint>
</robot>
