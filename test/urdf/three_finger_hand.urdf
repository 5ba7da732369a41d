<?xml version="1.0"?>
<!-- Test hand: a palm rotation joint shared by three fingers 120 degrees apart (3, 3 and 2
     flexion joints: 9 joints in all), each with a fingertip sensor whose -x axis points at the
     hand axis when the fingers are straight. -->
<robot name="three_finger_hand">
  <link name="hand_base"/>
  <link name="palm"/>
  <joint name="palm_joint" type="revolute">
    <parent link="hand_base"/>
    <child link="palm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="5" velocity="1"/>
  </joint>
  <link name="a_root"/>
  <joint name="a_mount" type="fixed">
    <parent link="palm"/>
    <child link="a_root"/>
    <origin xyz="0.050000000000 0.000000000000 0.02" rpy="0 0 0.000000000000"/>
  </joint>
  <link name="a_link1"/>
  <joint name="a_joint1" type="revolute">
    <parent link="a_root"/>
    <child link="a_link1"/>
    <origin xyz="0 0 0.000000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="a_link2"/>
  <joint name="a_joint2" type="revolute">
    <parent link="a_link1"/>
    <child link="a_link2"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="a_link3"/>
  <joint name="a_joint3" type="revolute">
    <parent link="a_link2"/>
    <child link="a_link3"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="a_tip_sensor"/>
  <joint name="a_tip_mount" type="fixed">
    <parent link="a_link3"/>
    <child link="a_tip_sensor"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
  </joint>
  <link name="b_root"/>
  <joint name="b_mount" type="fixed">
    <parent link="palm"/>
    <child link="b_root"/>
    <origin xyz="-0.025000000000 0.043301270189 0.02" rpy="0 0 2.094395102393"/>
  </joint>
  <link name="b_link1"/>
  <joint name="b_joint1" type="revolute">
    <parent link="b_root"/>
    <child link="b_link1"/>
    <origin xyz="0 0 0.000000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="b_link2"/>
  <joint name="b_joint2" type="revolute">
    <parent link="b_link1"/>
    <child link="b_link2"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="b_link3"/>
  <joint name="b_joint3" type="revolute">
    <parent link="b_link2"/>
    <child link="b_link3"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="b_tip_sensor"/>
  <joint name="b_tip_mount" type="fixed">
    <parent link="b_link3"/>
    <child link="b_tip_sensor"/>
    <origin xyz="0 0 0.040000" rpy="0 0 0"/>
  </joint>
  <link name="c_root"/>
  <joint name="c_mount" type="fixed">
    <parent link="palm"/>
    <child link="c_root"/>
    <origin xyz="-0.025000000000 -0.043301270189 0.02" rpy="0 0 4.188790204786"/>
  </joint>
  <link name="c_link1"/>
  <joint name="c_joint1" type="revolute">
    <parent link="c_root"/>
    <child link="c_link1"/>
    <origin xyz="0 0 0.000000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="c_link2"/>
  <joint name="c_joint2" type="revolute">
    <parent link="c_link1"/>
    <child link="c_link2"/>
    <origin xyz="0 0 0.060000" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
  </joint>
  <link name="c_tip_sensor"/>
  <joint name="c_tip_mount" type="fixed">
    <parent link="c_link2"/>
    <child link="c_tip_sensor"/>
    <origin xyz="0 0 0.060000" rpy="0 0 0"/>
  </joint>
</robot>
