<!-- A free upright cylinder (cup, water bottle). -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <freejoint name="${id}_free"/>
  <geom name="${id}_geom" type="cylinder" size="${radius} ${half_height}" mass="${mass}" rgba="${rgba}"
        condim="4" friction="1.2 0.02 0.002" contype="1" conaffinity="3"/>
  <geom name="${id}_cap" type="cylinder" size="${cap_radius} 0.006" pos="0 0 ${cap_z}" mass="0.005"
        rgba="${rgba_dark}" contype="0" conaffinity="0"/>
</body>
