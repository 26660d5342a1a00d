<!-- A table: top and four legs; size from the scene (size_m = [x, y, height]). -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <geom name="${id}_top" type="box" size="${hx} ${hy} 0.015" pos="0 0 ${top_z}" rgba="${rgba}"
        contype="1" conaffinity="3" friction="0.9 0.02 0.002"/>
  <geom name="${id}_leg1" type="box" size="0.025 0.025 ${leg_hz}" pos="${leg_x} ${leg_y} ${leg_hz}" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_leg2" type="box" size="0.025 0.025 ${leg_hz}" pos="-${leg_x} ${leg_y} ${leg_hz}" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_leg3" type="box" size="0.025 0.025 ${leg_hz}" pos="${leg_x} -${leg_y} ${leg_hz}" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_leg4" type="box" size="0.025 0.025 ${leg_hz}" pos="-${leg_x} -${leg_y} ${leg_hz}" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
</body>
