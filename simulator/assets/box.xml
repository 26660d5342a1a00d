<!-- A storage box on the floor (0.23 x 0.27 x 0.13 m, shallow enough for the robot camera to see an apple inside) with a lid hinged along its back top edge
     (+x side); its front (-x) carries a vertical fin handle the gripper pinches. The lid opens by
     the arm lifting the handle along its arc; past vertical it rests on its 1.8 rad stop. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <geom name="${id}_bottom" type="box" size="0.115 0.135 0.008" pos="0 0 0.008" rgba="${rgba}" contype="1" conaffinity="3" friction="1.0 0.05 0.01"/>
  <geom name="${id}_wall_front" type="box" size="0.006 0.135 0.06" pos="-0.109 0 0.06" rgba="${rgba}" contype="1" conaffinity="3"/>
  <geom name="${id}_wall_back" type="box" size="0.006 0.135 0.06" pos="0.109 0 0.06" rgba="${rgba}" contype="1" conaffinity="3"/>
  <geom name="${id}_wall_left" type="box" size="0.115 0.006 0.06" pos="0 0.129 0.06" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_wall_right" type="box" size="0.115 0.006 0.06" pos="0 -0.129 0.06" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <body name="${id}_lid" pos="0.115 0 0.126">
    <joint name="${id}_hinge" type="hinge" axis="0 1 0" range="0 1.8" damping="0.3" frictionloss="0.02"/>
    <geom name="${id}_lid_panel" type="box" size="0.118 0.138 0.006" pos="-0.118 0 0" rgba="${rgba_lid}" mass="0.3" contype="1" conaffinity="3"/>
    <geom name="${id}_handle" type="box" size="0.03 0.007 0.015" pos="-0.266 0 0" rgba="0.3 0.22 0.15 1" mass="0.02" contype="1" conaffinity="3" friction="1.5 0.05 0.005"/>
    <site name="${id}_handle_site" pos="-0.276 0 0" size="0.006"/>
  </body>
</body>
