<?xml version="1.0"?>
<!-- The slider-crank of Fung & Chen, "Steady-state response of the flexible
     connecting rod of a slider-crank mechanism with time-dependent boundary
     condition", J. Sound Vib. 199 (1997): the seed's numerical example.
     Parameters and their sources: docs/model.md, "Default parameters".
     Standard URDF carries the topology; <flexible>, <drive> and <loop_joint>
     are flexcrank's extensions (README "Model file"). -->
<robot name="fung_chen_1997">
  <link name="world"/>

  <!-- Rigid crank OA, r = 0.0508 m (the xyz of the pin joint below). -->
  <link name="crank"/>
  <joint name="crank_drive" type="continuous">
    <parent link="world"/>
    <child link="crank"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <drive speed="100"/>  <!-- Omega [rad/s], constant -->
  </joint>

  <!-- Flexible connecting rod AB: 2 in x 1/8 in steel strip, bending about
       its weak axis. I = b h^3 / 12 is inferred (docs/model.md). Damping
       "0.002 times the sum of mass and stiffness". -->
  <link name="rod">
    <flexible length="0.254" elements="4"
              youngs_modulus="2.0684e11" poisson_ratio="0.3" shear_coefficient="0.85"
              density="7747.96" area="1.6129e-4" second_moment="1.35492e-10"
              rayleigh_alpha="0.002" rayleigh_beta="0.002"
              geometric_stiffness="false" mass_model="consistent"/>
  </link>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="%n%n%n%n"/>
    <axis xyz="0 0 1"/>
  </joint>

  <!-- Slider on the X axis; the seed gives no slider mass (M4 = 0). -->
  <link name="slider">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="slider_guide" type="prismatic">
    <parent link="world"/>
    <child link="slider"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="0" velocity="0"/>
  </joint>

  <!-- Closure at B: the rod's end stays on the slider axis. -->
  <loop_joint name="slider_end" type="slider_end" boundary="slider" link="rod" slider="slider"/>
</robot>
