// Per-sensor contact detection from slow, noisy force samples.
#pragma once

#include <cstdint>
#include <limits>

#include "tactile_grasp_controller/core/cusum.h"
#include "tactile_grasp_controller/core/phase.h"

namespace tactile_grasp_controller::core {

// The latest sample of one sensor as the real-time loop sees it: the loop runs at 1 kHz, the
// sensors at 100-180 Hz, so most cycles see the same sample again; only a newer stamp counts.
struct TactileSample {
  double force = 0.0;   // N, normal force, positive pushes the object
  double stamp = -1.0;  // s, acquisition time; negative means "never received"
};

// Why a sample was not taken (the last reason is kept, every rejection is counted).
enum class SampleRejection : std::uint8_t {
  kNone = 0,
  kBadStamp = 1,   // the stamp is NaN or infinite
  kFuture = 2,     // stamped later than now + max_stamp_skew
  kBackwards = 3,  // stamped before the last accepted sample
  kTooOld = 4,     // stamped earlier than now - (max_latency + max_stamp_skew)
};

const char* toString(SampleRejection rejection);

struct ContactStatus {
  bool contact = false;
  // No acceptable sample arrived within the timeout, by the controller's own clock.
  bool stale = false;
  bool invalid = false;  // the last accepted sample's force is NaN or infinite
  bool new_sample = false;
  double force = 0.0;   // N, last valid force (0 before any)
  double stamp = -1.0;  // s, acquisition stamp of that force (-1 before any)
  // s, stamp of the first sample of the evidence that declared the current contact: the first
  // of the streak above the threshold, or the CUSUM's change point (its first sample after its
  // statistic was last 0); NaN without contact
  double onset_stamp = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t rejected = 0;  // samples rejected since configure()
  SampleRejection last_rejection = SampleRejection::kNone;
};

// Contact, by `detection`: threshold, `contact_samples` consecutive new samples above the
// noise threshold (the paper's); cusum, an alarm of a CUSUM on the new samples (cusum.h),
// restarted whenever contact is released. Release, either way, needs `release_samples`
// consecutive new samples below the release threshold.
//
// The one staleness rule of the project. A sample is new when its stamp differs from the one
// seen last cycle; it is accepted when its stamp is finite, newer than the last accepted one,
// and within [now - max_latency - max_stamp_skew, now + max_stamp_skew]. A sensor is stale when no
// sample was accepted for `timeout` by the controller's clock (arrival), so a sender whose clock
// is off by less than max_stamp_skew is never stale for it, and a sample stamped in the future
// cannot freeze a sensor's value. A non-finite force in an accepted sample makes the sensor
// invalid until a finite one arrives.
// Real-time safe: no allocation, no locks.
class ContactDetector {
 public:
  struct Config {
    double noise_threshold = 0.21;   // N
    double release_threshold = 0.1;  // N
    int contact_samples = 1;
    int release_samples = 3;
    double timeout = 0.1;          // s
    double max_stamp_skew = 0.05;  // s, tolerated offset between the sender's clock and ours
    double max_latency = 0.1;      // s, oldest a sample may be on arrival (beyond the skew)
    ContactDetection detection = ContactDetection::kThreshold;
    double cusum_drift = 0.05;     // N, subtracted from each sample (cusum)
    double cusum_threshold = 0.3;  // N, alarm when the sum exceeds it (cusum)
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
  double last_seen_stamp_ = -1.0;      // stamp of the sample seen last cycle, taken or not
  double last_accepted_stamp_ = -1.0;  // newest accepted stamp
  double last_arrival_ = -1.0;         // controller time at which it was accepted
  double first_update_ = -1.0;         // controller time of the first update after configure()
  int above_count_ = 0;
  int below_count_ = 0;
  double streak_start_ = 0.0;  // stamp of the first sample of the streak above the threshold
  double change_point_ = 0.0;  // stamp of the CUSUM's first sample since it was last 0
  Cusum cusum_;
};

}  // namespace tactile_grasp_controller::core
