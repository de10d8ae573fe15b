<?xml version="1.0"?>
<!-- The bundled crank-rocker (four_bar.urdf) with a flexible coupler, for
     `flexcrank mechanism`: ground 0.4 m, crank 0.1 m at 20 rad/s, rocker
     0.3 m, under gravity; the coupler a 0.35 m aluminium-like strip
     (E 7e9 Pa, 2700 kg/m^3, 1.25e-3 m^2, I 1.7e-9 m^4: 1.18 kg, first
     pinned-pinned bending mode near 150 rad/s, between the crank's 7th and
     8th harmonics), a corotational beam of 4 elements with light damping.
     The loop closes at the beam's tip. Elements: docs/mechanism_file.md. -->
<robot name="four_bar_flexible">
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
    <flexible length="0.35" elements="4" youngs_modulus="7e9" density="2700" area="1.25e-3"
              second_moment="1.7e-9" rayleigh_beta="1e-4"/>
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
