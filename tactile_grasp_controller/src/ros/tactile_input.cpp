// Tactile input: TactileForces on a topic, or the RobotHW's TactileSensorInterface read in the
// loop. Either way the loop hands the core one (force, stamp) per sensor; which samples count
// is the core's one staleness rule (ContactDetector).
#include <sstream>

#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

namespace tactile_grasp_controller {

// ---- Non-real-time -------------------------------------------------------------------------

bool TactileGraspController::connectTactileInput(ros::NodeHandle& root_nh,
                                                 ros::NodeHandle& controller_nh) {
  const std::string& name = this->name_;
  std::string source;
  controller_nh.param<std::string>("tactile_source", source, "topic");
  if (source == "topic") {
    std::string topic;
    controller_nh.param<std::string>("tactile_topic", topic, "/tactile_forces");
    tactile_sub_ = root_nh.subscribe(topic, 10, &TactileGraspController::tactileCallback, this,
                                     ros::TransportHints().tcpNoDelay());
    tactile_description_ = "topic '" + root_nh.resolveName(topic) + "'";
    return true;
  }
  if (source != "hardware") {
    ROS_ERROR_STREAM_NAMED(name,
                           "tactile_source must be 'topic' or 'hardware', not '" << source << "'");
    return false;
  }
  auto* sensors = robot_hw_ ? robot_hw_->get<TactileSensorInterface>() : nullptr;
  if (!sensors) {
    ROS_ERROR_STREAM_NAMED(name,
                           "tactile_source is 'hardware' but the robot exposes no "
                           "tactile_grasp_controller::TactileSensorInterface");
    return false;
  }
  for (const auto& sensor : parameters_.sensors) {
    try {
      tactile_handles_.push_back(sensors->getHandle(sensor.name));
    } catch (const hardware_interface::HardwareInterfaceException&) {
      std::ostringstream available;
      for (const auto& known : sensors->getNames()) available << " '" << known << "'";
      ROS_ERROR_STREAM_NAMED(name, "The robot has no tactile sensor '"
                                       << sensor.name << "'; it has:" << available.str());
      return false;
    }
  }
  tactile_description_ = "the robot's TactileSensorInterface";
  return true;
}

void TactileGraspController::tactileCallback(const TactileForces::ConstPtr& msg) {
  if (msg->names.size() != msg->forces.size()) {
    ROS_WARN_STREAM_THROTTLE_NAMED(5, this->name_,
                                   "Tactile message with " << msg->names.size() << " names and "
                                                           << msg->forces.size()
                                                           << " forces ignored");
    return;
  }
  std::lock_guard<std::mutex> guard(samples_mutex_);
  const double stamp = msg->header.stamp.toSec();
  for (std::size_t k = 0; k < msg->names.size(); ++k) {
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
      if (parameters_.sensors[s].name == msg->names[k])
        latest_samples_[s] = {msg->forces[k], stamp};
    }
  }
  samples_in_.write(latest_samples_);
}

// ---- Real-time -----------------------------------------------------------------------------

void TactileGraspController::readSamples() {
  if (!tactile_handles_.empty()) {
    for (std::size_t s = 0; s < samples_.size(); ++s) {
      samples_[s] = {tactile_handles_[s].getForce(), tactile_handles_[s].getStamp()};
    }
    return;
  }
  SampleArray incoming;
  if (samples_in_.read(incoming)) {
    for (std::size_t s = 0; s < samples_.size(); ++s) samples_[s] = incoming[s];
  }
}

}  // namespace tactile_grasp_controller
