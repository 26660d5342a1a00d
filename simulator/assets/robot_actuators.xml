<!-- The youBot-like robot's actuators (inserted into world.xml's <actuator> section): base
     position servos, arm joint servos, and finger servos whose force limit each grasp sets
     (services/executor/robot.py, "Holding by friction"). -->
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
