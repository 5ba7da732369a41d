// The fake TIAGo gripper for ros_control: a RobotHW around the core's GripperPlant, exposing
// the two finger joints (position command, joint state). It is the robot of the roslaunch
// demos and of the rostests; the node in fake_gripper_node.cpp runs controller_manager on it.
#pragma once

#include <hardware_interface/joint_command_interface.h>
#include <hardware_interface/joint_state_interface.h>
#include <hardware_interface/robot_hw.h>

#include <array>
#include <memory>
#include <string>

#include "tactile_grasp_controller/core/gripper_plant.h"

namespace tactile_grasp_controller::ros_glue {

class FakeGripperHW : public hardware_interface::RobotHW {
 public:
  static constexpr const char* kJointNames[2] = {"gripper_left_finger_joint",
                                                 "gripper_right_finger_joint"};

  FakeGripperHW(const core::PlantConfig& config, double q0);

  void read();                // plant state into the joint handles
  void write(double period);  // the commands into the plant, advanced by `period` seconds

  // Replaces the object (or removes it), keeping the fingers where they are.
  void placeObject(const core::ObjectConfig& object, bool present);
  void push(double force) { plant_->setExternalForce(force); }

  const core::GripperPlant& plant() const { return *plant_; }

 private:
  core::PlantConfig config_;
  std::unique_ptr<core::GripperPlant> plant_;
  hardware_interface::JointStateInterface state_interface_;
  hardware_interface::PositionJointInterface position_interface_;
  std::array<double, 2> position_{}, velocity_{}, effort_{}, command_{};
};

}  // namespace tactile_grasp_controller::ros_glue
