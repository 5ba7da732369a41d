#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "tactile_grasp_controller/ros/parameter_loading.h"

namespace tactile_grasp_controller {
namespace {

constexpr std::size_t kResultCapacity = 256;  // error strings fit without allocating

bool inForceControl(const core::GraspStatus& status) {
  for (const auto& sensor : status.sensors) {
    if (sensor.phase == core::Phase::kForceControl) return true;
  }
  return false;
}

}  // namespace

bool TactileGraspController::init(hardware_interface::PositionJointInterface* hw,
                                  ros::NodeHandle& root_nh, ros::NodeHandle& controller_nh) {
  if (!JointTrajectoryControllerBase::init(hw, root_nh, controller_nh)) return false;
  const std::string& name = this->name_;

  XmlRpc::XmlRpcValue grasp;
  if (!controller_nh.getParam("grasp", grasp)) {
    ROS_ERROR_STREAM_NAMED(name, "Missing parameter '"
                                     << controller_nh.getNamespace()
                                     << "/grasp' (see config/tiago_gripper.yaml)");
    return false;
  }
  // The joints are JTC's; a `grasp/joints` list, if given, must agree with them.
  if (grasp.getType() == XmlRpc::XmlRpcValue::TypeStruct && !grasp.hasMember("joints")) {
    XmlRpc::XmlRpcValue joints;
    joints.setSize(static_cast<int>(this->joint_names_.size()));
    for (std::size_t j = 0; j < this->joint_names_.size(); ++j) {
      joints[static_cast<int>(j)] = this->joint_names_[j];
    }
    grasp["joints"] = joints;
  }
  std::string urdf;
  if (!root_nh.getParam("robot_description", urdf)) {
    ROS_ERROR_STREAM_NAMED(name, "Missing parameter 'robot_description'");
    return false;
  }
  try {
    parameters_ = ros_glue::parametersFromXmlRpc(grasp);
    if (parameters_.joints != this->joint_names_) {
      throw std::invalid_argument("grasp/joints must equal the controller's joints, in order");
    }
    if (parameters_.sensors.size() > kMaxSensors) {
      throw std::invalid_argument("at most " + std::to_string(kMaxSensors) + " sensors");
    }
    if (parameters_.joints.size() > kMaxJoints) {
      throw std::invalid_argument("at most " + std::to_string(kMaxJoints) + " joints");
    }
    if (controller_nh.hasParam("force_closure_worker")) {
      ROS_WARN_STREAM_NAMED(name,
                            "'force_closure_worker' is ignored: force closure is solved "
                            "in the control cycle");
    }
    core_ = std::make_unique<core::GraspController>(parameters_, urdf);
    planning_kinematics_ = std::make_unique<core::SensorKinematics>(
        urdf, parameters_.base_link, parameters_.joints, parameters_.sensors);
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM_NAMED(name, "Cannot configure the grasp controller: " << e.what());
    return false;
  }

  const std::size_t n = parameters_.sensors.size();
  const std::size_t nj = parameters_.joints.size();
  q_ = q_trajectory_ = held_ = sent_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nj));
  samples_.assign(n, core::TactileSample{});
  for (std::size_t s = 0; s < n; ++s) goals_[s] = parameters_.sensors[s].goal_force;

  controller_nh.param("grasp_timeout", grasp_timeout_, 2.0);
  if (!(grasp_timeout_ > 0.0) || !std::isfinite(grasp_timeout_)) {
    ROS_ERROR_STREAM_NAMED(
        name, "grasp_timeout must be a finite number of seconds > 0, not " << grasp_timeout_);
    return false;
  }
  double publish_rate = 100.0;
  controller_nh.param("grasp_state_publish_rate", publish_rate, 100.0);
  if (!(publish_rate > 0.0)) {
    ROS_ERROR_STREAM_NAMED(name, "grasp_state_publish_rate must be > 0 Hz");
    return false;
  }
  publish_period_ = ros::Duration(1.0 / publish_rate);

  grasp_state_publisher_ = std::make_unique<realtime_tools::RealtimePublisher<GraspState>>(
      controller_nh, "grasp_state", 10);
  {
    auto& msg = grasp_state_publisher_->msg_;
    for (const auto& sensor : parameters_.sensors) msg.sensor_names.push_back(sensor.name);
    msg.sensor_phase.resize(n);
    msg.contact.resize(n);
    msg.stale.resize(n);
    msg.invalid.resize(n);
    msg.rejected_samples.resize(n);
    msg.force.resize(n);
    msg.goal.resize(n);
    msg.error.resize(n);
    msg.joint_names = parameters_.joints;
    msg.joint_phase.resize(nj);
    msg.command.resize(nj);
    msg.delta.resize(nj);
  }

  if (!connectTactileInput(root_nh, controller_nh)) return false;
  advertiseServices(controller_nh);
  ready_.store(true, std::memory_order_release);
  ROS_INFO_STREAM_NAMED(name, "Tactile grasp controller ready: "
                                  << n << " sensors from " << tactile_description_ << ", mode "
                                  << core::toString(parameters_.tuning.mode));
  return true;
}

bool TactileGraspController::initRequest(hardware_interface::RobotHW* robot_hw,
                                         ros::NodeHandle& root_nh, ros::NodeHandle& controller_nh,
                                         ClaimedResources& claimed_resources) {
  robot_hw_ = robot_hw;
  const bool ok = JointTrajectoryControllerBase::initRequest(robot_hw, root_nh, controller_nh,
                                                             claimed_resources);
  robot_hw_ = nullptr;
  return ok;
}

void TactileGraspController::starting(const ros::Time& time) {
  JointTrajectoryControllerBase::starting(time);
  grasp_running_ = false;  // holding, as JTC does, until a goal arrives
  frozen_ = false;
  for (std::size_t j = 0; j < this->joint_names_.size(); ++j) {
    sent_(j) = this->desired_state_.position[j];
  }
  writeCommand();  // new trajectories are classified from here on
}

// ---- The control cycle (real-time) --------------------------------------------------------

void TactileGraspController::beginCommand(double now) {
  grasp_running_ = command_is_grasp_.load(std::memory_order_acquire);
  hold_requested_.store(false, std::memory_order_release);
  frozen_ = false;
  fault_reported_ = false;
  ever_contact_ = false;
  goal_detached_ = false;
  if (!grasp_running_) return;
  // A joint whose position is not a number starts from its command: the core then sees the
  // invalid joint state in update() and holds every joint, never a NaN command.
  for (std::size_t j = 0; j < this->joint_names_.size(); ++j) {
    const double q = this->current_state_.position[j];
    q_(j) = std::isfinite(q) ? q : sent_(j);
  }
  core_->start(now, q_, sent_);  // continues from what was last sent: no step at a preemption
  // The end of the whole trajectory JTC installed (every joint), handed over with it.
  trajectory_end_ = command_end_.load(std::memory_order_relaxed);
}

void TactileGraspController::freeze() {
  if (frozen_) return;  // already holding: keep what was held first
  frozen_ = true;
  held_ = sent_;
  // A joint still on its trajectory (approaching, or catching up after a fault) holds where it
  // is, as JTC's own hold does with stop_trajectory_duration 0: a finger lagging its command by
  // millimetres would otherwise go on into an object its sensor has not reported yet. (With a
  // stop duration JTC stops from its desired state instead, and so does this.)
  if (this->stop_trajectory_duration_ != 0.0) return;
  const auto& joints = core_->status().joints;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const double q = this->current_state_.position[j];
    if (joints[j].phase == core::Phase::kTrajectory && std::isfinite(q)) held_(j) = q;
  }
}

void TactileGraspController::endGoal(bool succeeded, std::int32_t error_code, const char* text) {
  // The loop ends a goal as JTC's own update() does: through rt_active_goal_, from this thread.
  RealtimeGoalHandlePtr goal(this->rt_active_goal_);
  if (!goal) return;
  auto& result = goal->preallocated_result_;
  result->error_code = error_code;
  result->error_string.assign(text, std::min(std::strlen(text), kResultCapacity - 1));
  if (succeeded) {
    goal->setSucceeded(result);
  } else {
    goal->setAborted(result);
  }
  this->rt_active_goal_.reset();
  this->successful_joint_traj_.reset();
}

void TactileGraspController::judgeGoal(const TimeData& time_data) {
  using Result = control_msgs::FollowJointTrajectoryResult;
  const core::GraspStatus& status = core_->status();
  const auto& sensors = parameters_.sensors;

  // Bad data: abort and hold every joint at its command. Reported as what it is.
  for (std::size_t s = 0; s < status.sensors.size(); ++s) {
    const auto& sensor = status.sensors[s];
    if (!core::GraspController::faulty(sensor)) continue;
    freeze();
    if (!fault_reported_ && this->rt_active_goal_) {
      if (sensor.invalid) {
        std::snprintf(message_.data(), message_.size(),
                      "tactile sensor '%s' gave a non-finite force: holding",
                      sensors[s].name.c_str());
      } else {
        std::snprintf(message_.data(), message_.size(),
                      "tactile sensor '%s' is stale: no acceptable sample for %.3f s (%u rejected, "
                      "last: %s): holding",
                      sensors[s].name.c_str(), parameters_.sensor_timeout, sensor.rejected,
                      core::toString(sensor.last_rejection));
      }
      fault_reported_ = true;
      endGoal(false, Result::PATH_TOLERANCE_VIOLATED, message_.data());
    }
    return;
  }
  // Before the first contact the goal is JTC's to judge.
  if (!ever_contact_ || !this->rt_active_goal_) return;

  const double uptime = time_data.uptime.toSec();
  if (status.outcome == core::GraspOutcome::kSucceeded) {
    endGoal(true, Result::SUCCESSFUL, "every sensor settled on its goal force");
  } else if (status.outcome == core::GraspOutcome::kNotSettled) {
    const auto s = static_cast<std::size_t>(std::max(status.unsettled_sensor, 0));
    std::snprintf(message_.data(), message_.size(),
                  "tactile sensor '%s' did not settle within settle_timeout %.3f s of force "
                  "control: force %.3f N, goal %.3f N, error %.3f N: holding",
                  sensors[s].name.c_str(), parameters_.settle_timeout, status.sensors[s].force,
                  status.sensors[s].goal, status.sensors[s].error);
    endGoal(false, Result::GOAL_TOLERANCE_VIOLATED, message_.data());
  } else if (uptime >= trajectory_end_ + grasp_timeout_ && !inForceControl(status) &&
             status.force_control_time == 0.0) {
    std::snprintf(message_.data(), message_.size(),
                  "no force closure within grasp_timeout %.3f s after the trajectory's end: "
                  "holding",
                  grasp_timeout_);
    freeze();  // what it has, never more, now that no goal asks for anything
    endGoal(false, Result::GOAL_TOLERANCE_VIOLATED, message_.data());
  }
}

void TactileGraspController::updateFuncExtensionPoint(const Trajectory& /*curr_traj*/,
                                                      const TimeData& time_data) {
  const double now = time_data.time.toSec();
  const double dt = time_data.period.toSec();
  const std::size_t nj = this->joint_names_.size();

  const std::uint32_t generation = command_generation_.load(std::memory_order_acquire);
  if (generation != seen_generation_) {
    seen_generation_ = generation;
    beginCommand(now);
  }

  // Parameters and samples that arrived since the last cycle.
  core::ForceControlTuning tuning;
  if (tuning_in_.read(tuning)) core_->setTuning(tuning);
  if (goals_in_.read(goals_)) {
    for (std::size_t s = 0; s < samples_.size(); ++s) core_->setGoalForce(s, goals_[s]);
  }
  readSamples();

  if (!grasp_running_) {
    // Plain JTC (no grasp yet, or a release): the sensors' freshness is kept up to date.
    core_->observe(now, samples_);
    for (std::size_t j = 0; j < nj; ++j) sent_(j) = this->desired_state_.position[j];
    writeCommand();
    return;
  }

  // Cancelled: every joint stays at its command.
  if (hold_requested_.exchange(false, std::memory_order_acq_rel)) freeze();

  for (std::size_t j = 0; j < nj; ++j) {
    q_(j) = this->current_state_.position[j];
    q_trajectory_(j) = this->desired_state_.position[j];
  }
  const Eigen::VectorXd& command = core_->update(now, dt, q_, q_trajectory_, samples_);
  const core::GraspStatus& status = core_->status();
  events_since_publish_ |= status.events;
  for (const auto& sensor : status.sensors) ever_contact_ = ever_contact_ || sensor.contact;

  // From the first contact on the tactile outcome decides: JTC must stop judging the goal
  // against a trajectory the fingers no longer follow.
  if (ever_contact_ && !goal_detached_) tryDetachGoalFromTrajectory();
  judgeGoal(time_data);

  // desired_state_ holds JTC's trajectory sample here; a freeze holds what was last sent.
  for (std::size_t j = 0; j < nj; ++j) {
    const double value = frozen_ ? held_(j) : command(j);
    sent_command_.held[j] = frozen_ || status.joints[j].phase != core::Phase::kTrajectory ||
                            value != this->desired_state_.position[j];
    if (value != this->desired_state_.position[j]) {
      this->desired_state_.position[j] = value;
      this->desired_state_.velocity[j] = 0.0;
      this->desired_state_.acceleration[j] = 0.0;
      // JTC's feedback and state topic report the error of what is commanded.
      this->state_error_.position[j] = value - this->current_state_.position[j];
      this->state_error_.velocity[j] = -this->current_state_.velocity[j];
      this->state_error_.acceleration[j] = 0.0;
    }
    sent_(j) = value;
  }
  writeCommand();
  publishGraspState(time_data.time);
}

void TactileGraspController::writeCommand() {
  sent_command_.overriding = false;
  for (std::size_t j = 0; j < this->joint_names_.size(); ++j) {
    sent_command_.position[j] = sent_(j);
    if (!grasp_running_) sent_command_.held[j] = false;
    sent_command_.overriding = sent_command_.overriding || sent_command_.held[j];
  }
  sent_out_.writeFromTheOnlyWriter(sent_command_);
}

}  // namespace tactile_grasp_controller

PLUGINLIB_EXPORT_CLASS(tactile_grasp_controller::TactileGraspController,
                       controller_interface::ControllerBase)
