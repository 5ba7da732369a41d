<?xml version="1.0"?>
<package format="3">
  <name>tactile_grasp_controller</name>
  <version>0.1.0</version>
  <description>
    A JointTrajectoryController that feels: grasping under pose uncertainty with fingertip
    force sensors (Lach et al., "Robust Grasping under Uncertainty Employing Tactile Sensors").
    A middleware-agnostic C++ core, a ros_control plugin, and Python tooling.
  </description>
  <maintainer email="maintainers@users.noreply.github.com">tactile_grasp_controller maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>

  <depend>eigen</depend>
  <depend>orocos_kdl</depend>
  <depend>kdl_parser</depend>
  <depend>urdfdom</depend>
  <depend>yaml-cpp</depend>
  <depend>coinor-libclp-dev</depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>controller_manager</exec_depend>
  <exec_depend>controller_manager_msgs</exec_depend>
  <!-- The plugin; Debian does not package these, the build skips the plugin without them. -->
  <depend>controller_interface</depend>
  <depend>hardware_interface</depend>
  <depend>joint_trajectory_controller</depend>
  <depend>realtime_tools</depend>
  <depend>control_msgs</depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>benchmark</test_depend>

  <export>
    <controller_interface plugin="${prefix}/tactile_grasp_controller_plugins.xml"/>
  </export>
</package>
