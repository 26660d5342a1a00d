<!-- The RedBot-like robot's actuators (inserted into world.xml's <actuator> section): base
     position servos, both arms' joint servos (stiffer than the youBot's: each arm lifts 2 kg),
     and finger servos whose force limit each grasp sets (services/executor/robot.py). -->
    <position name="base_x" joint="base_x" kp="8000" ctrlrange="-50 50"/>
    <position name="base_y" joint="base_y" kp="8000" ctrlrange="-50 50"/>
    <position name="base_yaw" joint="base_yaw" kp="2000" ctrlrange="-1000 1000"/>
    <position name="arm_1" joint="arm_1" kp="900" ctrlrange="-2.9 2.9"/>
    <position name="arm_2" joint="arm_2" kp="1500" ctrlrange="-2.2 2.2"/>
    <position name="arm_3" joint="arm_3" kp="900" ctrlrange="-3.0 3.0"/>
    <position name="arm_4" joint="arm_4" kp="400" ctrlrange="-2.7 2.7"/>
    <position name="arm_5" joint="arm_5" kp="250" ctrlrange="-1.8 1.8"/>
    <position name="arm_6" joint="arm_6" kp="80" ctrlrange="-2.9 2.9"/>
    <position name="finger_left" joint="finger_left" kp="2000" ctrlrange="0 0.07" forcerange="-40 40"/>
    <position name="finger_right" joint="finger_right" kp="2000" ctrlrange="0 0.07" forcerange="-40 40"/>
    <position name="left_arm_1" joint="left_arm_1" kp="900" ctrlrange="-2.9 2.9"/>
    <position name="left_arm_2" joint="left_arm_2" kp="1500" ctrlrange="-2.2 2.2"/>
    <position name="left_arm_3" joint="left_arm_3" kp="900" ctrlrange="-3.0 3.0"/>
    <position name="left_arm_4" joint="left_arm_4" kp="400" ctrlrange="-2.7 2.7"/>
    <position name="left_arm_5" joint="left_arm_5" kp="250" ctrlrange="-1.8 1.8"/>
    <position name="left_arm_6" joint="left_arm_6" kp="80" ctrlrange="-2.9 2.9"/>
    <position name="left_finger_left" joint="left_finger_left" kp="2000" ctrlrange="0 0.07" forcerange="-40 40"/>
    <position name="left_finger_right" joint="left_finger_right" kp="2000" ctrlrange="0 0.07" forcerange="-40 40"/>
