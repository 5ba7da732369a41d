#include "tactile_grasp_controller/core/parameters.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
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

std::vector<ParameterError> validateTuningChange(GraspParameters in_force,
                                                 const ForceControlTuning& tuning) {
  in_force.tuning = tuning;
  return validate(in_force);
}

std::vector<ParameterError> validateGoalChange(GraspParameters in_force, std::size_t sensor,
                                               double goal) {
  if (sensor >= in_force.sensors.size()) {
    return {{"sensor", "index " + std::to_string(sensor) + ": the controller has " +
                           std::to_string(in_force.sensors.size()) + " sensors"}};
  }
  in_force.sensors[sensor].goal_force = goal;
  return validate(in_force);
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
    // Where the sensor is: exactly one of frame or parent, origin with parent only.
    const bool has_frame = !sensor.frame.empty();
    const bool has_parent = !sensor.parent.empty();
    if (!has_frame && !has_parent) {
      check.fail(field + ".frame",
                 "must name the sensor's URDF link, or give parent (a URDF link) and origin");
    } else if (has_frame && has_parent) {
      check.fail(field + ".parent", "give either frame or parent with origin, not both");
    }
    if (has_parent && !sensor.origin) {
      check.fail(field + ".origin",
                 "is required with parent: the sensor frame's xyz [m] and rpy [rad] in '" +
                     sensor.parent + "'");
    }
    if (!has_parent && sensor.origin) check.fail(field + ".origin", "is only used with parent");
    if (sensor.origin) {
      if (!sensor.origin->xyz.allFinite()) {
        check.fail(field + ".origin.xyz", "must be three finite numbers (m)");
      }
      if (!sensor.origin->rpy.allFinite()) {
        check.fail(field + ".origin.rpy", "must be three finite numbers (rad)");
      }
    }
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
  if (p.contact_detection != ContactDetection::kThreshold &&
      p.contact_detection != ContactDetection::kCusum) {
    check.fail("contact_detection", "must be threshold or cusum");
  }
  check.range("noise_sigma", p.noise_sigma, 0.0, ParameterLimits::kMaxForce, false);
  check.range("contact_min_force", p.contact_min_force, 0.0, ParameterLimits::kMaxForce, false);
  check.range("false_alarms_per_hour", p.false_alarms_per_hour, 0.0, 3.6e6, false);
  check.range("sensor_rate", p.sensor_rate, 0.0, 1.0e5, false);
  // The CUSUM alarms on samples above its drift; below release_threshold they would release
  // the contact again at once (chatter).
  if (p.contact_detection == ContactDetection::kCusum &&
      p.contact_min_force / 2.0 < p.release_threshold) {
    check.fail("contact_min_force", number(p.contact_min_force) +
                                        " must be at least twice release_threshold " +
                                        number(p.release_threshold) + " (contact_detection cusum)");
  }
  if (p.reapproach_distance != std::numeric_limits<double>::infinity()) {
    check.range("reapproach_distance", p.reapproach_distance, 0.0, 1.0, true);
  }
  check.range("contact_samples", p.contact_samples, 1, ParameterLimits::kMaxSamples, true);
  check.range("release_samples", p.release_samples, 1, ParameterLimits::kMaxSamples, true);
  check.range("sensor_timeout", p.sensor_timeout, 0.0, 10.0, false);
  check.range("max_stamp_skew", p.max_stamp_skew, 0.0, 3600.0, true);
  check.range("max_sensor_latency", p.max_sensor_latency, 0.0, 10.0, false);
  check.range("goal_tolerance", p.goal_tolerance, 0.0, ParameterLimits::kMaxForce, false);
  check.range("settle_time", p.settle_time, 0.0, 60.0, true);
  check.range("settle_timeout", p.settle_timeout, 0.0, 3600.0, false);
  if (p.settle_criterion != SettleCriterion::kEachCycle &&
      p.settle_criterion != SettleCriterion::kWindow) {
    check.fail("settle_criterion", "must be each_cycle or window");
  }
  if (p.settle_criterion == SettleCriterion::kWindow &&
      !(p.settle_time * p.sensor_rate <= ParameterLimits::kMaxSettleSamples)) {
    check.fail("settle_time", number(p.settle_time) + " s at sensor_rate " + number(p.sensor_rate) +
                                  " Hz holds more than " +
                                  std::to_string(ParameterLimits::kMaxSettleSamples) +
                                  " samples (settle_criterion window)");
  }
  if (std::isfinite(p.settle_timeout) && p.settle_timeout <= p.settle_time) {
    check.fail("settle_timeout", "must be longer than settle_time");
  }
  check.range("jacobian_damping", p.jacobian_damping, 0.0, 1.0, false);
  check.range("stiffness_min", p.stiffness_min, ParameterLimits::kMinStiffness,
              ParameterLimits::kMaxStiffness, true);
  check.range("stiffness_max", p.stiffness_max, ParameterLimits::kMinStiffness,
              ParameterLimits::kMaxStiffness, true);
  if (!(p.stiffness_min <= p.stiffness_max)) {
    check.fail("stiffness_max", number(p.stiffness_max) + " must be at least stiffness_min " +
                                    number(p.stiffness_min));
  }
  if (p.stiffness_estimation &&
      !(p.tuning.stiffness >= p.stiffness_min && p.tuning.stiffness <= p.stiffness_max)) {
    check.fail("stiffness", number(p.tuning.stiffness) + " must lie within [stiffness_min " +
                                number(p.stiffness_min) + ", stiffness_max " +
                                number(p.stiffness_max) + "] (stiffness_estimation)");
  }
  check.range("stiffness_memory", p.stiffness_memory, 0.0, 3600.0, false);
  check.range("stiffness_min_excitation", p.stiffness_min_excitation, 0.0, 1.0, false);
  if (p.drift_compensation != DriftCompensation::kNone &&
      p.drift_compensation != DriftCompensation::kHold &&
      p.drift_compensation != DriftCompensation::kAlways) {
    check.fail("drift_compensation", "must be none, hold or always");
  }
  check.range("drift_kp", p.drift_kp, 0.0, ParameterLimits::kMaxGain, true);
  check.range("drift_ki", p.drift_ki, 0.0, ParameterLimits::kMaxGain, true);
  check.range("drift_max_offset", p.drift_max_offset, 0.0, 1.0, true);
  check.range("drift_balance_rate", p.drift_balance_rate, 0.0, ParameterLimits::kMaxGain, true);
  check.range("drift_tolerance", p.drift_tolerance, 0.0, 1.0, true);
  if (p.proportional_cutoff != std::numeric_limits<double>::infinity()) {
    check.range("proportional_cutoff", p.proportional_cutoff, 0.0, 1.0e5, false);
  }
  check.range("max_delta_q", p.max_delta_q, 0.0, 1.0, false);
  check.range("backoff_speed", p.backoff_speed, 0.0, 1.0, false);
  check.range("overload_stiffness_ratio", p.overload_stiffness_ratio, 0.0, 100.0, true);
  check.range("rejoin_speed", p.rejoin_speed, 0.0, 10.0, false);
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

// Three numbers, or nothing (and an error naming the field).
std::optional<Eigen::Vector3d> readVector3(const YAML::Node& node, const std::string& field,
                                           std::vector<ParameterError>& errors) {
  const auto values = read<std::vector<double>>(node, field, errors, {});
  if (values.size() != 3) {
    errors.push_back({field, "must have three components"});
    return std::nullopt;
  }
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

// origin: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}, as a URDF <origin>; either may be left out
// (zero).
FixedOrigin readOrigin(const YAML::Node& node, const std::string& field,
                       std::vector<ParameterError>& errors) {
  FixedOrigin origin;
  if (!node.IsMap()) {
    errors.push_back({field, "must be a map {xyz: [x, y, z], rpy: [roll, pitch, yaw]} (m, rad)"});
    return origin;
  }
  for (const auto& item : node) {
    const auto key = item.first.as<std::string>();
    if (key == "xyz" || key == "rpy") {
      if (const auto v = readVector3(item.second, field + "." + key, errors)) {
        (key == "xyz" ? origin.xyz : origin.rpy) = *v;
      }
    } else {
      errors.push_back({field + "." + key, "is not a key of origin (xyz, rpy)"});
    }
  }
  return origin;
}

void readSensor(const YAML::Node& node, std::size_t index, SensorParameters& sensor,
                std::vector<ParameterError>& errors) {
  const std::string field = "sensors[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    errors.push_back({field,
                      "must be a map with name, frame (or parent and origin), normal_axis, "
                      "goal_force, max_force"});
    return;
  }
  for (const auto& item : node) {
    const auto key = item.first.as<std::string>();
    const auto& value = item.second;
    if (key == "name") {
      sensor.name = read<std::string>(value, field + ".name", errors, "");
    } else if (key == "frame") {
      sensor.frame = read<std::string>(value, field + ".frame", errors, "");
    } else if (key == "parent") {
      sensor.parent = read<std::string>(value, field + ".parent", errors, "");
    } else if (key == "origin") {
      sensor.origin = readOrigin(value, field + ".origin", errors);
    } else if (key == "normal_axis") {
      if (const auto axis = readVector3(value, field + ".normal_axis", errors)) {
        sensor.normal_axis = *axis;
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

// Stores one value of the YAML map into the parameters, recording errors by field name.
using FieldReader =
    std::function<void(const YAML::Node&, GraspParameters&, std::vector<ParameterError>&)>;

template <typename T, typename Member>
FieldReader plain(const std::string& field, Member member) {
  return [field, member](const YAML::Node& node, GraspParameters& p,
                         std::vector<ParameterError>& errors) {
    T& target = member(p);
    target = read<T>(node, field, errors, target);
  };
}

template <typename Enum>
FieldReader named(const std::string& field, Enum (*parse)(const std::string&),
                  std::function<Enum&(GraspParameters&)> member) {
  return [field, parse, member](const YAML::Node& node, GraspParameters& p,
                                std::vector<ParameterError>& errors) {
    try {
      member(p) = parse(read<std::string>(node, field, errors, ""));
    } catch (const std::invalid_argument& e) {
      errors.push_back({field, e.what()});
    }
  };
}

const std::map<std::string, FieldReader>& fieldReaders() {
  using P = GraspParameters;
  static const std::map<std::string, FieldReader> readers = {
      {"base_link", plain<std::string>(
                        "base_link", [](P & p) -> auto& { return p.base_link; })},
      {"joints", plain<std::vector<std::string>>(
                     "joints", [](P & p) -> auto& { return p.joints; })},
      {"sensors",
       [](const YAML::Node& node, P& p, std::vector<ParameterError>& errors) {
         if (!node.IsSequence()) {
           errors.push_back({"sensors", "must be a list of sensors"});
           return;
         }
         p.sensors.resize(node.size());
         for (std::size_t i = 0; i < node.size(); ++i) readSensor(node[i], i, p.sensors[i], errors);
       }},
      {"kp", plain<double>(
                 "kp", [](P & p) -> auto& { return p.tuning.kp; })},
      {"ki", plain<double>(
                 "ki", [](P & p) -> auto& { return p.tuning.ki; })},
      {"stiffness", plain<double>(
                        "stiffness", [](P & p) -> auto& { return p.tuning.stiffness; })},
      {"noise_threshold",
       plain<double>(
           "noise_threshold", [](P & p) -> auto& { return p.tuning.noise_threshold; })},
      {"mode", named<ForceControlMode>(
                   "mode", parseForceControlMode, [](P & p) -> auto& { return p.tuning.mode; })},
      {"contact_detection", named<ContactDetection>(
                                "contact_detection", parseContactDetection,
                                [](P & p) -> auto& { return p.contact_detection; })},
      {"noise_sigma", plain<double>(
                          "noise_sigma", [](P & p) -> auto& { return p.noise_sigma; })},
      {"contact_min_force",
       plain<double>(
           "contact_min_force", [](P & p) -> auto& { return p.contact_min_force; })},
      {"false_alarms_per_hour",
       plain<double>(
           "false_alarms_per_hour", [](P & p) -> auto& { return p.false_alarms_per_hour; })},
      {"sensor_rate", plain<double>(
                          "sensor_rate", [](P & p) -> auto& { return p.sensor_rate; })},
      {"reapproach_distance",
       plain<double>(
           "reapproach_distance", [](P & p) -> auto& { return p.reapproach_distance; })},
      {"release_threshold",
       plain<double>(
           "release_threshold", [](P & p) -> auto& { return p.release_threshold; })},
      {"contact_samples", plain<int>(
                              "contact_samples", [](P & p) -> auto& { return p.contact_samples; })},
      {"release_samples", plain<int>(
                              "release_samples", [](P & p) -> auto& { return p.release_samples; })},
      {"sensor_timeout", plain<double>(
                             "sensor_timeout", [](P & p) -> auto& { return p.sensor_timeout; })},
      {"max_stamp_skew", plain<double>(
                             "max_stamp_skew", [](P & p) -> auto& { return p.max_stamp_skew; })},
      {"max_sensor_latency",
       plain<double>(
           "max_sensor_latency", [](P & p) -> auto& { return p.max_sensor_latency; })},
      {"delay_compensation",
       plain<bool>(
           "delay_compensation", [](P & p) -> auto& { return p.delay_compensation; })},
      {"settle_timeout", plain<double>(
                             "settle_timeout", [](P & p) -> auto& { return p.settle_timeout; })},
      {"goal_tolerance", plain<double>(
                             "goal_tolerance", [](P & p) -> auto& { return p.goal_tolerance; })},
      {"settle_criterion", named<SettleCriterion>(
                               "settle_criterion", parseSettleCriterion,
                               [](P & p) -> auto& { return p.settle_criterion; })},
      {"settle_time", plain<double>(
                          "settle_time", [](P & p) -> auto& { return p.settle_time; })},
      {"stiffness_estimation",
       plain<bool>(
           "stiffness_estimation", [](P & p) -> auto& { return p.stiffness_estimation; })},
      {"stiffness_min", plain<double>(
                            "stiffness_min", [](P & p) -> auto& { return p.stiffness_min; })},
      {"stiffness_max", plain<double>(
                            "stiffness_max", [](P & p) -> auto& { return p.stiffness_max; })},
      {"stiffness_memory",
       plain<double>(
           "stiffness_memory", [](P & p) -> auto& { return p.stiffness_memory; })},
      {"stiffness_min_excitation",
       plain<double>(
           "stiffness_min_excitation", [](P & p) -> auto& { return p.stiffness_min_excitation; })},
      {"drift_compensation", named<DriftCompensation>(
                                 "drift_compensation", parseDriftCompensation,
                                 [](P & p) -> auto& { return p.drift_compensation; })},
      {"drift_kp", plain<double>(
                       "drift_kp", [](P & p) -> auto& { return p.drift_kp; })},
      {"drift_ki", plain<double>(
                       "drift_ki", [](P & p) -> auto& { return p.drift_ki; })},
      {"drift_max_offset",
       plain<double>(
           "drift_max_offset", [](P & p) -> auto& { return p.drift_max_offset; })},
      {"drift_balance_rate",
       plain<double>(
           "drift_balance_rate", [](P & p) -> auto& { return p.drift_balance_rate; })},
      {"drift_tolerance", plain<double>(
                              "drift_tolerance", [](P & p) -> auto& { return p.drift_tolerance; })},
      {"proportional_cutoff",
       plain<double>(
           "proportional_cutoff", [](P & p) -> auto& { return p.proportional_cutoff; })},
      {"jacobian_damping",
       plain<double>(
           "jacobian_damping", [](P & p) -> auto& { return p.jacobian_damping; })},
      {"max_delta_q", plain<double>(
                          "max_delta_q", [](P & p) -> auto& { return p.max_delta_q; })},
      {"backoff_speed", plain<double>(
                            "backoff_speed", [](P & p) -> auto& { return p.backoff_speed; })},
      {"overload_stiffness_ratio",
       plain<double>(
           "overload_stiffness_ratio", [](P & p) -> auto& { return p.overload_stiffness_ratio; })},
      {"rejoin_speed", plain<double>(
                           "rejoin_speed", [](P & p) -> auto& { return p.rejoin_speed; })},
      {"closure_predicate", named<ClosurePredicate>(
                                "closure_predicate", parseClosurePredicate,
                                [](P & p) -> auto& { return p.closure_predicate; })},
      {"closure_subsets", plain<std::vector<std::vector<std::string>>>(
                              "closure_subsets", [](P & p) -> auto& { return p.closure_subsets; })},
      {"contact_model",
       named<ContactModel>(
           "contact_model", parseContactModel, [](P & p) -> auto& { return p.contact_model; })},
      {"friction_coefficient",
       plain<double>(
           "friction_coefficient", [](P & p) -> auto& { return p.friction_coefficient; })},
      {"torsion_coefficient",
       plain<double>(
           "torsion_coefficient", [](P & p) -> auto& { return p.torsion_coefficient; })},
      {"friction_cone_edges",
       plain<int>(
           "friction_cone_edges", [](P & p) -> auto& { return p.friction_cone_edges; })},
  };
  return readers;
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
    const auto reader = fieldReaders().find(key);
    if (reader == fieldReaders().end()) {
      errors.push_back({key, "is not a known grasp parameter"});
    } else {
      reader->second(item.second, p, errors);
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
