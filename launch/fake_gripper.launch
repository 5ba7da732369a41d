<launch>
  <!-- The simulated TIAGo gripper with the tactile grasp controller: no robot needed. -->
  <arg name="with_object" default="true"/>
  <arg name="object_offset" default="0.0"/>
  <arg name="start_controller" default="gripper_controller"/>
  <arg name="stopped_controllers" default="gripper_jtc"/>
  <!-- topic: the forces arrive on /tactile_forces, as from the LabJack driver;
       hardware: the controller reads the fake RobotHW's TactileSensorInterface. -->
  <arg name="tactile_source" default="topic"/>

  <param name="robot_description" textfile="$(find tactile_grasp_controller)/urdf/tiago_tactile_gripper.urdf"/>
  <rosparam file="$(find tactile_grasp_controller)/config/tiago_gripper_controllers.yaml" command="load"/>
  <rosparam file="$(find tactile_grasp_controller)/config/fake_gripper_controllers.yaml" command="load"/>
  <rosparam file="$(find tactile_grasp_controller)/config/tiago_gripper.yaml" ns="gripper_controller/grasp" command="load"/>
  <param name="gripper_controller/tactile_source" value="$(arg tactile_source)"/>

  <node name="fake_gripper" pkg="tactile_grasp_controller" type="fake_gripper_node" output="screen">
    <param name="with_object" value="$(arg with_object)"/>
    <param name="object/offset" value="$(arg object_offset)"/>
  </node>

  <node name="controller_spawner" pkg="controller_manager" type="spawner" output="screen"
        args="joint_state_controller $(arg start_controller)"/>
  <node name="stopped_spawner" pkg="controller_manager" type="spawner" output="screen"
        args="--stopped $(arg stopped_controllers)"/>
</launch>
