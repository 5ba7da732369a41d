#include "spring_plant.h"

#include <algorithm>
#include <cmath>

namespace tgc_test {

SpringGripperPlant::SpringGripperPlant(const SpringGripperConfig& config, double q0)
    : config_(config), q_{q0, q0}, rng_(config.seed) {}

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
  if (now + 1e-12 >= next_sample_time_) {
    next_sample_time_ += 1.0 / config_.sensor_rate;
    for (int f = 0; f < 2; ++f) {
      if (pending_count_[f] == static_cast<int>(pending_[f].size())) continue;
      const double value = force(f) + config_.noise_std * noise_(rng_);
      pending_[f][pending_count_[f]++] = {now + config_.sensor_latency, {value, now}};
    }
  }
  for (int f = 0; f < 2; ++f) {
    int kept = 0;
    for (int i = 0; i < pending_count_[f]; ++i) {
      if (pending_[f][i].available_at <= now + 1e-12) {
        published_[f] = pending_[f][i].sample;
      } else {
        pending_[f][kept++] = pending_[f][i];
      }
    }
    pending_count_[f] = kept;
  }
}

}  // namespace tgc_test
