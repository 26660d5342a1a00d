<!-- RedBot-like dual-arm mobile manipulator (paper 6.1): the youBot-like holonomic base (same
     chassis, so the same navigation footprint), a torso with two 6-joint arms (shoulder yaw,
     shoulder pitch, elbow pitch and a spherical wrist: pitch, deviation, roll), each with a
     parallel gripper opening 14 cm, and an RGB-D camera on a head mast. The right arm is the
     primary one and keeps the youBot's names (arm_1.., gripper, finger_left.., grasp_site); the
     left arm's names carry the prefix `left_` (simulator/kinematics.py). Inserted into world.xml's
     worldbody. Collision bits as robot.xml: base contype 2, arms and grippers contype 4 /
     conaffinity 1 (they hit floor, furniture and objects, not each other). -->
<body name="base" pos="0 0 0">
  <joint name="base_x" type="slide" axis="1 0 0" damping="600" armature="1"/>
  <joint name="base_y" type="slide" axis="0 1 0" damping="600" armature="1"/>
  <joint name="base_yaw" type="hinge" axis="0 0 1" damping="150" armature="0.5"/>
  <geom name="base_chassis" type="box" size="0.29 0.19 0.05" pos="0 0 0.08" mass="30"
        rgba="0.2 0.2 0.22 1" contype="2" conaffinity="0"/>
  <geom name="base_plate" type="box" size="0.27 0.17 0.004" pos="0 0 0.134" mass="0.1"
        rgba="0.55 0.08 0.08 1" contype="0" conaffinity="0"/>
  <geom name="wheel_fl" type="cylinder" size="0.05 0.03" pos="0.2 0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_fr" type="cylinder" size="0.05 0.03" pos="0.2 -0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_bl" type="cylinder" size="0.05 0.03" pos="-0.2 0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="wheel_br" type="cylinder" size="0.05 0.03" pos="-0.2 -0.2 0.05" zaxis="0 1 0"
        rgba="0.05 0.05 0.05 1" contype="0" conaffinity="0" mass="0.5"/>
  <geom name="torso" type="box" size="0.07 0.13 0.17" pos="0.0 0 0.31" mass="5"
        rgba="0.78 0.78 0.8 1" contype="0" conaffinity="0"/>
  <geom name="shoulders" type="box" size="0.05 0.22 0.03" pos="0.07 0 0.43" mass="1"
        rgba="0.3 0.3 0.33 1" contype="0" conaffinity="0"/>
  <geom name="mast" type="box" size="0.02 0.02 0.28" pos="-0.04 0 0.76" mass="0.5"
        rgba="0.5 0.5 0.52 1" contype="0" conaffinity="0"/>
  <geom name="mast_head" type="box" size="0.04 0.07 0.03" pos="-0.02 0 1.07" mass="0.2"
        rgba="0.1 0.1 0.12 1" contype="0" conaffinity="0"/>
  <!-- on the centre line, 1.10 m up, looking forward and 55 degrees down over the arms -->
  <camera name="robot_cam" pos="0.0 0 1.10" xyaxes="0 -1 0 0.819 0 0.574" fovy="70"/>
  <site name="base_site" pos="0 0 0" size="0.01"/>
  <body name="arm_link1" pos="0.12 -0.17 0.45" gravcomp="1">
    <joint name="arm_1" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="12" armature="0.05"/>
    <geom name="arm_link1_geom" type="cylinder" size="0.05 0.04" pos="0 0 0.04" mass="1.5"
          rgba="0.72 0.1 0.1 1" contype="4" conaffinity="1"/>
    <body name="arm_link2" pos="0 0 0.08" gravcomp="1">
      <joint name="arm_2" type="hinge" axis="0 1 0" range="-2.2 2.2" damping="12" armature="0.05"/>
      <geom name="arm_link2_geom" type="capsule" fromto="0 0 0 0 0 0.36" size="0.035" mass="1.4"
            rgba="0.8 0.12 0.12 1" contype="4" conaffinity="1"/>
      <body name="arm_link3" pos="0 0 0.36" gravcomp="1">
        <joint name="arm_3" type="hinge" axis="0 1 0" range="-3.0 3.0" damping="8" armature="0.04"/>
        <geom name="arm_link3_geom" type="capsule" fromto="0 0 0 0 0 0.34" size="0.03" mass="1.0"
              rgba="0.85 0.85 0.87 1" contype="4" conaffinity="1"/>
        <body name="arm_link4" pos="0 0 0.34" gravcomp="1">
          <joint name="arm_4" type="hinge" axis="0 1 0" range="-2.7 2.7" damping="5" armature="0.03"/>
          <geom name="arm_link4_geom" type="cylinder" size="0.032 0.03" zaxis="0 1 0" mass="0.3"
                rgba="0.25 0.25 0.28 1" contype="4" conaffinity="1"/>
          <body name="arm_link5" pos="0 0 0" gravcomp="1">
            <joint name="arm_5" type="hinge" axis="1 0 0" range="-1.8 1.8" damping="4" armature="0.03"/>
            <geom name="arm_link5_geom" type="cylinder" size="0.03 0.028" zaxis="1 0 0" mass="0.2"
                  rgba="0.3 0.3 0.33 1" contype="0" conaffinity="0"/>
            <body name="gripper" pos="0 0 0" gravcomp="1">
              <joint name="arm_6" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="2" armature="0.02"/>
              <geom name="gripper_palm" type="box" size="0.025 0.075 0.03" pos="0 0 0.06" mass="0.3"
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
  <body name="left_arm_link1" pos="0.12 0.17 0.45" gravcomp="1">
    <joint name="left_arm_1" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="12" armature="0.05"/>
    <geom name="left_arm_link1_geom" type="cylinder" size="0.05 0.04" pos="0 0 0.04" mass="1.5"
          rgba="0.72 0.1 0.1 1" contype="4" conaffinity="1"/>
    <body name="left_arm_link2" pos="0 0 0.08" gravcomp="1">
      <joint name="left_arm_2" type="hinge" axis="0 1 0" range="-2.2 2.2" damping="12" armature="0.05"/>
      <geom name="left_arm_link2_geom" type="capsule" fromto="0 0 0 0 0 0.36" size="0.035" mass="1.4"
            rgba="0.8 0.12 0.12 1" contype="4" conaffinity="1"/>
      <body name="left_arm_link3" pos="0 0 0.36" gravcomp="1">
        <joint name="left_arm_3" type="hinge" axis="0 1 0" range="-3.0 3.0" damping="8" armature="0.04"/>
        <geom name="left_arm_link3_geom" type="capsule" fromto="0 0 0 0 0 0.34" size="0.03" mass="1.0"
              rgba="0.85 0.85 0.87 1" contype="4" conaffinity="1"/>
        <body name="left_arm_link4" pos="0 0 0.34" gravcomp="1">
          <joint name="left_arm_4" type="hinge" axis="0 1 0" range="-2.7 2.7" damping="5" armature="0.03"/>
          <geom name="left_arm_link4_geom" type="cylinder" size="0.032 0.03" zaxis="0 1 0" mass="0.3"
                rgba="0.25 0.25 0.28 1" contype="4" conaffinity="1"/>
          <body name="left_arm_link5" pos="0 0 0" gravcomp="1">
            <joint name="left_arm_5" type="hinge" axis="1 0 0" range="-1.8 1.8" damping="4" armature="0.03"/>
            <geom name="left_arm_link5_geom" type="cylinder" size="0.03 0.028" zaxis="1 0 0" mass="0.2"
                  rgba="0.3 0.3 0.33 1" contype="0" conaffinity="0"/>
            <body name="left_gripper" pos="0 0 0" gravcomp="1">
              <joint name="left_arm_6" type="hinge" axis="0 0 1" range="-2.9 2.9" damping="2" armature="0.02"/>
              <geom name="left_gripper_palm" type="box" size="0.025 0.075 0.03" pos="0 0 0.06" mass="0.3"
                    rgba="0.12 0.12 0.14 1" contype="4" conaffinity="1"/>
              <site name="left_grasp_site" pos="0 0 0.16" size="0.008" rgba="0 1 0 0.3"/>
              <body name="left_finger_left" pos="0 0 0" gravcomp="1">
                <joint name="left_finger_left" type="slide" axis="0 1 0" range="0 0.07" damping="4" armature="0.01"/>
                <geom name="left_finger_left_geom" type="box" size="0.02 0.006 0.05" pos="0 0.006 0.14"
                      mass="0.05" rgba="0.6 0.62 0.65 1" contype="4" conaffinity="1" friction="1.5 0.05 0.005" priority="1" solref="0.004 1"/>
              </body>
              <body name="left_finger_right" pos="0 0 0" gravcomp="1">
                <joint name="left_finger_right" type="slide" axis="0 -1 0" range="0 0.07" damping="4" armature="0.01"/>
                <geom name="left_finger_right_geom" type="box" size="0.02 0.006 0.05" pos="0 -0.006 0.14"
                      mass="0.05" rgba="0.55 0.57 0.6 1" contype="4" conaffinity="1" friction="1.5 0.05 0.005" priority="1" solref="0.004 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</body>
