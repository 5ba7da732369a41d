// The fake TIAGo gripper for ros_control: a RobotHW around the core's GripperPlant, exposing
// the two finger joints (position command, joint state) and the two fingertip load cells
// (TactileSensorInterface: "left", "right"). It is the robot of the roslaunch demos and of the
// rostests; the node in fake_gripper_node.cpp runs controller_manager on it and also publishes
// the load cells on the tactile topic, as the LabJack driver does.
#pragma once

#include <hardware_interface/joint_command_interface.h>
#include <hardware_interface/joint_state_interface.h>
#include <hardware_interface/robot_hw.h>

#include <array>
#include <memory>
#include <string>

#include "tactile_grasp_controller/core/gripper_plant.h"
#include "tactile_grasp_controller/ros/tactile_sensor_interface.h"

namespace tactile_grasp_controller::ros_glue {

// What a broken sensor chain does (the plants' own load-cell faults, one implementation).
using SensorFault = core::LoadCellFault;

class FakeGripperHW : public hardware_interface::RobotHW {
 public:
  static constexpr const char* kJointNames[2] = {"gripper_left_finger_joint",
                                                 "gripper_right_finger_joint"};
  static constexpr const char* kSensorNames[2] = {"left", "right"};

  // `clock_origin`: the ROS time (s) of the plant's t = 0, so that sample stamps are ROS times.
  FakeGripperHW(const core::PlantConfig& config, double q0, double clock_origin = 0.0);

  void read();                // plant state into the joint and tactile handles
  void write(double period);  // the commands into the plant, advanced by `period` seconds

  // Replaces the object (or removes it), keeping the fingers where they are; the new plant's
  // clock starts at `clock_origin`.
  void placeObject(const core::ObjectConfig& object, bool present, double clock_origin);
  void push(double force) { plant_->setExternalForce(force); }
  void setFault(int sensor, SensorFault fault, double bias = 0.0);
  // Replaces the stamp the controller sees until the next read() (a driver's bad stamp).
  void corruptStamp(int sensor, double stamp) { tactile_stamp_[sensor] = stamp; }
  // Replaces a joint's position the controller reads until the next read() (an encoder fault).
  void corruptPosition(int joint, double position) { position_[joint] = position; }

  // The load cell as the controller sees it (faults applied): N, and ROS time of acquisition.
  double tactileForce(int sensor) const { return tactile_force_[sensor]; }
  double tactileStamp(int sensor) const { return tactile_stamp_[sensor]; }

  const core::GripperPlant& plant() const { return *plant_; }

 private:
  core::PlantConfig config_;
  std::unique_ptr<core::GripperPlant> plant_;
  double clock_origin_;
  hardware_interface::JointStateInterface state_interface_;
  hardware_interface::PositionJointInterface position_interface_;
  TactileSensorInterface tactile_interface_;
  std::array<double, 2> position_{}, velocity_{}, effort_{}, command_{};
  std::array<double, 2> held_command_{};  // the last finite command of each finger
  std::array<double, 2> tactile_force_{}, tactile_stamp_{};
  // Kept to be given to a new plant (placeObject).
  std::array<SensorFault, 2> fault_{SensorFault::kNone, SensorFault::kNone};
  std::array<double, 2> fault_value_{};
};

}  // namespace tactile_grasp_controller::ros_glue
