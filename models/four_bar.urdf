<?xml version="1.0"?>
<!-- A Grashof crank-rocker under gravity, for `flexcrank mechanism`: ground
     d = 0.4 m between the pivots O2 (0, 0) and O4 (0.4, 0), crank a = 0.1 m
     at 20 rad/s, coupler b = 0.35 m, rocker c = 0.3 m (s + l = 0.5 <
     p + q = 0.65: the crank turns fully). Drawn at crank angle 0, closed:
     the coupler at 0.94797 rad, the rocker at 1.89594 rad.
     Elements: docs/mechanism_file.md. -->
<robot name="four_bar">
  <link name="ground"/>
  <gravity g="9.81"/>

  <link name="crank">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="4.1666666666666665e-04"/>
    </inertial>
  </link>
  <joint name="crank_drive" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <axis xyz="0 0 1"/>
    <drive speed="20"/>
  </joint>

  <link name="coupler">
    <inertial>
      <origin xyz="0.175 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.01225"/>
    </inertial>
  </link>
  <joint name="crank_coupler" type="continuous">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.9479697413828938"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="rocker">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.0075"/>
    </inertial>
  </link>
  <joint name="rocker_pivot" type="revolute">
    <parent link="ground"/>
    <child link="rocker"/>
    <origin xyz="0.4 0 0" rpy="0 0 1.8959394827657876"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="0"/>
  </joint>

  <loop_joint name="coupler_rocker" type="pin" link1="rocker" point1="0.3 0" link2="coupler" point2="0.35 0"/>
</robot>
