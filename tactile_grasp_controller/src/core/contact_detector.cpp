#include "tactile_grasp_controller/core/contact_detector.h"

#include <cmath>

namespace tactile_grasp_controller::core {

void ContactDetector::configure(const Config& config) {
  config_ = config;
  reset();
}

void ContactDetector::reset() {
  status_ = ContactStatus{};
  above_count_ = 0;
  below_count_ = 0;
  // Keep last_stamp_: a sample received before the reset is not new afterwards.
  reset_time_ = -1.0;
}

const ContactStatus& ContactDetector::update(double now, const TactileSample& sample) {
  if (reset_time_ < 0.0) reset_time_ = now;
  status_.new_sample = false;

  if (sample.stamp > last_stamp_) {
    last_stamp_ = sample.stamp;
    // A NaN is not a force: report it, count nothing, keep the last valid value.
    last_sample_invalid_ = !std::isfinite(sample.force);
    if (!last_sample_invalid_) {
      status_.new_sample = true;
      last_valid_stamp_ = sample.stamp;
      status_.force = sample.force;
      if (sample.force > config_.noise_threshold) {
        ++above_count_;
        below_count_ = 0;
      } else if (sample.force < config_.release_threshold) {
        ++below_count_;
        above_count_ = 0;
      } else {
        // Inside the hysteresis band: neither counts, both streaks end.
        above_count_ = 0;
        below_count_ = 0;
      }
      if (!status_.contact && above_count_ >= config_.contact_samples) status_.contact = true;
      if (status_.contact && below_count_ >= config_.release_samples) status_.contact = false;
    }
  }

  // Judged by the sample's own stamp: a message delayed in transport is as old as it says.
  // Before any valid sample, the clock starts at the first update after reset().
  const double reference = last_valid_stamp_ < 0.0 ? reset_time_ : last_valid_stamp_;
  status_.stale = last_sample_invalid_ || now - reference > config_.timeout;
  return status_;
}

}  // namespace tactile_grasp_controller::core
