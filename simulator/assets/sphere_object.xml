<!-- A free spherical object (apple, orange, football, watermelon); rolling friction keeps it from
     rolling away after it is set down. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <freejoint name="${id}_free"/>
  <geom name="${id}_geom" type="sphere" size="${radius}" mass="${mass}" rgba="${rgba}" condim="6"
        friction="1.2 0.02 0.004" contype="1" conaffinity="3"/>
</body>
