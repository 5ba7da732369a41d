#include "tactile_grasp_controller/core/finger_servo.h"

#include <cmath>

namespace tactile_grasp_controller::core {

FingerServo::FingerServo(const FingerServoConfig& config)
    : config_(config),
      damping_(2.0 * config.damping_ratio * std::sqrt(config.stiffness * config.finger_mass)),
      effort_limit_(config.max_effort) {}

double FingerServo::effort(double h, double command, double q, double v) {
  const auto& s = config_;
  const double wanted = s.stiffness * (command - q) - damping_ * v;
  // Current protection: a sustained overload lowers the limit to the continuous effort; it
  // recovers as the overload time cools down.
  overload_ = std::max(0.0, overload_ + (std::abs(wanted) > s.continuous_effort ? h : -h));
  const double target = overload_ > s.overload_time ? s.continuous_effort : s.max_effort;
  effort_limit_ += (target - effort_limit_) * (h / s.protection_time_constant);
  effort_ = std::clamp(wanted, -effort_limit_, effort_limit_);
  return effort_;
}

}  // namespace tactile_grasp_controller::core
