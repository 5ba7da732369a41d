#include "tactile_grasp_controller/core/parameters.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace tactile_grasp_controller::core {
namespace {

std::string joinErrors(const std::vector<ParameterError>& errors) {
  std::ostringstream out;
  out << "invalid grasp parameters:";
  for (const auto& error : errors) out << "\n  " << error.field << ": " << error.message;
  return out.str();
}

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Collects errors with the field name and a uniform message.
class Checker {
 public:
  explicit Checker(std::vector<ParameterError>& errors) : errors_(errors) {}

  void finite(const std::string& field, double value) {
    if (!std::isfinite(value)) fail(field, number(value) + " is not a finite number");
  }
  // lower < value <= upper, or lower <= value <= upper when closed.
  void range(const std::string& field, double value, double lower, double upper,
             bool lower_closed) {
    const bool ok =
        std::isfinite(value) && (lower_closed ? value >= lower : value > lower) && value <= upper;
    if (!ok) {
      fail(field, number(value) + " is out of range: must be in " + (lower_closed ? "[" : "(") +
                      number(lower) + ", " + number(upper) + "]");
    }
  }
  void fail(const std::string& field, const std::string& message) {
    errors_.push_back({field, message});
  }

 private:
  std::vector<ParameterError>& errors_;
};

}  // namespace

InvalidParameters::InvalidParameters(std::vector<ParameterError> errors)
    : std::invalid_argument(joinErrors(errors)), errors_(std::move(errors)) {}

std::vector<ParameterError> validate(const ForceControlTuning& tuning) {
  std::vector<ParameterError> errors;
  Checker check(errors);
  check.range("kp", tuning.kp, 0.0, ParameterLimits::kMaxGain, true);
  check.range("ki", tuning.ki, 0.0, ParameterLimits::kMaxGain, true);
  if (tuning.kp == 0.0 && tuning.ki == 0.0) check.fail("kp", "kp and ki cannot both be 0");
  check.range("stiffness", tuning.stiffness, ParameterLimits::kMinStiffness,
              ParameterLimits::kMaxStiffness, true);
  check.range("noise_threshold", tuning.noise_threshold, 0.0, ParameterLimits::kMaxForce, false);
  if (tuning.mode != ForceControlMode::kHold && tuning.mode != ForceControlMode::kFinish) {
    check.fail("mode", "must be hold or finish");
  }
  return errors;
}

std::vector<ParameterError> validateGoalForce(const SensorParameters& sensor, double goal) {
  std::vector<ParameterError> errors;
  Checker(errors).range("sensors[" + sensor.name + "].goal_force", goal, 0.0, sensor.max_force,
                        false);
  return errors;
}

std::vector<ParameterError> validate(const GraspParameters& p) {
  std::vector<ParameterError> errors = validate(p.tuning);
  Checker check(errors);

  if (p.base_link.empty()) check.fail("base_link", "must name the hand base link");
  if (p.joints.empty()) check.fail("joints", "must list at least one controlled joint");
  std::set<std::string> joint_names;
  for (const auto& joint : p.joints) {
    if (joint.empty()) check.fail("joints", "contains an empty name");
    if (!joint_names.insert(joint).second) check.fail("joints", "'" + joint + "' is listed twice");
  }

  if (p.sensors.empty()) check.fail("sensors", "must list at least one sensor");
  std::set<std::string> sensor_names;
  for (std::size_t i = 0; i < p.sensors.size(); ++i) {
    const auto& sensor = p.sensors[i];
    const std::string field =
        "sensors[" + (sensor.name.empty() ? std::to_string(i) : sensor.name) + "]";
    if (sensor.name.empty()) check.fail(field + ".name", "must not be empty");
    if (!sensor_names.insert(sensor.name).second) {
      check.fail(field + ".name", "'" + sensor.name + "' is listed twice");
    }
    if (sensor.frame.empty()) check.fail(field + ".frame", "must name the sensor's URDF link");
    const double norm = sensor.normal_axis.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-6) {
      check.fail(field + ".normal_axis", "must be a unit vector, has norm " + number(norm));
    }
    check.range(field + ".max_force", sensor.max_force, p.tuning.noise_threshold,
                ParameterLimits::kMaxForce, false);
    check.range(field + ".goal_force", sensor.goal_force, 0.0, sensor.max_force, false);
    if (sensor.goal_force <= p.tuning.noise_threshold) {
      check.fail(field + ".goal_force", number(sensor.goal_force) +
                                            " must be above noise_threshold " +
                                            number(p.tuning.noise_threshold));
    }
  }

  check.range("release_threshold", p.release_threshold, 0.0, p.tuning.noise_threshold, true);
  if (p.release_threshold >= p.tuning.noise_threshold) {
    check.fail("release_threshold", "must be below noise_threshold (hysteresis)");
  }
  check.range("contact_samples", p.contact_samples, 1, ParameterLimits::kMaxSamples, true);
  check.range("release_samples", p.release_samples, 1, ParameterLimits::kMaxSamples, true);
  check.range("sensor_timeout", p.sensor_timeout, 0.0, 10.0, false);
  check.range("goal_tolerance", p.goal_tolerance, 0.0, ParameterLimits::kMaxForce, false);
  check.range("settle_time", p.settle_time, 0.0, 60.0, true);
  check.range("jacobian_damping", p.jacobian_damping, 0.0, 1.0, false);
  check.range("max_delta_q", p.max_delta_q, 0.0, 1.0, false);
  check.range("backoff_speed", p.backoff_speed, 0.0, 1.0, false);
  check.range("friction_coefficient", p.friction_coefficient, 0.0, 10.0, true);
  check.range("torsion_coefficient", p.torsion_coefficient, 0.0, 1.0, true);
  check.range("friction_cone_edges", p.friction_cone_edges, ParameterLimits::kMinConeEdges,
              ParameterLimits::kMaxConeEdges, true);

  if (p.closure_predicate == ClosurePredicate::kSubsets) {
    if (p.closure_subsets.empty()) {
      check.fail("closure_subsets", "closure_predicate 'subsets' needs at least one subset");
    }
    for (const auto& subset : p.closure_subsets) {
      if (subset.empty()) check.fail("closure_subsets", "contains an empty subset");
      for (const auto& name : subset) {
        if (!sensor_names.count(name)) {
          check.fail("closure_subsets", "'" + name + "' is not a configured sensor");
        }
      }
    }
  } else if (!p.closure_subsets.empty()) {
    check.fail("closure_subsets", "is only used with closure_predicate 'subsets'");
  }
  return errors;
}

void checkParameters(const GraspParameters& parameters) {
  auto errors = validate(parameters);
  if (!errors.empty()) throw InvalidParameters(std::move(errors));
}

namespace {

template <typename T>
T read(const YAML::Node& node, const std::string& field, std::vector<ParameterError>& errors,
       T fallback) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    errors.push_back({field, "cannot be read as the expected type"});
    return fallback;
  }
}

void readSensor(const YAML::Node& node, std::size_t index, SensorParameters& sensor,
                std::vector<ParameterError>& errors) {
  const std::string field = "sensors[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    errors.push_back({field, "must be a map with name, frame, normal_axis, goal_force, max_force"});
    return;
  }
  for (const auto& item : node) {
    const auto key = item.first.as<std::string>();
    const auto& value = item.second;
    if (key == "name") {
      sensor.name = read<std::string>(value, field + ".name", errors, "");
    } else if (key == "frame") {
      sensor.frame = read<std::string>(value, field + ".frame", errors, "");
    } else if (key == "normal_axis") {
      auto axis = read<std::vector<double>>(value, field + ".normal_axis", errors, {});
      if (axis.size() != 3) {
        errors.push_back({field + ".normal_axis", "must have three components"});
      } else {
        sensor.normal_axis = Eigen::Vector3d(axis[0], axis[1], axis[2]);
      }
    } else if (key == "goal_force") {
      sensor.goal_force = read<double>(value, field + ".goal_force", errors, sensor.goal_force);
    } else if (key == "max_force") {
      sensor.max_force = read<double>(value, field + ".max_force", errors, sensor.max_force);
    } else {
      errors.push_back({field + "." + key, "is not a known sensor parameter"});
    }
  }
}

}  // namespace

GraspParameters parametersFromYaml(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string("grasp parameters are not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("grasp parameters must be a YAML map");

  GraspParameters p;
  std::vector<ParameterError> errors;
  for (const auto& item : root) {
    const auto key = item.first.as<std::string>();
    const auto& v = item.second;
    if (key == "base_link") {
      p.base_link = read<std::string>(v, key, errors, "");
    } else if (key == "joints") {
      p.joints = read<std::vector<std::string>>(v, key, errors, {});
    } else if (key == "sensors") {
      if (!v.IsSequence()) {
        errors.push_back({key, "must be a list of sensors"});
        continue;
      }
      p.sensors.resize(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) readSensor(v[i], i, p.sensors[i], errors);
    } else if (key == "kp") {
      p.tuning.kp = read<double>(v, key, errors, p.tuning.kp);
    } else if (key == "ki") {
      p.tuning.ki = read<double>(v, key, errors, p.tuning.ki);
    } else if (key == "stiffness") {
      p.tuning.stiffness = read<double>(v, key, errors, p.tuning.stiffness);
    } else if (key == "noise_threshold") {
      p.tuning.noise_threshold = read<double>(v, key, errors, p.tuning.noise_threshold);
    } else if (key == "mode") {
      try {
        p.tuning.mode = parseForceControlMode(read<std::string>(v, key, errors, "finish"));
      } catch (const std::invalid_argument& e) {
        errors.push_back({key, e.what()});
      }
    } else if (key == "release_threshold") {
      p.release_threshold = read<double>(v, key, errors, p.release_threshold);
    } else if (key == "contact_samples") {
      p.contact_samples = read<int>(v, key, errors, p.contact_samples);
    } else if (key == "release_samples") {
      p.release_samples = read<int>(v, key, errors, p.release_samples);
    } else if (key == "sensor_timeout") {
      p.sensor_timeout = read<double>(v, key, errors, p.sensor_timeout);
    } else if (key == "goal_tolerance") {
      p.goal_tolerance = read<double>(v, key, errors, p.goal_tolerance);
    } else if (key == "settle_time") {
      p.settle_time = read<double>(v, key, errors, p.settle_time);
    } else if (key == "jacobian_damping") {
      p.jacobian_damping = read<double>(v, key, errors, p.jacobian_damping);
    } else if (key == "max_delta_q") {
      p.max_delta_q = read<double>(v, key, errors, p.max_delta_q);
    } else if (key == "backoff_speed") {
      p.backoff_speed = read<double>(v, key, errors, p.backoff_speed);
    } else if (key == "closure_predicate") {
      try {
        p.closure_predicate = parseClosurePredicate(read<std::string>(v, key, errors, "geometric"));
      } catch (const std::invalid_argument& e) {
        errors.push_back({key, e.what()});
      }
    } else if (key == "closure_subsets") {
      p.closure_subsets = read<std::vector<std::vector<std::string>>>(v, key, errors, {});
    } else if (key == "contact_model") {
      try {
        p.contact_model = parseContactModel(read<std::string>(v, key, errors, "soft_finger"));
      } catch (const std::invalid_argument& e) {
        errors.push_back({key, e.what()});
      }
    } else if (key == "friction_coefficient") {
      p.friction_coefficient = read<double>(v, key, errors, p.friction_coefficient);
    } else if (key == "torsion_coefficient") {
      p.torsion_coefficient = read<double>(v, key, errors, p.torsion_coefficient);
    } else if (key == "friction_cone_edges") {
      p.friction_cone_edges = read<int>(v, key, errors, p.friction_cone_edges);
    } else {
      errors.push_back({key, "is not a known grasp parameter"});
    }
  }
  if (!errors.empty()) throw InvalidParameters(std::move(errors));
  checkParameters(p);
  return p;
}

GraspParameters parametersFromYamlFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot read grasp parameters from '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  return parametersFromYaml(text.str());
}

}  // namespace tactile_grasp_controller::core
