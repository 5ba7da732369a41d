<?xml version="1.0"?>
<!-- TIAGo's parallel-jaw gripper with load-cell fingertips, reduced to what the controller
     needs: the two finger joints of the TIAGo description (0 = closed, 0.045 m = open) and a
     fingertip sensor frame on each finger whose origin is the contact surface. -->
<robot name="tiago_tactile_gripper">
  <link name="gripper_link"/>
  <link name="gripper_left_finger_link"/>
  <link name="gripper_right_finger_link"/>
  <link name="gripper_left_fingertip_sensor_link"/>
  <link name="gripper_right_fingertip_sensor_link"/>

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
  <!-- The sensing surface sits 5 mm inside the finger link; the normal points at the object,
       -y for the left finger and +y for the right one (config/tiago_gripper.yaml). -->
  <joint name="gripper_left_fingertip_sensor_joint" type="fixed">
    <parent link="gripper_left_finger_link"/>
    <child link="gripper_left_fingertip_sensor_link"/>
    <origin xyz="0.08 0.005 0" rpy="0 0 0"/>
  </joint>
  <joint name="gripper_right_fingertip_sensor_joint" type="fixed">
    <parent link="gripper_right_finger_link"/>
    <child link="gripper_right_fingertip_sensor_link"/>
    <origin xyz="0.08 -0.005 0" rpy="0 0 0"/>
  </joint>
</robot>
