// A finger's position servo as TIAGo's gripper has it, shared by both plants (the 1-D
// GripperPlant and the MuJoCo one): a PD law on the joint position around the finger's mass,
// with an effort limit that the low-level current protection lowers after a sustained
// overload (the decay the paper saw in Fig. 4) and a velocity limit. The servo gives the
// effort; each plant integrates its finger with it.
#pragma once

#include <algorithm>

namespace tactile_grasp_controller::core {

struct FingerServoConfig {
  double stiffness = 1000.0;              // N/m, position gain of the servo
  double damping_ratio = 1.0;             // 1, of the servo around the finger's mass
  double finger_mass = 0.05;              // kg, effective moving mass
  double max_velocity = 0.05;             // m/s
  double max_effort = 15.0;               // N, peak effort
  double continuous_effort = 6.0;         // N, what the current protection falls back to
  double overload_time = 2.0;             // s above continuous_effort before protection acts
  double protection_time_constant = 0.5;  // s, decay of the effort limit once it acts
  double lower_limit = 0.0;               // m
  double upper_limit = 0.045;             // m
};

class FingerServo {
 public:
  explicit FingerServo(const FingerServoConfig& config);

  // The effort (N, along the joint's opening direction) held over the next `h` s for
  // `command` (m), with the finger at `q` (m) moving at `v` (m/s).
  double effort(double h, double command, double q, double v);

  // A finger velocity within the servo's limit.
  double limitVelocity(double v) const {
    return std::clamp(v, -config_.max_velocity, config_.max_velocity);
  }

  double lastEffort() const { return effort_; }         // N
  double effortLimit() const { return effort_limit_; }  // N, where the protection has it
  const FingerServoConfig& config() const { return config_; }

 private:
  FingerServoConfig config_;
  double damping_;         // N s/m, from the damping ratio around the finger's mass
  double effort_ = 0.0;    // N
  double effort_limit_;    // N
  double overload_ = 0.0;  // s of accumulated overload
};

}  // namespace tactile_grasp_controller::core
