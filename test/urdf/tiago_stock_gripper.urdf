<?xml version="1.0"?>
<!-- The kinematics of TIAGo's stock PAL gripper as its robot description has them, reduced to
     what the controller reads: no fingertip sensor links. From pal_gripper_description,
     urdf/gripper.urdf.xacro (github.com/pal-robotics/pal_gripper, branch kinetic-devel, the
     ROS 1 release), instantiated by tiago_description with name="gripper": both finger joints
     have their origin at gripper_link, the left one moves along -x, the right one along +x,
     0 (closed) to 0.045 m each; the fingers reach down along -z (finger collision boxes
     0.01 x 0.05 x 0.11 m centred at x = -/+0.005, z = -0.165: the inner contact faces lie in
     the finger links' x = 0 planes). Used to check config/tiago_gripper_stock_urdf.yaml. -->
<robot name="tiago_stock_gripper">
  <link name="gripper_link"/>
  <link name="gripper_left_finger_link"/>
  <link name="gripper_right_finger_link"/>

  <joint name="gripper_right_finger_joint" type="prismatic">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="gripper_link"/>
    <child link="gripper_right_finger_link"/>
    <axis xyz="1 0 0"/>
    <limit effort="64" lower="0.0" upper="0.045" velocity="0.05"/>
  </joint>
  <joint name="gripper_left_finger_joint" type="prismatic">
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <parent link="gripper_link"/>
    <child link="gripper_left_finger_link"/>
    <axis xyz="-1 0 0"/>
    <limit effort="64" lower="0" upper="0.045" velocity="0.05"/>
  </joint>
</robot>
