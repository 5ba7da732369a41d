// State publishing: the core's GraspStatus as GraspState on ~grasp_state, from the loop through
// a RealtimePublisher (trylock: a busy publisher skips a cycle, never blocks).
#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

namespace tactile_grasp_controller {

// Real-time.
void TactileGraspController::publishGraspState(const ros::Time& now) {
  if (now - last_publish_ < publish_period_ || !grasp_state_publisher_->trylock()) return;
  last_publish_ = now;
  const core::GraspStatus& status = core_->status();
  auto& msg = grasp_state_publisher_->msg_;
  msg.header.stamp = now;
  for (std::size_t s = 0; s < status.sensors.size(); ++s) {
    const auto& sensor = status.sensors[s];
    msg.sensor_phase[s] = static_cast<std::uint8_t>(sensor.phase);
    msg.contact[s] = sensor.contact;
    msg.stale[s] = sensor.stale;
    msg.invalid[s] = sensor.invalid;
    msg.rejected_samples[s] = sensor.rejected;
    msg.force[s] = sensor.force;
    msg.goal[s] = sensor.goal;
    msg.error[s] = sensor.error;
  }
  for (std::size_t j = 0; j < status.joints.size(); ++j) {
    msg.joint_phase[j] = static_cast<std::uint8_t>(status.joints[j].phase);
    msg.command[j] = this->desired_state_.position[j];
    msg.delta[j] = status.joints[j].delta;
  }
  msg.force_closure = status.closure.force_closure;
  msg.closure_margin = status.closure.margin;
  msg.closure_pending = false;  // kept for the layout: closure is solved in the cycle
  msg.outcome = static_cast<std::uint8_t>(status.outcome);
  msg.stiffness = status.stiffness;
  msg.events = events_since_publish_;
  events_since_publish_ = 0;
  grasp_state_publisher_->unlockAndPublish();
}

}  // namespace tactile_grasp_controller
