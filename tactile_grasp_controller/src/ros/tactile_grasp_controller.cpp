#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tactile_grasp_controller/ros/parameter_loading.h"

namespace tactile_grasp_controller {
namespace {

constexpr std::size_t kResultCapacity = 256;  // error strings fit without allocating

std::string joinErrors(const std::vector<core::ParameterError>& errors) {
  std::ostringstream out;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    out << (i ? "; " : "") << errors[i].field << ": " << errors[i].message;
  }
  return out.str();
}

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
    core_ = std::make_unique<core::GraspController>(parameters_, urdf, /*start_worker=*/true);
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

  for (const auto& sensor : parameters_.sensors) {
    stale_messages_.push_back("tactile sensor '" + sensor.name +
                              "' is stale: no valid sample for " +
                              std::to_string(parameters_.sensor_timeout) + " s");
  }
  no_contact_message_ = "the trajectory finished without contact: nothing grasped";
  no_closure_message_ = "no force closure within grasp_timeout after the trajectory's end";
  succeeded_message_ = "every sensor settled on its goal force";

  controller_nh.param("grasp_timeout", grasp_timeout_, 2.0);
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
    msg.force.resize(n);
    msg.goal.resize(n);
    msg.error.resize(n);
    msg.joint_names = parameters_.joints;
    msg.joint_phase.resize(nj);
    msg.command.resize(nj);
    msg.delta.resize(nj);
  }

  if (!connectTactileInput(root_nh, controller_nh)) return false;
  services_.push_back(controller_nh.advertiseService(
      "set_target_force", &TactileGraspController::setTargetForce, this));
  services_.push_back(
      controller_nh.advertiseService("set_gains", &TactileGraspController::setGains, this));
  services_.push_back(
      controller_nh.advertiseService("set_stiffness", &TactileGraspController::setStiffness, this));
  services_.push_back(controller_nh.advertiseService(
      "set_noise_threshold", &TactileGraspController::setNoiseThreshold, this));
  services_.push_back(
      controller_nh.advertiseService("set_mode", &TactileGraspController::setMode, this));
  // dynamic_reconfigure: the YAML values first, so that its defaults overwrite nothing.
  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<TactileGraspConfig>>(
      services_mutex_, controller_nh);
  reconfigure_target_ = parameters_.sensors.front().goal_force;
  showInReconfigure();
  reconfigure_server_->setCallback(
      [this](TactileGraspConfig& config, std::uint32_t level) { reconfigure(config, level); });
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

void TactileGraspController::starting(const ros::Time& time) {
  JointTrajectoryControllerBase::starting(time);
  grasp_running_ = false;  // holding, as JTC does, until a goal arrives
  frozen_ = false;
}

// ---- Goals (non-real-time) ----------------------------------------------------------------

bool TactileGraspController::isOpening(const trajectory_msgs::JointTrajectory& trajectory) {
  if (trajectory.points.empty()) return false;
  const auto& last = trajectory.points.back().positions;
  Eigen::VectorXd q(static_cast<Eigen::Index>(this->joint_names_.size()));
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(q.size());
  for (std::size_t j = 0; j < this->joint_names_.size(); ++j) q(j) = this->joints_[j].getPosition();
  for (std::size_t k = 0; k < trajectory.joint_names.size() && k < last.size(); ++k) {
    const auto it =
        std::find(this->joint_names_.begin(), this->joint_names_.end(), trajectory.joint_names[k]);
    if (it != this->joint_names_.end()) {
      const auto j = it - this->joint_names_.begin();
      delta(j) = last[k] - q(j);
    }
  }
  planning_kinematics_->update(q);
  // Opening: no sensor moves towards its contact normal.
  for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
    const Eigen::Vector3d motion =
        planning_kinematics_->jacobian().middleRows<3>(3 * static_cast<Eigen::Index>(s)) * delta;
    if (motion.dot(planning_kinematics_->normal(s)) > 1e-9) return false;
  }
  return true;
}

void TactileGraspController::beginGrasp(bool tactile) {
  tactile_goal_.store(tactile, std::memory_order_release);
  hold_requested_.store(false, std::memory_order_release);
  grasp_generation_.fetch_add(1, std::memory_order_acq_rel);
}

void TactileGraspController::goalCB(GoalHandle gh) {
  // What JTC lets through but no grasp can use: nothing to follow, or positions that are not
  // numbers. Rejected with JTC's code for an invalid goal.
  const auto& trajectory = gh.getGoal()->trajectory;
  std::string invalid;
  if (trajectory.points.empty()) invalid = "empty trajectory: no point to follow";
  for (const auto& point : trajectory.points) {
    for (const double p : point.positions) {
      if (!std::isfinite(p)) invalid = "trajectory position is not a finite number";
    }
  }
  if (!invalid.empty()) {
    control_msgs::FollowJointTrajectoryResult result;
    result.error_code = control_msgs::FollowJointTrajectoryResult::INVALID_GOAL;
    result.error_string = invalid;
    ROS_ERROR_STREAM_NAMED(this->name_, "Rejected goal: " << invalid);
    gh.setRejected(result);
    return;
  }
  const bool opening = isOpening(trajectory);
  JointTrajectoryControllerBase::goalCB(gh);  // validates, preempts, accepts or rejects
  RealtimeGoalHandlePtr accepted = this->rt_active_goal_;
  if (!accepted || !(accepted->gh_ == gh)) return;  // rejected
  if (opening) {
    beginGrasp(false);  // release: plain JTC, which keeps the goal
    return;
  }
  // A grasp: the plugin ends it, not JTC's tolerance checks.
  accepted->preallocated_result_->error_string.reserve(kResultCapacity);
  grasp_goal_owner_ = accepted;
  this->rt_active_goal_.reset();
  grasp_goal_.store(accepted.get(), std::memory_order_release);
  beginGrasp(true);
}

void TactileGraspController::trajectoryCommandCB(const JointTrajectoryConstPtr& msg) {
  const bool opening = isOpening(*msg);
  JointTrajectoryControllerBase::trajectoryCommandCB(msg);
  beginGrasp(!opening);
}

void TactileGraspController::cancelCB(GoalHandle gh) {
  RealtimeGoalHandle* goal = grasp_goal_.load(std::memory_order_acquire);
  if (goal && goal->gh_ == gh) {
    grasp_goal_.store(nullptr, std::memory_order_release);
    hold_requested_.store(true, std::memory_order_release);  // the fingers stay where they are
    gh.setCanceled();
    return;
  }
  JointTrajectoryControllerBase::cancelCB(gh);
}

void TactileGraspController::preemptActiveGoal() {
  RealtimeGoalHandle* goal = grasp_goal_.exchange(nullptr, std::memory_order_acq_rel);
  if (goal) goal->gh_.setCanceled();
  JointTrajectoryControllerBase::preemptActiveGoal();
}

// ---- Tactile input and services (non-real-time) -------------------------------------------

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

bool TactileGraspController::applyTuning(const core::ForceControlTuning& tuning,
                                         std::string& message) {
  auto errors = core::validate(tuning);
  for (const auto& sensor : parameters_.sensors) {
    if (!(tuning.noise_threshold < sensor.goal_force)) {
      errors.push_back(
          {"noise_threshold", "must be below the goal force of '" + sensor.name + "'"});
    }
  }
  if (!errors.empty()) {
    message = joinErrors(errors);
    return false;
  }
  parameters_.tuning = tuning;
  tuning_in_.write(tuning);
  message = "ok";
  return true;
}

TactileGraspConfig TactileGraspController::configInForce() const {
  TactileGraspConfig config;
  config.kp = parameters_.tuning.kp;
  config.ki = parameters_.tuning.ki;
  config.stiffness = parameters_.tuning.stiffness;
  config.noise_threshold = parameters_.tuning.noise_threshold;
  config.mode = core::toString(parameters_.tuning.mode);
  config.target_force = reconfigure_target_;
  return config;
}

void TactileGraspController::showInReconfigure() {
  if (reconfigure_server_) reconfigure_server_->updateConfig(configInForce());
}

void TactileGraspController::reconfigure(TactileGraspConfig& config, std::uint32_t /*level*/) {
  // Called with services_mutex_ held by the server.
  auto tuning = parameters_.tuning;
  tuning.kp = config.kp;
  tuning.ki = config.ki;
  tuning.stiffness = config.stiffness;
  tuning.noise_threshold = config.noise_threshold;
  std::string message;
  bool ok = true;
  try {
    tuning.mode = core::parseForceControlMode(config.mode);
  } catch (const std::invalid_argument& e) {
    ok = false;
    message = e.what();
  }
  ForceArray goals{};
  for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
    goals[s] = parameters_.sensors[s].goal_force;
  }
  const bool new_target = config.target_force != reconfigure_target_;
  if (ok && new_target) {
    // One target for every sensor; per-sensor targets come from the service.
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
      auto errors = core::validateGoalForce(parameters_.sensors[s], config.target_force);
      if (!(config.target_force > tuning.noise_threshold)) {
        errors.push_back({"target_force", "must be above noise_threshold"});
      }
      if (!errors.empty()) {
        ok = false;
        message = joinErrors(errors);
      }
      goals[s] = config.target_force;
    }
  }
  if (ok) {
    const auto saved = parameters_.sensors;
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
      parameters_.sensors[s].goal_force = goals[s];
    }
    ok = applyTuning(tuning, message);
    if (!ok) parameters_.sensors = saved;
  }
  if (!ok) {
    ROS_ERROR_STREAM_NAMED(this->name_, "dynamic_reconfigure rejected: " << message);
  } else if (new_target) {
    reconfigure_target_ = config.target_force;
    goals_in_.write(goals);
  }
  config = configInForce();  // what is in force, accepted or not
}

bool TactileGraspController::applyAndShow(const core::ForceControlTuning& tuning,
                                          std::string& message) {
  const bool ok = applyTuning(tuning, message);
  if (ok) showInReconfigure();
  return ok;
}

bool TactileGraspController::setTargetForce(SetTargetForce::Request& req,
                                            SetTargetForce::Response& res) {
  boost::recursive_mutex::scoped_lock guard(services_mutex_);
  ForceArray goals{};
  for (std::size_t s = 0; s < parameters_.sensors.size(); ++s)
    goals[s] = parameters_.sensors[s].goal_force;
  std::vector<core::ParameterError> errors;
  if (req.sensors.empty()) {
    if (req.forces.size() != 1) {
      errors.push_back({"forces", "give one force for all sensors, or names with forces"});
    } else {
      for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) goals[s] = req.forces[0];
    }
  } else if (req.sensors.size() != req.forces.size()) {
    errors.push_back({"forces", "needs one value per name in sensors"});
  } else {
    for (std::size_t k = 0; k < req.sensors.size(); ++k) {
      const auto it = std::find_if(parameters_.sensors.begin(), parameters_.sensors.end(),
                                   [&](const auto& s) { return s.name == req.sensors[k]; });
      if (it == parameters_.sensors.end()) {
        errors.push_back({"sensors", "'" + req.sensors[k] + "' is not a configured sensor"});
      } else {
        goals[it - parameters_.sensors.begin()] = req.forces[k];
      }
    }
  }
  if (errors.empty()) {
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) {
      auto e = core::validateGoalForce(parameters_.sensors[s], goals[s]);
      if (!(goals[s] > parameters_.tuning.noise_threshold)) {
        e.push_back({"sensors[" + parameters_.sensors[s].name + "].goal_force",
                     "must be above noise_threshold"});
      }
      errors.insert(errors.end(), e.begin(), e.end());
    }
  }
  res.success = errors.empty();
  if (!res.success) {
    res.message = joinErrors(errors);
    return true;
  }
  for (std::size_t s = 0; s < parameters_.sensors.size(); ++s)
    parameters_.sensors[s].goal_force = goals[s];
  goals_in_.write(goals);
  reconfigure_target_ = goals[0];
  showInReconfigure();
  res.message = "ok";
  return true;
}

bool TactileGraspController::setGains(SetGains::Request& req, SetGains::Response& res) {
  boost::recursive_mutex::scoped_lock guard(services_mutex_);
  auto tuning = parameters_.tuning;
  tuning.kp = req.kp;
  tuning.ki = req.ki;
  res.success = applyAndShow(tuning, res.message);
  return true;
}

bool TactileGraspController::setStiffness(SetStiffness::Request& req, SetStiffness::Response& res) {
  boost::recursive_mutex::scoped_lock guard(services_mutex_);
  auto tuning = parameters_.tuning;
  tuning.stiffness = req.stiffness;
  res.success = applyAndShow(tuning, res.message);
  return true;
}

bool TactileGraspController::setNoiseThreshold(SetNoiseThreshold::Request& req,
                                               SetNoiseThreshold::Response& res) {
  boost::recursive_mutex::scoped_lock guard(services_mutex_);
  auto tuning = parameters_.tuning;
  tuning.noise_threshold = req.threshold;
  res.success = applyAndShow(tuning, res.message);
  return true;
}

bool TactileGraspController::setMode(SetMode::Request& req, SetMode::Response& res) {
  boost::recursive_mutex::scoped_lock guard(services_mutex_);
  auto tuning = parameters_.tuning;
  try {
    tuning.mode = core::parseForceControlMode(req.mode);
  } catch (const std::invalid_argument& e) {
    res.success = false;
    res.message = e.what();
    return true;
  }
  res.success = applyAndShow(tuning, res.message);
  return true;
}

// ---- The control cycle (real-time) --------------------------------------------------------

void TactileGraspController::finishGoal(RealtimeGoalHandle* goal, bool succeeded,
                                        const std::string& text) {
  // Only the loop clears a goal it ends; a concurrent cancel has cleared it already.
  RealtimeGoalHandle* expected = goal;
  if (!grasp_goal_.compare_exchange_strong(expected, nullptr, std::memory_order_acq_rel)) return;
  auto& result = goal->preallocated_result_;
  result->error_code = succeeded
                           ? control_msgs::FollowJointTrajectoryResult::SUCCESSFUL
                           : control_msgs::FollowJointTrajectoryResult::GOAL_TOLERANCE_VIOLATED;
  result->error_string.assign(text, 0, std::min(text.size(), kResultCapacity));
  if (succeeded) {
    goal->setSucceeded(result);
  } else {
    goal->setAborted(result);
  }
}

void TactileGraspController::updateFuncExtensionPoint(const Trajectory& curr_traj,
                                                      const TimeData& time_data) {
  const double now = time_data.time.toSec();
  const double dt = time_data.period.toSec();
  const std::size_t nj = this->joint_names_.size();

  const std::uint32_t generation = grasp_generation_.load(std::memory_order_acquire);
  if (generation != seen_generation_) {
    seen_generation_ = generation;
    grasp_running_ = tactile_goal_.load(std::memory_order_acquire);
    frozen_ = false;
    ever_contact_ = false;
    for (std::size_t j = 0; j < nj; ++j) q_(j) = this->current_state_.position[j];
    sent_ = q_;
    core_->start(now, q_);
    trajectory_end_ =
        curr_traj.empty() || curr_traj[0].empty() ? 0.0 : curr_traj[0].back().endTime();
  }

  // Parameters and samples that arrived since the last cycle.
  core::ForceControlTuning tuning;
  if (tuning_in_.read(tuning)) core_->setTuning(tuning);
  if (goals_in_.read(goals_)) {
    for (std::size_t s = 0; s < samples_.size(); ++s) core_->setGoalForce(s, goals_[s]);
  }
  if (!tactile_handles_.empty()) {
    for (std::size_t s = 0; s < samples_.size(); ++s) {
      samples_[s] = {tactile_handles_[s].getForce(), tactile_handles_[s].getStamp()};
    }
  } else {
    SampleArray incoming;
    if (samples_in_.read(incoming)) {
      for (std::size_t s = 0; s < samples_.size(); ++s) samples_[s] = incoming[s];
    }
  }

  if (!grasp_running_) return;  // no grasp yet, or a release: plain JTC

  // desired_state_ holds JTC's fresh trajectory sample here; what the joints were last told is
  // sent_, and that is where a freeze must hold them (never the trajectory's end).
  if (hold_requested_.exchange(false, std::memory_order_acq_rel) && !frozen_) {
    frozen_ = true;
    held_ = sent_;
  }

  for (std::size_t j = 0; j < nj; ++j) {
    q_(j) = this->current_state_.position[j];
    q_trajectory_(j) = this->desired_state_.position[j];
  }
  const Eigen::VectorXd& command = core_->update(now, dt, q_, q_trajectory_, samples_);
  const core::GraspStatus& status = core_->status();
  events_since_publish_ |= status.events;

  bool stale = false;
  std::size_t stale_sensor = 0;
  for (std::size_t s = 0; s < status.sensors.size(); ++s) {
    ever_contact_ = ever_contact_ || status.sensors[s].contact;
    if (status.sensors[s].stale && !stale) {
      stale = true;
      stale_sensor = s;
    }
  }

  RealtimeGoalHandle* goal = grasp_goal_.load(std::memory_order_acquire);
  if (stale && !frozen_) {
    // Bad data: abort and hold every joint where it is commanded now.
    frozen_ = true;
    held_ = sent_;
    if (goal) finishGoal(goal, false, stale_messages_[stale_sensor]);
  } else if (goal) {
    const double uptime = time_data.uptime.toSec();
    if (status.outcome == core::GraspOutcome::kSucceeded) {
      finishGoal(goal, true, succeeded_message_);
    } else if (uptime >= trajectory_end_ && !ever_contact_) {
      finishGoal(goal, true, no_contact_message_);
    } else if (uptime >= trajectory_end_ + grasp_timeout_ && !inForceControl(status) &&
               core_->tuning().mode == core::ForceControlMode::kFinish) {
      finishGoal(goal, false, no_closure_message_);
    }
  }

  for (std::size_t j = 0; j < nj; ++j) {
    const double value = frozen_ ? held_(j) : command(j);
    if (value != this->desired_state_.position[j]) {
      this->desired_state_.position[j] = value;
      this->desired_state_.velocity[j] = 0.0;
      this->desired_state_.acceleration[j] = 0.0;
    }
    sent_(j) = value;
  }
  publishGraspState(time_data.time);
}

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
  msg.closure_pending = status.closure_pending;
  msg.outcome = static_cast<std::uint8_t>(status.outcome);
  msg.events = events_since_publish_;
  events_since_publish_ = 0;
  grasp_state_publisher_->unlockAndPublish();
}

}  // namespace tactile_grasp_controller

PLUGINLIB_EXPORT_CLASS(tactile_grasp_controller::TactileGraspController,
                       controller_interface::ControllerBase)
