// Run-time configuration: the services and dynamic_reconfigure, both over the core's one
// validation. Non-real-time; the values reach the loop through LatestValue hand-overs.
#include <algorithm>
#include <sstream>

#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"

namespace tactile_grasp_controller {
namespace {

std::string joinErrors(const std::vector<core::ParameterError>& errors) {
  std::ostringstream out;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    out << (i ? "; " : "") << errors[i].field << ": " << errors[i].message;
  }
  return out.str();
}

}  // namespace

void TactileGraspController::advertiseServices(ros::NodeHandle& controller_nh) {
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
}

bool TactileGraspController::applyTuning(const core::ForceControlTuning& tuning,
                                         std::string& message) {
  const auto errors = core::validateTuningChange(parameters_, tuning);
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
    for (std::size_t s = 0; s < parameters_.sensors.size(); ++s) goals[s] = config.target_force;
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
    // The one validation, the YAML's, of the parameters with the new goals.
    auto in_force = parameters_;
    for (std::size_t s = 0; s < in_force.sensors.size(); ++s)
      in_force.sensors[s].goal_force = goals[s];
    errors = core::validate(in_force);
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

}  // namespace tactile_grasp_controller
