// Per-sensor contact detection from slow, noisy force samples.
#pragma once

#include <cstdint>

namespace tactile_grasp_controller::core {

// The latest sample of one sensor as the real-time loop sees it: the loop runs at 1 kHz, the
// sensors at 100-180 Hz, so most cycles see the same sample again; only a newer stamp counts.
struct TactileSample {
  double force = 0.0;   // N, normal force, positive pushes the object
  double stamp = -1.0;  // s, acquisition time; negative means "never received"
};

struct ContactStatus {
  bool contact = false;
  bool stale = false;  // no new sample within the timeout, or a NaN/inf value
  bool new_sample = false;
  double force = 0.0;  // N, last valid force (0 before any)
};

// Contact needs `contact_samples` consecutive new samples above the noise threshold; release
// needs `release_samples` consecutive new samples below the (lower) release threshold.
// Real-time safe: no allocation, no locks.
class ContactDetector {
 public:
  struct Config {
    double noise_threshold = 0.21;   // N
    double release_threshold = 0.1;  // N
    int contact_samples = 1;
    int release_samples = 3;
    double timeout = 0.1;  // s
  };

  // Non-real-time.
  void configure(const Config& config);

  // Real-time. Forget contact and counters (start of a grasp).
  void reset();
  // Real-time. The threshold may change at run time (service); contact state is kept.
  void setNoiseThreshold(double threshold) { config_.noise_threshold = threshold; }

  // Real-time. `now` is the controller's clock, in the same time base as the stamps.
  const ContactStatus& update(double now, const TactileSample& sample);

  const ContactStatus& status() const { return status_; }

 private:
  Config config_;
  ContactStatus status_;
  double last_stamp_ = -1.0;        // newest stamp seen, valid or not
  double last_valid_stamp_ = -1.0;  // newest stamp with a finite force
  bool last_sample_invalid_ = false;
  double reset_time_ = -1.0;
  int above_count_ = 0;
  int below_count_ = 0;
};

}  // namespace tactile_grasp_controller::core
