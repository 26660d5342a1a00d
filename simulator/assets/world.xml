<!-- The world around the robot; dollar-brace fields are filled by simulator/compose.py from a
     scene file (robot.xml, the furniture and object templates, one grasp constraint per graspable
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
    <position name="base_x" joint="base_x" kp="6000" ctrlrange="-50 50"/>
    <position name="base_y" joint="base_y" kp="6000" ctrlrange="-50 50"/>
    <position name="base_yaw" joint="base_yaw" kp="1500" ctrlrange="-1000 1000"/>
    <position name="arm_1" joint="arm_1" kp="400" ctrlrange="-2.9 2.9"/>
    <position name="arm_2" joint="arm_2" kp="600" ctrlrange="-1.7 1.7"/>
    <position name="arm_3" joint="arm_3" kp="400" ctrlrange="-2.6 2.6"/>
    <position name="arm_4" joint="arm_4" kp="200" ctrlrange="-2.7 2.7"/>
    <position name="arm_5" joint="arm_5" kp="60" ctrlrange="-2.9 2.9"/>
    <position name="finger_left" joint="finger_left" kp="2000" ctrlrange="0 0.07" forcerange="-25 25"/>
    <position name="finger_right" joint="finger_right" kp="2000" ctrlrange="0 0.07" forcerange="-25 25"/>
  </actuator>
</mujoco>
