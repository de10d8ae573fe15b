<?xml version="1.0"?>
<!-- The seed's slider-crank (fung_chen_1997.urdf) with a rigid connecting
     rod, for `flexcrank mechanism`: crank r = 0.0508 m at 100 rad/s, rod
     L = 0.254 m of the seed's steel strip (m = rho A L, izz = m L^2 / 12),
     no slider mass (the seed's M4 = 0), so the rod's end B is held on the
     X axis by a slider loop instead of a slider body.
     Elements: docs/mechanism_file.md. -->
<robot name="rigid_slider_crank">
  <link name="world"/>

  <link name="crank"/>  <!-- massless: its speed is prescribed -->
  <joint name="crank_drive" type="continuous">
    <parent link="world"/>
    <child link="crank"/>
    <axis xyz="0 0 1"/>
    <drive speed="100"/>
  </joint>

  <link name="rod">
    <inertial>
      <origin xyz="0.127 0 0"/>
      <mass value="0.31741579097359995"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.0017065330975377312" iyz="0" izz="0.0017065330975377312"/>
    </inertial>
  </link>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="0.0508 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <!-- B, the rod's end, stays on the X axis of the world. -->
  <loop_joint name="slider_end" type="slider" link1="world" point1="0 0" axis="1 0" link2="rod" point2="0.254 0"/>
</robot>
