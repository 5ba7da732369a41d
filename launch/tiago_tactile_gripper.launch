<launch>
  <!-- On a real TIAGo with load-cell fingertips on a LabJack U6: the LabJack publisher, and the
       tactile grasp controller swapped in for the running stock gripper_controller under the
       same name, so that every client of /gripper_controller/follow_joint_trajectory keeps
       working. Run it on the robot (or a machine on its ROS master) after the robot's bringup,
       from an environment where `source tools/env.sh` was done. -->
  <arg name="calibration" default="$(find tactile_grasp_controller)/config/labjack_calibration.yaml"
       doc="the calibration YAML written by `tactile-labjack scale` and `bias`"/>
  <arg name="labjack" default="true" doc="start the LabJack publisher (false: forces come from elsewhere)"/>
  <arg name="labjack_rate" default="150" doc="Hz, in (0, 1000]; a U6 answers about 178 scans/s for two bridges at x1000"/>
  <arg name="tactile_source" default="topic" doc="topic, or hardware when the robot's RobotHW exposes the sensors"/>
  <arg name="sensors" default="$(find tactile_grasp_controller)/config/tiago_gripper_stock_urdf.yaml"
       doc="YAML with the grasp `sensors` loaded over config/tiago_gripper.yaml (default: for the stock URDF)"/>

  <!-- The running stock controller read its parameters when it was loaded: replacing them
       now does not disturb it until the swap. -->
  <rosparam file="$(find tactile_grasp_controller)/config/tiago_gripper_controllers.yaml" command="load"/>
  <rosparam file="$(find tactile_grasp_controller)/config/tiago_gripper.yaml" ns="gripper_controller/grasp" command="load"/>
  <!-- TIAGo's stock description has no fingertip sensor links: replace the sensors of
       config/tiago_gripper.yaml (made for urdf/tiago_tactile_gripper.urdf) by finger links and
       origins. -->
  <rosparam file="$(arg sensors)" ns="gripper_controller/grasp" command="load"/>
  <param name="gripper_controller/tactile_source" value="$(arg tactile_source)"/>

  <node if="$(arg labjack)" name="labjack_publisher" pkg="tactile_grasp_controller"
        type="labjack_publisher.py" output="screen" respawn="true" respawn_delay="2">
    <param name="device" value="u6"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="rate" value="$(arg labjack_rate)"/>
    <param name="topic" value="/tactile_forces"/>
  </node>

  <!-- Loads the replacement under a probe name first; if it does not load, the stock
       controller keeps running and this node (and so the launch) ends with status 1. Any later
       failure, and the launch's shutdown, bring the stock controller back. -->
  <node name="swap_gripper_controller" pkg="tactile_grasp_controller" type="swap_controller.py"
        args="--stay gripper_controller" output="screen" required="true"/>
</launch>
