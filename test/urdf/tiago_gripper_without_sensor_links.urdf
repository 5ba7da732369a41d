<?xml version="1.0"?>
<!-- urdf/tiago_tactile_gripper.urdf without its fingertip sensor links, as in a robot
     description that was not edited for the sensors: the same joints, the same numbers. The
     sensors are then given as parent + origin (test_sensor_kinematics.cpp), with the origins of
     the sensor joints removed here: xyz="0.08 0.005 0" (left) and "0.08 -0.005 0" (right). -->
<robot name="tiago_tactile_gripper">
  <link name="gripper_link"/>
  <link name="gripper_left_finger_link"/>
  <link name="gripper_right_finger_link"/>

  <joint name="gripper_left_finger_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="gripper_left_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.045" effort="16" velocity="0.05"/>
  </joint>
  <joint name="gripper_right_finger_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="gripper_right_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.045" effort="16" velocity="0.05"/>
  </joint>
</robot>
