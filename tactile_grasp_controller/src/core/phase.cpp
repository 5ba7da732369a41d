#include "tactile_grasp_controller/core/phase.h"

#include <stdexcept>

namespace tactile_grasp_controller::core {

const char* toString(Phase phase) {
  switch (phase) {
    case Phase::kTrajectory:
      return "trajectory";
    case Phase::kContact:
      return "contact";
    case Phase::kForceControl:
      return "force_control";
  }
  return "unknown";
}

const char* toString(ForceControlMode mode) {
  return mode == ForceControlMode::kHold ? "hold" : "finish";
}

const char* toString(ClosurePredicate predicate) {
  switch (predicate) {
    case ClosurePredicate::kGeometric:
      return "geometric";
    case ClosurePredicate::kAllSensors:
      return "all_sensors";
    case ClosurePredicate::kSubsets:
      return "subsets";
  }
  return "unknown";
}

const char* toString(ContactModel model) {
  return model == ContactModel::kSoftFinger ? "soft_finger" : "point_with_friction";
}

const char* toString(ContactDetection detection) {
  return detection == ContactDetection::kCusum ? "cusum" : "threshold";
}

const char* toString(DriftCompensation drift) {
  switch (drift) {
    case DriftCompensation::kHold:
      return "hold";
    case DriftCompensation::kAlways:
      return "always";
    case DriftCompensation::kNone:
      break;
  }
  return "none";
}

const char* toString(SettleCriterion criterion) {
  return criterion == SettleCriterion::kWindow ? "window" : "each_cycle";
}

ForceControlMode parseForceControlMode(const std::string& text) {
  if (text == "hold") return ForceControlMode::kHold;
  if (text == "finish") return ForceControlMode::kFinish;
  throw std::invalid_argument("mode '" + text + "' is not one of: hold, finish");
}

ClosurePredicate parseClosurePredicate(const std::string& text) {
  if (text == "geometric") return ClosurePredicate::kGeometric;
  if (text == "all_sensors") return ClosurePredicate::kAllSensors;
  if (text == "subsets") return ClosurePredicate::kSubsets;
  throw std::invalid_argument("closure_predicate '" + text +
                              "' is not one of: geometric, all_sensors, subsets");
}

ContactModel parseContactModel(const std::string& text) {
  if (text == "soft_finger") return ContactModel::kSoftFinger;
  if (text == "point_with_friction") return ContactModel::kPointWithFriction;
  throw std::invalid_argument("contact_model '" + text +
                              "' is not one of: soft_finger, point_with_friction");
}

ContactDetection parseContactDetection(const std::string& text) {
  if (text == "threshold") return ContactDetection::kThreshold;
  if (text == "cusum") return ContactDetection::kCusum;
  throw std::invalid_argument("contact_detection '" + text + "' is not one of: threshold, cusum");
}

SettleCriterion parseSettleCriterion(const std::string& text) {
  if (text == "each_cycle") return SettleCriterion::kEachCycle;
  if (text == "window") return SettleCriterion::kWindow;
  throw std::invalid_argument("settle_criterion '" + text + "' is not one of: each_cycle, window");
}

DriftCompensation parseDriftCompensation(const std::string& text) {
  if (text == "none") return DriftCompensation::kNone;
  if (text == "hold") return DriftCompensation::kHold;
  if (text == "always") return DriftCompensation::kAlways;
  throw std::invalid_argument("drift_compensation '" + text +
                              "' is not one of: none, hold, always");
}

}  // namespace tactile_grasp_controller::core
