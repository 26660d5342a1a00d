<!-- A plate (22 cm) standing on its parent: a flat disc with a low rim, static. -->
<body name="${id}" pos="${pos}" quat="${quat}">
  <geom name="${id}_disc" type="cylinder" size="0.11 0.005" pos="0 0 0.005" rgba="${rgba}"
        contype="1" conaffinity="3" friction="1.0 0.05 0.01"/>
  <geom name="${id}_rim1" type="box" size="0.006 0.045 0.009" pos="0.105 0 0.009" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim2" type="box" size="0.006 0.045 0.009" pos="-0.105 0 0.009" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim3" type="box" size="0.045 0.006 0.009" pos="0 0.105 0.009" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim4" type="box" size="0.045 0.006 0.009" pos="0 -0.105 0.009" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim5" type="box" size="0.006 0.045 0.009" pos="0.074 0.074 0.009" euler="0 0 -0.785" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim6" type="box" size="0.006 0.045 0.009" pos="-0.074 -0.074 0.009" euler="0 0 -0.785" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim7" type="box" size="0.006 0.045 0.009" pos="0.074 -0.074 0.009" euler="0 0 0.785" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
  <geom name="${id}_rim8" type="box" size="0.006 0.045 0.009" pos="-0.074 0.074 0.009" euler="0 0 0.785" rgba="${rgba_dark}" contype="1" conaffinity="3"/>
</body>
