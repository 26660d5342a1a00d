<!-- The world around the robot; dollar-brace fields are filled by simulator/compose.py from a
     scene file (the robot model's body and actuators, the furniture and object templates, one grasp constraint per graspable
     body, static extras such as training distractors). Physics: 2 ms steps, implicitfast. No
     shadows and no multisampling: each costs several times the frame rate in software
     rendering, and without multisampling depth is exact. Elliptic friction cones with
     impratio 10 let a pinch hold an object by friction without creeping (docs/executor.md,
     "Holding by friction"); the fingers' stiff position servos (kp 2000) make their force
     limit, which each grasp sets, the squeeze. -->
<mujoco model="artprof_${scene}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <map znear="0.02" zfar="30"/>
  </visual>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.62 0.6 0.56" rgb2="0.52 0.5 0.47"
             width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 4" dir="0.2 0.3 -1" diffuse="0.5 0.5 0.5"
           castshadow="false"/>
    <geom name="floor" type="plane" size="${floor_half_x} ${floor_half_y} 0.1" pos="${floor_pos}"
          material="floor_mat" contype="1" conaffinity="1"/>
    <camera name="overview_cam" pos="${overview_pos}" xyaxes="${overview_xyaxes}" fovy="${overview_fovy}"/>
${robot}
${bodies}
${extra_worldbody}
  </worldbody>
  <equality>
${equalities}
  </equality>
  <actuator>
${robot_actuators}
  </actuator>
</mujoco>
