<!-- youBot-like mobile manipulator: holonomic base (slide x, slide y, hinge yaw), a 5-joint arm
     (yaw, three pitches, roll) and a two-finger parallel gripper, plus a mast camera.
     Inserted into world.xml's worldbody. Frames: base x forward, z up; arm joints at zero point
     straight up. Collision bits: base contype 2 (hits furniture and objects, not the floor or the
     arm), arm and gripper contype 4 / conaffinity 1 (hit floor, furniture, objects; not each other). -->
<body name="base" pos="0 0 0">
  <joint name="base_x" type="slide" axis="1 0 0" damping="600" armature="1"/>
  <joint name="base_y" type="slide" axis="0 1 0" damping="600" armature="1"/>
  <joint name="base_yaw" type="hinge" axis="0 0 1" damping="150" armature="0.5"/>
  <geom name="base_chassis" type="box" size="0.29 0.19 0.05" pos="0 0 0.08" mass="20"
        rgba="0.18 0.18 0.2 1" contype="2" conaffinity="0"/>
  <geom name="base_plate" type="box" size="0.27 0.17 0.004" pos="0 0 0.134" mass="0.1"
        rgba="0.3 0.3 0.33 1" contype="0" conaffinity="0"/>
  <geom name="wheel_fl" type="cylinder" size="0.05 0.03" pos="0.2 0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_fr" type="cylinder" size="0.05 0.03" pos="0.2 -0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_bl" type="cylinder" size="0.05 0.03" pos="-0.2 0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_br" type="cylinder" size="0.05 0.03" pos="-0.2 -0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="mast" type="box" size="0.02 0.02 0.44" pos="-0.24 -0.1 0.57" mass="0.5"
        rgba="0.5 0.5 0.52 1" contype="0" conaffinity="0"/>
  <geom name="mast_head" type="box" size="0.03 0.05 0.025" pos="-0.23 -0.1 1.02" mass="0.1"
        rgba="0.1 0.1 0.12 1" contype="0" conaffinity="0"/>
  <!-- right of the centre line, looks forward and 58 degrees down: sees the table top, into an opened box on the floor and
       into a pulled-out drawer in front of the robot -->
  <camera name="robot_cam" pos="-0.2 -0.1 1.02" xyaxes="0 -1 0 0.848 0 0.530" fovy="70"/>
  <site name="base_site" pos="0 0 0" size="0.01"/>
  <body name="arm_link1" pos="0.17 0 0.138" gravcomp="1">
    <joint name="arm_1" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="8" armature="0.05"/>
    <geom name="arm_link1_geom" type="cylinder" size="0.055 0.05" pos="0 0 0.05" mass="1.5"
          rgba="0.95 0.55 0.1 1" contype="4" conaffinity="1"/>
    <body name="arm_link2" pos="0 0 0.112" gravcomp="1">
      <joint name="arm_2" type="hinge" axis="0 1 0" range="-1.7 1.7" damping="8" armature="0.05"/>
      <geom name="arm_link2_geom" type="capsule" fromto="0 0 0 0 0 0.38" size="0.035" mass="1.2"
            rgba="1.0 0.6 0.15 1" contype="4" conaffinity="1"/>
      <body name="arm_link3" pos="0 0 0.38" gravcomp="1">
        <joint name="arm_3" type="hinge" axis="0 1 0" range="-2.6 2.6" damping="6" armature="0.04"/>
        <geom name="arm_link3_geom" type="capsule" fromto="0 0 0 0 0 0.38" size="0.03" mass="0.9"
              rgba="0.9 0.5 0.08 1" contype="4" conaffinity="1"/>
        <body name="arm_link4" pos="0 0 0.38" gravcomp="1">
          <joint name="arm_4" type="hinge" axis="0 1 0" range="-2.7 2.7" damping="4" armature="0.03"/>
          <geom name="arm_link4_geom" type="cylinder" size="0.03 0.03" zaxis="0 1 0" mass="0.3"
                rgba="0.25 0.25 0.28 1" contype="4" conaffinity="1"/>
          <body name="gripper" pos="0 0 0" gravcomp="1">
            <joint name="arm_5" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="2" armature="0.02"/>
            <geom name="gripper_palm" type="box" size="0.025 0.065 0.03" pos="0 0 0.06" mass="0.3"
                  rgba="0.12 0.12 0.14 1" contype="4" conaffinity="1"/>
            <site name="grasp_site" pos="0 0 0.16" size="0.008" rgba="0 1 0 0.3"/>
            <body name="finger_left" pos="0 0 0" gravcomp="1">
              <joint name="finger_left" type="slide" axis="0 1 0" range="0 0.07" damping="4" armature="0.01"/>
              <geom name="finger_left_geom" type="box" size="0.02 0.006 0.05" pos="0 0.006 0.14"
                    mass="0.05" rgba="0.6 0.62 0.65 1" contype="4" conaffinity="1" friction="1.5 0.05 0.005" priority="1" solref="0.004 1"/>
            </body>
            <body name="finger_right" pos="0 0 0" gravcomp="1">
              <joint name="finger_right" type="slide" axis="0 -1 0" range="0 0.07" damping="4" armature="0.01"/>
              <geom name="finger_right_geom" type="box" size="0.02 0.006 0.05" pos="0 -0.006 0.14"
                    mass="0.05" rgba="0.55 0.57 0.6 1" contype="4" conaffinity="1" friction="1.5 0.05 0.005" priority="1" solref="0.004 1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</body>
