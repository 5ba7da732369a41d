// The fake gripper with the offset tape roll, driven cycle by cycle by one TactileGraspController
// at 1 kHz of synthetic time, the force closure solved in the cycle (no wall-clock thread).
// With `tactile_source: topic` the rig forwards each new load-cell sample as the fake node
// publishes it, through `stamp_of` (identity unless a test skews or corrupts the stamps).
#pragma once

#include <ros/ros.h>

#include <algorithm>
#include <functional>
#include <string>

#include "tactile_grasp_controller/ros/fake_gripper_hw.h"
#include "testable_controllers.h"

namespace tgc_ros_test {

namespace tgc = tactile_grasp_controller;
using tgc::ros_glue::FakeGripperHW;

constexpr double kOffset = 0.012;  // m, the tape roll towards the left finger

inline tgc::core::PlantConfig offsetTapeRoll() {
  tgc::core::PlantConfig config;
  config.with_object = true;
  config.object.mass = 0.049;
  config.object.diameter = 0.051;
  config.object.stiffness = 1000.0;
  config.object.offset = kOffset;
  return config;
}

inline trajectory_msgs::JointTrajectory::Ptr trajectoryTo(double left, double right,
                                                          double duration) {
  auto msg = boost::make_shared<trajectory_msgs::JointTrajectory>();
  msg->joint_names = {"gripper_left_finger_joint", "gripper_right_finger_joint"};
  trajectory_msgs::JointTrajectoryPoint end;
  end.positions = {left, right};
  end.time_from_start = ros::Duration(duration);
  msg->points = {end};
  return msg;
}

struct Rig {
  static constexpr double kStart = 1000.0;  // s, ROS time of the first cycle
  FakeGripperHW hw{offsetTapeRoll(), 0.044, kStart};
  TestableTactile controller;
  ros::Time time{kStart};
  const ros::Duration period{0.001};
  bool topic = true;
  double last_stamp[2] = {-1.0, -1.0};
  hardware_interface::PositionJointInterface* joints =
      hw.get<hardware_interface::PositionJointInterface>();

  bool init(const std::string& ns) {
    ros::NodeHandle root, nh(ns);
    std::string source;
    nh.param<std::string>("tactile_source", source, "topic");
    topic = source == "topic";
    controller_interface::ControllerBase::ClaimedResources claimed;
    return controller.initRequest(&hw, root, nh, claimed) && controller.startRequest(time);
  }
  void cycle() {
    hw.read();
    if (topic) forwardSamples();
    controller.update(time, period);
    hw.write(period.toSec());
    time += period;
  }
  std::function<double(double)> stamp_of = [](double stamp) { return stamp; };
  void forwardSamples() {  // what the fake node publishes, stamped at acquisition
    if (!(hw.tactileStamp(0) > last_stamp[0]) && !(hw.tactileStamp(1) > last_stamp[1])) return;
    auto msg = boost::make_shared<tgc::TactileForces>();
    // A ROS stamp is always finite: a test corrupts stamps within ros::Time's range.
    msg->header.stamp = ros::Time(stamp_of(std::max(hw.tactileStamp(0), hw.tactileStamp(1))));
    msg->names = {"left", "right"};
    msg->forces = {hw.tactileForce(0), hw.tactileForce(1)};
    last_stamp[0] = hw.tactileStamp(0);
    last_stamp[1] = hw.tactileStamp(1);
    controller.tactileCallback(msg);
  }
  double command(int finger) const {
    return joints->getHandle(FakeGripperHW::kJointNames[finger]).getCommand();
  }
  double maxForce() const {
    return std::max(hw.plant().contactForce(0), hw.plant().contactForce(1));
  }
};

}  // namespace tgc_ros_test
