<!-- A cabinet on the floor (0.40 deep, 0.50 wide, 0.45 high) with one drawer in its top section
     sliding out of its front (-x) face: a tray 10 cm deep, so the robot's camera sees into it
     once pulled out; the drawer front carries a vertical fin handle. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <geom name="${id}_side_left" type="box" size="0.2 0.01 0.225" pos="0 0.24 0.225" rgba="${rgba}" contype="1" conaffinity="3"/>
  <geom name="${id}_side_right" type="box" size="0.2 0.01 0.225" pos="0 -0.24 0.225" rgba="${rgba}" contype="1" conaffinity="3"/>
  <geom name="${id}_back" type="box" size="0.01 0.23 0.225" pos="0.19 0 0.225" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_top" type="box" size="0.2 0.25 0.01" pos="0 0 0.44" rgba="${rgba}" contype="1" conaffinity="3"/>
  <geom name="${id}_shelf" type="box" size="0.19 0.23 0.01" pos="0 0 0.27" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_lower_front" type="box" size="0.01 0.23 0.13" pos="-0.19 0 0.13" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <body name="${drawer_id}" pos="0 0 0.28">
    <joint name="${drawer_id}_slide" type="slide" axis="-1 0 0" range="0 ${drawer_travel}" damping="3" frictionloss="0.3"/>
    <geom name="${drawer_id}_bottom" type="box" size="0.17 0.215 0.006" pos="0 0 0.012" rgba="${rgba_drawer}" mass="0.6" contype="1" conaffinity="3" friction="1.0 0.05 0.01"/>
    <geom name="${drawer_id}_front" type="box" size="0.01 0.228 0.047" pos="-0.18 0 0.053" rgba="${rgba_drawer}" mass="0.3" contype="1" conaffinity="3"/>
    <geom name="${drawer_id}_back" type="box" size="0.006 0.215 0.036" pos="0.164 0 0.054" rgba="${rgba_drawer_dark}" mass="0.1" contype="1" conaffinity="3"/>
    <geom name="${drawer_id}_left" type="box" size="0.17 0.006 0.036" pos="0 0.209 0.054" rgba="${rgba_drawer_dark}" mass="0.1" contype="1" conaffinity="3"/>
    <geom name="${drawer_id}_right" type="box" size="0.17 0.006 0.036" pos="0 -0.209 0.054" rgba="${rgba_drawer_dark}" mass="0.1" contype="1" conaffinity="3"/>
    <geom name="${drawer_id}_handle" type="box" size="0.03 0.007 0.015" pos="-0.22 0 0.055" rgba="0.72 0.72 0.75 1" mass="0.02" contype="1" conaffinity="3" friction="1.5 0.05 0.005"/>
    <site name="${drawer_id}_handle_site" pos="-0.23 0 0.055" size="0.006"/>
  </body>
</body>
