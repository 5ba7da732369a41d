<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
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

  <!-- rosdep keys of rosdistro for noetic (the README's catkin workspace); on Debian,
       tools/setup.sh installs the same from Debian's packages. -->
  <buildtool_depend>catkin</buildtool_depend>

  <!-- Messages, services, dynamic_reconfigure -->
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>dynamic_reconfigure</depend>

  <!-- The core library (no ROS): Eigen, KDL from the URDF, urdfdom, yaml-cpp -->
  <depend>eigen</depend>
  <build_depend>liborocos-kdl-dev</build_depend>
  <build_export_depend>liborocos-kdl-dev</build_export_depend>
  <exec_depend>liborocos-kdl</exec_depend>
  <depend>kdl_parser</depend>
  <depend>liburdfdom-dev</depend>
  <depend>yaml-cpp</depend>
  <!-- COIN-OR CLP: the tests' oracle of the in-loop force-closure solver -->
  <test_depend>coinor-libclp-dev</test_depend>
  <!-- The Python bindings of the core (tactile_grasp_controller._core) -->
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>

  <!-- The ros_control plugin and the fake gripper node. Debian does not package ros_control:
       without it the build skips the plugin, the node and their tests. -->
  <depend>roscpp</depend>
  <depend>xmlrpcpp</depend>
  <depend>pluginlib</depend>
  <depend>actionlib</depend>
  <depend>control_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>controller_interface</depend>
  <depend>hardware_interface</depend>
  <depend>joint_trajectory_controller</depend>
  <depend>realtime_tools</depend>
  <depend>controller_manager</depend>
  <!-- launch/fake_gripper.launch spawns it beside the plugin -->
  <exec_depend>joint_state_controller</exec_depend>

  <!-- Python nodes. labjack_publisher.py: rospy, std_srvs, diagnostic_*, PyYAML; with
       _device:=u6 also LabJackPython (pip, no rosdep key) and LabJack's Exodriver.
       swap_controller.py: rospy, controller_manager_msgs. -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>controller_manager_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- The commands tactile-grasp (simulation, bag analysis) and tactile-labjack (calibration) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <!-- Tests: gtest, rostest with Python test nodes, the launch file check, pytest -->
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>roslib</test_depend>
  <test_depend>python3-rospkg</test_depend>
  <test_depend>actionlib_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>benchmark</test_depend>

  <export>
    <controller_interface plugin="${prefix}/tactile_grasp_controller_plugins.xml"/>
  </export>
</package>
