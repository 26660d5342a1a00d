<!-- A free banana: two capsules at an angle, lying on its side. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <freejoint name="${id}_free"/>
  <geom name="${id}_geom" type="capsule" fromto="-0.08 0 0 0 0.02 0" size="0.018" mass="0.06"
        rgba="${rgba}" condim="4" friction="1.2 0.02 0.002" contype="1" conaffinity="3"/>
  <geom name="${id}_tip" type="capsule" fromto="0 0.02 0 0.08 0 0" size="0.018" mass="0.06"
        rgba="${rgba_dark}" condim="4" friction="1.2 0.02 0.002" contype="1" conaffinity="3"/>
</body>
