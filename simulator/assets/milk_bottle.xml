<!-- A free glass milk bottle: a body of white milk, a narrower neck and a coloured cap, 7 cm across
     and 12 cm tall (the knowledge base's MilkBottle). The origin is the body's centre. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <freejoint name="${id}_free"/>
  <geom name="${id}_geom" type="cylinder" size="${radius} ${half_height}" mass="${mass}" rgba="${rgba}"
        condim="4" friction="1.2 0.02 0.002" contype="1" conaffinity="3"/>
  <geom name="${id}_neck" type="cylinder" size="0.021 0.011" pos="0 0 0.054" mass="0.01"
        rgba="${rgba}" condim="4" friction="1.2 0.02 0.002" contype="1" conaffinity="3"/>
  <geom name="${id}_cap" type="cylinder" size="0.023 0.006" pos="0 0 0.071" mass="0.005"
        rgba="0.15 0.35 0.85 1" contype="0" conaffinity="0"/>
</body>
