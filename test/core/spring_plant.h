// The ideal spring plant of the control-law tests: two prismatic fingers driven by first-order
// position servos, a fixed elastic object between them, and fingertip load cells sampled slowly,
// late and noisily. Deliberately simpler than core/gripper_plant.h, so that the law's own
// properties (convergence, overshoot) are tested apart from the gripper's dynamics.
// Allocation-free per step.
#pragma once

#include <array>
#include <cstdint>

#include "tactile_grasp_controller/core/contact_detector.h"
#include "tactile_grasp_controller/core/load_cells.h"

namespace tgc_test {

using tactile_grasp_controller::core::TactileSample;

struct SpringGripperConfig {
  double servo_bandwidth = 6.283;  // rad/s, first-order servo pole (1 Hz)
  double max_velocity = 0.05;      // m/s, per finger
  double finger_offset = 0.005;    // m, fingertip surface at y = +-(q + offset)
  double object_center = 0.0;      // m, along y in the gripper frame
  double object_radius = 0.0255;   // m
  double object_stiffness = 1000;  // N/m, per contact
  double sensor_rate = 100.0;      // Hz
  double sensor_latency = 0.005;   // s, acquisition to availability
  double noise_std = 0.0;          // N, Gaussian
  std::uint32_t seed = 1;
};

// Finger 0 is the left one (+y), finger 1 the right one (-y). q = 0 is closed.
class SpringGripperPlant {
 public:
  explicit SpringGripperPlant(const SpringGripperConfig& config, double q0 = 0.04);

  void step(double now, double dt, double command_left, double command_right);

  double position(int finger) const { return q_[finger]; }
  double force(int finger) const;  // N, true contact force
  const TactileSample& sample(int finger) const { return load_cells_.sample(finger); }

 private:
  SpringGripperConfig config_;
  std::array<double, 2> q_;
  tactile_grasp_controller::core::LoadCells load_cells_;
};

}  // namespace tgc_test
