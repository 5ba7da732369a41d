#include "spring_plant.h"

#include <algorithm>
#include <cmath>

namespace tgc_test {
namespace {

tactile_grasp_controller::core::LoadCellConfig loadCellConfig(const SpringGripperConfig& c) {
  tactile_grasp_controller::core::LoadCellConfig l;
  l.rate = c.sensor_rate;
  l.latency = c.sensor_latency;
  l.noise_std = {c.noise_std, c.noise_std};
  l.bias_error = {0.0, 0.0};
  l.quantum = 0.0;  // the ideal plant publishes the value unrounded
  return l;
}

}  // namespace

SpringGripperPlant::SpringGripperPlant(const SpringGripperConfig& config, double q0)
    : config_(config), q_{q0, q0}, load_cells_(loadCellConfig(config), config.seed) {}

double SpringGripperPlant::force(int finger) const {
  // Penetration of the fingertip surface into the object's surface on its side.
  const double tip = config_.finger_offset + q_[finger];
  const double surface = finger == 0 ? config_.object_center + config_.object_radius
                                     : config_.object_radius - config_.object_center;
  return config_.object_stiffness * std::max(0.0, surface - tip);
}

void SpringGripperPlant::step(double now, double dt, double command_left, double command_right) {
  const std::array<double, 2> command{command_left, command_right};
  for (int f = 0; f < 2; ++f) {
    const double velocity = std::clamp(config_.servo_bandwidth * (command[f] - q_[f]),
                                       -config_.max_velocity, config_.max_velocity);
    q_[f] += velocity * dt;
  }
  // The core's load cells (the plants' own): sampled at the new positions, stamped `now`.
  load_cells_.update(now, 1e-12, {force(0), force(1)});
}

}  // namespace tgc_test
